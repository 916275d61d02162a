//! The PPR controller (proportional, pulse, ramp) of Table 2.

use super::{Controller, VelocityEstimator, exceeds, sign};
use crate::error::{Error, Result};

/// The regions of the `(e, y-dot)` phase plane (Fig. 6, Table 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(i8)]
pub enum Region {
    /// Region 0, moving (`|v| > V_s`): `u = K_p e` (Eq. 10).
    Proportional = 0,
    /// Region I, stuck far from the target (`|e| > E_I`): `u = K_p e + u_PL sign(e)` (Eq. 15).
    Pulse = 1,
    /// Region II, stuck near the target (`E_II < |e| <= E_I`):
    /// `u_r(k) = sign(e(k)) S_r + u_r(k-1)`, `u = K_p e + u_r` (Eqs. 17-19); on a change of
    /// the error's sign, as [`RampOnSignChange`] says.
    Ramp = 2,
    /// Region III, on target (`|e| <= E_II`): `u = K_p e + u_R`, the ramp held (Eq. 31).
    Target = 3,
}

/// When the ramp command `u_r` returns to zero. The paper leaves this open.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RampReset {
    /// At every region-0 sample. With a 1 um sensor at 250 Hz any change of count reads as
    /// `|v| >= 0.25 mm/s > V_s`, so this throws the ramp away at each count the ramp gains.
    Motion,
    /// At every region-I sample: a pulse starts a new approach, and the ramp that follows it
    /// starts from zero; single motion samples during a ramp keep it.
    Pulse,
    /// Only by [`Controller::reset`].
    Never,
}

crate::choice!(RampReset, "controller.ramp_reset" {
    Pulse = "pulse",
    Motion = "motion",
    Never = "never",
});

/// What the ramp `u_r` does at a region-II sample whose error has the sign opposite to
/// `u_r(k-1)` (an overrun while ramping). Eqs. 17-18 write the ramp as
/// `u_r = sign(e) S_r t`, the sign of the error multiplying the whole ramp; Eq. 19 writes it
/// as the accumulation `u_r(k) = sign(e(k)) S_r + u_r(k-1)`. The two agree until the error
/// changes sign. Independent of [`RampReset`], which says when `u_r` returns to zero.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RampOnSignChange {
    /// Eq. 19 read literally: `u_r(k) = sign(e(k)) S_r + u_r(k-1)`, so the ramp unwinds by
    /// `S_r` a sample and pushes the old way until it crosses zero.
    Unwind,
    /// Eq. 18 with `t` starting again: `u_r(k) = sign(e(k)) S_r`, then growing by `S_r` a
    /// sample in the new direction: Sec. 4's overrun "triggered the second ramp". Table 2's
    /// rule ([`PprParams::paper`]).
    Restart,
    /// Eq. 18 with `t` running on: `u_r(k) = sign(e(k)) (|u_r(k-1)| + S_r)`, the magnitude
    /// kept and the sign taken from the error.
    Flip,
}

crate::choice!(RampOnSignChange, "controller.ramp_on_sign_change" {
    Unwind = "unwind",
    Restart = "restart",
    Flip = "flip",
});

impl RampOnSignChange {
    /// `u_r(k)` at a region-II sample with error sign `direction` (+-1), after `ramp` =
    /// `u_r(k-1)`, for slope `slope` = `S_r`.
    #[inline(always)]
    fn next(self, ramp: f64, direction: f64, slope: f64) -> f64 {
        if ramp * direction >= 0.0 {
            return ramp + direction * slope;
        }
        match self {
            RampOnSignChange::Unwind => ramp + direction * slope,
            RampOnSignChange::Restart => direction * slope,
            RampOnSignChange::Flip => direction * (ramp.abs() + slope),
        }
    }
}

/// PPR parameters (Table 2), positions in mm and voltages in V.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PprParams {
    /// `K_p`, V/mm.
    pub kp: f64,
    /// `V_s`: speed below which the axis counts as stuck (Eq. 7), mm/s.
    pub stick_velocity: f64,
    /// `E_I`: error limit below which no pulse is given (Eq. 14), mm.
    pub pulse_error_limit: f64,
    /// `E_II`: target tolerance (Eqs. 13, 30), mm.
    pub target_tolerance: f64,
    /// `u_PL`: pulse level (Eq. 15), V.
    pub pulse_level: f64,
    /// `S_r`: ramp slope (Eq. 28), V/sample.
    pub ramp_slope: f64,
    /// When `u_r` resets.
    pub ramp_reset: RampReset,
    /// What `u_r` does when the error changes sign while ramping.
    pub ramp_on_sign_change: RampOnSignChange,
}

