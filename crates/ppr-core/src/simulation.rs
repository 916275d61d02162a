//! The sampled closed loop: sensor, controller, zero-order hold, plant.

use crate::controller::{AnyController, Controller, ControllerSpec, VelocityEstimator};
use crate::error::{Error, Result, within};
use crate::plant::Plant;
use crate::sensor::SensorReader;
use crate::stepping::adaptive::{self, DEFAULT_STEP_TOLERANCE};
use crate::stepping::{Observation, PlantStepper, Stepper, WithStepper, with_stepper};
pub use crate::stepping::{REFINEMENT_BUDGET, REFINEMENT_FLOOR, SUBSTEP_CHUNK};
use crate::trajectory::Trajectory;
use std::sync::atomic::{AtomicBool, Ordering};

/// Shortest sub-step, s.
pub const MIN_SUBSTEP: f64 = 1e-6;
/// Longest sub-step, s.
pub const MAX_SUBSTEP: f64 = 1e-3;
/// Longest run, s.
pub const MAX_DURATION: f64 = 3600.0;
/// Most samples in one run.
pub const MAX_SAMPLES: f64 = 1e7;

/// Lowest and highest sample rate, Hz.
pub const SAMPLE_RATE_RANGE: (f64, f64) = (1e-3, 1e6);

/// Checks a controller sample rate (Hz) against [`SAMPLE_RATE_RANGE`].
pub fn check_sample_rate(sample_rate: f64) -> Result<()> {
    within(
        "sample_rate",
        sample_rate,
        SAMPLE_RATE_RANGE.0,
        SAMPLE_RATE_RANGE.1,
        "Hz",
    )
}

/// How to run the loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimulationConfig {
    /// Length of the run, s.
    pub duration: f64,
    /// `F_s`: controller sample rate, Hz (the paper: 250 Hz).
    pub sample_rate: f64,
    /// Requested integrator sub-step, s, in [1 us, 1 ms] and at most the sample period. The
    /// step used is the largest that is no longer and divides the sample period evenly.
    pub substep: f64,
    /// Seed of the sensor noise.
    pub seed: u64,
    /// Apply `u(k)` one sample late, over `[(k+1) T, (k+2) T)`, as a computation delay.
    pub computation_delay: bool,
    /// The plant stepper.
    pub stepper: Stepper,
    /// Local error allowed per step of [`Stepper::Adaptive`], mm of table position (the
    /// scales of the other states follow from it: [`crate::stepping::adaptive`]), in
    /// [`adaptive::STEP_TOLERANCE_RANGE`]; checked for every stepper, used by that
    /// one only.
    pub step_tolerance: f64,
}

impl SimulationConfig {
    /// A run of `duration` s at 250 Hz on the default stepper ([`Stepper::Auto`]), 10 us
    /// sub-steps where the fixed step runs.
    pub fn paper(duration: f64) -> Self {
        SimulationConfig {
            duration,
            sample_rate: 250.0,
            substep: 10e-6,
            seed: 0,
            computation_delay: false,
            stepper: Stepper::Auto,
            step_tolerance: DEFAULT_STEP_TOLERANCE,
        }
    }

    /// Checks the fields.
    pub fn validate(&self) -> Result<()> {
        check_sample_rate(self.sample_rate)?;
        adaptive::check_tolerance(self.step_tolerance)?;
        let period = 1.0 / self.sample_rate;
        within(
            "substep",
            self.substep,
            MIN_SUBSTEP,
            MAX_SUBSTEP.min(period),
            "s (1 us to 1 ms, and at most the sample period 1/sample_rate)",
        )?;
        if !(self.duration > 0.0 && self.duration <= MAX_DURATION) {
            return Err(Error::invalid(
                "duration",
                self.duration,
                format!("> 0 and <= {MAX_DURATION} s"),
            ));
        }
        if self.duration * self.sample_rate > MAX_SAMPLES {
            return Err(Error::invalid(
                "duration",
                self.duration,
                format!(
                    "<= {:e} s at sample_rate {} Hz (at most {MAX_SAMPLES:e} samples)",
                    MAX_SAMPLES / self.sample_rate,
                    self.sample_rate
                ),
            ));
        }
        Ok(())
    }

