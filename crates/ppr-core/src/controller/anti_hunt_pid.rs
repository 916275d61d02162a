//! PID with the usual remedies for hunting: conditional integration, integrator clamping and
//! an integrator reset at reversal.
//!
//! Hunting is the limit cycle of integral control under static friction (Armstrong-Helouvry,
//! Dupont, Canudas de Wit 1994, Sec. 5; the paper's refs [11, 15]): stuck near the target the
//! integral winds up until the table breaks away, overshoots, sticks on the other side and the
//! integral winds the other way. The paper: "In some systems, however, integral control
//! suffers the hunting problem [11,15] and derivative control has to handle the noise in
//! measurement."

use super::{Controller, Pid, PidParams, sign};
use crate::error::Result;

/// When the integral `I` returns to zero.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntegratorReset {
    /// Never (plain PID integration, with the band and the clamp).
    Never,
    /// When the measured motion reverses: the latest change of the measured position has the
    /// opposite sign of the change before it. The integral that drove the table past the
    /// target is dropped as the table turns back.
    VelocityReversal,
    /// When the measured error changes sign (its last non-zero sign): the table crossed the
    /// target.
    ErrorCrossing,
}

crate::choice!(IntegratorReset, "controller.reset" {
    Never = "never",
    VelocityReversal = "velocity_reversal",
    ErrorCrossing = "error_crossing",
});

/// Parameters of [`AntiHuntPid`]: the PID gains and the remedy, positions in mm, output in V.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AntiHuntPidParams {
    /// `K_p`, `K_i`, `K_d` and the derivative's signal, as [`PidParams`].
    pub pid: PidParams,
    /// Conditional integration: `I` integrates only while `|e| > integration_band`, mm.
    /// With the 1 um sensor any band below one count (0.5 um) acts only at `e = 0`.
    pub integration_band: f64,
    /// Clamp of the integral action: `|K_i I| <= integral_limit`, V (infinite: no clamp).
    pub integral_limit: f64,
    /// When `I` resets.
    pub reset: IntegratorReset,
}

crate::describe! {
    AntiHuntPidParams: "anti_hunt_pid", template = AntiHuntPidParams {
        pid: PidParams::paper(),
        integration_band: 0.0,
        integral_limit: f64::INFINITY,
        reset: IntegratorReset::Never,
    };
    pid: flatten(super::PidParams),
    integration_band: real { unit: "mm", range: crate::parameters::Range::non_negative(), doc: "the integral integrates only while |e| > integration_band" },
    integral_limit: real { unit: "V", range: crate::parameters::Range::positive_or_infinite(), doc: "clamp |K_i I| <= integral_limit (infinite: none)" },
    reset: choice(IntegratorReset) { doc: "when the integral resets" },
}

impl AntiHuntPidParams {
    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        crate::parameters::check_fields(self, "controller")
    }
}

/// The PID of [`Pid`] with its integration replaced, at sample period `T`:
/// `I(k) = clamp(I'(k-1) + T e(k) [|e(k)| > band], +-integral_limit / K_i)` where `I'(k-1)` is
/// `0` at a reset (see [`IntegratorReset`]) and `I(k-1)` otherwise; `u(k) = K_p e(k) +
/// K_i I(k) + K_d D(k)` as the plain PID. With band 0, no clamp and no reset it is [`Pid`]
/// bit for bit.
#[derive(Debug, Clone)]
pub struct AntiHuntPid {
    pid: Pid,
    band: f64,
    /// Largest `|I|`, mm s.
    integral_bound: f64,
    reset: IntegratorReset,
    previous: Option<f64>,
    /// Sign of the last non-zero change of the measured position.
    direction: f64,
    /// Sign of the last non-zero measured error.
    error_sign: f64,
}

impl AntiHuntPid {
    /// A controller at rest for sample period `sample_period` (s).
    pub fn new(params: AntiHuntPidParams, sample_period: f64) -> Self {
        let ki = params.pid.ki;
        AntiHuntPid {
            pid: Pid::new(params.pid, sample_period),
            band: params.integration_band,
            integral_bound: if ki > 0.0 {
                params.integral_limit / ki
            } else {
                f64::INFINITY
            },
            reset: params.reset,
            previous: None,
            direction: 0.0,
            error_sign: 0.0,
        }
    }

    /// `I(k)`, mm s.
    pub fn integral(&self) -> f64 {
        self.pid.integral()
    }

