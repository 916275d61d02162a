//! [`Modulated`]: the contact varied with position ([`FrictionVariation`]) and dwell time
//! ([`DwellStiction`]).

use super::position::periodic_factor;
use super::{DwellStiction, FrictionVariation, LocalContact, MIN_FACTOR, Modulation, RandomField};

/// The amplitudes and fields of a [`FrictionVariation`], ready for evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
struct VariedFields {
    amplitude: [f64; 3],
    fields: [RandomField; 3],
    /// The periodic part: amplitude, wavenumber `1 / P` (turns/mm), phase (turns).
    periodic: (f64, f64, f64),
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

    /// The periodic factor of both levels at `y` (1 without a periodic part).
    #[inline(always)]
    fn periodic(&self, y: f64) -> f64 {
        let (a, wavenumber, phase) = self.periodic;
        periodic_factor(a, wavenumber, phase, y)
    }

    /// `(static, Coulomb)` level factors at `y`, the periodic part included: those of
    /// [`Modulation::local`] before the Coulomb level's clamp to the static one.
    #[inline(always)]
    fn level_factors(&self, y: f64) -> (f64, f64) {
        let p = self.periodic(y);
        (self.factor(0, y) * p, self.factor(1, y) * p)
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
            let (wavenumber, phase) = v.periodic_turns();
            VariedFields {
                amplitude: [v.static_amplitude, v.coulomb_amplitude, stiffness_amplitude],
                fields: v.fields(),
                periodic: (v.periodic_amplitude, wavenumber, phase),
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
    /// the periodic part included, before the clamp of the Coulomb level to the static one;
    /// all 1 without variation.
    pub fn factors(&self, y: f64) -> (f64, f64, f64) {
        match &self.variation {
            Some(v) => {
                let (s, c) = v.level_factors(y);
                (s, c, v.factor(2, y))
            }
            None => (1.0, 1.0, 1.0),
        }
    }
}

impl Modulation for Modulated {
    #[inline]
    fn at_position(&self, nominal: &LocalContact, angle: f64) -> LocalContact {
        let mut c = *nominal;
        if let Some(v) = &self.variation {
            let y = self.position(angle);
            let (s, k) = v.level_factors(y);
            let l = &mut c.levels;
            l.static_forward *= s;
            l.static_backward *= s;
            l.coulomb_forward = (l.coulomb_forward * k).min(l.static_forward);
            l.coulomb_backward = (l.coulomb_backward * k).min(l.static_backward);
            let k = v.factor(2, y);
            c.stiffness_forward *= k;
            c.stiffness_backward *= k;
        }
        c
    }

    #[inline]
    fn with_dwell(&self, contact: &LocalContact) -> LocalContact {
        let mut c = *contact;
        if let Some(d) = &self.dwell {
            c.levels.static_forward *= d.factor;
            c.levels.static_backward *= d.factor;
        }
        c
    }

    fn varies_with_position(&self) -> bool {
        self.variation
            .as_ref()
            .is_some_and(|v| v.amplitude.iter().any(|a| *a > 0.0) || v.periodic.0 > 0.0)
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
    use super::super::position::tests::variation;
    use super::*;
    use crate::friction::Levels;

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
}
