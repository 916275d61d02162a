//! The plant of Fig. 2(b): voltage amplifier, DC motor and ball screw, all inertia reflected
//! to the motor shaft (Table 1).

use crate::error::Result;
use crate::friction::Friction;
use crate::sensor::Sensor;

/// The electromechanical axis, its friction and its position sensor.
///
/// Equations (states: armature current `i` A, motor angle `theta` rad, speed `omega` rad/s):
/// `L di/dt = K_A u - R i - K_B omega` (with `L = 0` the current is algebraic,
/// `i = (K_A u - K_B omega) / R`), `J domega/dt = K_T i - D(omega) omega - T_f`,
/// table position `y = G_r theta` mm.
#[derive(Debug, Clone, PartialEq)]
pub struct Plant {
    /// `J`: inertia of motor and ball screw reflected to the motor shaft, N m s^2.
    pub inertia: f64,
    /// `D` for `omega > 0`: viscous damping, N m/(rad/s).
    pub damping_forward: f64,
    /// `D` for `omega <= 0`: viscous damping, N m/(rad/s).
    pub damping_backward: f64,
    /// `G_r`: ball-screw ratio, mm/rad (lead 4 mm: `4 / (2 pi)`).
    pub screw_ratio: f64,
    /// `K_A`: voltage amplifier gain, dimensionless.
    pub amplifier_gain: f64,
    /// `K_B`: back-EMF constant, V/(rad/s).
    pub back_emf_constant: f64,
    /// `K_T`: torque constant, N m/A.
    pub torque_constant: f64,
    /// `L`: armature inductance, H; 0 makes the current algebraic.
    pub inductance: f64,
    /// `R`: armature resistance, ohm.
    pub resistance: f64,
    /// Limit `|u| <= voltage_limit` on the command, V; `f64::INFINITY` for none.
    pub voltage_limit: f64,
    /// D/A resolution of the command: the held voltage is quantised to the nearest multiple
    /// of it (before the limit), V; 0 means exact.
    pub command_resolution: f64,
    /// `A`: amplitude of the motor's torque ripple (cogging)
    /// `T_r(theta) = A sin(2 pi theta / p + phi)` added to `K_T i`, N m; 0 means none
    /// ([`crate::ripple`]).
    pub ripple_amplitude: f64,
    /// `p`: the ripple's period in motor angle, rad (the slot period, `2 pi / slots`).
    pub ripple_period: f64,
    /// `phi`: the ripple's phase at `theta = 0`, rad.
    pub ripple_phase: f64,
    /// `tau_a`: the voltage amplifier's first-order lag, s (bandwidth `1 / (2 pi tau_a)` Hz):
    /// `tau_a du_a/dt = u - u_a` and the motor sees `K_A u_a`; 0 means an ideal amplifier
    /// ([`crate::stepping::chain`]).
    pub amplifier_time_constant: f64,
    /// The friction load `T_f`.
    pub friction: Friction,
    /// The position sensor.
    pub sensor: Sensor,
}

crate::describe! {
    Plant: "plant", template = Plant::paper();
    inertia: real { unit: "N m s^2", range: crate::parameters::Range::positive(), doc: "J: inertia at the motor shaft" },
    damping_forward: real { unit: "N m/(rad/s)", range: crate::parameters::Range::non_negative(), doc: "D for omega > 0: viscous damping" },
    damping_backward: real { unit: "N m/(rad/s)", range: crate::parameters::Range::non_negative(), doc: "D for omega <= 0: viscous damping" },
    screw_ratio: real { unit: "mm/rad", range: crate::parameters::Range::positive(), doc: "G_r: ball-screw ratio" },
    amplifier_gain: real { unit: "1", range: crate::parameters::Range::positive(), doc: "K_A: voltage amplifier gain" },
    back_emf_constant: real { unit: "V/(rad/s)", range: crate::parameters::Range::non_negative(), doc: "K_B: back-EMF constant" },
    torque_constant: real { unit: "N m/A", range: crate::parameters::Range::positive(), doc: "K_T: torque constant" },
    inductance: real { unit: "H", range: crate::parameters::Range::non_negative(), doc: "L: armature inductance (0: algebraic current)" },
    resistance: real { unit: "ohm", range: crate::parameters::Range::positive(), doc: "R: armature resistance" },
    voltage_limit: real { unit: "V", range: crate::parameters::Range::positive_or_infinite(), doc: "limit |u| <= voltage_limit on the command (infinite: none)" },
    friction: model(crate::friction::Friction) { doc: "the friction load T_f (none: no friction)" },
    sensor: nested(Sensor) { doc: "the position sensor" },
    command_resolution: real { unit: "V", range: crate::parameters::Range::non_negative(), doc: "D/A resolution: the held command quantised to this step (0: exact)" },
    ripple_amplitude: real { unit: "N m", range: crate::parameters::Range::finite(), doc: "A: motor torque ripple A sin(2 pi theta / p + phi) added to K_T i (0: none)" },
    ripple_period: real { unit: "rad", range: crate::parameters::Range::positive(), doc: "p: the ripple's period in motor angle (slot period, 2 pi / slots)" },
    ripple_phase: real { unit: "rad", range: crate::parameters::Range::finite(), doc: "phi: the ripple's phase at theta = 0" },
    amplifier_time_constant: real { unit: "s", range: crate::parameters::Range::non_negative(), doc: "tau_a: the amplifier's first-order lag, bandwidth 1/(2 pi tau_a) (0: ideal; the adaptive steppers)" },
}

