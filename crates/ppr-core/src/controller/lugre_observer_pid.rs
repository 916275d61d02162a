//! Model-based friction compensation: a LuGre observer feeding the estimated friction torque
//! forward, on top of a PD or PID loop (Canudas de Wit, Olsson, Astrom, Lischinsky 1995,
//! "A new model for control of systems with friction", IEEE TAC 40(3), Sec. V; the paper's
//! ref [11]).
//!
//! The paper (Sec. 1): "The model-based methods try to estimate the friction load and
//! counteract it by the opposite control [1,3-5]. [...] But it has been pointed out that
//! identifying this mode in the low-velocity regime is a difficult task [13]. To accomplish
//! the identification requires a very stiff low-velocity-control loop [1,2]. Although the
//! task is not easy, the model-based approach argues its value by removing the need for
//! high-gain PI or PID controllers."

use super::{Controller, Pid, PidParams, VelocityEstimator};
use crate::error::{Error, Result};
use crate::friction::stribeck::{NEVER_SKIP, exp_neg, stribeck};
use crate::friction::{LocalContact, LuGre};

/// Parameters of [`LuGreObserverPid`]: the loop, the nominal friction model and the plant
/// constants that turn a torque into volts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LuGreObserverPidParams {
    /// The feedback loop (PD with `ki = 0`), positions mm, output V.
    pub pid: PidParams,
    /// The nominal LuGre model of the observer, SI at the motor shaft (N m/rad, N m, rad/s,
    /// N m s/rad); its `variation` and `dwell` must be `None`.
    pub friction: LuGre,
    /// `G_r`, mm/rad: table millimetres to motor radians.
    pub screw_ratio: f64,
    /// `K_A`, -.
    pub amplifier_gain: f64,
    /// `K_T`, N m/A.
    pub torque_constant: f64,
    /// `R`, ohm.
    pub resistance: f64,
    /// `k`: gain of the observer's correction term `+k e / G_r` in `dz_hat/dt`, 1/s.
    pub observer_gain: f64,
    /// Time constant of the first-order low-pass on the first-difference velocity, s
    /// (0: the raw first difference of Eq. 6).
    pub velocity_time_constant: f64,
}

crate::describe! {
    LuGreObserverPidParams: "lugre_observer_pid", template = LuGreObserverPidParams::paper(PidParams::paper(), 0.0, 0.0);
    pid: flatten(super::PidParams),
    observer_gain: real { unit: "1/s", range: crate::parameters::Range::non_negative(), doc: "k: gain of the observer's correction term" },
    velocity_time_constant: real { unit: "s", range: crate::parameters::Range::non_negative(), doc: "low-pass time constant of the first-difference velocity (0: raw)" },
    friction: nested(crate::friction::LuGre) { doc: "the observer's nominal LuGre model (no variation, no dwell)" },
    screw_ratio: real { unit: "mm/rad", range: crate::parameters::Range::positive(), doc: "G_r: table millimetres per motor radian" },
    amplifier_gain: real { unit: "1", range: crate::parameters::Range::positive(), doc: "K_A: amplifier gain" },
    torque_constant: real { unit: "N m/A", range: crate::parameters::Range::positive(), doc: "K_T: torque constant" },
    resistance: real { unit: "ohm", range: crate::parameters::Range::positive(), doc: "R: armature resistance" },
}

impl LuGreObserverPidParams {
    /// The observer on Table 1: nominal model [`LuGre::paper`], the constants of
    /// [`Plant::paper`](crate::plant::Plant::paper), around the loop `pid`.
    pub fn paper(pid: PidParams, observer_gain: f64, velocity_time_constant: f64) -> Self {
        let plant = crate::plant::Plant::paper();
        LuGreObserverPidParams {
            pid,
            friction: LuGre::paper(),
            screw_ratio: plant.screw_ratio,
            amplifier_gain: plant.amplifier_gain,
            torque_constant: plant.torque_constant,
            resistance: plant.resistance,
            observer_gain,
            velocity_time_constant,
        }
    }

    /// Checks every field; the friction fields are named `controller.friction.<field>`.
    pub fn validate(&self) -> Result<()> {
        crate::parameters::check_fields(self, "controller")?;
        if self.friction.variation.is_some() || self.friction.dwell.is_some() {
            return Err(Error::invalid_text(
                "controller.friction",
                "a model with variation or dwell",
                "a uniform LuGre model (variation and dwell None)",
            ));
        }
        self.friction.validate_as("controller.friction")
    }
}

/// The PID of [`Pid`] plus the friction the observer estimates, in volts, at period `T`.
///
/// From the measured position only: `v(k)` is the first difference of Eq. (6) (mm/s), low-pass
/// filtered with time constant `tau` (`v_f += T / (tau + T) (v - v_f)`), in rad/s at the motor
/// (`omega = v_f / G_r`). The observer state `z_hat` (rad) follows the LuGre equation with
/// the correction term, `dz_hat/dt = omega - sigma0 |omega| z_hat / g(omega) + k e / G_r`,
/// integrated exactly over the sample with `omega` and `e` held (a first-order system),
/// and kept within the model's invariant interval `[-T_sb / sigma0_b, T_sf / sigma0_f]`.
/// Friction estimate `T_hat = sigma0 z_hat + sigma1 dz_hat/dt + sigma2 omega` (N m, the
/// rate the sample's mean), fed forward as `u_ff = R T_hat / (K_A K_T)` (V): the voltage
/// whose steady current makes that torque (inductance and back-EMF left out). Output
/// `u(k) = u_PID(k) + u_ff(k)`.
#[derive(Debug, Clone)]
pub struct LuGreObserverPid {
    pid: Pid,
    /// The nominal levels and `sigma0`.
    contact: LocalContact,
    inverse_stribeck_velocity: f64,
    bristle_damping: f64,
    viscous: f64,
    /// `G_r`, mm/rad.
    screw_ratio: f64,
    /// `k`, 1/s.
    observer_gain: f64,
    velocity: VelocityEstimator,
    filtered: f64,
    /// `T / (tau + T)`.
    smoothing: f64,
    volts_per_torque: f64,
    bounds: (f64, f64),
    deflection: f64,
    estimate: f64,
}

