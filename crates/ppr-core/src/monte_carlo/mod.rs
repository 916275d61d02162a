//! Monte Carlo runs and parameter sweeps of the step response.
//!
//! A [`SweepSpec`] names a base plant, controller and step size, a grid of values of some
//! parameter paths ([`paths`]) and distributions ([`Distribution`]) of others. Trial `i`:
//!
//! 1. takes grid point `i mod G` (`G` the product of the grid sizes, 1 without a grid;
//!    row-major, the last grid entry varies fastest);
//! 2. seeds its own stream, `ChaCha8Rng::seed_from_u64(seed)` with `set_stream(i)`; the
//!    first `u64` of the stream is the trial's sensor-noise seed ([`trial_sensor_seed`]),
//!    then the varied values are drawn in the listed order;
//! 3. applies the values, checks plant, controller and step (status 1 and no simulation if
//!    that fails; status 2 if a truncated distribution gave up), simulates and computes
//!    [`crate::metrics::step_metrics`] with the spec's tolerance.
//!
//! So a trial depends only on `(seed, i, spec)`: any range of trials, on any number of
//! threads, gives the same rows ([`run_range`]). Only the metrics are kept, never the
//! trajectories.

#[cfg(test)]
mod computation_delay_tests;
mod distribution;
pub mod paths;
mod run;
#[cfg(test)]
mod tests;

pub use distribution::{Distribution, TRUNCATION_TRIES};
pub use paths::{Target, valid_paths};
pub use run::{STATUS_DIVERGED, STATUS_GAVE_UP, STATUS_INVALID, STATUS_OK, SweepTable, run_range};

use crate::config::SimulationConfig;
use crate::controller::ControllerSpec;
use crate::error::{Error, Result, positive};
use crate::metrics::StuckBand;
use crate::plant::Plant;
use rand::rngs::ChaCha8Rng;
use rand::{Rng, SeedableRng};

/// What to sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    /// The base plant; each trial changes only the swept paths.
    pub plant: Plant,
    /// The base controller.
    pub controller: ControllerSpec,
    /// The step size, mm (the path `reference`).
    pub reference: f64,
    /// Duration, sample rate, sub-step, computation delay and plant stepper of every trial.
    /// Its `seed` is not used: trial `i`'s sensor noise is seeded by [`trial_sensor_seed`].
    pub config: SimulationConfig,
    /// Settling band of the metrics, mm.
    pub tolerance: f64,
    /// Error band of the metrics' stuck periods ([`crate::metrics::StepMetrics::longest_stuck`]).
    pub stuck_band: StuckBand,
    /// Seed of the draws.
    pub seed: u64,
    /// Paths drawn from distributions, in draw order.
    pub varied: Vec<(String, Distribution)>,
    /// Paths set from lists of values, row-major (the last entry varies fastest).
    pub grid: Vec<(String, Vec<f64>)>,
}

/// The generator of trial `trial`: `seed_from_u64(seed)` on stream `trial`.
pub fn trial_rng(seed: u64, trial: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(trial);
    rng
}

/// The sensor-noise seed of trial `trial`: the first `u64` of its stream.
pub fn trial_sensor_seed(seed: u64, trial: u64) -> u64 {
    trial_rng(seed, trial).next_u64()
}

impl SweepSpec {
    /// The base as a [`Target`].
    pub fn base(&self) -> Target {
        Target {
            plant: self.plant.clone(),
            controller: self.controller.clone(),
            reference: self.reference,
        }
    }

    /// Number of grid points `G` (1 without a grid). Assumes [`SweepSpec::validate`] passed.
    pub fn grid_points(&self) -> u64 {
        self.grid
            .iter()
            .fold(1u64, |g, (_, v)| g.saturating_mul(v.len() as u64))
    }

    /// Checks everything that is the same for all trials: the base plant, controller and
    /// step (valid on their own), the configuration, the stepper against the base's friction
    /// model ([`crate::config::Stepper::check`]), the tolerance, every path (known, not
    /// swept twice), every distribution and every grid list (non-empty, finite values).
    pub fn validate(&self) -> Result<()> {
        let base = self.base();
        check_target(&base)?;
        self.config.validate()?;
        // the sweep paths change numbers only, never the friction model: the base's decides
        self.config.stepper.check(&self.plant.friction)?;
        positive("tolerance", self.tolerance, "mm")?;
        self.stuck_band.validate()?;
        let mut seen: Vec<&str> = Vec::new();
        let grid = self.grid.iter().map(|(p, _)| ("grid", p.as_str()));
        let varied = self.varied.iter().map(|(p, _)| ("vary", p.as_str()));
        for (kind, path) in grid.chain(varied) {
            let name = format!("{kind}[{path:?}]");
            if !paths::has_path(&base, path) {
                return Err(paths::unknown_path(&base, &name, path));
            }
            if seen.contains(&path) {
                return Err(Error::invalid_text(
                    name,
                    format!("{path:?}"),
                    "a path swept once only (it appears twice in grid and vary)",
                ));
            }
            seen.push(path);
        }
        for (path, values) in &self.grid {
            let name = format!("grid[{path:?}]");
            if values.is_empty() {
                return Err(Error::invalid_text(
                    name,
                    "[]",
                    "a non-empty list of values",
                ));
            }
            if let Some((k, v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(Error::invalid(format!("{name}[{k}]"), *v, "finite"));
            }
        }
        if self.grid_points() == u64::MAX {
            return Err(Error::invalid_text(
                "grid",
                "too many points",
                "fewer than 2^64 grid points",
            ));
        }
        for (path, d) in &self.varied {
            d.validate(&format!("vary[{path:?}]"))?;
        }
        Ok(())
    }

    /// The swept values of trial `trial`, grid then varied in spec order; a truncated
    /// distribution that gave up gives NaN. Does not validate.
    pub(crate) fn values_unchecked(&self, trial: u64) -> Vec<(String, f64)> {
        let mut out = Vec::with_capacity(self.grid.len() + self.varied.len());
        let mut point = trial % self.grid_points();
        let mut grid = vec![0.0; self.grid.len()];
        for (slot, (_, values)) in grid.iter_mut().zip(&self.grid).rev() {
            let n = values.len() as u64;
            *slot = values[(point % n) as usize];
            point /= n;
        }
        out.extend(self.grid.iter().map(|(p, _)| p.clone()).zip(grid));
        let mut rng = trial_rng(self.seed, trial);
        let _sensor_seed = rng.next_u64();
        for (path, d) in &self.varied {
            out.push((path.clone(), d.sample(&mut rng).unwrap_or(f64::NAN)));
        }
        out
    }
}

/// Checks a trial's plant, controller and step size.
pub fn check_target(target: &Target) -> Result<()> {
    target.plant.validate()?;
    target.controller.validate()?;
    if !target.reference.is_finite() {
        return Err(Error::invalid("reference", target.reference, "finite (mm)"));
    }
    Ok(())
}

/// The swept values of trial `trial` (grid, then varied, in spec order), after validating
/// `spec`: what a replay of the trial sets. NaN marks a truncation that gave up.
pub fn trial_values(spec: &SweepSpec, trial: u64) -> Result<Vec<(String, f64)>> {
    spec.validate()?;
    Ok(spec.values_unchecked(trial))
}
