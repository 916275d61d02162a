//! Stiction that varies with position and dwell time (the spread of the pulse responses of
//! Figs. 9-11; the paper, Sec. 2: `T_s` "depends on several factors such as dwell time,
//! position, temperature, lubrication, loading conditions").
//!
//! * [`RandomField`]: a seeded, smooth, stationary Gaussian-like random function of the table
//!   position `y` (mm) with zero mean, unit variance and correlation
//!   `exp(-r^2 / (2 l^2))` at separation `r`, `l` the correlation length.
//! * [`FrictionVariation`]: three independent fields scale the static level, the Coulomb
//!   level and the contact stiffness along the travel.
//! * [`DwellStiction`]: the static level rises with the time the contact has been stuck.
//! * [`Modulation`]: how a prepared friction model gets its local contact parameters;
//!   [`Uniform`] (the nominal contact, a zero-sized no-op: the default path compiles to the
//!   model without any of this) or [`Modulated`].
//!
//! # Construction of the field (bit-identical on every IEEE-754 machine)
//!
//! `f(y) = sqrt(2 / N) sum_{j=1..N} cos(2 pi (kappa_j y + phi_j))`, with `N = modes`,
//! phases `phi_j` uniform in `[0, 1)` turns and wavenumbers `2 pi kappa_j` (rad/mm) drawn
//! from the Gaussian spectrum `N(0, 1 / l^2)`: then over the draws `E f = 0`,
//! `E f(y)^2 = 1` and `E f(y) f(y + r) = E cos(2 pi kappa r) = exp(-r^2 / (2 l^2))` exactly,
//! for any `N`; the marginal tends to a Gaussian as `N` grows (central limit). Every
//! realisation is an analytic function of `y` bounded by `|f| <= sqrt(2 N)`.
//!
//! The draws come from ChaCha8 (`rand::rngs::ChaCha8Rng::seed_from_u64(seed)`, a portable
//! stream): per field, per mode, first a standard normal by the Marsaglia polar method
//! (uniforms with 53 random bits from `next_u64`), then the phase (one more uniform). The
//! three fields of a [`FrictionVariation`] are drawn one after the other (static, Coulomb,
//! stiffness) from the one stream, always all three, so a field depends only on `seed`,
//! `modes` and `correlation_length`, not on the other amplitudes. The logarithm of the
//! polar method and the cosine of the sum are evaluated here with `+ - * /` and `sqrt` only
//! (IEEE-754 correctly rounded, no fused multiply-add: Rust never contracts), not with the
//! platform's `libm`, so the field is bit-identical for the same seed on any machine.

use super::Levels;
use crate::error::{Error, Result, non_negative, positive, within};
use rand::rngs::ChaCha8Rng;
use rand::{Rng, SeedableRng};
use std::f64::consts::TAU;

/// Most Fourier modes a field may have (the modes live inline, so the prepared model stays
/// `Copy` and the hot loop allocates nothing).
pub const MAX_MODES: usize = 64;

/// Default number of Fourier modes of a field.
pub const DEFAULT_MODES: usize = 32;

/// No varied level or stiffness falls below this fraction of its nominal value: the factor
/// `1 + amplitude * f(y)` is clamped from below here (with amplitude 0.3 that is a 3-sigma
/// excursion of the field, rarer than 1 in 700 positions).
pub const MIN_FACTOR: f64 = 0.1;

/// Largest accepted `|start_position|`, mm. With [`CORRELATION_LENGTH_RANGE`] it keeps the
/// phase `kappa y` of every mode far inside the range (`< 2^51` turns) where the reduction
/// of [`cos_turns`] is exact.
pub const MAX_POSITION: f64 = 1e6;

/// Accepted correlation lengths, mm.
pub const CORRELATION_LENGTH_RANGE: (f64, f64) = (1e-6, 1e6);

/// `1.5 * 2^52`: `(t + M) - M` rounds `t` to the nearest integer for `|t| < 2^51`.
const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;

/// Taylor coefficients `(-1)^k / (2k + 1)!`, `k = 0..=10`, of `sin x / x` in `x^2`: on
/// `|x| <= pi / 2` the first omitted term is below 1.3e-18.
const SIN_COEFFICIENTS: [f64; 11] = [
    1.0,
    -0.16666666666666666,
    0.008333333333333333,
    -0.0001984126984126984,
    2.7557319223985893e-06,
    -2.505210838544172e-08,
    1.6059043836821613e-10,
    -7.647163731819816e-13,
    2.8114572543455206e-15,
    -8.22063524662433e-18,
    1.9572941063391263e-20,
];