    /// The sample times `k T`, `k = 0..=N` (s), after checking the configuration.
    pub fn sample_times(&self) -> Result<Vec<f64>> {
        self.validate()?;
        let period = 1.0 / self.sample_rate;
        Ok((0..=self.intervals()).map(|k| k as f64 * period).collect())
    }

    /// Number of sample intervals `N`; the run records samples `0..=N`.
    pub fn intervals(&self) -> usize {
        (self.duration * self.sample_rate).round().max(1.0) as usize
    }

    /// Sub-steps per sample interval and the sub-step used, s.
    pub fn substeps(&self) -> (usize, f64) {
        let period = 1.0 / self.sample_rate;
        let n = (period / self.substep * (1.0 - 1e-12)).ceil().max(1.0) as usize;
        (n, period / n as f64)
    }
}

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

/// Something a run asks, between chunks of sub-steps, whether to stop.
pub trait Cancel {
    /// Whether the run should stop now with [`Error::Cancelled`].
    fn cancelled(&self) -> bool;
}

impl Cancel for AtomicBool {
    #[inline]
    fn cancelled(&self) -> bool {
        self.load(Ordering::Relaxed)
    }
}

/// [`simulate`], stopping with [`Error::Cancelled`] soon after `cancel` says so (it is asked
/// after every [`SUBSTEP_CHUNK`] sub-steps and at every sample).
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
/// (finiteness, [`ABSURD`], refinement budget) and the same `cancel` questions. The
/// controller is used as given (not reset).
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

/// Checks the inputs of one run and builds its controller.
pub(crate) fn check_run(
    plant: &Plant,
    controller: &ControllerSpec,
    reference: &[f64],
    config: &SimulationConfig,
) -> Result<AnyController> {
    check_inputs(plant, reference, config)?;
    controller.build(1.0 / config.sample_rate)
}

