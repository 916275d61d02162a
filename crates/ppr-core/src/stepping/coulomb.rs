//! The stick/slip stepper of the static + Coulomb model ([`CoulombStepper`]).

use super::{Observation, PlantStepper, ros2_step};
use crate::dynamics::{ANGLE, CURRENT, Motor, SPEED, State};
use crate::friction::stribeck::exp_neg;
use crate::friction::{BristleEval, BristleFriction, Levels, LocalContact, Modulation, Uniform};

/// The friction torque during slip, `direction T_c(theta)`, for ROS2: the Coulomb level on
/// the side of `direction` at each stage's angle (constant for the uniform model).
#[derive(Debug, Clone, Copy)]
struct SlipTorque<'a, M: Modulation> {
    direction: f64,
    nominal: &'a LocalContact,
    modulation: &'a M,
}

impl<M: Modulation> BristleFriction for SlipTorque<'_, M> {
    #[inline(always)]
    fn evaluate(&self, angle: f64, _omega: f64, _z: f64) -> BristleEval {
        let (coulomb, _) = self
            .modulation
            .local(self.nominal, angle)
            .levels
            .side(self.direction);
        BristleEval {
            torque: self.direction * coulomb,
            ..BristleEval::default()
        }
    }
}

/// Stick/slip stepper of the static + Coulomb model (Fig. 1), its levels given by `M`
/// ([`Uniform`]: constant).
///
/// Stuck: `omega = 0`, the angle is frozen, the current follows `L di/dt = K_A u - R i`
/// exactly; the contact breaks away in the direction of the applied torque `K_T i + T_r(theta)`
/// (with the motor's torque ripple, [`crate::ripple`]) when it exceeds `T_s` on that side. Slipping in direction `s`: the friction is `s T_c` and the
/// plant is advanced by ROS2; when the speed reaches zero or changes sign within a sub-step
/// the axis sticks with `omega = 0`. Sticking needs the applied torque to exceed `T_s >= T_c`
/// before slip resumes, so the switch has hysteresis and does not chatter. With a
/// position-varying contact the levels are those at the current angle (`T_s(y) >= T_c(y)`
/// everywhere, so the hysteresis remains); the dwell time counts the sub-steps that end
/// stuck.
#[derive(Debug, Clone)]
pub struct CoulombStepper<M: Modulation = Uniform> {
    motor: Motor,
    nominal: LocalContact,
    modulation: M,
    h: f64,
    /// `exp(-R h / L)`: exact decay of the current over one sub-step at standstill (the
    /// portable `exp_neg`, the same bits on every machine).
    current_decay: f64,
    x: State,
    stuck: bool,
    /// Direction of slip, +1 or -1 (meaningful when not stuck).
    direction: f64,
}

impl CoulombStepper {
    /// A stepper with constant `levels`, stuck at rest, with sub-step `h` (s).
    pub fn new(motor: Motor, levels: Levels, h: f64) -> Self {
        Self::with_modulation(motor, levels, Uniform, h)
    }
}

impl<M: Modulation> CoulombStepper<M> {
    /// A stepper stuck at rest with sub-step `h` (s), its levels `levels` modulated by
    /// `modulation`.
    pub fn with_modulation(motor: Motor, levels: Levels, modulation: M, h: f64) -> Self {
        CoulombStepper {
            motor,
            nominal: LocalContact {
                levels,
                stiffness_forward: 0.0,
                stiffness_backward: 0.0,
            },
            modulation,
            h,
            current_decay: exp_neg(motor.electrical_rate() * h),
            x: State::zeros(),
            stuck: true,
            direction: 1.0,
        }
    }

    /// Whether the contact is stuck.
    pub fn is_stuck(&self) -> bool {
        self.stuck
    }

    /// The modulation (its dwell state, ...).
    pub fn modulation(&self) -> &M {
        &self.modulation
    }

    /// The levels in force now (at the current angle and dwell), N m.
    #[inline(always)]
    fn levels(&self) -> Levels {
        self.modulation.local(&self.nominal, self.x[ANGLE]).levels
    }