/// `cos(2 pi t)` from `+ - *` only: reduces `t` to `u` in `[-1/2, 1/2]` turns (exactly), uses
/// `cos(2 pi u) = sin(2 pi (1/4 - |u|))` with `|1/4 - |u|| <= 1/4`, and the degree-21 Taylor
/// polynomial of the sine there, in Estrin's scheme (short dependency chains). Branch-free;
/// accurate to a few ulp; `|result| <= 1 + 1e-15` for every input (the reduced argument is
/// clamped), NaN for NaN.
#[inline(always)]
pub fn cos_turns(t: f64) -> f64 {
    let c = &SIN_COEFFICIENTS;
    let nearest = (t + ROUND_MAGIC) - ROUND_MAGIC;
    let u = (t - nearest).clamp(-0.5, 0.5);
    let x = TAU * (0.25 - u.abs());
    let z = x * x;
    let z2 = z * z;
    let z4 = z2 * z2;
    let z8 = z4 * z4;
    let q0 = (c[0] + c[1] * z) + (c[2] + c[3] * z) * z2;
    let q1 = (c[4] + c[5] * z) + (c[6] + c[7] * z) * z2;
    let q2 = (c[8] + c[9] * z) + c[10] * z2;
    x * ((q0 + q1 * z4) + q2 * z8)
}

/// Natural logarithm of a positive normal number from `+ - * /` only: `x = 2^e m` with
/// `m` in `[sqrt(1/2), sqrt(2))` (exact bit manipulation), `ln m = 2 atanh(s)`,
/// `s = (m - 1) / (m + 1)`, `|s| <= 0.172`, by its series to `s^23`. Used for the polar
/// method's `ln s`, `s` in `(0, 1)`.
fn portable_ln(x: f64) -> f64 {
    debug_assert!(x.is_normal() && x > 0.0);
    let bits = x.to_bits();
    let mut exponent = ((bits >> 52) & 0x7ff) as i64 - 1023;
    let mut m = f64::from_bits((bits & ((1u64 << 52) - 1)) | (1023u64 << 52));
    if m > std::f64::consts::SQRT_2 {
        m *= 0.5;
        exponent += 1;
    }
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    // 2 s sum_k s^(2k) / (2k + 1), k = 0..=11
    let mut p = 1.0 / 23.0;
    for k in (0..11).rev() {
        p = p * s2 + 1.0 / (2 * k + 1) as f64;
    }
    exponent as f64 * std::f64::consts::LN_2 + 2.0 * s * p
}

/// A uniform draw in [0, 1) with 53 random bits.
fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A standard normal draw (Marsaglia polar method, portable logarithm).
fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    loop {
        let a = unit(rng) * 2.0 - 1.0;
        let b = unit(rng) * 2.0 - 1.0;
        let s = a * a + b * b;
        if s > 0.0 && s < 1.0 {
            return a * (-2.0 * portable_ln(s) / s).sqrt();
        }
    }
}

/// One realisation of the random field of the module notes: a function of the table
/// position `y` (mm) with unit variance and correlation length `l` (mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RandomField {
    modes: usize,
    /// `kappa_j`, turns/mm (zero past `modes`).
    wavenumber: [f64; MAX_MODES],
    /// `phi_j`, turns (zero past `modes`).
    phase: [f64; MAX_MODES],
    /// `sqrt(2 / N)`.
    scale: f64,
}

impl RandomField {
    /// Draws `modes` (1..=[`MAX_MODES`]) modes of correlation length `correlation_length`
    /// (mm, > 0) from `rng`.
    pub fn draw(rng: &mut ChaCha8Rng, modes: usize, correlation_length: f64) -> Self {
        let modes = modes.clamp(1, MAX_MODES);
        let mut wavenumber = [0.0; MAX_MODES];
        let mut phase = [0.0; MAX_MODES];
        let per_turn = 1.0 / (TAU * correlation_length);
        for j in 0..modes {
            wavenumber[j] = standard_normal(rng) * per_turn;
            phase[j] = unit(rng);
        }
        RandomField {
            modes,
            wavenumber,
            phase,
            scale: (2.0 / modes as f64).sqrt(),
        }
    }

