//! The plant steppers, all in one place, and the one choice among them.
//!
//! A stepper advances the plant over one sample interval under the held voltage
//! ([`PlantStepper`]); the closed loop, `ppr_core::axis` and the sweeps only ever see this
//! trait. One file per stepper:
//!
//! * [`fixed`]: fixed-sub-step ROS2 with refinement for the bristle models (`"fixed"`);
//! * [`adaptive`]: RODAS3 (ROS2 on a contact varying with position) with error-controlled
//!   step lengths (`"adaptive"`);
//! * [`split`]: the split step, explicit mechanics and exact relaxations (`"split"`);
//! * [`coulomb`]: stick/slip switching of the static + Coulomb model;
//! * [`stiction_spring`]: the stiction spring's stick/slip stepper;
//! * [`gms`]: the Generalized Maxwell-Slip elements;
//! * [`exact`]: the exact propagator of the piecewise-affine plants (`"exact"`);
//! * [`lanes`]: trials stepped together in SIMD lanes (the batched loops of sweeps,
//!   [`crate::batch`]: the fixed step's and the adaptive stepper's);
//! * [`ros2`] and its block-elimination solve: the Rosenbrock step they share; [`rodas3`]: the
//!   third-order step of the adaptive stepper, on the same solve.
//!
//! `choice.rs` holds the capability table of the [`crate::Stepper`] names (which stepper runs
//! which friction model) and [`with_stepper`], the one dispatch that builds the stepper of a
//! run. [`Cancel`] and [`HoldStop`] are the protocol of [`PlantStepper::hold`]: the loop's
//! question whether to stop, and why a hold stopped early.
//! Adding a friction model touches its own file in `friction/`, the [`crate::Friction`]
//! enum, the capability table and the dispatch.

use crate::config::SUBSTEP_CHUNK;
use crate::dynamics::{ANGLE, BRISTLE, Motor, SPEED, State};
use crate::friction::BristleFriction;
use std::sync::atomic::{AtomicBool, Ordering};

pub mod adaptive;
pub mod chain;
mod choice;
pub mod coulomb;
pub mod exact;
pub mod fixed;
pub mod gms;
pub mod lanes;
pub mod rodas3;
pub mod ros2;
mod ros2_factor;
pub mod split;
pub mod stiction_spring;

pub use choice::{WithStepper, with_stepper};
pub use coulomb::CoulombStepper;
pub use fixed::BristleStepper;
pub(crate) use ros2::{GAMMA, REFINE_ATOL, REFINE_RTOL, split_step};
pub use ros2::{MAX_REFINEMENT, refined_step, ros2_step, ros2_step_dense};
pub use ros2_factor::{Ros2Factor, solve_dense};

/// The plant's state as the closed loop sees it at a sample instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// Motor angle, rad.
    pub angle: f64,
    /// Motor speed, rad/s.
    pub speed: f64,
    /// Armature current, A.
    pub current: f64,
    /// Friction torque `T_f`, N m.
    pub friction_torque: f64,
    /// Bristle deflection `z`, rad (0 for models without one).
    pub bristle: f64,
}

/// Something a run asks, between chunks of sub-steps, whether to stop.
pub trait Cancel {
    /// Whether the run should stop now with [`crate::Error::Cancelled`].
    fn cancelled(&self) -> bool;
}

impl Cancel for AtomicBool {
    #[inline]
    fn cancelled(&self) -> bool {
        self.load(Ordering::Relaxed)
    }
}

/// Why [`PlantStepper::hold`] stopped before the end of the sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HoldStop {
    /// `cancel` said so.
    Cancelled,
    /// The stepper's refinements passed the budget after `done` sub-steps of the sample.
    OutOfBudget {
        /// Sub-steps of the sample done, of `substeps`.
        done: usize,
    },
}

/// Something that advances the plant over sub-steps of fixed length under a held voltage.
pub trait PlantStepper {
    /// Most sub-steps per [`PlantStepper::advance`] call from the loop; `usize::MAX` for a
    /// stepper whose advance over a sample must not be split (its cost is bounded apart).
    const CHUNK: usize = SUBSTEP_CHUNK;
    /// Advances `substeps` sub-steps under voltage `u` (V).
    fn advance(&mut self, u: f64, substeps: usize);
    /// The current state; `u` is the voltage being held (for an algebraic current).
    fn observe(&self, u: f64) -> Observation;
    /// Sub-steps split so far by the refinement test (0 for steppers without one).
    fn refinements(&self) -> u64 {
        0
    }
    /// Samples that hit a cap on the work per sample and were finished in a simpler way
    /// (the exact stepper's [`crate::stepping::exact::MAX_SWITCHES`]; 0 for steppers without one).
    fn capped_samples(&self) -> u64 {
        0
    }
    /// Steps of its own length the stepper accepted so far (the adaptive stepper's; 0 for
    /// steppers that do not count them).
    fn steps(&self) -> u64 {
        0
    }
    /// The position the sensor sees, mm, where it is not the table's `G_r theta`: the output
    /// of a sensor with a lag ([`chain`]); `None` for the steppers without one.
    fn sensed_position(&self) -> Option<f64> {
        None
    }
    /// Holds voltage `u` (V) over one sample interval of `substeps` sub-steps: by default in
    /// chunks of at most [`PlantStepper::CHUNK`]; after each it checks
    /// [`PlantStepper::refinements`] against `budget` (a total for the run so far) and asks
    /// `cancel`. A stepper that chooses its own steps ([`crate::stepping::adaptive`]) makes the
    /// same checks on its own work.
    #[inline(always)]
    fn hold(
        &mut self,
        u: f64,
        substeps: usize,
        budget: u64,
        cancel: &dyn Cancel,
    ) -> std::result::Result<(), HoldStop> {
        let mut done = 0;
        while done < substeps {
            let n = (substeps - done).min(Self::CHUNK);
            self.advance(u, n);
            done += n;
            if self.refinements() > budget {
                return Err(HoldStop::OutOfBudget { done });
            }
            if cancel.cancelled() {
                return Err(HoldStop::Cancelled);
            }
        }
        Ok(())
    }
}

/// The [`Observation`] of a bristle model's state `x` under voltage `u` (V): the steppers of
/// the bristle models ([`BristleStepper`], [`crate::stepping::adaptive::AdaptiveStepper`]).
#[inline]
pub(crate) fn bristle_observation<F: BristleFriction>(
    motor: &Motor,
    friction: &F,
    x: &State,
    u: f64,
) -> Observation {
    let fe = friction.evaluate(x[ANGLE], x[SPEED], x[BRISTLE]);
    Observation {
        angle: x[ANGLE],
        speed: x[SPEED],
        current: motor.current(x, u),
        friction_torque: fe.torque,
        bristle: x[BRISTLE],
    }
}

/// Whether every entry of `x` is finite (`|x| < inf`, false for NaN).
#[inline(always)]
pub(crate) fn finite(x: &State) -> bool {
    (x[0].abs() + x[1].abs() + x[2].abs() + x[3].abs()) < f64::INFINITY
}