impl LuGreObserverPid {
    /// A controller at rest for sample period `sample_period` (s).
    pub fn new(params: LuGreObserverPidParams, sample_period: f64) -> Self {
        LuGreObserverPid {
            pid: Pid::new(params.pid, sample_period),
            contact: params.friction.nominal(),
            inverse_stribeck_velocity: 1.0 / params.friction.stribeck_velocity,
            bristle_damping: params.friction.bristle_damping,
            viscous: params.friction.viscous,
            screw_ratio: params.screw_ratio,
            observer_gain: params.observer_gain,
            velocity: VelocityEstimator::new(sample_period),
            filtered: 0.0,
            smoothing: sample_period / (params.velocity_time_constant + sample_period),
            volts_per_torque: params.resistance / (params.amplifier_gain * params.torque_constant),
            bounds: params.friction.deflection_bounds(),
            deflection: 0.0,
            estimate: 0.0,
        }
    }

    /// `z_hat`, rad.
    pub fn deflection(&self) -> f64 {
        self.deflection
    }

    /// `T_hat` of the last step, N m.
    pub fn friction_estimate(&self) -> f64 {
        self.estimate
    }

    /// Advances the observer one sample with `omega` (rad/s) and `e` (mm) held; returns
    /// `T_hat` (N m).
    #[inline(always)]
    fn observe(&mut self, omega: f64, error: f64) -> f64 {
        let period = self.pid.period();
        let contact = &self.contact;
        let z = self.deflection;
        let sigma0 = contact.stiffness(z);
        let (g, _) = stribeck(
            contact.levels.side(omega),
            self.inverse_stribeck_velocity,
            omega,
            NEVER_SKIP,
        );
        let rate = sigma0 * omega.abs() / g;
        let drive = omega + self.observer_gain * error / self.screw_ratio;
        let next = if rate * period > 1e-12 {
            let equilibrium = drive / rate;
            equilibrium + (z - equilibrium) * exp_neg(rate * period)
        } else {
            z + period * drive
        };
        let next = next.clamp(self.bounds.0, self.bounds.1);
        let mean_rate = (next - z) / period;
        self.deflection = next;
        contact.stiffness(next) * next + self.bristle_damping * mean_rate + self.viscous * omega
    }
}

impl Controller for LuGreObserverPid {
    #[inline]
    fn step(&mut self, reference: f64, measured: f64) -> f64 {
        let v = self.velocity.update(measured);
        self.filtered += self.smoothing * (v - self.filtered);
        let omega = self.filtered / self.screw_ratio;
        self.estimate = self.observe(omega, reference - measured);
        self.pid.step(reference, measured) + self.volts_per_torque * self.estimate
    }

    fn reset(&mut self) {
        self.pid.reset();
        self.velocity.reset();
        self.filtered = 0.0;
        self.deflection = 0.0;
        self.estimate = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> LuGreObserverPidParams {
        LuGreObserverPidParams::paper(PidParams::proportional(1.0), 1.0, 0.0)
    }

    #[test]
    fn stuck_the_estimate_integrates_the_error_up_to_breakaway() {
        let p = params();
        let mut c = LuGreObserverPid::new(p, 4e-3);
        let u0 = c.step(0.01, 0.0);
        // z_hat = T k e / G_r after one sample, the feed-forward sigma0 z + sigma1 z / T
        let z = 4e-3 * 1.0 * 0.01 / p.screw_ratio;
        assert!((c.deflection() - z).abs() < 1e-18);
        let t = 72.0 * z + p.friction.bristle_damping * z / 4e-3;
        assert!(
            (u0 - 0.01 - 0.53 * t / (19.88 * 0.278)).abs() < 1e-12,
            "{u0}"
        );
        for _ in 0..100_000 {
            c.step(0.01, 0.0);
        }
        let (_, high) = p.friction.deflection_bounds();
        assert_eq!(c.deflection(), high);
        assert!((c.friction_estimate() - 0.44).abs() < 1e-12);
    }

    #[test]
    fn moving_the_deflection_approaches_the_coulomb_level() {
        let p = LuGreObserverPidParams {
            observer_gain: 0.0,
            ..params()
        };
        let mut c = LuGreObserverPid::new(p, 4e-3);
        for k in 0..500 {
            c.step(0.0, -1e-3 * k as f64); // 0.25 mm/s backward
        }
        assert!(
            (c.friction_estimate() + 0.41).abs() < 1e-9,
            "{}",
            c.friction_estimate()
        );
        c.reset();
        assert_eq!(c.deflection(), 0.0);
    }

    #[test]
    fn bad_input_names_the_field() {
        let mut p = params();
        p.friction.stribeck_velocity = 0.0;
        assert_eq!(
            p.validate().unwrap_err().parameter(),
            "controller.friction.stribeck_velocity"
        );
        let p = LuGreObserverPidParams {
            observer_gain: -1.0,
            ..params()
        };
        assert_eq!(
            p.validate().unwrap_err().parameter(),
            "controller.observer_gain"
        );
        let p = LuGreObserverPidParams {
            resistance: 0.0,
            ..params()
        };
        assert_eq!(
            p.validate().unwrap_err().parameter(),
            "controller.resistance"
        );
    }
}
