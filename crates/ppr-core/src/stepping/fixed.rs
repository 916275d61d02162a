//! The fixed-sub-step stepper of the bristle models (`stepper = "fixed"`): ROS2
//! ([`super::ros2`]) at the run's sub-step, refined where it cannot follow the dynamics.
//!
//! The friction may vary with position (it is evaluated at each stage's angle) and carry a
//! discrete dwell state, updated after every sub-step outside the ODE
//! ([`BristleFriction::after_substep`]).

use super::{Observation, PlantStepper, bristle_observation, refined_step};
use crate::dynamics::{Motor, SPEED, State};
use crate::friction::BristleFriction;

/// ROS2 stepper for a bristle friction model `F`.
#[derive(Debug, Clone)]
pub struct BristleStepper<F: BristleFriction> {
    motor: Motor,
    friction: F,
    h: f64,
    x: State,
    refinements: u64,
}

impl<F: BristleFriction> BristleStepper<F> {
    /// A stepper at rest (all states zero) with sub-step `h` (s).
    pub fn new(motor: Motor, friction: F, h: f64) -> Self {
        BristleStepper {
            motor,
            friction,
            h,
            x: State::zeros(),
            refinements: 0,
        }
    }

    /// The state vector `[i, theta, omega, z]`.
    pub fn state(&self) -> &State {
        &self.x
    }

    /// The friction model with its discrete state.
    pub fn friction(&self) -> &F {
        &self.friction
    }

    /// One sub-step under voltage `u` (V): the body of [`PlantStepper::advance`], for callers
    /// that interleave several steppers sub-step by sub-step (the batched loop).
    #[inline(always)]
    pub fn substep(&mut self, u: f64) {
        self.refinements += refined_step(&self.motor, &self.friction, &mut self.x, u, self.h, 0);
        self.friction.after_substep(self.x[SPEED], self.h);
    }
}

impl<F: BristleFriction> PlantStepper for BristleStepper<F> {
    #[inline]
    fn advance(&mut self, u: f64, substeps: usize) {
        let mut x = self.x;
        let mut refinements = 0;
        for _ in 0..substeps {
            refinements += refined_step(&self.motor, &self.friction, &mut x, u, self.h, 0);
            self.friction.after_substep(x[SPEED], self.h);
        }
        self.x = x;
        self.refinements += refinements;
    }

    fn observe(&self, u: f64) -> Observation {
        bristle_observation(&self.motor, &self.friction, &self.x, u)
    }

    fn refinements(&self) -> u64 {
        self.refinements
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::{ANGLE, BRISTLE};
    use crate::friction::{LuGre, NoFriction};
    use crate::plant::Plant;
    use crate::stepping::{ros2_step, ros2_step_dense};

    #[test]
    fn ros2_is_second_order_on_the_linear_plant() {
        let motor = Motor::new(&Plant::paper());
        let run = |h: f64| {
            let mut s = BristleStepper::new(motor, NoFriction, h);
            s.advance(0.5, (0.02 / h).round() as usize);
            s.state()[ANGLE]
        };
        let reference = run(0.25e-6);
        let e1 = (run(40e-6) - reference).abs();
        let e2 = (run(20e-6) - reference).abs();
        let order = (e1 / e2).log2();
        assert!(
            (1.8..2.3).contains(&order),
            "order {order}, errors {e1} {e2}"
        );
    }

    /// Drives the axis with +-0.2 V reversals every 0.2 s for 2 s at sub-step `h`.
    fn reversals<F: BristleFriction>(friction: F, h: f64) -> BristleStepper<F> {
        let motor = Motor::new(&Plant::paper());
        let mut s = BristleStepper::new(motor, friction, h);
        let per_segment = (0.2 / h).round() as usize;
        for k in 0..10 {
            let u = if k % 2 == 0 { 0.2 } else { -0.2 };
            s.advance(u, per_segment);
            assert!(s.state().iter().all(|v| v.is_finite()), "{:?}", s.state());
        }
        s
    }

    #[test]
    fn stiff_contact_stays_stable_at_every_allowed_substep() {
        let model = LuGre {
            stiffness_forward: 1e5,
            stiffness_backward: 1e5,
            ..LuGre::paper()
        }
        .prepared();
        let reference = reversals(model, 1e-6).state()[ANGLE];
        for h in [1e-3, 1e-4, 1e-5] {
            let s = reversals(model, h);
            let error = (s.state()[ANGLE] - reference).abs();
            // under-resolved contact modes are damped, not followed: the angle stays within
            // 3e-4 rad (0.19 um at the table, a fifth of a sensor count) of the 1 us run
            assert!(error < 3e-4, "h = {h}: angle error {error} rad");
        }
    }

    #[test]
    fn structured_and_dense_steps_follow_the_same_trajectory() {
        // the fast path (block elimination) against the plain dense LU, 2 s of reversals
        for inductance in [1.1e-3, 0.0] {
            let motor = Motor::new(&Plant {
                inductance,
                ..Plant::paper()
            });
            let f = LuGre::paper().prepared();
            let (mut fast, mut dense) = (State::zeros(), State::zeros());
            let mut worst: f64 = 0.0;
            for k in 0..200_000 {
                let u = if (k / 20_000_u32).is_multiple_of(2) {
                    0.2
                } else {
                    -0.2
                };
                fast = ros2_step(&motor, &f, &fast, u, 10e-6).0;
                dense = ros2_step_dense(&motor, &f, &dense, u, 10e-6).0;
                worst = worst.max((fast[ANGLE] - dense[ANGLE]).abs());
            }
            // round-off only: 1e-12 rad is 6e-13 mm at the table
            assert!(worst < 1e-12, "L = {inductance}: {worst:e} rad");
        }
    }

    #[test]
    fn paper_contact_at_the_default_substep_is_never_refined() {
        let s = reversals(LuGre::paper().prepared(), 10e-6);
        assert_eq!(s.refinements(), 0);
        let stiff = LuGre {
            stiffness_forward: 1e5,
            stiffness_backward: 1e5,
            ..LuGre::paper()
        };
        assert!(reversals(stiff.prepared(), 1e-3).refinements() > 0);
    }

    #[test]
    fn zero_amplitude_variation_reproduces_the_uniform_model_bit_for_bit() {
        let model = LuGre {
            variation: Some(crate::friction::FrictionVariation::none()),
            ..LuGre::paper()
        };
        let uniform = reversals(LuGre::paper().prepared(), 10e-6);
        let varied = reversals(
            model.prepared_with(model.modulation(std::f64::consts::FRAC_2_PI).unwrap()),
            10e-6,
        );
        assert_eq!(uniform.state(), varied.state());
    }

    #[test]
    fn varied_contact_stays_in_its_invariant_interval_and_stable() {
        let model = LuGre {
            stiffness_forward: 2e4,
            stiffness_backward: 2e4,
            variation: Some(crate::friction::FrictionVariation {
                static_amplitude: 0.3,
                coulomb_amplitude: 0.3,
                stiffness_amplitude: 0.3,
                correlation_length: 0.02,
                ..crate::friction::FrictionVariation::none()
            }),
            ..LuGre::paper()
        };
        model.validate().unwrap();
        let prepared = model.prepared_with(model.modulation(std::f64::consts::FRAC_2_PI).unwrap());
        let (low, high) = prepared.deflection_bounds();
        for h in [1e-3, 1e-5] {
            let s = reversals(prepared, h);
            let z = s.state()[BRISTLE];
            assert!(low <= z && z <= high);
        }
    }
}
