//! The fixed-sub-step stepper of the stiction spring ([`StictionSpring`]): ROS2 in each mode,
//! modes switched at sub-step resolution. The exact stepper ([`crate::exact::ExactStepper`])
//! is its accuracy oracle; at the switches it is first order in the sub-step.

use crate::dynamics::{ANGLE, BRISTLE, Motor, SPEED, State};
use crate::friction::{BristleEval, BristleFriction, StictionSpring, bristle_output};
use crate::integrator::{Observation, PlantStepper, ros2_step};

/// The stuck contact as a bristle model: `z = delta`, `dz/dt = omega`,
/// `T_f = K_s(z) z + sigma1 omega`.
#[derive(Debug, Clone, Copy)]
struct StuckSpring(StictionSpring);

impl BristleFriction for StuckSpring {
    #[inline(always)]
    fn evaluate(&self, _angle: f64, omega: f64, z: f64) -> BristleEval {
        let m = &self.0;
        bristle_output(
            m.stiffness(z),
            m.bristle_damping,
            0.0,
            omega,
            z,
            (omega, 1.0, 0.0),
        )
    }
}

/// The slipping contact: a constant torque `s T_c`, `z` frozen.
#[derive(Debug, Clone, Copy)]
struct Sliding(f64);

impl BristleFriction for Sliding {
    #[inline(always)]
    fn evaluate(&self, _angle: f64, _omega: f64, _z: f64) -> BristleEval {
        BristleEval {
            torque: self.0,
            ..BristleEval::default()
        }
    }
}

/// Stick/slip stepper of the stiction spring with sub-step `h`.
///
/// State `[i, theta, omega, z]` with `z = delta` while stuck. Stuck: one ROS2 step of the
/// spring model; when it ends with `K_s z >= T_s` (either side) the contact slips in that
/// direction from the next sub-step on. Slipping in direction `s`: one ROS2 step under
/// `T_f = s T_c`; when it ends with `s omega <= 0` the speed is set to 0 and the contact
/// sticks with `z = s T_c / K_s` (the anchor where the friction is continuous). While
/// slipping `z` holds that value (it is what the contact sticks at).
#[derive(Debug, Clone)]
pub struct StictionSpringStepper {
    motor: Motor,
    model: StictionSpring,
    breakaway: (f64, f64),
    h: f64,
    x: State,
    /// `None` stuck, `Some(s)` slipping in direction `s`.
    slip: Option<f64>,
}

impl StictionSpringStepper {
    /// A stepper stuck at rest (`delta = 0`) with sub-step `h` (s).
    pub fn new(motor: Motor, model: StictionSpring, h: f64) -> Self {
        StictionSpringStepper {
            motor,
            model,
            breakaway: model.breakaway_deflections(),
            h,
            x: State::zeros(),
            slip: None,
        }
    }

    /// Whether the contact is stuck.
    pub fn is_stuck(&self) -> bool {
        self.slip.is_none()
    }

    /// The state `[i, theta, omega, z]`.
    pub fn state(&self) -> &State {
        &self.x
    }

    #[inline(always)]
    fn step(&mut self, u: f64) {
        match self.slip {
            None => {
                let (next, _) =
                    ros2_step(&self.motor, &StuckSpring(self.model), &self.x, u, self.h);
                self.x = next;
                let z = next[BRISTLE];
                let s = if z >= self.breakaway.0 {
                    1.0
                } else if z <= -self.breakaway.1 {
                    -1.0
                } else {
                    return;
                };
                self.slip = Some(s);
                self.x[BRISTLE] = self.model.restick_deflection(s);
            }
            Some(s) => {
                let torque = s * self.model.levels.side(s).0;
                let (next, _) = ros2_step(&self.motor, &Sliding(torque), &self.x, u, self.h);
                self.x = next;
                if s * next[SPEED] <= 0.0 {
                    self.x[SPEED] = 0.0;
                    self.slip = None;
                }
            }
        }
    }
}

impl PlantStepper for StictionSpringStepper {
    #[inline]
    fn advance(&mut self, u: f64, substeps: usize) {
        for _ in 0..substeps {
            self.step(u);
        }
    }

    fn observe(&self, u: f64) -> Observation {
        let z = self.x[BRISTLE];
        let friction_torque = match self.slip {
            None => self.model.stiffness(z) * z + self.model.bristle_damping * self.x[SPEED],
            Some(s) => s * self.model.levels.side(s).0,
        };
        Observation {
            angle: self.x[ANGLE],
            speed: self.x[SPEED],
            current: self.motor.current(&self.x, u),
            friction_torque,
            bristle: z,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::Plant;

    #[test]
    fn sticks_below_breakaway_slips_above_and_resticks_continuously() {
        let plant = Plant::paper();
        let model = StictionSpring::paper();
        let u_m = model.levels.static_forward / plant.torque_per_volt();
        let mut s = StictionSpringStepper::new(Motor::new(&plant), model, 10e-6);
        s.advance(0.99 * u_m, 50_000);
        assert!(s.is_stuck());
        // settled on the spring: K_s delta = 0.99 T_s
        let o = s.observe(0.99 * u_m);
        assert!((o.friction_torque - 0.99 * 0.44).abs() < 1e-6, "{o:?}");
        s.advance(1.01 * u_m, 20_000);
        assert!(!s.is_stuck());
        assert_eq!(s.observe(1.01 * u_m).friction_torque, 0.20);
        // drive off: the slip ends and the contact sticks at delta = T_c / K_s
        let mut sticks = false;
        for _ in 0..100_000 {
            s.advance(0.0, 1);
            if s.is_stuck() {
                sticks = true;
                let o = s.observe(0.0);
                assert_eq!(o.speed, 0.0);
                assert!((o.friction_torque - 0.20).abs() < 1e-12, "{o:?}");
                break;
            }
        }
        assert!(sticks);
    }
}
