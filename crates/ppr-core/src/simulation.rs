//! The sampled closed loop: sensor, controller, zero-order hold, plant. The entry points
//! ([`simulate`], [`simulate_cancellable`], [`simulate_with`]) and the loop itself
//! ([`run_loop`]), monomorphised over plant stepper and controller.
//!
//! What the loop is built of lives below it: the configuration and its limits in
//! [`crate::config`], the input checks in `checks`, the plant steppers and their one dispatch
//! ([`crate::stepping::with_stepper`]) in [`crate::stepping`], the controller dispatch in
//! [`AnyController::with`], the sampled side and the zero-order hold in
//! `sample_hold.rs`, the divergence and budget rules in [`crate::divergence`].

use crate::config::SimulationConfig;
use crate::controller::{AnyController, Controller, ControllerSpec, WithController};
use crate::divergence::{out_of_budget, refinement_budget};
use crate::error::{Error, Result};
use crate::plant::Plant;
use crate::sample_hold::SampledSide;
use crate::stepping::{Cancel, HoldStop, PlantStepper, WithStepper, with_stepper};
use crate::trajectory::Trajectory;
use std::sync::atomic::AtomicBool;

mod checks;
use checks::check_inputs;
pub(crate) use checks::check_run;

/// Runs `controller` against `plant` for `config.duration`, reference `reference` (mm) given
/// per sample (`N + 1` values) or as one constant value; everything starts at rest at zero.
pub fn simulate(
    plant: &Plant,
    controller: &ControllerSpec,
    reference: &[f64],
    config: &SimulationConfig,
) -> Result<Trajectory> {
    simulate_cancellable(
        plant,
        controller,
        reference,
        config,
        &AtomicBool::new(false),
    )
}

/// [`simulate`], stopping with [`Error::Cancelled`] soon after `cancel` says so (it is asked
/// after every [`SUBSTEP_CHUNK`](crate::config::SUBSTEP_CHUNK) sub-steps and at every
/// sample).
pub fn simulate_cancellable(
    plant: &Plant,
    controller: &ControllerSpec,
    reference: &[f64],
    config: &SimulationConfig,
    cancel: &dyn Cancel,
) -> Result<Trajectory> {
    let built = check_run(plant, controller, reference, config)?;
    run_plant(plant, reference, config, cancel, built)
}

/// [`simulate_cancellable`] with any controller `controller` (the caller's own type: a
/// binding's, a user's), which the loop calls once per sample with the sensor value the
/// built-in controllers see; statically dispatched, with the same checks per sample
/// (finiteness, [`ABSURD`](crate::divergence::ABSURD), refinement budget) and the same
/// `cancel` questions. The controller is used as given (not reset).
pub fn simulate_with<C: Controller>(
    plant: &Plant,
    controller: C,
    reference: &[f64],
    config: &SimulationConfig,
    cancel: &dyn Cancel,
) -> Result<Trajectory> {
    check_inputs(plant, reference, config)?;
    run_plant(plant, reference, config, cancel, Single(controller))
}

/// Picks the plant stepper for `plant` and `config` and runs the loop with `controller`.
fn run_plant<K: LoopController>(
    plant: &Plant,
    reference: &[f64],
    config: &SimulationConfig,
    cancel: &dyn Cancel,
    built: K,
) -> Result<Trajectory> {
    let run = Run {
        plant,
        reference,
        config,
        cancel,
    };
    with_stepper(plant, config, RunWith(run, built))?
}

/// The inputs of one run, checked.
#[derive(Clone, Copy)]
struct Run<'a> {
    plant: &'a Plant,
    reference: &'a [f64],
    config: &'a SimulationConfig,
    cancel: &'a dyn Cancel,
}

/// A checked run and its controller, waiting for the plant stepper.
struct RunWith<'a, K>(Run<'a>, K);

impl<K: LoopController> WithStepper for RunWith<'_, K> {
    type Output = Result<Trajectory>;

    /// Runs the loop, monomorphised over stepper and controller.
    fn with<S: PlantStepper + Send + Sync + 'static>(self, stepper: S) -> Result<Trajectory> {
        let RunWith(run, controller) = self;
        controller.run(stepper, run)
    }
}

/// A controller the loop can run: [`AnyController`] dispatches once on its variant
/// ([`AnyController::with`]), a [`Single`] controller runs as it is.
trait LoopController {
    fn run<S: PlantStepper>(self, stepper: S, run: Run<'_>) -> Result<Trajectory>;
}

impl LoopController for AnyController {
    fn run<S: PlantStepper>(self, stepper: S, run: Run<'_>) -> Result<Trajectory> {
        self.with(StepperRun(stepper, run))
    }
}

/// One concrete controller type.
struct Single<C>(C);

impl<C: Controller> LoopController for Single<C> {
    fn run<S: PlantStepper>(self, stepper: S, run: Run<'_>) -> Result<Trajectory> {
        StepperRun(stepper, run).with(self.0)
    }
}

/// A run and its plant stepper, waiting for the concrete controller.
struct StepperRun<'a, S>(S, Run<'a>);

impl<S: PlantStepper> WithController for StepperRun<'_, S> {
    type Output = Result<Trajectory>;

    fn with<C: Controller>(self, controller: C) -> Result<Trajectory> {
        let StepperRun(
            stepper,
            Run {
                plant,
                reference,
                config,
                cancel,
            },
        ) = self;
        run_loop(stepper, controller, plant, reference, config, cancel)
    }
}

/// The loop itself, monomorphised over plant stepper and controller.
///
/// At `t = k T`: read the sensor, compute `u(k)`, record; then hold the voltage (clipped to
/// the limit) over `[k T, (k+1) T)`, or `u(k-1)` with a computation delay. The hold is
/// advanced in chunks of at most [`PlantStepper::CHUNK`] sub-steps; after each the loop
/// asks `cancel` and checks the refinement budget ([`refinement_budget`]), and every sample
/// checks that the state and voltage are finite and not absurd
/// ([`ABSURD`](crate::divergence::ABSURD)). That hold is
/// [`PlantStepper::hold`], shared with [`crate::axis::Axis`], which steps the same plant sample by
/// sample from the caller's loop.
pub fn run_loop<S: PlantStepper, C: Controller>(
    mut stepper: S,
    controller: C,
    plant: &Plant,
    reference: &[f64],
    config: &SimulationConfig,
    cancel: &dyn Cancel,
) -> Result<Trajectory> {
    let intervals = config.intervals();
    let (substeps, h) = config.substeps();
    let budget = refinement_budget(config);
    let mut side = SampledSide::new(controller, plant, reference, config);
    for k in 0..=intervals {
        if cancel.cancelled() {
            return Err(Error::Cancelled);
        }
        let u = side.sample(k, stepper.observe(side.applied), stepper.sensed_position())?;
        if k < intervals
            && let Err(stop) = stepper.hold(u, substeps, budget, cancel)
        {
            return Err(match stop {
                HoldStop::Cancelled => Error::Cancelled,
                HoldStop::OutOfBudget { done } => {
                    let t = k as f64 * side.period + done as f64 * h;
                    side.diverged(t, stepper.observe(u), out_of_budget(budget))
                }
            });
        }
    }
    let mut out = side.finish(stepper.refinements());
    out.capped_samples = stepper.capped_samples();
    out.steps = stepper.steps();
    Ok(out)
}

#[cfg(test)]
mod tests;