crate::describe! {
    PprParams: "ppr", template = PprParams::paper();
    kp: real { unit: "V/mm", range: crate::parameters::Range::non_negative(), doc: "K_p: proportional gain (Eq. 10)" },
    stick_velocity: real { unit: "mm/s", range: crate::parameters::Range::non_negative(), doc: "V_s: speed below which the axis counts as stuck (Eq. 7)" },
    pulse_error_limit: real { unit: "mm", range: crate::parameters::Range::non_negative(), doc: "E_I: error limit below which no pulse is given (Eq. 14)" },
    target_tolerance: real { unit: "mm", range: crate::parameters::Range::non_negative(), doc: "E_II: target tolerance (Eqs. 13, 30), <= E_I" },
    pulse_level: real { unit: "V", range: crate::parameters::Range::non_negative(), doc: "u_PL: pulse level (Eq. 15)" },
    ramp_slope: real { unit: "V/sample", range: crate::parameters::Range::non_negative(), doc: "S_r: ramp slope (Eq. 28)" },
    ramp_reset: choice(RampReset) { doc: "when the ramp command u_r returns to zero" },
    ramp_on_sign_change: choice(RampOnSignChange) { doc: "what u_r does when the error changes sign while ramping (Eqs. 18-19)" },
}

impl PprParams {
    /// Table 2: `V_s = 0.05 mm/s`, `K_p = 1 V/mm`, `E_I = 3 um`, `E_II = 0.5 um`,
    /// `u_PL = 0.1 V`, `S_r = 1 mV/sample`; the ramp resets at each pulse and restarts on a
    /// change of the error's sign (Eq. 18; Sec. 4's overrun "triggered the second ramp").
    pub fn paper() -> Self {
        PprParams {
            kp: 1.0,
            stick_velocity: 0.05,
            pulse_error_limit: 3e-3,
            target_tolerance: 0.5e-3,
            pulse_level: 0.1,
            ramp_slope: 1e-3,
            ramp_reset: RampReset::Pulse,
            ramp_on_sign_change: RampOnSignChange::Restart,
        }
    }

    /// Checks every field and `E_II <= E_I`.
    pub fn validate(&self) -> Result<()> {
        crate::parameters::check_fields(self, "controller")?;
        if self.target_tolerance > self.pulse_error_limit {
            return Err(Error::invalid(
                "controller.target_tolerance",
                self.target_tolerance,
                format!(
                    "<= pulse_error_limit = {} mm (E_II <= E_I, Fig. 6)",
                    self.pulse_error_limit
                ),
            ));
        }
        Ok(())
    }
}

/// The pulse level `u_PL` of region I (Eq. 15), as a law the PPR state machine is generic
/// over: Table 2's constant level ([`FixedLevel`]) or a variable one
/// ([`super::GrowingLevel`]).
pub trait PulseLevel: Clone + std::fmt::Debug {
    /// The level (V, >= 0) of this region-I sample; `params` are the machine's.
    fn pulse(&mut self, params: &PprParams) -> f64;
    /// A sample outside region I (the pulse, if any, has ended).
    fn rest(&mut self);
    /// Back to the state before the first sample.
    fn reset(&mut self);
}

/// Table 2's law: `u_PL` = `PprParams::pulse_level` at every region-I sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FixedLevel;

impl PulseLevel for FixedLevel {
    #[inline(always)]
    fn pulse(&mut self, params: &PprParams) -> f64 {
        params.pulse_level
    }
    #[inline(always)]
    fn rest(&mut self) {}
    fn reset(&mut self) {}
}

/// The PPR state machine. Each call to [`Controller::step`] estimates the speed by Eq. (6),
/// picks the region and applies its law; successive region-I samples form the variable-width
/// pulse of Sec. 3.4. The pulse level comes from the law `L` (Table 2's constant by default).
#[derive(Debug, Clone)]
pub struct Ppr<L: PulseLevel = FixedLevel> {
    params: PprParams,
    level: L,
    velocity: VelocityEstimator,
    ramp: f64,
    region: Region,
}

impl Ppr<FixedLevel> {
    /// A controller at rest for sample period `sample_period` (s).
    pub fn new(params: PprParams, sample_period: f64) -> Self {
        Ppr::with_level(params, FixedLevel, sample_period)
    }
}

impl<L: PulseLevel> Ppr<L> {
    /// A controller at rest with pulse-level law `level`, for sample period `sample_period` (s).
    pub fn with_level(params: PprParams, level: L, sample_period: f64) -> Self {
        Ppr {
            params,
            level,
            velocity: VelocityEstimator::new(sample_period),
            ramp: 0.0,
            region: Region::Target,
        }
    }

    /// `u_r`: the ramp command (held as `u_R` in region III), V.
    pub fn ramp(&self) -> f64 {
        self.ramp
    }

    /// The region of the last step.
    pub fn current_region(&self) -> Region {
        self.region
    }
}