/// Checks plant, reference and configuration of one run.
fn check_inputs(plant: &Plant, reference: &[f64], config: &SimulationConfig) -> Result<()> {
    plant.validate()?;
    config.validate()?;
    config.stepper.check_plant(plant, config.substeps().1)?;
    let samples = config.intervals() + 1;
    if reference.len() != 1 && reference.len() != samples {
        return Err(Error::invalid_text(
            "reference",
            format!("{} values", reference.len()),
            format!("one value or one per sample ({samples} for this duration and sample rate)"),
        ));
    }
    if let Some((k, r)) = reference.iter().enumerate().find(|(_, r)| !r.is_finite()) {
        return Err(Error::invalid(format!("reference[{k}]"), *r, "finite (mm)"));
    }
    Ok(())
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

/// A controller the loop can run: [`AnyController`] dispatches once on its variant, a
/// [`Single`] controller runs as it is.
trait LoopController {
    fn run<S: PlantStepper>(self, stepper: S, run: Run<'_>) -> Result<Trajectory>;
}

impl LoopController for AnyController {
    fn run<S: PlantStepper>(self, stepper: S, run: Run<'_>) -> Result<Trajectory> {
        match self {
            AnyController::Pid(c) => Single(c).run(stepper, run),
            AnyController::Ppr(c) => Single(c).run(stepper, run),
            AnyController::OpenLoop(c) => Single(c).run(stepper, run),
            AnyController::VariablePpr(c) => Single(c).run(stepper, run),
            AnyController::Impulsive(c) => Single(c).run(stepper, run),
            AnyController::AntiHuntPid(c) => Single(c).run(stepper, run),
            AnyController::LuGreObserverPid(c) => Single(c).run(stepper, run),
            AnyController::DitherPid(c) => Single(c).run(stepper, run),
        }
    }
}

/// One concrete controller type.
struct Single<C>(C);

impl<C: Controller> LoopController for Single<C> {
    fn run<S: PlantStepper>(self, stepper: S, run: Run<'_>) -> Result<Trajectory> {
        let Run {
            plant,
            reference,
            config,
            cancel,
        } = run;
        run_loop(stepper, self.0, plant, reference, config, cancel)
    }
}

/// Largest magnitude of a state (mm, rad/s, A, N m, rad) or held voltage (V) that is not a
/// divergence: a run whose state passes it, or turns non-finite, stops with
/// [`Error::Diverged`] at that sample.
pub const ABSURD: f64 = 1e12;

/// Refinements a run of `substeps` sub-steps in all may make ([`REFINEMENT_BUDGET`] per
/// sub-step on average, and [`REFINEMENT_FLOOR`] more); a run that needs more stops with
/// [`Error::Diverged`]. Its work is then at most about `1 + 2 REFINEMENT_BUDGET` times that
/// of its sub-steps.
pub fn refinement_budget(config: &SimulationConfig) -> u64 {
    let (substeps, _) = config.substeps();
    budget_for((config.intervals() as u64).saturating_mul(substeps as u64))
}

/// The refinement budget of `substeps` sub-steps in all (see [`refinement_budget`]).
pub(crate) fn budget_for(substeps: u64) -> u64 {
    substeps
        .saturating_mul(REFINEMENT_BUDGET)
        .saturating_add(REFINEMENT_FLOOR)
}

/// The loop itself, monomorphised over plant stepper and controller.
///
/// At `t = k T`: read the sensor, compute `u(k)`, record; then hold the voltage (clipped to
/// the limit) over `[k T, (k+1) T)`, or `u(k-1)` with a computation delay. The hold is
/// advanced in chunks of at most [`PlantStepper::CHUNK`] sub-steps; after each the loop
/// asks `cancel` and checks the refinement budget ([`refinement_budget`]), and every sample
/// checks that the state and voltage are finite and not absurd ([`ABSURD`]). That hold is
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
        let u = side.sample(k, stepper.observe(side.applied))?;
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

/// What of `values` (name, value, whether bounded by [`ABSURD`] or only required finite) ran
/// away, as the reason of an [`Error::Diverged`]; `None` when every value is sane.
#[cold]
pub(crate) fn runaway(values: &[(&str, f64, bool)]) -> Option<String> {
    let what = values
        .iter()
        .filter(|(_, v, bounded)| !v.is_finite() || (*bounded && v.abs() > ABSURD))
        .map(|(name, v, _)| format!("{name} is {v:e}"))
        .collect::<Vec<_>>();
    (!what.is_empty()).then(|| {
        format!(
            "{} (not finite, or beyond {ABSURD:e} in magnitude)",
            what.join(", ")
        )
    })
}

/// [`Error::Diverged`] at `t` (s) for `reason`, with the state `state` (position through
/// the screw ratio `screw_ratio`, mm/rad) and the controller output `control` (V).
#[cold]
pub(crate) fn diverged(
    t: f64,
    reason: String,
    screw_ratio: f64,
    state: &Observation,
    control: f64,
) -> Error {
    Error::Diverged {
        time: t,
        reason,
        position: screw_ratio * state.angle,
        speed: state.speed,
        current: state.current,
        control,
    }
}

/// The reason of a run that ran out of its refinement budget.
pub(crate) fn out_of_budget(budget: u64) -> String {
    format!(
        "the sub-step refinement ran out of its budget of {budget} refinements (the state \
         changes faster than the sub-step can follow)"
    )
}

/// The sampled side of one closed loop: sensor, controller, velocity estimate, zero-order
/// hold and the record. [`run_loop`] and the batched loop ([`crate::stepping::batch`]) share it, so a
/// trial gives the same bits whichever runs it.
pub(crate) struct SampledSide<'a, C: Controller> {
    controller: C,
    sensor: SensorReader,
    velocity: VelocityEstimator,
    out: Trajectory,
    reference: &'a [f64],
    pub(crate) period: f64,
    screw_ratio: f64,
    hold: ZeroOrderHold,
    /// The voltage held over the current interval, V.
    pub(crate) applied: f64,
}

/// The zero-order hold in front of the plant: the voltage limit, and the computation delay
/// that holds `u(k-1)` over `[k T, (k+1) T)` (0 V over the first interval).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ZeroOrderHold {
    limit: f64,
    delay: bool,
    pending: f64,
}