    /// A field seeded on its own: the first field of [`FrictionVariation`]'s stream.
    pub fn seeded(seed: u64, modes: usize, correlation_length: f64) -> Self {
        Self::draw(
            &mut ChaCha8Rng::seed_from_u64(seed),
            modes,
            correlation_length,
        )
    }

    /// Number of modes `N`.
    pub fn modes(&self) -> usize {
        self.modes
    }

    /// `max |f|`: `sqrt(2 N)` (every cosine at most 1), with a margin for rounding.
    pub fn bound(&self) -> f64 {
        (2.0 * self.modes as f64).sqrt() * (1.0 + 1e-12)
    }

    /// `f(y)`, dimensionless, at table position `y` (mm). Four interleaved partial sums (a
    /// fixed order, so still deterministic) let the compiler use SIMD lanes.
    #[inline]
    pub fn value(&self, y: f64) -> f64 {
        let n = self.modes;
        let (k, p) = (&self.wavenumber[..n], &self.phase[..n]);
        let mut acc = [0.0; 4];
        let mut chunks_k = k.chunks_exact(4);
        let mut chunks_p = p.chunks_exact(4);
        for (ck, cp) in (&mut chunks_k).zip(&mut chunks_p) {
            for lane in 0..4 {
                acc[lane] += cos_turns(ck[lane] * y + cp[lane]);
            }
        }
        for (kj, pj) in chunks_k.remainder().iter().zip(chunks_p.remainder()) {
            acc[0] += cos_turns(kj * y + pj);
        }
        self.scale * ((acc[0] + acc[1]) + (acc[2] + acc[3]))
    }
}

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
/// checked but not applied.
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
}

impl FrictionVariation {
    /// No variation (all amplitudes 0), correlation length 0.1 mm, seed 0, 32 modes.
    pub fn none() -> Self {
        FrictionVariation {
            static_amplitude: 0.0,
            coulomb_amplitude: 0.0,
            stiffness_amplitude: 0.0,
            correlation_length: 0.1,
            seed: 0,
            modes: DEFAULT_MODES,
            start_position: 0.0,
        }
    }

    /// Checks every field; names are `{prefix}.static_amplitude` and so on.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        for (name, value) in [
            ("static_amplitude", self.static_amplitude),
            ("coulomb_amplitude", self.coulomb_amplitude),
            ("stiffness_amplitude", self.stiffness_amplitude),
        ] {
            if !(value.is_finite() && (0.0..1.0).contains(&value)) {
                return Err(Error::invalid(
                    format!("{prefix}.{name}"),
                    value,
                    "in [0, 1) (relative standard deviation)",
                ));
            }
        }
        within(
            &format!("{prefix}.correlation_length"),
            self.correlation_length,
            CORRELATION_LENGTH_RANGE.0,
            CORRELATION_LENGTH_RANGE.1,
            "mm",
        )?;
        if !(1..=MAX_MODES).contains(&self.modes) {
            return Err(Error::invalid_text(
                format!("{prefix}.modes"),
                self.modes.to_string(),
                format!("an integer in [1, {MAX_MODES}]"),
            ));
        }
        within(
            &format!("{prefix}.start_position"),
            self.start_position,
            -MAX_POSITION,
            MAX_POSITION,
            "mm",
        )
    }

    /// The three fields (static, Coulomb, stiffness), drawn in that order from one stream.
    pub fn fields(&self) -> [RandomField; 3] {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let mut draw = || RandomField::draw(&mut rng, self.modes, self.correlation_length);
        [draw(), draw(), draw()]
    }

    /// Largest factor of the static level and smallest factor of the stiffness that any
    /// position can produce: `1 + a_s sqrt(2 N)` and `max(1 - a_k sqrt(2 N), MIN_FACTOR)`.
    pub fn extreme_factors(&self) -> (f64, f64) {
        let bound = (2.0 * self.modes.clamp(1, MAX_MODES) as f64).sqrt() * (1.0 + 1e-12);
        (
            1.0 + self.static_amplitude * bound,
            (1.0 - self.stiffness_amplitude * bound).max(MIN_FACTOR),
        )
    }
}