impl<L: PulseLevel> Controller for Ppr<L> {
    #[inline]
    fn step(&mut self, reference: f64, measured: f64) -> f64 {
        let p = &self.params;
        let error = reference - measured;
        let speed = self.velocity.update(measured);
        let abs_error = error.abs();
        let proportional = p.kp * error;
        if exceeds(speed.abs(), p.stick_velocity) {
            self.level.rest();
            self.region = Region::Proportional;
            if p.ramp_reset == RampReset::Motion {
                self.ramp = 0.0;
            }
            proportional
        } else if exceeds(abs_error, p.pulse_error_limit) {
            self.region = Region::Pulse;
            if p.ramp_reset != RampReset::Never {
                self.ramp = 0.0;
            }
            proportional + self.level.pulse(p) * sign(error)
        } else if exceeds(abs_error, p.target_tolerance) {
            self.level.rest();
            self.region = Region::Ramp;
            self.ramp = p
                .ramp_on_sign_change
                .next(self.ramp, sign(error), p.ramp_slope);
            proportional + self.ramp
        } else {
            self.level.rest();
            self.region = Region::Target;
            proportional + self.ramp
        }
    }

    fn region(&self) -> i8 {
        self.region as i8
    }

    fn reset(&mut self) {
        self.velocity.reset();
        self.level.reset();
        self.ramp = 0.0;
        self.region = Region::Target;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: f64 = 4e-3;

    #[test]
    fn regions_follow_table_2() {
        let mut c = Ppr::new(PprParams::paper(), T);
        // at rest 0.1 mm away: a pulse, u = Kp e + u_PL
        let u = c.step(0.1, 0.0);
        assert_eq!(c.current_region(), Region::Pulse);
        assert!((u - 0.2).abs() < 1e-15);
        // a count change in 4 ms is 0.25 mm/s > V_s: region 0, u = Kp e
        let u = c.step(0.1, 0.001);
        assert_eq!(c.current_region(), Region::Proportional);
        assert!((u - 0.099).abs() < 1e-15);
        // stuck 2 um short: ramp grows 1 mV per sample
        c.step(0.1, 0.098);
        assert_eq!(c.current_region(), Region::Proportional);
        c.step(0.1, 0.098);
        assert_eq!(c.current_region(), Region::Ramp);
        let u = c.step(0.1, 0.098);
        assert_eq!(c.current_region(), Region::Ramp);
        assert!((c.ramp() - 2e-3).abs() < 1e-15);
        assert!((u - (0.002 + 2e-3)).abs() < 1e-12);
        // exactly 3 um (up to round-off) is region II, not a pulse
        c.step(0.1, 0.097);
        assert_eq!(c.current_region(), Region::Proportional);
        c.step(0.1, 0.097);
        assert_eq!(c.current_region(), Region::Ramp);
        // on target: the ramp is held
        c.step(0.1, 0.1);
        let held = c.ramp();
        let u = c.step(0.1, 0.1);
        assert_eq!(c.current_region(), Region::Target);
        assert_eq!(c.ramp(), held);
        assert!((u - held).abs() < 1e-15);
    }

    #[test]
    fn successive_pulse_samples_form_a_wider_pulse() {
        let mut c = Ppr::new(PprParams::paper(), T);
        let widths: Vec<i8> = (0..3)
            .map(|_| {
                c.step(-0.05, 0.0);
                c.region()
            })
            .collect();
        assert_eq!(widths, [1, 1, 1]);
    }

    #[test]
    fn ramp_reset_rules() {
        let run = |rule| {
            let mut c = Ppr::new(
                PprParams {
                    ramp_reset: rule,
                    ..PprParams::paper()
                },
                T,
            );
            c.step(0.1, 0.098);
            c.step(0.1, 0.098); // ramp 2 mV
            c.step(0.1, 0.099); // motion sample
            let after_motion = c.ramp();
            c.step(0.1, 0.099);
            c.step(0.1, 0.0); // big jump: motion
            c.step(0.1, 0.0); // stuck far away: pulse
            (after_motion, c.ramp())
        };
        assert_eq!(run(RampReset::Motion).0, 0.0);
        let (m, p) = run(RampReset::Pulse);
        assert!((m - 2e-3).abs() < 1e-15);
        assert_eq!(p, 0.0);
        let (m, p) = run(RampReset::Never);
        assert!((m - 2e-3).abs() < 1e-15);
        assert!((p - 3e-3).abs() < 1e-15);
    }

    #[test]
    fn ramp_reset_names() {
        assert_eq!(RampReset::from_name("motion").unwrap(), RampReset::Motion);
        assert_eq!(
            RampReset::from_name("sometimes").unwrap_err().parameter(),
            "controller.ramp_reset"
        );
    }

    /// Ramps `n` samples 2 um short, jumps 4 um past the target (one motion sample, the ramp
    /// kept by the pulse reset), then stays stuck 2 um past for `m` samples; `u_r` and `u` of
    /// those `m` samples. `S_r = 2^-10 V` so the sums are exact.
    fn overrun(rule: RampOnSignChange, n: usize, m: usize) -> Vec<(f64, f64)> {
        let mut c = Ppr::new(
            PprParams {
                ramp_slope: SLOPE,
                ramp_on_sign_change: rule,
                ..PprParams::paper()
            },
            T,
        );
        for _ in 0..n {
            c.step(0.1, 0.098);
            assert_eq!(c.current_region(), Region::Ramp);
        }
        c.step(0.1, 0.102);
        assert_eq!(c.current_region(), Region::Proportional);
        (0..m)
            .map(|_| {
                let u = c.step(0.1, 0.102);
                assert_eq!(c.current_region(), Region::Ramp);
                (c.ramp(), u)
            })
            .collect()
    }

    const SLOPE: f64 = 1.0 / 1024.0;

    #[test]
    fn ramp_after_a_sign_change_by_rule() {
        let (n, m) = (5, 8);
        let e = 0.1 - 0.102;
        // the j-th sample after the overrun (j = 1..m), in units of S_r
        type InSlopes = fn(f64, f64) -> f64;
        let closed_forms: [(RampOnSignChange, InSlopes); 3] = [
            (RampOnSignChange::Unwind, |n, j| n - j),
            (RampOnSignChange::Restart, |_, j| -j),
            (RampOnSignChange::Flip, |n, j| -(n + j)),
        ];
        for (rule, units) in closed_forms {
            for (i, (ramp, u)) in overrun(rule, n, m).into_iter().enumerate() {
                let expected = units(n as f64, (i + 1) as f64) * SLOPE;
                assert_eq!(ramp, expected, "{rule:?}, sample {}", i + 1);
                assert_eq!(u, e + expected, "{rule:?}, sample {}", i + 1);
            }
        }
    }

    #[test]
    fn the_rules_agree_without_a_sign_change() {
        let run = |rule| {
            let mut c = Ppr::new(
                PprParams {
                    ramp_on_sign_change: rule,
                    ..PprParams::paper()
                },
                T,
            );
            let path = [
                0.098, 0.098, 0.099, 0.099, 0.0995, 0.1, 0.098, 0.0, 0.0, 0.098,
            ];
            path.map(|y| (c.step(0.1, y), c.ramp()))
        };
        let unwind = run(RampOnSignChange::Unwind);
        assert_eq!(run(RampOnSignChange::Restart), unwind);
        assert_eq!(run(RampOnSignChange::Flip), unwind);
    }

    #[test]
    fn unwind_is_the_accumulation_of_eq_19() {
        let params = PprParams {
            ramp_on_sign_change: RampOnSignChange::Unwind,
            ..PprParams::paper()
        };
        let mut c = Ppr::new(params, T);
        let mut ramp = 0.0;
        for y in [
            0.098, 0.098, 0.098, 0.102, 0.102, 0.102, 0.102, 0.102, 0.1, 0.102,
        ] {
            let u = c.step(0.1, y);
            let e: f64 = 0.1 - y;
            if c.current_region() == Region::Ramp {
                ramp += e.signum() * 1e-3;
            }
            assert_eq!(c.ramp(), ramp);
            if c.current_region() != Region::Proportional {
                assert_eq!(u, e + ramp);
            }
        }
        assert!(ramp < 0.0, "the ramp unwound past zero: {ramp}");
    }

    #[test]
    fn ramp_on_sign_change_names() {
        assert_eq!(
            RampOnSignChange::from_name("restart").unwrap(),
            RampOnSignChange::Restart
        );
        assert_eq!(
            RampOnSignChange::from_name("flip").unwrap(),
            RampOnSignChange::Flip
        );
        let err = RampOnSignChange::from_name("reverse").unwrap_err();
        assert_eq!(err.parameter(), "controller.ramp_on_sign_change");
        assert!(err.to_string().contains("\"reverse\""), "{err}");
    }

    #[test]
    fn target_tolerance_above_pulse_limit_is_rejected() {
        let p = PprParams {
            target_tolerance: 4e-3,
            ..PprParams::paper()
        };
        let err = p.validate().unwrap_err();
        assert_eq!(err.parameter(), "controller.target_tolerance");
        assert!(err.to_string().contains("0.003"), "{err}");
    }

    #[test]
    fn reset_forgets_everything() {
        let mut c = Ppr::new(PprParams::paper(), T);
        c.step(0.1, 0.098);
        c.step(0.1, 0.098);
        c.reset();
        assert_eq!(c.ramp(), 0.0);
        let mut fresh = Ppr::new(PprParams::paper(), T);
        assert_eq!(c.step(0.1, 0.05), fresh.step(0.1, 0.05));
    }
}