impl ZeroOrderHold {
    /// The hold of `plant`'s voltage limit, with `delay` a computation delay.
    pub(crate) fn new(plant: &Plant, delay: bool) -> Self {
        ZeroOrderHold {
            limit: plant.voltage_limit,
            delay,
            pending: 0.0,
        }
    }

    /// The voltage (V) to hold over this sample's interval for the controller output `u`
    /// (V): `u`, or the last sample's with a delay, clipped to the limit.
    #[inline(always)]
    pub(crate) fn apply(&mut self, u: f64) -> f64 {
        let next = if self.delay {
            std::mem::replace(&mut self.pending, u)
        } else {
            u
        };
        next.clamp(-self.limit, self.limit)
    }
}

impl<'a, C: Controller> SampledSide<'a, C> {
    pub(crate) fn new(
        controller: C,
        plant: &Plant,
        reference: &'a [f64],
        config: &SimulationConfig,
    ) -> Self {
        let period = 1.0 / config.sample_rate;
        SampledSide {
            controller,
            sensor: SensorReader::new(plant.sensor, config.seed),
            velocity: VelocityEstimator::new(period),
            out: Trajectory::with_capacity(config.intervals() + 1),
            reference,
            period,
            screw_ratio: plant.screw_ratio,
            hold: ZeroOrderHold::new(plant, config.computation_delay),
            applied: 0.0,
        }
    }

    /// Sample `k` of the plant state `state`: records it and returns the voltage to hold
    /// over `[k T, (k+1) T)` (also kept in `applied`), or [`Error::Diverged`] if a recorded
    /// value is not finite or a state or the held voltage passes [`ABSURD`].
    #[inline]
    pub(crate) fn sample(&mut self, k: usize, state: Observation) -> Result<f64> {
        let r = if self.reference.len() == 1 {
            self.reference[0]
        } else {
            self.reference[k]
        };
        let position = self.screw_ratio * state.angle;
        let measured = self.sensor.read(position);
        let u = self.controller.step(r, measured);
        let out = &mut self.out;
        out.time.push(k as f64 * self.period);
        out.reference.push(r);
        out.position.push(position);
        out.measured.push(measured);
        out.control.push(u);
        out.region.push(self.controller.region());
        out.velocity_estimate.push(self.velocity.update(measured));
        out.current.push(state.current);
        out.speed.push(state.speed);
        out.friction_torque.push(state.friction_torque);
        self.applied = self.hold.apply(u);
        let sane = |v: f64| v.abs() <= ABSURD;
        let estimate = *out.velocity_estimate.last().unwrap_or(&0.0);
        let ok = sane(position)
            & sane(state.speed)
            & sane(state.current)
            & sane(state.friction_torque)
            & sane(state.bristle)
            & sane(self.applied)
            & measured.is_finite()
            & estimate.is_finite()
            & u.is_finite();
        if ok {
            Ok(self.applied)
        } else {
            Err(self.diverge_at(k as f64 * self.period, &state, u))
        }
    }

    /// [`Error::Diverged`] at time `t` (s) with the stepper's state `state` under the held
    /// voltage (out of the refinement budget, between samples).
    #[cold]
    pub(crate) fn diverged(&self, t: f64, state: Observation, reason: String) -> Error {
        let control = *self.out.control.last().unwrap_or(&0.0);
        diverged(t, reason, self.screw_ratio, &state, control)
    }