/// Static friction rising with dwell time (see [`DwellStiction::factor`]).
///
/// "Stuck" is a discrete state updated after every integrator sub-step, outside the ODE:
/// the dwell time `tau` starts at `initial_dwell`; after a sub-step of length `h` it becomes
/// `tau + h` if the contact is stuck at the sub-step's end and 0 otherwise; the next
/// sub-step uses `T_s (1 + gain tau / (tau + time_constant))`. Stuck means
/// `|omega| <= stuck_speed` for the bristle models (presliding counts as stuck, sliding
/// resets) and the stepper's exact stick state for the Coulomb model (which ignores
/// `stuck_speed`). The rise applies to the (position-varied) static level only; the Coulomb
/// level stays, so `T_s >= T_c` still holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DwellStiction {
    /// Relative rise of `T_s` after a long dwell (`T_s (1 + gain)` as `tau -> inf`), >= 0.
    pub gain: f64,
    /// Dwell time of half the rise, s, > 0.
    pub time_constant: f64,
    /// Speed at or below which a bristle contact counts as stuck, rad/s, > 0.
    pub stuck_speed: f64,
    /// Dwell time already accumulated at `t = 0` (the axis starts at rest), s, >= 0.
    pub initial_dwell: f64,
}

impl DwellStiction {
    /// Default `stuck_speed`, rad/s: a fifth of the paper preset's Stribeck velocity
    /// (0.64 um/s at the table); the presliding creep of a slow torque ramp stays below it.
    pub const DEFAULT_STUCK_SPEED: f64 = 1e-3;

    /// Checks every field; names are `{prefix}.gain` and so on.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        non_negative(&format!("{prefix}.gain"), self.gain, "(relative rise)")?;
        positive(&format!("{prefix}.time_constant"), self.time_constant, "s")?;
        positive(&format!("{prefix}.stuck_speed"), self.stuck_speed, "rad/s")?;
        non_negative(&format!("{prefix}.initial_dwell"), self.initial_dwell, "s")
    }

    /// `1 + gain tau / (tau + time_constant)`: the factor of `T_s` after dwell `tau` (s).
    #[inline]
    pub fn factor(&self, tau: f64) -> f64 {
        1.0 + self.gain * tau / (tau + self.time_constant)
    }
}

/// The contact parameters in force at one instant: both levels and both stiffnesses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalContact {
    /// Coulomb and static levels, N m.
    pub levels: Levels,
    /// Stiffness for `z >= 0`, N m/rad (0 for the Coulomb model).
    pub stiffness_forward: f64,
    /// Stiffness for `z < 0`, N m/rad (0 for the Coulomb model).
    pub stiffness_backward: f64,
}

impl LocalContact {
    /// Stiffness on the side of `z` (forward when `z >= 0`), N m/rad.
    #[inline(always)]
    pub fn stiffness(&self, z: f64) -> f64 {
        if z >= 0.0 {
            self.stiffness_forward
        } else {
            self.stiffness_backward
        }
    }

    /// `(lowest, highest)` deflection `(-T_sb / K_sb, T_sf / K_sf)`, rad.
    #[inline(always)]
    pub fn deflection_bounds(&self) -> (f64, f64) {
        (
            -self.levels.static_backward / self.stiffness_backward,
            self.levels.static_forward / self.stiffness_forward,
        )
    }
}

/// How a prepared friction model obtains its contact parameters: constant ([`Uniform`]) or
/// varying with position and dwell ([`Modulated`]). The friction models are generic over it
/// (monomorphised: the uniform path is the plain model).
pub trait Modulation: Copy {
    /// The contact at motor angle `angle` (rad), given the nominal one.
    fn local(&self, nominal: &LocalContact, angle: f64) -> LocalContact;

    /// Whether a bristle contact at speed `omega` (rad/s) counts as stuck.
    fn stuck_at(&self, omega: f64) -> bool;

    /// Updates the discrete state after a sub-step of `h` s that ended `stuck` or not.
    fn after_substep(&mut self, stuck: bool, h: f64);

    /// `(lowest, highest)` deflection any position and dwell can reach: an invariant
    /// interval of the exact dynamics (`sigma0(y) z > T_s(y, tau) >= g(v)` everywhere
    /// beyond it, so `dz/dt` points back inside).
    fn deflection_bounds(&self, nominal: &LocalContact) -> (f64, f64);
}

