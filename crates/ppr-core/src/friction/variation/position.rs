//! [`FrictionVariation`]: the levels and the stiffness varied along the travel by three
//! random fields, its limits and its validation.

use super::field::{MAX_MODES, RandomField};
use crate::error::Result;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;

/// Default number of Fourier modes of a field.
pub const DEFAULT_MODES: usize = 32;

/// No varied level or stiffness falls below this fraction of its nominal value: the factor
/// `1 + amplitude * f(y)` is clamped from below here (with amplitude 0.3 that is a 3-sigma
/// excursion of the field, rarer than 1 in 700 positions).
pub const MIN_FACTOR: f64 = 0.1;

/// Largest accepted `|start_position|`, mm. With [`CORRELATION_LENGTH_RANGE`] it keeps the
/// phase `kappa y` of every mode far inside the range (`< 2^51` turns) where the reduction
/// of [`cos_turns`](super::cos_turns) is exact.
pub const MAX_POSITION: f64 = 1e6;

/// Accepted correlation lengths, mm.
pub const CORRELATION_LENGTH_RANGE: (f64, f64) = (1e-6, 1e6);

/// Accepted periods of the periodic part, mm: with [`MAX_POSITION`] the phase `y / P` stays
/// far inside the exact range of [`cos_turns`](super::cos_turns).
pub const PERIOD_RANGE: (f64, f64) = (1e-3, 1e6);

/// Default period of the periodic part, mm: the lead screw's lead (4 mm a turn).
pub const DEFAULT_PERIOD: f64 = 4.0;

/// Smooth random variation of the contact along the travel (see the module notes).
///
/// With `f_s`, `f_c`, `f_k` three independent [`RandomField`]s of the table position
/// `y = start_position + G_r theta` (mm):
/// `T_s(y) = T_s max(1 + static_amplitude f_s(y), MIN_FACTOR)`,
/// `T_c(y) = min(T_c max(1 + coulomb_amplitude f_c(y), MIN_FACTOR), T_s(y))` (clamped to the
/// local static level, so `T_s >= T_c` holds at every position), and
/// `K_s(y) = K_s max(1 + stiffness_amplitude f_k(y), MIN_FACTOR)`; the same factor applies
/// to the forward and the backward level. An amplitude is the relative standard deviation
/// (0.3 = +-30 %) before the clamps, which act only beyond `(1 - MIN_FACTOR) / amplitude`
/// standard deviations. The Coulomb model has no stiffness: there `stiffness_amplitude` is
/// checked but not applied (GMS refuses it: its element stiffnesses are not varied).
///
/// A periodic part with the lead screw's period multiplies both levels (both directions)
/// on top of the random texture: `p(y) = max(1 + periodic_amplitude cos(2 pi y / period +
/// periodic_phase), MIN_FACTOR)`, so `T_s(y) = T_s max(1 + a_s f_s(y), MIN_FACTOR) p(y)` and
/// `T_c(y) = min(T_c max(1 + a_c f_c(y), MIN_FACTOR) p(y), T_s(y))`: a variation of the
/// normal load (preload) of the screw along its turn, which scales static and Coulomb
/// friction alike. Its mean over a period is exactly 1 for `periodic_amplitude <= 1 -
/// MIN_FACTOR`; `periodic_amplitude = 0` leaves the levels' bits untouched.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionVariation {
    /// Relative standard deviation of `T_s` along the travel, in [0, 1).
    pub static_amplitude: f64,
    /// Relative standard deviation of `T_c` along the travel, in [0, 1).
    pub coulomb_amplitude: f64,
    /// Relative standard deviation of the contact stiffness `K_s`, in [0, 1).
    pub stiffness_amplitude: f64,
    /// Correlation length `l` of the fields, mm: correlation `exp(-r^2 / (2 l^2))`.
    pub correlation_length: f64,
    /// Seed of the fields' ChaCha8 stream.
    pub seed: u64,
    /// Fourier modes per field, 1..=[`MAX_MODES`].
    pub modes: usize,
    /// Table position at `t = 0` along the fields, mm: the run starts at
    /// `y = start_position` (the simulated position itself starts at 0).
    pub start_position: f64,
    /// Relative amplitude of the periodic part of both levels, in [0, 1).
    pub periodic_amplitude: f64,
    /// Period `P` of the periodic part, mm (the screw's lead, 4 mm by default).
    pub period: f64,
    /// Phase `phi` of the periodic part at `y = 0`, rad, in [0, 2 pi): its peak is at
    /// `y = -phi P / (2 pi)` (mod `P`).
    pub periodic_phase: f64,
}