    /// [`Error::Diverged`] at sample time `t` (s): names what is not finite or absurd.
    #[cold]
    fn diverge_at(&self, t: f64, state: &Observation, u: f64) -> Error {
        let out = &self.out;
        let last = |v: &Vec<f64>| *v.last().unwrap_or(&0.0);
        // (name, value, whether it is bounded by ABSURD or only needs to be finite)
        let values = [
            ("the position (mm)", last(&out.position), true),
            ("the measured position (mm)", last(&out.measured), false),
            (
                "the velocity estimate (mm/s)",
                last(&out.velocity_estimate),
                false,
            ),
            ("the speed (rad/s)", state.speed, true),
            ("the current (A)", state.current, true),
            ("the friction torque (N m)", state.friction_torque, true),
            ("the bristle deflection (rad)", state.bristle, true),
            ("the controller output (V)", u, false),
            ("the held voltage (V)", self.applied, true),
        ];
        let reason = runaway(&values).unwrap_or_default();
        self.diverged(t, *state, reason)
    }

    /// The record, with the stepper's refinement count.
    pub(crate) fn finish(mut self, refinements: u64) -> Trajectory {
        self.out.refinements = refinements;
        self.out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::{PidParams, PprParams};
    use crate::friction::Friction;

    #[test]
    fn substep_divides_the_sample_period() {
        let c = SimulationConfig {
            substep: 3e-6,
            ..SimulationConfig::paper(1.0)
        };
        let (n, h) = c.substeps();
        assert_eq!(n, 1334);
        assert!(h <= 3e-6 && (h * n as f64 - 4e-3).abs() < 1e-15);
        assert_eq!(SimulationConfig::paper(1.0).substeps().0, 400);
    }

    #[test]
    fn bad_config_names_the_parameter() {
        let bad = [
            (
                SimulationConfig {
                    sample_rate: 0.0,
                    ..SimulationConfig::paper(1.0)
                },
                "sample_rate",
            ),
            (
                SimulationConfig {
                    substep: 5e-3,
                    ..SimulationConfig::paper(1.0)
                },
                "substep",
            ),
            (
                SimulationConfig {
                    duration: -1.0,
                    ..SimulationConfig::paper(1.0)
                },
                "duration",
            ),
            (
                SimulationConfig {
                    duration: 1e9,
                    ..SimulationConfig::paper(1.0)
                },
                "duration",
            ),
            (
                SimulationConfig {
                    sample_rate: 1e5,
                    ..SimulationConfig::paper(200.0)
                },
                "duration",
            ),
        ];
        for (config, name) in bad {
            assert_eq!(config.validate().unwrap_err().parameter(), name);
        }
    }

    #[test]
    fn runs_are_bit_identical_and_sized() {
        let plant = Plant::paper();
        let spec = ControllerSpec::Ppr(PprParams::paper());
        let config = SimulationConfig::paper(0.5);
        let a = simulate(&plant, &spec, &[0.1], &config).unwrap();
        let b = simulate(&plant, &spec, &[0.1], &config).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.len(), 126);
        assert_eq!(a.time[125], 0.5);
    }

    #[test]
    fn varied_runs_are_seeded_and_bit_identical() {
        use crate::friction::{DwellStiction, FrictionVariation, LuGre};
        let with_seed = |seed| {
            let mut plant = Plant::paper();
            plant.friction = Friction::LuGre(LuGre {
                variation: Some(FrictionVariation {
                    static_amplitude: 0.3,
                    coulomb_amplitude: 0.3,
                    stiffness_amplitude: 0.3,
                    seed,
                    ..FrictionVariation::none()
                }),
                dwell: Some(DwellStiction {
                    gain: 0.3,
                    time_constant: 0.5,
                    stuck_speed: 1e-3,
                    initial_dwell: 0.0,
                }),
                ..LuGre::paper()
            });
            let spec = ControllerSpec::Ppr(PprParams::paper());
            simulate(&plant, &spec, &[0.1], &SimulationConfig::paper(0.5)).unwrap()
        };
        let a = with_seed(1);
        assert_eq!(a, with_seed(1));
        assert_ne!(a.friction_torque, with_seed(2).friction_torque);
    }

