//! Running trials: one trial, a range of trials on a thread pool, and the table of metrics.

use super::{SweepSpec, Target, check_target, paths, trial_sensor_seed};
use crate::batch::{LANES, Lane, simulate_adaptive_batch, simulate_batch};
use crate::config::SimulationConfig;
use crate::error::{Error, Result};
use crate::metrics::StepMetrics;
use crate::simulation::simulate_cancellable;
use crate::trajectory::Trajectory;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// Status of a trial that ran.
pub const STATUS_OK: u8 = 0;
/// Status of a trial whose drawn values make the plant, controller or step invalid.
pub const STATUS_INVALID: u8 = 1;
/// Status of a trial whose truncated distribution gave up.
pub const STATUS_GAVE_UP: u8 = 2;
/// Status of a trial whose run diverged ([`Error::Diverged`]).
pub const STATUS_DIVERGED: u8 = 3;

/// One row of the table.
struct Row {
    status: u8,
    values: Vec<f64>,
    metrics: Option<StepMetrics>,
    /// The run's [`Trajectory::capped_samples`] (0 unless it ran).
    capped_samples: u64,
}

/// The results of a range of trials, one entry per trial in trial order, column-wise.
/// Metrics are NaN (times, errors) or 0 (counts) when `status != 0`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SweepTable {
    /// Trial index.
    pub trial: Vec<u64>,
    /// [`STATUS_OK`], [`STATUS_INVALID`], [`STATUS_GAVE_UP`] or [`STATUS_DIVERGED`].
    pub status: Vec<u8>,
    /// The swept values by path: grid, then varied, in spec order (NaN where a truncation
    /// gave up).
    pub values: Vec<(String, Vec<f64>)>,
    pub settling_time: Vec<f64>,
    pub overshoot: Vec<f64>,
    pub overshoot_abs: Vec<f64>,
    pub final_error: Vec<f64>,
    pub rise_time: Vec<f64>,
    pub peak: Vec<f64>,
    pub peak_time: Vec<f64>,
    pub longest_stuck: Vec<f64>,
    pub pulse_count: Vec<u32>,
    pub ramp_count: Vec<u32>,
    /// Samples in PPR regions 0, I, II and III (`region_0` .. `region_3`).
    pub region_samples: [Vec<u32>; 4],
    /// Samples where the exact stepper hit its cap of mode switches
    /// ([`Trajectory::capped_samples`]; 0 with the fixed step).
    pub capped_samples: Vec<u32>,
}

impl SweepTable {
    /// Number of trials.
    pub fn len(&self) -> usize {
        self.trial.len()
    }

    /// Whether there are no trials.
    pub fn is_empty(&self) -> bool {
        self.trial.is_empty()
    }

    /// Appends the rows of `other` (a table of the same spec).
    pub fn append(&mut self, mut other: SweepTable) {
        self.trial.append(&mut other.trial);
        self.status.append(&mut other.status);
        if self.values.is_empty() {
            self.values = std::mem::take(&mut other.values);
        } else {
            for ((_, mine), (_, theirs)) in self.values.iter_mut().zip(&mut other.values) {
                mine.append(theirs);
            }
        }
        for (mine, theirs) in self.reals_mut().into_iter().zip(other.reals_mut()) {
            mine.append(theirs);
        }
        for (mine, theirs) in self.counts_mut().into_iter().zip(other.counts_mut()) {
            mine.append(theirs);
        }
    }

