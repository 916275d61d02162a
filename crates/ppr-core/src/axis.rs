//! The plant stepped sample by sample from the caller's own loop: voltage in (V), measured
//! position out (mm).
//!
//! [`Axis`] is the plant side of [`crate::simulation::run_loop`] without the controller: the
//! same stepper dispatch ([`with_stepper`]), the same zero-order hold
//! (`ZeroOrderHold`: voltage limit, computation delay), the same hold of a sample
//! ([`PlantStepper::hold`], its refinement budget and cancel checks), the same divergence
//! rules ([`crate::divergence`]) and the same seeded sensor. A loop
//!
//! ```
//! use ppr_core::axis::Axis;
//! use ppr_core::controller::{Controller, ControllerSpec, PprParams};
//! use ppr_core::{Plant, SimulationConfig};
//!
//! let config = SimulationConfig::paper(0.1);
//! let mut axis = Axis::new(&Plant::paper(), &config).unwrap();
//! let mut c = ControllerSpec::Ppr(PprParams::paper()).build(axis.period()).unwrap();
//! let mut y = axis.measured(); // sample 0, at t = 0
//! for _ in 0..config.intervals() {
//!     y = axis.step(c.step(0.1, y)).unwrap();
//! }
//! assert!((axis.time() - 0.1).abs() < 1e-12);
//! ```
//!
//! gives the positions, measurements and controls of `simulate` with that controller, bit
//! for bit.

use crate::config::{SimulationConfig, check_sample_rate};
use crate::divergence::{ABSURD, budget_for, diverged, out_of_budget, runaway};
use crate::error::{Error, Result};
use crate::plant::Plant;
use crate::sample_hold::ZeroOrderHold;
use crate::sensor::SensorReader;
use crate::stepping::{Cancel, HoldStop, Observation, PlantStepper, WithStepper, with_stepper};
use std::sync::atomic::AtomicBool;

/// A plant stepper behind one dynamic call per sample (static dispatch inside the sample).
trait SampleStepper: Send + Sync {
    fn hold(
        &mut self,
        u: f64,
        substeps: usize,
        budget: u64,
        cancel: &dyn Cancel,
    ) -> std::result::Result<(), HoldStop>;
    fn observe(&self, u: f64) -> Observation;
    fn refinements(&self) -> u64;
    fn capped_samples(&self) -> u64;
    fn steps(&self) -> u64;
    fn sensed_position(&self) -> Option<f64>;
}

impl<S: PlantStepper + Send + Sync> SampleStepper for S {
    fn hold(
        &mut self,
        u: f64,
        substeps: usize,
        budget: u64,
        cancel: &dyn Cancel,
    ) -> std::result::Result<(), HoldStop> {
        PlantStepper::hold(self, u, substeps, budget, cancel)
    }
    fn observe(&self, u: f64) -> Observation {
        PlantStepper::observe(self, u)
    }
    fn refinements(&self) -> u64 {
        PlantStepper::refinements(self)
    }
    fn capped_samples(&self) -> u64 {
        PlantStepper::capped_samples(self)
    }
    fn steps(&self) -> u64 {
        PlantStepper::steps(self)
    }
    fn sensed_position(&self) -> Option<f64> {
        PlantStepper::sensed_position(self)
    }
}

/// Boxes the stepper [`with_stepper`] builds.
struct Boxed;

impl WithStepper for Boxed {
    type Output = Box<dyn SampleStepper>;
    fn with<S: PlantStepper + Send + Sync + 'static>(self, stepper: S) -> Self::Output {
        Box::new(stepper)
    }
}

/// A simulated axis stepped one sample at a time.
///
/// Time starts at 0 with the plant at rest at position 0 and the first measurement taken
/// ([`Axis::measured`]); each [`Axis::step`] holds a voltage over one sample period and
/// takes the next measurement.
pub struct Axis {
    plant: Plant,
    config: SimulationConfig,
    stepper: Box<dyn SampleStepper>,
    sensor: SensorReader,
    hold: ZeroOrderHold,
    substeps: usize,
    h: f64,
    period: f64,
    /// Samples taken after the first: the axis is at `t = k T`.
    k: u64,
    state: Observation,
    /// The voltage held over the last interval, V.
    applied: f64,
    measured: f64,
    /// Set when a step failed: the state is not that of a sample any more.
    broken: Option<Error>,
}

impl std::fmt::Debug for Axis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Axis")
            .field("time", &self.time())
            .field("state", &self.state)
            .field("measured", &self.measured)
            .finish_non_exhaustive()
    }
}

impl Axis {
    /// The axis `plant` under `config` (its `duration` is not used; `sample_rate`,
    /// `substep`, `seed`, `computation_delay` and `stepper` are `simulate`'s). Checks both.
    pub fn new(plant: &Plant, config: &SimulationConfig) -> Result<Self> {
        plant.validate()?;
        check_sample_rate(config.sample_rate)?;
        // the checks of a one-sample run: the duration does not matter here
        let config = SimulationConfig {
            duration: 1.0 / config.sample_rate,
            ..*config
        };
        config.validate()?;
        let (substeps, h) = config.substeps();
        config.stepper.check_plant(plant, h)?;
        let stepper = with_stepper(plant, &config, Boxed)?;
        let mut sensor = SensorReader::new(plant.sensor, config.seed);
        let state = stepper.observe(0.0);
        let measured = sensor.read(
            stepper
                .sensed_position()
                .unwrap_or(plant.screw_ratio * state.angle),
        );
        Ok(Axis {
            plant: plant.clone(),
            config,
            stepper,
            sensor,
            hold: ZeroOrderHold::new(plant, config.computation_delay),
            substeps,
            h,
            period: 1.0 / config.sample_rate,
            k: 0,
            state,
            applied: 0.0,
            measured,
            broken: None,
        })
    }