/// The nominal contact everywhere, always: no variation, no dwell.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Uniform;

impl Modulation for Uniform {
    #[inline(always)]
    fn local(&self, nominal: &LocalContact, _angle: f64) -> LocalContact {
        *nominal
    }

    #[inline(always)]
    fn stuck_at(&self, _omega: f64) -> bool {
        false
    }

    #[inline(always)]
    fn after_substep(&mut self, _stuck: bool, _h: f64) {}

    #[inline(always)]
    fn deflection_bounds(&self, nominal: &LocalContact) -> (f64, f64) {
        nominal.deflection_bounds()
    }
}

/// The amplitudes and fields of a [`FrictionVariation`], ready for evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
struct VariedFields {
    amplitude: [f64; 3],
    fields: [RandomField; 3],
}

impl VariedFields {
    #[inline(always)]
    fn factor(&self, which: usize, y: f64) -> f64 {
        let a = self.amplitude[which];
        if a > 0.0 {
            (1.0 + a * self.fields[which].value(y)).max(MIN_FACTOR)
        } else {
            1.0
        }
    }
}

/// The dwell state: parameters, accumulated dwell time and the current factor of `T_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct DwellState {
    law: DwellStiction,
    tau: f64,
    factor: f64,
}

/// Position-varying and/or dwell-dependent contact (see [`FrictionVariation`] and
/// [`DwellStiction`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Modulated {
    /// `G_r`, mm/rad, and the table position at `theta = 0`, mm.
    screw_ratio: f64,
    start_position: f64,
    variation: Option<VariedFields>,
    /// `(largest static factor, smallest stiffness factor)` the variation can produce.
    variation_extremes: (f64, f64),
    dwell: Option<DwellState>,
}

impl Modulated {
    /// The modulation of `variation` and `dwell` (assumed validated) on an axis of screw
    /// ratio `screw_ratio` (mm/rad); `None` if both are `None`. `with_stiffness = false`
    /// (the Coulomb model) leaves the stiffness unvaried.
    pub fn new(
        variation: Option<&FrictionVariation>,
        dwell: Option<&DwellStiction>,
        screw_ratio: f64,
        with_stiffness: bool,
    ) -> Option<Self> {
        if variation.is_none() && dwell.is_none() {
            return None;
        }
        let mut extremes = (1.0, 1.0);
        let varied = variation.map(|v| {
            let stiffness_amplitude = if with_stiffness {
                v.stiffness_amplitude
            } else {
                0.0
            };
            extremes = FrictionVariation {
                stiffness_amplitude,
                ..*v
            }
            .extreme_factors();
            VariedFields {
                amplitude: [v.static_amplitude, v.coulomb_amplitude, stiffness_amplitude],
                fields: v.fields(),
            }
        });
        Some(Modulated {
            screw_ratio,
            start_position: variation.map_or(0.0, |v| v.start_position),
            variation: varied,
            variation_extremes: extremes,
            dwell: dwell.map(|d| DwellState {
                law: *d,
                tau: d.initial_dwell,
                factor: d.factor(d.initial_dwell),
            }),
        })
    }

    /// The table position (mm) at motor angle `angle` (rad), along the fields.
    #[inline(always)]
    pub fn position(&self, angle: f64) -> f64 {
        self.start_position + self.screw_ratio * angle
    }

    /// The dwell time `tau` so far, s (0 without dwell stiction).
    pub fn dwell_time(&self) -> f64 {
        self.dwell.map_or(0.0, |d| d.tau)
    }

    /// `(static, Coulomb, stiffness)` factors of the variation at table position `y` (mm),
    /// before the clamp of the Coulomb level to the static one; all 1 without variation.
    pub fn factors(&self, y: f64) -> (f64, f64, f64) {
        match &self.variation {
            Some(v) => (v.factor(0, y), v.factor(1, y), v.factor(2, y)),
            None => (1.0, 1.0, 1.0),
        }
    }
}