    #[test]
    fn a_runaway_state_is_caught_at_its_sample() {
        // integral gain 1e12 with no voltage limit: the state overflows within 0.2 s
        let spec = ControllerSpec::Pid(PidParams {
            ki: 1e12,
            ..PidParams::proportional(1.0)
        });
        let err = simulate(
            &Plant::paper(),
            &spec,
            &[0.1],
            &SimulationConfig::paper(0.2),
        );
        match err {
            Err(Error::Diverged { time, reason, .. }) => {
                assert!(time > 0.0 && time <= 0.2, "{time}");
                assert!(!reason.is_empty());
            }
            other => panic!("expected Diverged, got {other:?}"),
        }
    }

    #[test]
    fn the_sample_check_names_what_is_not_finite() {
        let plant = Plant::paper();
        let config = SimulationConfig::paper(0.1);
        let controller = ControllerSpec::Pid(PidParams::proportional(1.0))
            .build(1.0 / config.sample_rate)
            .unwrap();
        let mut side = SampledSide::new(controller, &plant, &[0.1], &config);
        let fine = Observation {
            angle: 0.0,
            speed: 0.0,
            current: 0.0,
            friction_torque: 0.0,
            bristle: 0.0,
        };
        assert!(side.sample(0, fine).is_ok());
        let err = side
            .sample(
                1,
                Observation {
                    speed: f64::NAN,
                    ..fine
                },
            )
            .unwrap_err();
        assert!(err.to_string().contains("speed (rad/s) is NaN"), "{err}");
        let err = side
            .sample(
                2,
                Observation {
                    current: 2.0 * ABSURD,
                    ..fine
                },
            )
            .unwrap_err();
        assert!(err.to_string().contains("current (A) is 2e12"), "{err}");
        assert!(err.to_string().contains("voltage_limit"), "{err}");
    }

    /// A plant that refines `per_substep` times in every sub-step, and counts its calls.
    struct Splitter {
        per_substep: u64,
        refinements: u64,
        calls: usize,
    }

    impl PlantStepper for Splitter {
        fn advance(&mut self, _u: f64, substeps: usize) {
            assert!(substeps <= SUBSTEP_CHUNK);
            self.calls += 1;
            self.refinements += self.per_substep * substeps as u64;
        }
        fn observe(&self, _u: f64) -> Observation {
            Observation {
                angle: 0.0,
                speed: 0.0,
                current: 0.0,
                friction_torque: 0.0,
                bristle: 0.0,
            }
        }
        fn refinements(&self) -> u64 {
            self.refinements
        }
    }

    fn run_splitter(per_substep: u64, cancel: &dyn Cancel) -> (Result<Trajectory>, u64) {
        let plant = Plant::paper();
        let config = SimulationConfig::paper(1.0);
        let controller = ControllerSpec::Pid(PidParams::proportional(1.0))
            .build(1.0 / config.sample_rate)
            .unwrap();
        let budget = refinement_budget(&config);
        let stepper = Splitter {
            per_substep,
            refinements: 0,
            calls: 0,
        };
        (
            run_loop(stepper, controller, &plant, &[0.1], &config, cancel),
            budget,
        )
    }

    #[test]
    fn the_refinement_budget_bounds_the_work_of_a_run() {
        let config = SimulationConfig::paper(1.0);
        assert_eq!(
            refinement_budget(&config),
            250 * 400 * REFINEMENT_BUDGET + REFINEMENT_FLOOR
        );
        // within the budget: the run ends normally
        let (ok, _) = run_splitter(REFINEMENT_BUDGET, &AtomicBool::new(false));
        assert_eq!(ok.unwrap().refinements, 250 * 400 * REFINEMENT_BUDGET);
        // over it: stopped within one chunk of running out, naming the budget and the time
        let (err, budget) = run_splitter(1000, &AtomicBool::new(false));
        match err.unwrap_err() {
            Error::Diverged { time, reason, .. } => {
                let substeps = budget.div_ceil(1000) as f64;
                let chunk = SUBSTEP_CHUNK as f64 * 10e-6;
                assert!((time - substeps * 10e-6).abs() <= chunk, "{time}");
                assert!(reason.contains("budget"), "{reason}");
            }
            other => panic!("{other:?}"),
        }
    }