/// The default ripple period, `2 pi / 24` rad (a 24-slot motor; the paper names no motor,
/// and the period matters only with a ripple amplitude).
pub const DEFAULT_RIPPLE_PERIOD: f64 = std::f64::consts::TAU / 24.0;

impl Plant {
    /// Table 1 of the paper, the LuGre preset [`crate::friction::LuGre::paper`] and the 1 um
    /// inductive displacement sensor.
    pub fn paper() -> Self {
        Plant {
            inertia: 2.02e-3,
            damping_forward: 50.46e-3,
            damping_backward: 13.85e-3,
            screw_ratio: 4.0 / (2.0 * std::f64::consts::PI),
            amplifier_gain: 19.88,
            back_emf_constant: 0.278,
            torque_constant: 0.278,
            inductance: 1.1e-3,
            resistance: 0.53,
            voltage_limit: f64::INFINITY,
            command_resolution: 0.0,
            ripple_amplitude: 0.0,
            ripple_period: DEFAULT_RIPPLE_PERIOD,
            ripple_phase: 0.0,
            amplifier_time_constant: 0.0,
            friction: Friction::LuGre(crate::friction::LuGre::paper()),
            sensor: Sensor::paper(),
        }
    }

    /// Viscous damping on the side of `omega` (forward when `omega > 0`), N m/(rad/s).
    #[inline(always)]
    pub fn damping(&self, omega: f64) -> f64 {
        if omega > 0.0 {
            self.damping_forward
        } else {
            self.damping_backward
        }
    }

    /// Checks every field; the error names the first one out of range.
    pub fn validate(&self) -> Result<()> {
        crate::parameters::check_fields(self, "plant")?;
        self.friction.validate()?;
        self.sensor.validate()
    }

    /// Motor torque per volt of command at standstill, `K_A K_T / R`, N m/V.
    pub fn torque_per_volt(&self) -> f64 {
        self.amplifier_gain * self.torque_constant / self.resistance
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_preset_is_valid() {
        Plant::paper().validate().unwrap();
    }

    #[test]
    fn paper_preset_is_table1_as_printed() {
        let p = Plant::paper();
        let printed = [
            (p.inertia, 2.02e-3),
            (p.damping_forward, 50.46e-3),
            (p.damping_backward, 13.85e-3),
            (p.screw_ratio, 4.0 / (2.0 * std::f64::consts::PI)),
            (p.amplifier_gain, 19.88),
            (p.back_emf_constant, 0.278),
            (p.torque_constant, 0.278),
            (p.inductance, 1.1e-3),
            (p.resistance, 0.53),
            (p.sensor.resolution, 1e-3),
        ];
        for (value, table) in printed {
            assert_eq!(value, table);
        }
        let Friction::LuGre(f) = p.friction else {
            panic!("the paper preset's friction is LuGre");
        };
        assert_eq!((f.stiffness_forward, f.stiffness_backward), (72.0, 79.0));
        let l = f.levels;
        assert_eq!((l.coulomb_forward, l.coulomb_backward), (0.20, 0.41));
        assert_eq!((l.static_forward, l.static_backward), (0.44, 0.67));
        assert!(p.voltage_limit.is_infinite() && p.sensor.noise_std == 0.0);
    }

    #[test]
    fn bad_inertia_is_named() {
        for bad in [-1.0, 0.0, f64::NAN] {
            let plant = Plant {
                inertia: bad,
                ..Plant::paper()
            };
            assert_eq!(plant.validate().unwrap_err().parameter(), "plant.inertia");
        }
    }

    #[test]
    fn damping_side_follows_omega() {
        let plant = Plant::paper();
        assert_eq!(plant.damping(1.0), plant.damping_forward);
        assert_eq!(plant.damping(-1.0), plant.damping_backward);
    }
}