crate::describe! {
    FrictionVariation: "friction_variation", template = FrictionVariation::none();
    static_amplitude: real { unit: "1", range: crate::parameters::Range::closed_open(0.0, 1.0), doc: "relative standard deviation of T_s along the travel" },
    coulomb_amplitude: real { unit: "1", range: crate::parameters::Range::closed_open(0.0, 1.0), doc: "relative standard deviation of T_c along the travel" },
    stiffness_amplitude: real { unit: "1", range: crate::parameters::Range::closed_open(0.0, 1.0), doc: "relative standard deviation of K_s along the travel" },
    correlation_length: real { unit: "mm", range: crate::parameters::Range::closed(CORRELATION_LENGTH_RANGE.0, CORRELATION_LENGTH_RANGE.1), doc: "correlation length l of the fields" },
    seed: seed { doc: "seed of the fields' stream" },
    modes: count { range: crate::parameters::Range::closed(1.0, MAX_MODES as f64), doc: "Fourier modes per field" },
    start_position: real { unit: "mm", range: crate::parameters::Range::closed(-MAX_POSITION, MAX_POSITION), doc: "table position at t = 0 along the fields" },
    periodic_amplitude: real { unit: "1", range: crate::parameters::Range::closed_open(0.0, 1.0), doc: "relative amplitude of the periodic part of both levels (the screw's period)" },
    period: real { unit: "mm", range: crate::parameters::Range::closed(PERIOD_RANGE.0, PERIOD_RANGE.1), doc: "period P of the periodic part (the lead screw's lead)" },
    periodic_phase: real { unit: "rad", range: crate::parameters::Range::closed_open(0.0, std::f64::consts::TAU), doc: "phase of the periodic part at y = 0" },
}

impl FrictionVariation {
    /// No variation (all amplitudes 0), correlation length 0.1 mm, seed 0, 32 modes, period
    /// 4 mm, phase 0.
    pub fn none() -> Self {
        FrictionVariation {
            static_amplitude: 0.0,
            coulomb_amplitude: 0.0,
            stiffness_amplitude: 0.0,
            correlation_length: 0.1,
            seed: 0,
            modes: DEFAULT_MODES,
            start_position: 0.0,
            periodic_amplitude: 0.0,
            period: DEFAULT_PERIOD,
            periodic_phase: 0.0,
        }
    }

    /// Checks every field; names are `{prefix}.static_amplitude` and so on.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        crate::parameters::check_fields(self, prefix)
    }

    /// The three fields (static, Coulomb, stiffness), drawn in that order from one stream.
    pub fn fields(&self) -> [RandomField; 3] {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let mut draw = || RandomField::draw(&mut rng, self.modes, self.correlation_length);
        [draw(), draw(), draw()]
    }

    /// Largest factor of the static level and smallest factor of the stiffness that any
    /// position can produce: `(1 + a_s sqrt(2 N)) (1 + a_p)` and `max(1 - a_k sqrt(2 N),
    /// MIN_FACTOR)`.
    pub fn extreme_factors(&self) -> (f64, f64) {
        let bound = (2.0 * self.modes.clamp(1, MAX_MODES) as f64).sqrt() * (1.0 + 1e-12);
        (
            (1.0 + self.static_amplitude * bound) * (1.0 + self.periodic_amplitude),
            (1.0 - self.stiffness_amplitude * bound).max(MIN_FACTOR),
        )
    }

    /// Smallest factor of the static and of the Coulomb level that any position can produce:
    /// `max(1 - a sqrt(2 N), MIN_FACTOR) max(1 - a_p, MIN_FACTOR)` with the amplitude `a` of
    /// each level (a lower bound: the Coulomb level is also clamped to the static one).
    pub fn lowest_level_factors(&self) -> (f64, f64) {
        let bound = (2.0 * self.modes.clamp(1, MAX_MODES) as f64).sqrt() * (1.0 + 1e-12);
        let periodic = (1.0 - self.periodic_amplitude).max(MIN_FACTOR);
        let lowest = |a: f64| (1.0 - a * bound).max(MIN_FACTOR) * periodic;
        (
            lowest(self.static_amplitude),
            lowest(self.coulomb_amplitude),
        )
    }

    /// The periodic factor `p(y) = max(1 + a_p cos(2 pi y / P + phi), MIN_FACTOR)` at table
    /// position `y` (mm); exactly 1 when `periodic_amplitude` is 0.
    #[inline]
    pub fn periodic_factor(&self, y: f64) -> f64 {
        let (wavenumber, phase) = self.periodic_turns();
        periodic_factor(self.periodic_amplitude, wavenumber, phase, y)
    }

    /// `(1 / P, phi / (2 pi))`: the periodic part's wavenumber (turns/mm) and phase (turns).
    pub(super) fn periodic_turns(&self) -> (f64, f64) {
        (
            1.0 / self.period,
            self.periodic_phase / std::f64::consts::TAU,
        )
    }
}