    #[inline(always)]
    fn step(&mut self, u: f64) {
        if self.stuck {
            if self.motor.inductive() {
                let steady = self.motor.stall_current(u);
                self.x[CURRENT] = steady + (self.x[CURRENT] - steady) * self.current_decay;
            }
            let applied = self
                .motor
                .torque(self.motor.current(&self.x, u), self.x[ANGLE]);
            let (_, stat) = self.levels().side(applied);
            if applied.abs() > stat {
                self.stuck = false;
                self.direction = applied.signum();
            }
        } else {
            let friction = SlipTorque {
                direction: self.direction,
                nominal: &self.nominal,
                modulation: &self.modulation,
            };
            let (mut next, _) = ros2_step(&self.motor, &friction, &self.x, u, self.h);
            if next[SPEED] * self.direction <= 0.0 {
                next[SPEED] = 0.0;
                self.stuck = true;
            }
            self.x = next;
        }
        self.modulation.after_substep(self.stuck, self.h);
    }
}

impl<M: Modulation> PlantStepper for CoulombStepper<M> {
    #[inline]
    fn advance(&mut self, u: f64, substeps: usize) {
        for _ in 0..substeps {
            self.step(u);
        }
    }

    fn observe(&self, u: f64) -> Observation {
        let current = self.motor.current(&self.x, u);
        let levels = self.levels();
        let friction_torque = if self.stuck {
            let applied = self.motor.torque(current, self.x[ANGLE]);
            let (_, stat) = levels.side(applied);
            applied.clamp(-stat, stat)
        } else {
            self.direction * levels.side(self.direction).0
        };
        Observation {
            angle: self.x[ANGLE],
            speed: self.x[SPEED],
            current,
            friction_torque,
            bristle: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::Plant;

    #[test]
    fn dwell_raises_the_coulomb_breakaway_torque_by_the_law() {
        use crate::friction::{DwellStiction, Modulated};
        let plant = Plant::paper();
        let motor = Motor::new(&plant);
        let law = DwellStiction {
            gain: 0.3,
            time_constant: 0.1,
            stuck_speed: 1e-3,
            initial_dwell: 0.0,
        };
        let h = 10e-6;
        // rest for 0.3 s, then hold a voltage just above the nominal breakaway: still stuck
        let m = Modulated::new(None, Some(&law), plant.screw_ratio, false).unwrap();
        let mut s = CoulombStepper::with_modulation(motor, Levels::paper(), m, h);
        s.advance(0.0, 30_000);
        assert!((s.modulation().dwell_time() - 0.3).abs() < 1e-9);
        let u_m = 0.44 / plant.torque_per_volt();
        s.advance(1.05 * u_m, 20_000);
        assert!(s.is_stuck());
        // T_s (1 + 0.3 * 0.5 / 0.6) = 1.25 T_s: 1.2 u_m holds, 1.3 u_m breaks away
        s.advance(1.2 * u_m, 10_000);
        assert!(s.is_stuck());
        s.advance(1.3 * u_m, 1_000);
        assert!(!s.is_stuck());
        assert_eq!(s.modulation().dwell_time(), 0.0);
    }

    #[test]
    fn coulomb_axis_sticks_below_static_and_slips_above() {
        let plant = Plant::paper();
        let motor = Motor::new(&plant);
        let mut s = CoulombStepper::new(motor, crate::friction::Levels::paper(), 10e-6);
        let u_m = 0.44 / plant.torque_per_volt();
        s.advance(0.99 * u_m, 20_000);
        assert!(s.is_stuck());
        assert_eq!(s.observe(0.99 * u_m).angle, 0.0);
        s.advance(1.01 * u_m, 2_000);
        assert!(!s.is_stuck());
        assert!(s.observe(1.01 * u_m).speed > 0.0);
        // switch the drive off: it slows down, sticks and stays stuck without chattering
        s.advance(0.0, 100_000);
        assert!(s.is_stuck());
        let rest = s.observe(0.0).angle;
        s.advance(0.0, 10_000);
        assert_eq!(s.observe(0.0).angle, rest);
    }
}
