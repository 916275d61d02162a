//! [`LuGreLanes`]: `N` inductive plants with uniform LuGre friction advanced together, the
//! ROS2 sub-step of [`crate::stepping::ros2_step`] written on [`Lanes`] (structure of
//! arrays: one SIMD instruction does the same operation for every trial).
//!
//! The plant on lanes (friction, rate, Jacobian, the solve of `W`) is [`super::lugre_plant`]'s;
//! the stages below are the scalar `ros2_stages`, in the same order, so each lane gets the
//! scalar bits (tested against single runs). A lane whose step the scalar code would treat specially (a singular `W`, or a step the
//! refinement test rejects) is redone by the scalar code itself from its saved state.

// Lane loops index several per-lane arrays at once: an index reads clearest.
#![allow(clippy::needless_range_loop)]

use super::lugre_plant::{LaneState, LuGrePlant};
use super::values::Lanes;
use crate::dynamics::{ANGLE, BRISTLE, Motor, SPEED, State};
use crate::friction::{BristleFriction, PreparedLuGre};
use crate::stepping::{
    GAMMA, Observation, PlantStepper, REFINE_ATOL, REFINE_RTOL, finite, refined_step, split_step,
};

/// `N` inductive plants with uniform LuGre friction, stepped together.
#[derive(Debug, Clone)]
pub struct LuGreLanes<const N: usize> {
    motors: [Motor; N],
    frictions: [PreparedLuGre; N],
    plant: LuGrePlant<N>,
    h: f64,
    x: [State; N],
    refinements: [u64; N],
}

impl<const N: usize> LuGreLanes<N> {
    /// The lanes at rest with sub-step `h` (s); `None` unless every motor is inductive.
    pub fn new(motors: [Motor; N], frictions: [PreparedLuGre; N], h: f64) -> Option<Self> {
        Some(LuGreLanes {
            plant: LuGrePlant::new(&motors, &frictions)?,
            motors,
            frictions,
            h,
            x: [State::zeros(); N],
            refinements: [0; N],
        })
    }

    /// Lane `l` as the scalar stepper sees it: its state after the sub-steps so far.
    pub fn state(&self, l: usize) -> &State {
        &self.x[l]
    }

    /// One sub-step of every lane of `x` under `u` (V).
    #[inline(always)]
    fn substep(&mut self, x: &mut LaneState<N>, u: Lanes<N>) {
        let (plant, h) = (&self.plant, self.h);
        let fe = plant.evaluate(x.0[SPEED], x.0[BRISTLE]);
        let f0 = plant.rate(x, u, &fe);
        let w = plant.factor(x, &fe, Lanes::splat(GAMMA * h));
        let solve = |f: &LaneState<N>| w.solve(f);
        // ros2_stages
        let k1 = solve(&f0);
        let mut x1 = LaneState(std::array::from_fn(|j| x.0[j] + k1.0[j] * h));
        plant.clamp_bristle(&mut x1);
        let r1 = plant.rate_at(&x1, u);
        let rhs = LaneState(std::array::from_fn(|j| r1.0[j] - k1.0[j] * 2.0));
        let k2 = solve(&rhs);
        let mut next = LaneState(std::array::from_fn(|j| {
            x.0[j] + (k1.0[j] * 1.5 + k2.0[j] * 0.5) * h
        }));
        plant.clamp_bristle(&mut next);
        let estimate: [Lanes<N>; 4] = std::array::from_fn(|j| (k1.0[j] + k2.0[j]) * (0.5 * h));
        // within_tolerance, and the cases the scalar code treats apart
        // the lanes whose W the scalar code factors too (else it takes its dense-LU fallback)
        let factored = w.factored();
        let mut ok = factored;
        for (j, atol) in REFINE_ATOL.iter().enumerate() {
            let scale = *atol + REFINE_RTOL * x.0[j].abs().max(next.0[j].abs());
            let error = estimate[j].abs();
            for l in 0..N {
                ok[l] &= error.0[l] <= scale.0[l];
            }
        }
        let z_scale = plant.z_scale();
        for l in 0..N {
            let z_scale = z_scale.0[l];
            ok[l] &= estimate[BRISTLE].0[l].abs() <= z_scale || !z_scale.is_finite();
        }
        if ok.iter().all(|ok| *ok) {
            *x = next;
            return;
        }
        for l in 0..N {
            // as in the scalar `refined_step`: a non-finite step is accepted, not split
            if ok[l] || (factored[l] && !finite(&State::from_fn(|j, _| next.0[j].0[l]))) {
                for j in 0..4 {
                    x.0[j].0[l] = next.0[j].0[l];
                }
                continue;
            }
            // a lane the scalar code treats apart: let it redo the sub-step from the state
            let mut lane = State::from_fn(|j, _| x.0[j].0[l]);
            let (motor, friction) = (&self.motors[l], &self.frictions[l]);
            self.refinements[l] += if factored[l] {
                // rejected by the refinement test: two half steps
                split_step(motor, friction, &mut lane, u.0[l], h, 0)
            } else {
                // singular W: the scalar step's dense-LU fallback
                refined_step(motor, friction, &mut lane, u.0[l], h, 0)
            };
            for j in 0..4 {
                x.0[j].0[l] = lane[j];
            }
        }
    }
}

