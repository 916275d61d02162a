//! Discrete PID: the paper's comparison controller and, with `ki = kd = 0`, its P controller
//! (Eq. 10).

use super::{Controller, VelocityEstimator};
use crate::error::Result;

/// Which signal the derivative acts on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DerivativeOn {
    /// `-d y / dt`: no kick when the reference steps (the default).
    Measurement,
    /// `d e / dt`: the textbook form; a reference step kicks the output.
    Error,
}

crate::choice!(DerivativeOn, "controller.derivative" {
    Measurement = "measurement",
    Error = "error",
});

/// PID gains, with the position in mm and the output in V.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidParams {
    /// `K_p`, V/mm.
    pub kp: f64,
    /// `K_i`, V/(mm s).
    pub ki: f64,
    /// `K_d`, V s/mm.
    pub kd: f64,
    /// What the derivative differentiates.
    pub derivative: DerivativeOn,
}

crate::describe! {
    PidParams: "pid", template = PidParams::paper();
    kp: real { unit: "V/mm", range: crate::parameters::Range::non_negative(), doc: "K_p: proportional gain" },
    ki: real { unit: "V/(mm s)", range: crate::parameters::Range::non_negative(), doc: "K_i: integral gain" },
    kd: real { unit: "V s/mm", range: crate::parameters::Range::non_negative(), doc: "K_d: derivative gain" },
    derivative: choice(DerivativeOn) { doc: "what the derivative differentiates" },
}

impl PidParams {
    /// The best PID of the paper's search (Sec. 4): `K_p = 1`, `K_i = 10`, `K_d = 0.003`.
    pub fn paper() -> Self {
        PidParams {
            kp: 1.0,
            ki: 10.0,
            kd: 0.003,
            derivative: DerivativeOn::Measurement,
        }
    }

    /// The P controller of Eq. (10) with gain `kp` (V/mm).
    pub fn proportional(kp: f64) -> Self {
        PidParams {
            kp,
            ki: 0.0,
            kd: 0.0,
            derivative: DerivativeOn::Measurement,
        }
    }

    /// Checks the gains.
    pub fn validate(&self) -> Result<()> {
        crate::parameters::check_fields(self, "controller")
    }
}

/// Discrete PID at sample period `T`:
/// `I(k) = I(k-1) + T e(k)` (backward Euler, so `e(k)` acts at once),
/// `D(k) = -(y(k) - y(k-1)) / T` on the measurement (or `(e(k) - e(k-1)) / T` on the error),
/// `u(k) = K_p e(k) + K_i I(k) + K_d D(k)`, `e = r - y`. The first sample has `D = 0`.
/// No filter on the derivative and no anti-windup, as in the paper.
#[derive(Debug, Clone)]
pub struct Pid {
    params: PidParams,
    period: f64,
    integral: f64,
    slope: VelocityEstimator,
}

impl Pid {
    /// A PID at rest for sample period `sample_period` (s).
    pub fn new(params: PidParams, sample_period: f64) -> Self {
        Pid {
            params,
            period: sample_period,
            integral: 0.0,
            slope: VelocityEstimator::new(sample_period),
        }
    }

    /// `I(k)`, mm s.
    pub fn integral(&self) -> f64 {
        self.integral
    }

    /// The gains.
    pub fn params(&self) -> &PidParams {
        &self.params
    }

    /// Sample period `T`, s.
    pub fn period(&self) -> f64 {
        self.period
    }

    /// One step with `I(k) = integrate(e(k), I(k-1))` in place of the backward-Euler sum
    /// `I(k-1) + T e(k)`: the hook of the compensators built on this PID (conditional
    /// integration, integrator reset, clamping). Everything else is [`Controller::step`].
    #[inline(always)]
    pub fn step_integrating(
        &mut self,
        reference: f64,
        measured: f64,
        integrate: impl FnOnce(f64, f64) -> f64,
    ) -> f64 {
        let p = &self.params;
        let error = reference - measured;
        self.integral = integrate(error, self.integral);
        let derivative = match p.derivative {
            DerivativeOn::Measurement => -self.slope.update(measured),
            DerivativeOn::Error => self.slope.update(error),
        };
        p.kp * error + p.ki * self.integral + p.kd * derivative
    }
}

impl Controller for Pid {
    #[inline]
    fn step(&mut self, reference: f64, measured: f64) -> f64 {
        let period = self.period;
        self.step_integrating(reference, measured, |error, integral| {
            integral + period * error
        })
    }

    fn reset(&mut self) {
        self.integral = 0.0;
        self.slope.reset();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn p_controller_is_eq_10() {
        let mut c = Pid::new(PidParams::proportional(1.0), 4e-3);
        assert_eq!(c.step(0.1, 0.02), 0.1 - 0.02);
        assert_eq!(c.region(), -1);
    }

    #[test]
    fn integral_and_derivative() {
        let mut c = Pid::new(
            PidParams {
                kp: 0.0,
                ki: 10.0,
                kd: 0.0,
                derivative: DerivativeOn::Measurement,
            },
            4e-3,
        );
        c.step(1.0, 0.0);
        let u = c.step(1.0, 0.0);
        assert!((u - 10.0 * 2.0 * 4e-3).abs() < 1e-15);
        let mut d = Pid::new(
            PidParams {
                kp: 0.0,
                ki: 0.0,
                kd: 0.003,
                derivative: DerivativeOn::Measurement,
            },
            4e-3,
        );
        assert_eq!(d.step(1.0, 0.0), 0.0);
        let u = d.step(1.0, 0.001);
        assert!((u + 0.003 * 0.25).abs() < 1e-12, "{u}");
        // on the error, a reference step kicks the output
        let mut e = Pid::new(
            PidParams {
                kp: 0.0,
                ki: 0.0,
                kd: 0.003,
                derivative: DerivativeOn::Error,
            },
            4e-3,
        );
        e.step(0.0, 0.0);
        assert!(e.step(1.0, 0.0) > 0.7);
    }

    #[test]
    fn negative_gain_is_rejected() {
        let p = PidParams {
            ki: -1.0,
            ..PidParams::paper()
        };
        assert_eq!(p.validate().unwrap_err().parameter(), "controller.ki");
    }
}