/// `max(1 + amplitude cos(2 pi (y wavenumber + phase)), MIN_FACTOR)`, `wavenumber = 1 / P`
/// (turns/mm), `phase` in turns; 1 for a zero amplitude.
#[inline(always)]
pub(super) fn periodic_factor(amplitude: f64, wavenumber: f64, phase: f64, y: f64) -> f64 {
    if amplitude > 0.0 {
        (1.0 + amplitude * super::cos_turns(y * wavenumber + phase)).max(MIN_FACTOR)
    } else {
        1.0
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    pub(in crate::friction::variation) fn variation(a: f64) -> FrictionVariation {
        FrictionVariation {
            static_amplitude: a,
            coulomb_amplitude: a,
            stiffness_amplitude: a,
            ..FrictionVariation::none()
        }
    }

    #[test]
    fn fields_are_independent_streams_and_do_not_depend_on_amplitudes() {
        let v = variation(0.3);
        let [s, c, k] = v.fields();
        assert_ne!(s, c);
        assert_ne!(c, k);
        assert_eq!(
            s,
            RandomField::seeded(v.seed, v.modes, v.correlation_length)
        );
        let only_static = FrictionVariation {
            coulomb_amplitude: 0.0,
            stiffness_amplitude: 0.0,
            ..v
        };
        assert_eq!(only_static.fields(), v.fields());
        // sample correlation between the static and Coulomb fields along a long stretch ~ 0
        let n = 20_000;
        let dot: f64 = (0..n)
            .map(|i| {
                let y = i as f64 * 0.05;
                s.value(y) * c.value(y)
            })
            .sum::<f64>()
            / n as f64;
        assert!(dot.abs() < 0.2, "{dot}");
    }

    #[test]
    fn bad_parameters_are_named() {
        let p = "plant.friction.variation";
        for (v, name) in [
            (
                FrictionVariation {
                    static_amplitude: 1.0,
                    ..FrictionVariation::none()
                },
                "static_amplitude",
            ),
            (
                FrictionVariation {
                    coulomb_amplitude: -0.1,
                    ..FrictionVariation::none()
                },
                "coulomb_amplitude",
            ),
            (
                FrictionVariation {
                    stiffness_amplitude: f64::NAN,
                    ..FrictionVariation::none()
                },
                "stiffness_amplitude",
            ),
            (
                FrictionVariation {
                    correlation_length: 0.0,
                    ..FrictionVariation::none()
                },
                "correlation_length",
            ),
            (
                FrictionVariation {
                    modes: 0,
                    ..FrictionVariation::none()
                },
                "modes",
            ),
            (
                FrictionVariation {
                    modes: MAX_MODES + 1,
                    ..FrictionVariation::none()
                },
                "modes",
            ),
            (
                FrictionVariation {
                    start_position: f64::INFINITY,
                    ..FrictionVariation::none()
                },
                "start_position",
            ),
        ] {
            assert_eq!(
                v.validate(p).unwrap_err().parameter(),
                format!("{p}.{name}")
            );
        }
    }
}
