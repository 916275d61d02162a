//! PPR with a variable pulse level: the paper's future-work item (Sec. 6, "Applying the
//! variable pulse level in the pulse scheme to reduce the transient period further is also a
//! future topic").
//!
//! The paper fixes `u_PL` and says why that is a compromise (Sec. 3.6): "a lower pulse level
//! benefits the stability of the pulse scheme at the cost of a longer transient period,
//! whereas a higher one yields faster performance at the risk of limit cycling". Here the
//! level grows while the axis stays stuck: a pulse starts low, and only an axis that does not
//! break away gets the full level. The state machine is PPR's own ([`Ppr`] generic over the
//! law [`GrowingLevel`]); only `u_PL` of Eq. (15) changes.

use super::Ppr;
use super::ppr::{PprParams, PulseLevel, RampOnSignChange};
use crate::error::{Error, Result};

/// Parameters of PPR with a growing pulse level. Positions in mm, voltages in V.
///
/// At the `n`-th consecutive region-I sample (`n = 0` the first of a pulse),
/// `u_PL(n) = min(u_PL,max, u_PL,0 + S_p n)`, and `u = K_p e + u_PL(n) sign(e)` (Eq. 15);
/// any sample outside region I ends the pulse. Every other law is Table 2's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VariablePprParams {
    /// The PPR parameters; `pulse_level` is the cap `u_PL,max` (V).
    pub base: PprParams,
    /// `u_PL,0`: the level of a pulse's first sample, V, `<= base.pulse_level`.
    pub pulse_start: f64,
    /// `S_p`: how much the level grows per further stuck region-I sample, V/sample.
    pub pulse_growth: f64,
}

crate::describe! {
    VariablePprParams: "variable_ppr", template = VariablePprParams::paper_tuned();
    base: flatten(super::PprParams),
    pulse_start: real { unit: "V", range: crate::parameters::Range::non_negative(), doc: "u_PL,0: the level of a pulse's first sample, <= pulse_level" },
    pulse_growth: real { unit: "V/sample", range: crate::parameters::Range::non_negative(), doc: "S_p: growth of the level per further stuck region-I sample" },
}

impl VariablePprParams {
    /// Table 2 with a level that starts at 0.04 V and grows 0.02 V per stuck sample up to
    /// Table 2's 0.1 V: the grid optimum of `benches/tune_pulse.py` (objective: the largest
    /// 1 um settling time over the paper's six steps and twelve untested ones, 5 um to 0.5 mm
    /// in both directions, on `Plant::paper()`), with the ramp unwinding on a sign change of
    /// the error (Eq. 19), the rule the grid was searched with.
    pub fn paper_tuned() -> Self {
        VariablePprParams {
            base: PprParams {
                ramp_on_sign_change: RampOnSignChange::Unwind,
                ..PprParams::paper()
            },
            pulse_start: 0.04,
            pulse_growth: 0.02,
        }
    }

    /// Checks the PPR fields, `0 <= pulse_start <= pulse_level` and `pulse_growth >= 0`.
    pub fn validate(&self) -> Result<()> {
        crate::parameters::check_fields(self, "controller")?;
        self.base.validate()?;
        if self.pulse_start > self.base.pulse_level {
            return Err(Error::invalid(
                "controller.pulse_start",
                self.pulse_start,
                format!(
                    "<= pulse_level = {} V (the level starts below its cap)",
                    self.base.pulse_level
                ),
            ));
        }
        Ok(())
    }
}

/// The law `u_PL(n) = min(u_PL,max, u_PL,0 + S_p n)` over the consecutive region-I samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GrowingLevel {
    start: f64,
    growth: f64,
    stuck: u32,
}

impl GrowingLevel {
    /// A law starting at `start` (V) and growing `growth` (V/sample).
    pub fn new(start: f64, growth: f64) -> Self {
        GrowingLevel {
            start,
            growth,
            stuck: 0,
        }
    }
}

impl PulseLevel for GrowingLevel {
    #[inline(always)]
    fn pulse(&mut self, params: &PprParams) -> f64 {
        let level = (self.start + self.growth * f64::from(self.stuck)).min(params.pulse_level);
        self.stuck = self.stuck.saturating_add(1);
        level
    }
    #[inline(always)]
    fn rest(&mut self) {
        self.stuck = 0;
    }
    fn reset(&mut self) {
        self.stuck = 0;
    }
}

/// PPR with a growing pulse level.
pub type VariablePpr = Ppr<GrowingLevel>;

impl Ppr<GrowingLevel> {
    /// A controller at rest for sample period `sample_period` (s).
    pub fn variable(params: VariablePprParams, sample_period: f64) -> Self {
        Ppr::with_level(
            params.base,
            GrowingLevel::new(params.pulse_start, params.pulse_growth),
            sample_period,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::{Controller, Region};

    const T: f64 = 4e-3;

    #[test]
    fn the_level_grows_while_stuck_and_restarts_after_motion() {
        let mut c = Ppr::variable(VariablePprParams::paper_tuned(), T);
        // 0.1 mm away and stuck: u - Kp e is the level, 0.04, 0.06, 0.08, 0.1, 0.1
        let levels: Vec<f64> = (0..5).map(|_| c.step(0.1, 0.0) - 0.1).collect();
        assert_eq!(c.current_region(), Region::Pulse);
        for (got, want) in levels.iter().zip([0.04, 0.06, 0.08, 0.1, 0.1]) {
            assert!((got - want).abs() < 1e-12, "{levels:?}");
        }
        // motion ends the pulse: the next one starts low again
        c.step(0.1, 0.001);
        assert_eq!(c.current_region(), Region::Proportional);
        let u = c.step(0.1, 0.001);
        assert_eq!(c.current_region(), Region::Pulse);
        assert!((u - 0.099 - 0.04).abs() < 1e-12);
        // reset too
        c.step(0.1, 0.001);
        c.reset();
        assert!((c.step(-0.1, 0.0) + 0.1 + 0.04).abs() < 1e-12);
    }

    #[test]
    fn a_constant_level_is_table_2() {
        let p = PprParams::paper();
        let same = VariablePprParams {
            base: p,
            pulse_start: p.pulse_level,
            pulse_growth: 0.0,
        };
        let mut a = Ppr::variable(same, T);
        let mut b = Ppr::new(p, T);
        for k in 0..200 {
            let y = 0.1 * (1.0 - (-(k as f64) / 40.0).exp()) + 1e-3 * ((k / 7) % 3) as f64;
            assert_eq!(a.step(0.1, y).to_bits(), b.step(0.1, y).to_bits());
            assert_eq!(a.region(), b.region());
        }
    }

    #[test]
    fn bad_levels_are_rejected_by_name() {
        let bad = |f: fn(&mut VariablePprParams)| {
            let mut p = VariablePprParams::paper_tuned();
            f(&mut p);
            p.validate().unwrap_err().parameter().to_string()
        };
        assert_eq!(bad(|p| p.pulse_start = 0.2), "controller.pulse_start");
        assert_eq!(bad(|p| p.pulse_start = -0.01), "controller.pulse_start");
        assert_eq!(
            bad(|p| p.pulse_growth = f64::NAN),
            "controller.pulse_growth"
        );
        assert_eq!(bad(|p| p.base.kp = -1.0), "controller.kp");
        let err = VariablePprParams {
            pulse_start: 0.2,
            ..VariablePprParams::paper_tuned()
        }
        .validate()
        .unwrap_err();
        assert!(err.to_string().contains("0.1 V"), "{err}");
    }
}