    /// Whether this sample resets the integral; updates the remembered signs.
    #[inline(always)]
    fn resets(&mut self, error: f64, measured: f64) -> bool {
        let (last, new) = match self.reset {
            IntegratorReset::Never => return false,
            IntegratorReset::VelocityReversal => {
                let change = self.previous.map_or(0.0, |p| sign(measured - p));
                self.previous = Some(measured);
                (&mut self.direction, change)
            }
            IntegratorReset::ErrorCrossing => (&mut self.error_sign, sign(error)),
        };
        if new == 0.0 {
            return false;
        }
        let reversed = *last != 0.0 && new != *last;
        *last = new;
        reversed
    }
}

impl Controller for AntiHuntPid {
    #[inline]
    fn step(&mut self, reference: f64, measured: f64) -> f64 {
        let reset = self.resets(reference - measured, measured);
        let (period, band, bound) = (self.pid.period(), self.band, self.integral_bound);
        self.pid
            .step_integrating(reference, measured, |error, integral| {
                let start = if reset { 0.0 } else { integral };
                let next = if super::exceeds(error.abs(), band) {
                    start + period * error
                } else {
                    start
                };
                next.clamp(-bound, bound)
            })
    }

    fn reset(&mut self) {
        self.pid.reset();
        self.previous = None;
        self.direction = 0.0;
        self.error_sign = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(reset: IntegratorReset) -> AntiHuntPidParams {
        AntiHuntPidParams {
            pid: PidParams::paper(),
            integration_band: 0.0,
            integral_limit: f64::INFINITY,
            reset,
        }
    }

    #[test]
    fn without_a_remedy_it_is_the_pid_bit_for_bit() {
        let mut plain = Pid::new(PidParams::paper(), 4e-3);
        let mut remedy = AntiHuntPid::new(params(IntegratorReset::Never), 4e-3);
        for k in 0..50 {
            let y = 1e-3 * ((k * 7) % 11) as f64;
            assert_eq!(
                plain.step(0.005, y).to_bits(),
                remedy.step(0.005, y).to_bits()
            );
        }
    }

    #[test]
    fn the_band_holds_the_integral() {
        let p = AntiHuntPidParams {
            integration_band: 2e-3,
            ..params(IntegratorReset::Never)
        };
        let mut c = AntiHuntPid::new(p, 4e-3);
        c.step(0.002, 0.0); // |e| = band: held
        assert_eq!(c.integral(), 0.0);
        c.step(0.003, 0.0);
        assert!((c.integral() - 4e-3 * 0.003).abs() < 1e-18);
    }

    #[test]
    fn the_clamp_bounds_the_integral_action() {
        let p = AntiHuntPidParams {
            integral_limit: 0.05,
            ..params(IntegratorReset::Never)
        };
        let mut c = AntiHuntPid::new(p, 4e-3);
        for _ in 0..1000 {
            c.step(1.0, 0.0);
        }
        assert_eq!(c.integral(), 0.05 / 10.0);
    }

    #[test]
    fn a_velocity_reversal_resets() {
        let mut c = AntiHuntPid::new(params(IntegratorReset::VelocityReversal), 4e-3);
        for y in [0.0, 0.001, 0.002, 0.002] {
            c.step(0.01, y);
        }
        assert!(c.integral() > 0.0);
        c.step(0.01, 0.001); // moved back: reset, then this sample's error integrates
        assert!((c.integral() - 4e-3 * 0.009).abs() < 1e-18);
    }

    #[test]
    fn an_error_crossing_resets() {
        let mut c = AntiHuntPid::new(params(IntegratorReset::ErrorCrossing), 4e-3);
        c.step(0.01, 0.0);
        c.step(0.01, 0.01); // e = 0: no sign, no reset
        assert!(c.integral() > 0.0);
        c.step(0.01, 0.012);
        assert!((c.integral() + 4e-3 * 0.002).abs() < 1e-15);
        c.reset();
        assert_eq!(c.integral(), 0.0);
    }

    #[test]
    fn bad_input_names_the_field() {
        let bad = AntiHuntPidParams {
            integration_band: -1.0,
            ..params(IntegratorReset::Never)
        };
        assert_eq!(
            bad.validate().unwrap_err().parameter(),
            "controller.integration_band"
        );
        for limit in [0.0, f64::NAN] {
            let bad = AntiHuntPidParams {
                integral_limit: limit,
                ..params(IntegratorReset::Never)
            };
            assert_eq!(
                bad.validate().unwrap_err().parameter(),
                "controller.integral_limit"
            );
        }
        assert_eq!(
            IntegratorReset::from_name("sometimes")
                .unwrap_err()
                .parameter(),
            "controller.reset"
        );
    }
}