    /// Says cancel on its `n`-th question.
    struct CancelAt(std::cell::Cell<usize>);

    impl Cancel for CancelAt {
        fn cancelled(&self) -> bool {
            let n = self.0.get();
            self.0.set(n.saturating_sub(1));
            n == 1
        }
    }

    #[test]
    fn cancel_is_asked_between_chunks_within_a_sample() {
        // 400 sub-steps per sample: the third question falls inside sample 0's hold
        let (err, _) = run_splitter(0, &CancelAt(std::cell::Cell::new(3)));
        assert_eq!(err.unwrap_err(), Error::Cancelled);
    }

    #[test]
    fn a_set_cancel_flag_stops_the_run() {
        let err = simulate_cancellable(
            &Plant::paper(),
            &ControllerSpec::Ppr(PprParams::paper()),
            &[0.1],
            &SimulationConfig::paper(1.0),
            &AtomicBool::new(true),
        )
        .unwrap_err();
        assert_eq!(err, Error::Cancelled);
    }

    /// A P controller outside the built-in ones: `u = r - y`, region 7, counting its calls.
    struct OwnP<'a>(&'a std::cell::Cell<usize>);

    impl Controller for OwnP<'_> {
        fn step(&mut self, reference: f64, measured: f64) -> f64 {
            self.0.set(self.0.get() + 1);
            1.0 * (reference - measured)
        }
        fn region(&self) -> i8 {
            7
        }
        fn reset(&mut self) {}
    }

    #[test]
    fn any_controller_runs_like_the_built_in_one() {
        let plant = Plant::paper();
        let config = SimulationConfig::paper(0.5);
        let calls = std::cell::Cell::new(0);
        let no = AtomicBool::new(false);
        let own = simulate_with(&plant, OwnP(&calls), &[0.1], &config, &no).unwrap();
        let pid = ControllerSpec::Pid(PidParams::proportional(1.0));
        let built = simulate(&plant, &pid, &[0.1], &config).unwrap();
        assert_eq!(calls.get(), 126);
        assert!(own.region.iter().all(|&g| g == 7));
        assert_eq!(own.control, built.control);
        assert_eq!(own.position, built.position);
        // the inputs are checked before the first call
        let bad = SimulationConfig {
            duration: -1.0,
            ..config
        };
        let err = simulate_with(&plant, OwnP(&calls), &[0.1], &bad, &no).unwrap_err();
        assert_eq!(err.parameter(), "duration");
        assert_eq!(calls.get(), 126);
    }

    #[test]
    fn a_non_finite_output_of_any_controller_stops_the_run_there() {
        struct Nan(usize);
        impl Controller for Nan {
            fn step(&mut self, _: f64, _: f64) -> f64 {
                self.0 += 1;
                if self.0 == 10 { f64::NAN } else { 0.0 }
            }
            fn reset(&mut self) {}
        }
        let no = AtomicBool::new(false);
        let err = simulate_with(
            &Plant::paper(),
            Nan(0),
            &[0.1],
            &SimulationConfig::paper(1.0),
            &no,
        )
        .unwrap_err();
        match err {
            Error::Diverged { time, reason, .. } => {
                assert_eq!(time, 9.0 * (1.0 / 250.0));
                assert!(reason.contains("controller output (V) is NaN"), "{reason}");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn reference_length_is_checked() {
        let err = simulate(
            &Plant::paper(),
            &ControllerSpec::Pid(PidParams::proportional(1.0)),
            &[0.0, 0.1],
            &SimulationConfig::paper(1.0),
        )
        .unwrap_err();
        assert_eq!(err.parameter(), "reference");
    }
}