    /// The real-valued metric columns by name, in a fixed order.
    pub fn real_columns(&self) -> [(&'static str, &Vec<f64>); 8] {
        [
            ("settling_time", &self.settling_time),
            ("overshoot", &self.overshoot),
            ("overshoot_abs", &self.overshoot_abs),
            ("final_error", &self.final_error),
            ("rise_time", &self.rise_time),
            ("peak", &self.peak),
            ("peak_time", &self.peak_time),
            ("longest_stuck", &self.longest_stuck),
        ]
    }

    /// The count columns by name (`pulse_count`, `ramp_count`, `region_0` .. `region_3`,
    /// `capped_samples`).
    pub fn count_columns(&self) -> [(&'static str, &Vec<u32>); 7] {
        [
            ("pulse_count", &self.pulse_count),
            ("ramp_count", &self.ramp_count),
            ("region_0", &self.region_samples[0]),
            ("region_1", &self.region_samples[1]),
            ("region_2", &self.region_samples[2]),
            ("region_3", &self.region_samples[3]),
            ("capped_samples", &self.capped_samples),
        ]
    }

    fn reals_mut(&mut self) -> [&mut Vec<f64>; 8] {
        [
            &mut self.settling_time,
            &mut self.overshoot,
            &mut self.overshoot_abs,
            &mut self.final_error,
            &mut self.rise_time,
            &mut self.peak,
            &mut self.peak_time,
            &mut self.longest_stuck,
        ]
    }

    fn counts_mut(&mut self) -> [&mut Vec<u32>; 7] {
        let [r0, r1, r2, r3] = &mut self.region_samples;
        let capped = &mut self.capped_samples;
        [
            &mut self.pulse_count,
            &mut self.ramp_count,
            r0,
            r1,
            r2,
            r3,
            capped,
        ]
    }

    fn with_paths(spec: &SweepSpec, capacity: usize) -> Self {
        let paths = spec
            .grid
            .iter()
            .map(|(p, _)| p)
            .chain(spec.varied.iter().map(|(p, _)| p));
        let mut table = SweepTable {
            values: paths
                .map(|p| (p.clone(), Vec::with_capacity(capacity)))
                .collect(),
            ..SweepTable::default()
        };
        table.trial.reserve(capacity);
        table.status.reserve(capacity);
        for c in table.reals_mut() {
            c.reserve(capacity);
        }
        for c in table.counts_mut() {
            c.reserve(capacity);
        }
        table
    }

    fn push(&mut self, trial: u64, row: Row) {
        self.trial.push(trial);
        self.status.push(row.status);
        for ((_, column), v) in self.values.iter_mut().zip(row.values) {
            column.push(v);
        }
        let m = row.metrics;
        let reals = m.map_or([f64::NAN; 8], |m| real_metrics(&m));
        for (column, v) in self.reals_mut().into_iter().zip(reals) {
            column.push(v);
        }
        let count = |n: usize| u32::try_from(n).unwrap_or(u32::MAX);
        let capped = usize::try_from(row.capped_samples).unwrap_or(usize::MAX);
        let counts = m.map_or([0; 7], |m| {
            let r = m.region_samples;
            [
                count(m.pulse_count),
                count(m.ramp_count),
                count(r[0]),
                count(r[1]),
                count(r[2]),
                count(r[3]),
                count(capped),
            ]
        });
        for (column, v) in self.counts_mut().into_iter().zip(counts) {
            column.push(v);
        }
    }
}

/// The real-valued metrics of a run in the order of [`SweepTable::real_columns`].
pub(super) fn real_metrics(m: &StepMetrics) -> [f64; 8] {
    [
        m.settling_time,
        m.overshoot,
        m.overshoot_abs,
        m.final_error,
        m.rise_time,
        m.peak,
        m.peak_time,
        m.longest_stuck,
    ]
}

/// A trial ready to run: its drawn values and the plant, controller and step they make.
struct Prepared {
    numbers: Vec<f64>,
    target: Target,
    config: SimulationConfig,
}

/// A drawn trial: ready to run, or already a row (it cannot run).
enum Drawn {
    Ready(Box<Prepared>),
    Done(Row),
}

/// Draws trial `trial` of a validated `spec`.
fn prepare_trial(spec: &SweepSpec, trial: u64) -> Drawn {
    let values = spec.values_unchecked(trial);
    let numbers: Vec<f64> = values.iter().map(|(_, v)| *v).collect();
    let invalid = |status| Row {
        status,
        values: numbers.clone(),
        metrics: None,
        capped_samples: 0,
    };
    if gave_up(spec, &values) {
        return Drawn::Done(invalid(STATUS_GAVE_UP));
    }
    let mut target: Target = spec.base();
    for (path, value) in &values {
        if paths::set(&mut target, path, *value).is_err() {
            return Drawn::Done(invalid(STATUS_INVALID));
        }
    }
    if check_target(&target).is_err() {
        return Drawn::Done(invalid(STATUS_INVALID));
    }
    let config = SimulationConfig {
        seed: trial_sensor_seed(spec.seed, trial),
        ..spec.config
    };
    Drawn::Ready(Box::new(Prepared {
        numbers,
        target,
        config,
    }))
}

/// The row of a prepared trial from its run.
fn finish_trial(spec: &SweepSpec, trial: Prepared, run: Result<Trajectory>) -> Result<Row> {
    let trajectory = match run {
        Ok(t) => t,
        Err(Error::Cancelled) => return Err(Error::Cancelled),
        Err(e) => {
            return Ok(Row {
                status: if matches!(e, Error::Diverged { .. }) {
                    STATUS_DIVERGED
                } else {
                    STATUS_INVALID
                },
                values: trial.numbers,
                metrics: None,
                capped_samples: 0,
            });
        }
    };
    let metrics = trajectory.step_metrics(spec.tolerance, spec.stuck_band)?;
    Ok(Row {
        status: STATUS_OK,
        values: trial.numbers,
        metrics: Some(metrics),
        capped_samples: trajectory.capped_samples,
    })
}

/// Runs one prepared trial alone.
fn run_single(spec: &SweepSpec, trial: Prepared, cancel: &AtomicBool) -> Result<Row> {
    let t = &trial.target;
    let run = simulate_cancellable(
        &t.plant,
        &t.controller,
        &[t.reference],
        &trial.config,
        cancel,
    );
    finish_trial(spec, trial, run)
}

/// Trials per task of a sweep of `trials` on `threads` threads: up to 4 batches of
/// [`LANES`], so that the adaptive batch ([`simulate_adaptive_batch`]) refills a lane whose
/// trial ended from the same task (its lanes idle only at the task's end), and at least 4
/// tasks per thread where there are trials enough. A multiple of [`LANES`]: the fixed step's
/// batches are the same either way (and no row depends on them).
fn group(trials: u64, threads: usize) -> u64 {
    let batches = trials / (LANES as u64 * 4 * threads.max(1) as u64);
    LANES as u64 * batches.clamp(1, 4)
}

/// Runs trials `lo..hi` of a validated `spec`: on the lanes of the adaptive batch
/// ([`simulate_adaptive_batch`]) when every trial that can run is one it steps; else in
/// batches of [`LANES`] consecutive trials from `lo` ([`run_batch`]). The rows are the same
/// bits either way.
fn run_trials(spec: &SweepSpec, lo: u64, hi: u64, cancel: &AtomicBool) -> Result<Vec<Row>> {
    if cancel.load(Ordering::Relaxed) {
        return Err(Error::Cancelled);
    }
    let drawn: Vec<Drawn> = (lo..hi).map(|i| prepare_trial(spec, i)).collect();
    let trials: Vec<&Prepared> = drawn
        .iter()
        .filter_map(|d| match d {
            Drawn::Ready(p) => Some(&**p),
            Drawn::Done(_) => None,
        })
        .collect();
    let references: Vec<[f64; 1]> = trials.iter().map(|t| [t.target.reference]).collect();
    let lanes: Vec<Lane<'_>> = trials
        .iter()
        .zip(&references)
        .map(|(t, reference)| Lane {
            plant: &t.target.plant,
            controller: &t.target.controller,
            reference,
            config: &t.config,
        })
        .collect();
    let runs = match simulate_adaptive_batch(&lanes, cancel) {
        None => None,
        Some(Err(e)) => return Err(e),
        Some(Ok(runs)) => Some(runs),
    };
    drop(lanes);
    let Some(runs) = runs else {
        let mut rows = Vec::with_capacity(drawn.len());
        let mut drawn = drawn.into_iter().peekable();
        while drawn.peek().is_some() {
            rows.extend(run_batch(
                spec,
                drawn.by_ref().take(LANES).collect(),
                cancel,
            )?);
        }
        return Ok(rows);
    };
    let mut runs = runs.into_iter();
    drawn
        .into_iter()
        .map(|d| match d {
            Drawn::Ready(trial) => match runs.next().expect("one run per ready trial") {
                Some(run) => finish_trial(spec, *trial, Ok(run)),
                // it stopped early on the lanes: alone, it gets its own status
                None => run_single(spec, *trial, cancel),
            },
            Drawn::Done(row) => Ok(row),
        })
        .collect()
}

/// Runs the drawn trials `drawn` (at most [`LANES`] consecutive ones): together as one
/// batch ([`crate::batch::simulate_batch`]) when there are [`LANES`] of them and they can
/// share one, else one by one.
fn run_batch(spec: &SweepSpec, drawn: Vec<Drawn>, cancel: &AtomicBool) -> Result<Vec<Row>> {
    let ready = |d: Drawn| match d {
        Drawn::Ready(p) => Some(*p),
        Drawn::Done(_) => None,
    };
    if drawn.len() == LANES && drawn.iter().all(|d| matches!(d, Drawn::Ready(_))) {
        let trials: Vec<Prepared> = drawn.into_iter().filter_map(ready).collect();
        let references: Vec<[f64; 1]> = trials.iter().map(|t| [t.target.reference]).collect();
        let lanes: [Lane<'_>; LANES] = std::array::from_fn(|l| Lane {
            plant: &trials[l].target.plant,
            controller: &trials[l].target.controller,
            reference: &references[l],
            config: &trials[l].config,
        });
        return match simulate_batch(&lanes, cancel) {
            Some(Ok(runs)) => trials
                .into_iter()
                .zip(runs)
                .map(|(trial, run)| finish_trial(spec, trial, Ok(run)))
                .collect(),
            Some(Err(Error::Cancelled)) => Err(Error::Cancelled),
            // a lane diverged (or failed): run them one by one, each gets its own status
            Some(Err(_)) | None => trials
                .into_iter()
                .map(|trial| run_single(spec, trial, cancel))
                .collect(),
        };
    }
    drawn
        .into_iter()
        .map(|d| match d {
            Drawn::Ready(trial) => run_single(spec, *trial, cancel),
            Drawn::Done(row) => Ok(row),
        })
        .collect()
}

/// Whether a NaN among `values` comes from a truncation that gave up (a grid value is never
/// NaN, and only a truncation draw returns none).
fn gave_up(spec: &SweepSpec, values: &[(String, f64)]) -> bool {
    values[spec.grid.len()..].iter().any(|(_, v)| v.is_nan())
}

/// Runs trials `start..stop` of `spec` on `threads` threads (`None`: rayon's global pool,
/// one thread per core) and returns their rows in trial order. `cancel` is read between
/// trials and inside each run; once set the call returns [`Error::Cancelled`].
pub fn run_range(
    spec: &SweepSpec,
    start: u64,
    stop: u64,
    threads: Option<usize>,
    cancel: &AtomicBool,
) -> Result<SweepTable> {
    spec.validate()?;
    if stop < start {
        return Err(Error::invalid_text(
            "stop",
            stop.to_string(),
            format!(">= start = {start}"),
        ));
    }
    // groups of `group` consecutive trials from `start` (the last may be shorter): a trial's
    // rows do not depend on the group or batch it falls in, so neither on `start` nor on the
    // threads
    let rows = || -> Result<Vec<Row>> {
        let group = group(stop - start, rayon::current_num_threads());
        let batches: Vec<Vec<Row>> = (start..stop)
            .step_by(group as usize)
            .collect::<Vec<u64>>()
            .into_par_iter()
            .map(|lo| run_trials(spec, lo, (lo + group).min(stop), cancel))
            .collect::<Result<_>>()?;
        Ok(batches.into_iter().flatten().collect())
    };
    let rows = match threads {
        None => rows()?,
        Some(n) => {
            if n == 0 {
                return Err(Error::invalid_text(
                    "threads",
                    "0",
                    ">= 1 (or None: all cores)",
                ));
            }
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| {
                    Error::invalid_text(
                        "threads",
                        n.to_string(),
                        format!("a number of threads the system can start ({e})"),
                    )
                })?;
            pool.install(rows)?
        }
    };
    let mut table = SweepTable::with_paths(spec, rows.len());
    for (i, row) in (start..stop).zip(rows) {
        table.push(i, row);
    }
    Ok(table)
}