impl Modulation for Modulated {
    #[inline]
    fn local(&self, nominal: &LocalContact, angle: f64) -> LocalContact {
        let mut c = *nominal;
        if let Some(v) = &self.variation {
            let y = self.position(angle);
            let s = v.factor(0, y);
            let l = &mut c.levels;
            l.static_forward *= s;
            l.static_backward *= s;
            let k = v.factor(1, y);
            l.coulomb_forward = (l.coulomb_forward * k).min(l.static_forward);
            l.coulomb_backward = (l.coulomb_backward * k).min(l.static_backward);
            let k = v.factor(2, y);
            c.stiffness_forward *= k;
            c.stiffness_backward *= k;
        }
        if let Some(d) = &self.dwell {
            c.levels.static_forward *= d.factor;
            c.levels.static_backward *= d.factor;
        }
        c
    }

    #[inline(always)]
    fn stuck_at(&self, omega: f64) -> bool {
        match &self.dwell {
            Some(d) => omega.abs() <= d.law.stuck_speed,
            None => false,
        }
    }

    #[inline]
    fn after_substep(&mut self, stuck: bool, h: f64) {
        if let Some(d) = &mut self.dwell {
            d.tau = if stuck { d.tau + h } else { 0.0 };
            d.factor = d.law.factor(d.tau);
        }
    }