impl<const N: usize> LuGreLanes<N> {
    /// `substeps` sub-steps of every lane, lane `l` under `u[l]` (V).
    #[inline(always)]
    fn advance_lanes(&mut self, u: &[f64; N], substeps: usize) {
        let u = Lanes(*u);
        let mut x = LaneState(std::array::from_fn(|j| {
            Lanes(std::array::from_fn(|l| self.x[l][j]))
        }));
        for _ in 0..substeps {
            self.substep(&mut x, u);
        }
        for (l, state) in self.x.iter_mut().enumerate() {
            *state = State::from_fn(|j, _| x.0[j].0[l]);
        }
    }
}

/// Several plants advanced together, each observed on its own.
pub trait LaneStepper<const N: usize> {
    /// `substeps` sub-steps, lane `l` under `u[l]` (V).
    fn advance(&mut self, u: &[f64; N], substeps: usize);
    /// Lane `l`'s state, under the voltage `u` it holds.
    fn observe(&self, l: usize, u: f64) -> Observation;
    /// Lane `l`'s refinement count.
    fn refinements(&self, l: usize) -> u64;
}

impl<const N: usize> LaneStepper<N> for LuGreLanes<N> {
    fn advance(&mut self, u: &[f64; N], substeps: usize) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU has AVX (checked just above). AVX changes the width of the
            // instructions, not the IEEE results (no FMA is enabled).
            unsafe { advance_avx(self, u, substeps) };
            return;
        }
        self.advance_lanes(u, substeps);
    }

    fn observe(&self, l: usize, u: f64) -> Observation {
        let x = &self.x[l];
        let fe = self.frictions[l].evaluate(x[ANGLE], x[SPEED], x[BRISTLE]);
        Observation {
            angle: x[ANGLE],
            speed: x[SPEED],
            current: self.motors[l].current(x, u),
            friction_torque: fe.torque,
            bristle: x[BRISTLE],
        }
    }

    fn refinements(&self, l: usize) -> u64 {
        self.refinements[l]
    }
}

/// [`LuGreLanes::advance_lanes`] compiled with AVX (4 f64 per instruction).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn advance_avx<const N: usize>(lanes: &mut LuGreLanes<N>, u: &[f64; N], substeps: usize) {
    lanes.advance_lanes(u, substeps);
}

/// Scalar steppers side by side: the batch of the models without a lane kernel.
impl<F: BristleFriction, const N: usize> LaneStepper<N>
    for [crate::stepping::BristleStepper<F>; N]
{
    fn advance(&mut self, u: &[f64; N], substeps: usize) {
        for _ in 0..substeps {
            for (s, u) in self.iter_mut().zip(u) {
                s.substep(*u);
            }
        }
    }

    fn observe(&self, l: usize, u: f64) -> Observation {
        PlantStepper::observe(&self[l], u)
    }

    fn refinements(&self, l: usize) -> u64 {
        PlantStepper::refinements(&self[l])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::friction::LuGre;
    use crate::plant::Plant;
    use crate::stepping::BristleStepper;

    #[test]
    fn the_kernel_with_and_without_avx_equals_scalar_steppers() {
        let motor = Motor::new(&Plant::paper());
        let frictions: [PreparedLuGre; 4] = std::array::from_fn(|l| {
            LuGre {
                stiffness_backward: 79.0 * (1.0 + 0.05 * l as f64),
                ..LuGre::paper()
            }
            .prepared()
        });
        let mut dispatched = LuGreLanes::new([motor; 4], frictions, 10e-6).unwrap();
        let mut plain = dispatched.clone();
        let mut scalar: [_; 4] =
            std::array::from_fn(|l| BristleStepper::new(motor, frictions[l], 10e-6));
        for k in 0..60 {
            let u: [f64; 4] =
                std::array::from_fn(|l| if (k / 5 + l) % 2 == 0 { 0.3 } else { -0.2 });
            LaneStepper::advance(&mut dispatched, &u, 400);
            plain.advance_lanes(&u, 400);
            LaneStepper::advance(&mut scalar, &u, 400);
            for l in 0..4 {
                assert_eq!(
                    dispatched.state(l),
                    scalar[l].state(),
                    "sample {k} lane {l}"
                );
                assert_eq!(plain.state(l), scalar[l].state(), "sample {k} lane {l}");
            }
        }
        // lanes with and without a torque ripple, side by side
        let rippled: [Motor; 4] = std::array::from_fn(|l| {
            Motor::new(&Plant {
                ripple_amplitude: [0.0, 0.05, -0.02, 0.0][l],
                ripple_phase: 0.3 * l as f64,
                ..Plant::paper()
            })
        });
        let mut lanes = LuGreLanes::new(rippled, frictions, 10e-6).unwrap();
        let mut scalar: [_; 4] =
            std::array::from_fn(|l| BristleStepper::new(rippled[l], frictions[l], 10e-6));
        for k in 0..60 {
            let u: [f64; 4] =
                std::array::from_fn(|l| if (k / 5 + l) % 2 == 0 { 0.3 } else { -0.2 });
            LaneStepper::advance(&mut lanes, &u, 400);
            LaneStepper::advance(&mut scalar, &u, 400);
            for l in 0..4 {
                assert_eq!(lanes.state(l), scalar[l].state(), "rippled {k} lane {l}");
            }
        }
        // an algebraic current has no kernel
        let algebraic = Motor::new(&Plant {
            inductance: 0.0,
            ..Plant::paper()
        });
        assert!(LuGreLanes::new([algebraic; 4], frictions, 10e-6).is_none());
    }
}
