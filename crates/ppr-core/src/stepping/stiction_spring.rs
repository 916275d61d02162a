//! The fixed-sub-step stepper of the stiction spring ([`StictionSpring`]): ROS2 in each mode,
//! a switch inside a sub-step placed by linear interpolation. The exact stepper
//! ([`crate::stepping::exact::ExactStepper`]) is its accuracy oracle.

use crate::dynamics::{ANGLE, BRISTLE, Motor, SPEED, State};
use crate::friction::{BristleEval, BristleFriction, StictionSpring, bristle_output};
use crate::stepping::{Observation, PlantStepper, ros2_step};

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

    /// One ROS2 step of length `h` of the stuck contact from `x`.
    #[inline(always)]
    fn stuck_step(&self, x: &State, u: f64, h: f64) -> State {
        ros2_step(&self.motor, &StuckSpring(self.model), x, u, h).0
    }

    /// One ROS2 step of length `h` of the contact slipping in direction `s` from `x`.
    #[inline(always)]
    fn slip_step(&self, x: &State, u: f64, h: f64, s: f64) -> State {
        let torque = s * self.model.levels.side(s).0;
        ros2_step(&self.motor, &Sliding(torque), x, u, h).0
    }

    /// One sub-step. A switch inside it (breakaway while stuck, the speed reaching 0 while
    /// slipping) is placed by linear interpolation of the switching quantity over the step
    /// that crossed it: the sub-step is redone as a step of the old mode up to the switch
    /// and one of the new mode after it (second order in `h` where the switch lies, instead
    /// of first with the switch moved to the sub-step's end). A second switch within the
    /// same sub-step waits for the next one.
    #[inline(always)]
    fn step(&mut self, u: f64) {
        let h = self.h;
        let x0 = self.x;
        match self.slip {
            None => {
                let next = self.stuck_step(&x0, u, h);
                let z = next[BRISTLE];
                let (s, bound) = if z >= self.breakaway.0 {
                    (1.0, self.breakaway.0)
                } else if z <= -self.breakaway.1 {
                    (-1.0, -self.breakaway.1)
                } else {
                    self.x = next;
                    return;
                };
                let before = x0[BRISTLE] - bound;
                let fraction = before / (before - (z - bound));
                self.slip = Some(s);
                if fraction > 0.0 && fraction < 1.0 {
                    let mut at = self.stuck_step(&x0, u, fraction * h);
                    at[BRISTLE] = self.model.restick_deflection(s);
                    self.x = self.slip_step(&at, u, (1.0 - fraction) * h, s);
                    self.x[BRISTLE] = at[BRISTLE];
                    self.end_slip_if_stopped(s);
                } else {
                    self.x = next;
                    self.x[BRISTLE] = self.model.restick_deflection(s);
                }
            }
            Some(s) => {
                let next = self.slip_step(&x0, u, h, s);
                if s * next[SPEED] > 0.0 {
                    self.x = next;
                    return;
                }
                let fraction = x0[SPEED] / (x0[SPEED] - next[SPEED]);
                self.slip = None;
                if fraction > 0.0 && fraction < 1.0 {
                    let mut at = self.slip_step(&x0, u, fraction * h, s);
                    at[SPEED] = 0.0;
                    self.x = self.stuck_step(&at, u, (1.0 - fraction) * h);
                } else {
                    self.x = next;
                    self.x[SPEED] = 0.0;
                }
            }
        }
    }

    /// After a breakaway inside the sub-step, the rest of it slipped: if the speed came back
    /// to 0 (or was never carried past it) the contact sticks at once.
    #[inline(always)]
    fn end_slip_if_stopped(&mut self, s: f64) {
        if s * self.x[SPEED] <= 0.0 {
            self.x[SPEED] = 0.0;
            self.slip = None;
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
                // it stuck inside the last sub-step and has moved on the spring since: the
                // friction is T_c plus what that motion (under 10 us) adds, no jump
                let o = s.observe(0.0);
                assert!(o.speed.abs() < 2e-3, "{o:?}");
                let since = model.bristle_damping * o.speed.abs()
                    + model.stiffness_forward * o.speed.abs() * 10e-6;
                assert!(
                    (o.friction_torque - 0.20).abs() <= 1.01 * since + 1e-12,
                    "{o:?}"
                );
                break;
            }
        }
        assert!(sticks);
    }
}