    fn deflection_bounds(&self, nominal: &LocalContact) -> (f64, f64) {
        let (static_max, stiffness_min) = self.variation_extremes;
        let dwell_max = self.dwell.map_or(1.0, |d| 1.0 + d.law.gain);
        let widen = static_max * dwell_max / stiffness_min * (1.0 + 1e-12);
        let (low, high) = nominal.deflection_bounds();
        (low * widen, high * widen)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn variation(a: f64) -> FrictionVariation {
        FrictionVariation {
            static_amplitude: a,
            coulomb_amplitude: a,
            stiffness_amplitude: a,
            ..FrictionVariation::none()
        }
    }

    #[test]
    fn portable_cosine_and_logarithm_match_the_platform() {
        let mut worst: f64 = 0.0;
        for i in -20_000..20_000 {
            let t = i as f64 * 1.2345e-3 + 1e-7 * (i as f64).powi(2);
            let a = cos_turns(t);
            let b = (TAU * t).cos();
            worst = worst.max((a - b).abs());
            assert!(a.abs() <= 1.0 + 1e-15);
        }
        // the platform cos reduces 2 pi t after rounding it: both are within a few ulp of
        // the exact cos(2 pi t), relative to |2 pi t| <= 2e3
        assert!(worst < 1e-12, "worst {worst}");
        for &x in &[1e-300, 1e-20, 0.1, 0.5, 0.7, 0.99999, 1.0, 1.5, 3.0, 1e10] {
            let (a, b) = (portable_ln(x), x.ln());
            assert!((a - b).abs() <= 4e-16 * b.abs().max(1.0), "{x}: {a} vs {b}");
        }
        assert!(cos_turns(f64::NAN).is_nan());
        assert!(cos_turns(1e300).abs() <= 1.0 + 1e-15);
    }

    #[test]
    fn field_is_seeded_and_reproducible_to_the_bit() {
        let a = RandomField::seeded(7, 32, 0.1);
        let b = RandomField::seeded(7, 32, 0.1);
        let c = RandomField::seeded(8, 32, 0.1);
        assert_eq!(a, b);
        let ys: Vec<f64> = (0..1000).map(|i| i as f64 * 1e-3).collect();
        let va: Vec<u64> = ys.iter().map(|&y| a.value(y).to_bits()).collect();
        let vb: Vec<u64> = ys.iter().map(|&y| b.value(y).to_bits()).collect();
        assert_eq!(va, vb);
        assert!(ys.iter().any(|&y| a.value(y) != c.value(y)));
        // pinned values: a change of the construction (or of the random stream) shows here.
        // They are produced by IEEE-754 + - * / and sqrt only, so they hold on any machine.
        let pinned = [a.value(0.0), a.value(0.25), a.value(-3.5)];
        assert_eq!(
            pinned.map(f64::to_bits),
            PINNED_BITS,
            "field values {pinned:?} changed"
        );
    }

    /// `RandomField::seeded(7, 32, 0.1).value(y)` at `y = 0, 0.25, -3.5` mm.
    const PINNED_BITS: [u64; 3] = [
        13819558563539533740,
        4594913125430249971,
        4608436495601714353,
    ];

    #[test]
    fn field_equals_its_defining_sum() {
        let f = RandomField::seeded(3, 16, 0.2);
        for i in 0..200 {
            let y = -1.0 + i as f64 * 0.01;
            let exact: f64 = (0..16)
                .map(|j| (TAU * (f.wavenumber[j] * y + f.phase[j])).cos())
                .sum::<f64>()
                * f.scale;
            assert!((f.value(y) - exact).abs() < 1e-12);
        }
        assert_eq!(f.wavenumber[16..], [0.0; MAX_MODES - 16]);
    }

    #[test]
    fn field_is_smooth() {
        let l = 0.1;
        let f = RandomField::seeded(11, 32, l);
        // slope bound of a sum of cosines: |f'| <= sqrt(2/N) sum 2 pi |kappa_j|
        let slope: f64 = f.wavenumber.iter().map(|k| TAU * k.abs()).sum::<f64>() * f.scale;
        let d = l * 1e-3;
        let mut prev = f.value(0.0);
        let mut roughness: f64 = 0.0;
        for i in 1..20_000 {
            let y = i as f64 * d;
            let v = f.value(y);
            assert!(
                (v - prev).abs() <= slope * d * (1.0 + 1e-6) + 1e-14,
                "jump at {y}"
            );
            prev = v;
            // second difference / d^2 stays bounded by sqrt(2/N) sum (2 pi kappa)^2
            let second = (f.value(y + d) - 2.0 * v + f.value(y - d)) / (d * d);
            roughness = roughness.max(second.abs());
        }
        let curvature: f64 = f.wavenumber.iter().map(|k| (TAU * k).powi(2)).sum::<f64>() * f.scale;
        assert!(
            roughness <= 1.01 * curvature + 1e-3,
            "{roughness} vs {curvature}"
        );
        // central differences converge to second order: the field is differentiable
        let y = 0.37;
        let fd = |h: f64| (f.value(y + h) - f.value(y - h)) / (2.0 * h);
        let (e1, e2) = ((fd(4e-3) - fd(1e-5)).abs(), (fd(2e-3) - fd(1e-5)).abs());
        assert!((3.5..4.5).contains(&(e1 / e2)), "{e1} {e2}");
    }

    #[test]
    fn unit_variance_and_gaussian_correlation_over_many_draws() {
        let l = 0.1;
        let draws = 4000;
        let lags = [0.0, 0.5 * l, l, 2.0 * l, 3.0 * l];
        let mut sum = 0.0;
        let mut square = 0.0;
        let mut products = [0.0; 5];
        for seed in 0..draws {
            let f = RandomField::seeded(seed, 32, l);
            let y0 = 0.123;
            let v0 = f.value(y0);
            sum += v0;
            square += v0 * v0;
            for (p, r) in products.iter_mut().zip(lags) {
                *p += v0 * f.value(y0 + r);
            }
        }
        let n = draws as f64;
        let mean = sum / n;
        let variance = square / n - mean * mean;
        // 4000 draws: standard error of the mean 0.016, of the variance about 0.022
        assert!(mean.abs() < 0.06, "mean {mean}");
        assert!((variance - 1.0).abs() < 0.08, "variance {variance}");
        for (p, r) in products.iter().zip(lags) {
            let correlation = p / n;
            let expected = (-r * r / (2.0 * l * l)).exp();
            assert!(
                (correlation - expected).abs() < 0.08,
                "lag {r}: {correlation} vs {expected}"
            );
        }
        // and along one realisation: the spatial mean square of a long stretch is about 1
        let f = RandomField::seeded(99, 64, l);
        let m: f64 = (0..100_000)
            .map(|i| f.value(i as f64 * 0.01).powi(2))
            .sum::<f64>()
            / 1e5;
        assert!((m - 1.0).abs() < 0.15, "spatial mean square {m}");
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

    fn nominal() -> LocalContact {
        LocalContact {
            levels: Levels::paper(),
            stiffness_forward: 72.0,
            stiffness_backward: 79.0,
        }
    }

    #[test]
    fn static_stays_above_coulomb_and_everything_positive_everywhere() {
        for seed in 0..20 {
            let v = FrictionVariation {
                seed,
                ..variation(0.9)
            };
            let m = Modulated::new(Some(&v), None, std::f64::consts::FRAC_2_PI, true).unwrap();
            let (low, high) = m.deflection_bounds(&nominal());
            for i in 0..5000 {
                let angle = (i as f64 - 2500.0) * 1e-3;
                let c = m.local(&nominal(), angle);
                let l = c.levels;
                assert!(l.static_forward >= l.coulomb_forward, "{l:?}");
                assert!(l.static_backward >= l.coulomb_backward, "{l:?}");
                assert!(l.coulomb_forward >= MIN_FACTOR * 0.2 * (1.0 - 1e-15));
                assert!(c.stiffness_forward >= MIN_FACTOR * 72.0 * (1.0 - 1e-15));
                assert!(l.static_forward / c.stiffness_forward <= high);
                assert!(-l.static_backward / c.stiffness_backward >= low);
            }
        }
    }

    #[test]
    fn variation_scales_by_one_plus_amplitude_times_field() {
        let v = FrictionVariation {
            static_amplitude: 0.3,
            seed: 5,
            ..FrictionVariation::none()
        };
        let m = Modulated::new(Some(&v), None, 2.0, true).unwrap();
        let [fs, _, _] = v.fields();
        let angle = 0.05;
        let y = 2.0 * angle;
        let c = m.local(&nominal(), angle);
        let factor = (1.0 + 0.3 * fs.value(y)).max(MIN_FACTOR);
        assert_eq!(c.levels.static_forward, 0.44 * factor);
        assert_eq!(c.levels.static_backward, 0.67 * factor);
        assert_eq!(c.stiffness_forward, 72.0);
        assert_eq!(c.levels.coulomb_forward, 0.20_f64.min(0.44 * factor));
        // start_position shifts the field
        let shifted = Modulated::new(
            Some(&FrictionVariation {
                start_position: y,
                ..v
            }),
            None,
            2.0,
            true,
        )
        .unwrap();
        assert_eq!(shifted.local(&nominal(), 0.0), c);
    }

    #[test]
    fn dwell_rise_law_and_stuck_state() {
        let law = DwellStiction {
            gain: 0.3,
            time_constant: 0.5,
            stuck_speed: 1e-3,
            initial_dwell: 0.0,
        };
        law.validate("plant.friction.dwell").unwrap();
        assert_eq!(law.factor(0.0), 1.0);
        assert!((law.factor(0.5) - 1.15).abs() < 1e-15);
        assert!((law.factor(1e9) - 1.3).abs() < 1e-9);
        let mut m = Modulated::new(None, Some(&law), std::f64::consts::FRAC_2_PI, true).unwrap();
        assert!(m.stuck_at(1e-3) && m.stuck_at(-5e-4) && !m.stuck_at(1.1e-3));
        let h = 1e-5;
        for _ in 0..50_000 {
            m.after_substep(true, h);
        }
        assert!((m.dwell_time() - 0.5).abs() < 1e-9);
        let c = m.local(&nominal(), 0.0);
        assert_eq!(c.levels.static_forward, 0.44 * law.factor(m.dwell_time()));
        assert_eq!(c.levels.coulomb_forward, 0.20);
        m.after_substep(false, h);
        assert_eq!(m.dwell_time(), 0.0);
        assert_eq!(m.local(&nominal(), 0.0), nominal());
        // initial dwell
        let m = Modulated::new(
            None,
            Some(&DwellStiction {
                initial_dwell: 2.0,
                ..law
            }),
            1.0,
            true,
        )
        .unwrap();
        assert_eq!(m.dwell_time(), 2.0);
        let (low, high) = m.deflection_bounds(&nominal());
        assert!(high >= 1.3 * 0.44 / 72.0 && low <= -1.3 * 0.67 / 79.0);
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
        let law = DwellStiction {
            gain: 0.3,
            time_constant: 1.0,
            stuck_speed: 1e-3,
            initial_dwell: 0.0,
        };
        let p = "plant.friction.dwell";
        for (d, name) in [
            (DwellStiction { gain: -1.0, ..law }, "gain"),
            (
                DwellStiction {
                    time_constant: 0.0,
                    ..law
                },
                "time_constant",
            ),
            (
                DwellStiction {
                    stuck_speed: f64::NAN,
                    ..law
                },
                "stuck_speed",
            ),
            (
                DwellStiction {
                    initial_dwell: -1.0,
                    ..law
                },
                "initial_dwell",
            ),
        ] {
            assert_eq!(
                d.validate(p).unwrap_err().parameter(),
                format!("{p}.{name}")
            );
        }
    }
}