    /// Holds `voltage` (V; clipped to the voltage limit, and applied one sample late with a
    /// computation delay) over `[t, t + T)` and returns the measurement at `t + T`, mm.
    ///
    /// A non-finite voltage is [`Error::InvalidParameter`] naming `voltage` (the axis is
    /// unchanged). A state that runs away is [`Error::Diverged`] at the sample where it
    /// shows, as in `simulate`; so is a step whose sub-step refinement passes the budget of
    /// a `simulate` run of the samples so far. After either the axis refuses to step until
    /// [`Axis::reset`].
    pub fn step(&mut self, voltage: f64) -> Result<f64> {
        self.step_cancellable(voltage, &AtomicBool::new(false))
    }

    /// [`Axis::step`], stopping with [`Error::Cancelled`] soon after `cancel` says so (it is
    /// asked after every chunk of sub-steps); the axis then refuses to step until reset.
    pub fn step_cancellable(&mut self, voltage: f64, cancel: &dyn Cancel) -> Result<f64> {
        if let Some(e) = &self.broken {
            return Err(e.clone());
        }
        if !voltage.is_finite() {
            return Err(Error::invalid("voltage", voltage, "finite (V)"));
        }
        let applied = self.hold.apply(voltage);
        if applied.abs() > ABSURD {
            let reason = format!("the held voltage (V) is {applied:e} (beyond {ABSURD:e})");
            return Err(self.fail(self.time(), self.state, voltage, reason));
        }
        // the budget of a `simulate` run of the samples so far, this one included
        let budget = budget_for((self.k + 1).saturating_mul(self.substeps as u64));
        match self.stepper.hold(applied, self.substeps, budget, cancel) {
            Ok(()) => {}
            Err(HoldStop::Cancelled) => {
                self.broken = Some(Error::invalid_text(
                    "axis",
                    "interrupted in the middle of a sample",
                    "reset() before the next step",
                ));
                return Err(Error::Cancelled);
            }
            Err(HoldStop::OutOfBudget { done }) => {
                let t = self.time() + done as f64 * self.h;
                let state = self.stepper.observe(applied);
                return Err(self.fail(t, state, voltage, out_of_budget(budget)));
            }
        }
        self.k += 1;
        self.applied = applied;
        self.state = self.stepper.observe(applied);
        let position = self.position();
        self.measured = self
            .sensor
            .read(self.stepper.sensed_position().unwrap_or(position));
        let s = &self.state;
        let values = [
            ("the position (mm)", position, true),
            ("the measured position (mm)", self.measured, false),
            ("the speed (rad/s)", s.speed, true),
            ("the current (A)", s.current, true),
            ("the friction torque (N m)", s.friction_torque, true),
            ("the bristle deflection (rad)", s.bristle, true),
        ];
        if let Some(reason) = runaway(&values) {
            return Err(self.fail(self.time(), self.state, voltage, reason));
        }
        Ok(self.measured)
    }

    /// Marks the axis broken with [`Error::Diverged`] at `t` (s) and returns the error.
    #[cold]
    fn fail(&mut self, t: f64, state: Observation, control: f64, reason: String) -> Error {
        let e = diverged(t, reason, self.plant.screw_ratio, &state, control);
        self.broken = Some(e.clone());
        e
    }

    /// Back to `t = 0` at rest, the sensor noise restarted from the seed and the first
    /// measurement taken again: the axis as [`Axis::new`] built it.
    pub fn reset(&mut self) {
        // the inputs were checked by `new`
        if let Ok(fresh) = Axis::new(&self.plant, &self.config) {
            *self = fresh;
        }
    }

    /// The time of the current sample, `k T`, s.
    pub fn time(&self) -> f64 {
        self.k as f64 * self.period
    }

    /// Samples stepped since the start (or reset).
    pub fn samples(&self) -> u64 {
        self.k
    }

    /// The sample period `T`, s.
    pub fn period(&self) -> f64 {
        self.period
    }

    /// The true table position, mm.
    pub fn position(&self) -> f64 {
        self.plant.screw_ratio * self.state.angle
    }

    /// The sensor's reading at the current sample, mm.
    pub fn measured(&self) -> f64 {
        self.measured
    }

    /// The plant state at the current sample (angle rad, speed rad/s, current A, friction
    /// torque N m, bristle deflection rad).
    pub fn state(&self) -> Observation {
        self.state
    }

    /// The voltage held over the last interval (after limit and delay), V; 0 at the start.
    pub fn applied(&self) -> f64 {
        self.applied
    }

    /// Sub-steps split by the refinement test so far.
    pub fn refinements(&self) -> u64 {
        self.stepper.refinements()
    }

    /// Samples where the exact stepper hit its cap of mode switches so far.
    pub fn capped_samples(&self) -> u64 {
        self.stepper.capped_samples()
    }

    /// Steps the adaptive stepper accepted so far (0 for the other steppers).
    pub fn steps(&self) -> u64 {
        self.stepper.steps()
    }

    /// The plant.
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// The configuration (its `duration` is one sample period).
    pub fn config(&self) -> &SimulationConfig {
        &self.config
    }
}

#[cfg(test)]
mod tests;
