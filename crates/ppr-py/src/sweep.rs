//! Monte Carlo / parameter sweeps: `sweep_paths`, `sweep_validate`, `sweep_run`,
//! `sweep_trial_values`. Conversion only; every check is `ppr_core::monte_carlo`'s.

use crate::errors::{CoreError, no_panic};
use crate::{convert, signals};
use numpy::PyArray1;
use ppr_core::SimulationConfig;
use ppr_core::monte_carlo::{self, Distribution, SweepSpec};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

fn shape_error(path: &str, what: &str) -> PyErr {
    PyTypeError::new_err(format!(
        "vary[{path:?}]: {what}; a distribution is one of ('fixed', v), ('uniform', low, high), \
         ('normal', mean, std), ('lognormal', mu, sigma), ('choice', [v, ...]), \
         ('signed_uniform', low, high), ('truncated', inner, low, high)"
    ))
}

/// A distribution tuple such as `("normal", mean, std)`.
fn distribution(path: &str, obj: &Bound<'_, PyAny>) -> PyResult<Distribution> {
    let tuple = obj
        .cast::<PyTuple>()
        .map_err(|_| shape_error(path, "expected a tuple"))?;
    if tuple.is_empty() {
        return Err(shape_error(path, "empty tuple"));
    }
    let kind: String = tuple
        .get_item(0)?
        .extract()
        .map_err(|_| shape_error(path, "the first item must be the distribution's name"))?;
    let arity = match kind.as_str() {
        "fixed" | "choice" => 2,
        "uniform" | "normal" | "lognormal" | "signed_uniform" => 3,
        "truncated" => 4,
        other => {
            return Err(CoreError(ppr_core::Error::invalid_text(
                format!("vary[{path:?}]"),
                format!("{other:?}"),
                "one of 'fixed', 'uniform', 'normal', 'lognormal', 'choice', 'signed_uniform', 'truncated'",
            ))
            .into());
        }
    };
    if tuple.len() != arity {
        return Err(shape_error(
            path,
            &format!(
                "{kind:?} takes {} parameters, got {}",
                arity - 1,
                tuple.len() - 1
            ),
        ));
    }
    let real = |k: usize| -> PyResult<f64> {
        tuple.get_item(k)?.extract::<f64>().map_err(|_| {
            shape_error(
                path,
                &format!("parameter {k} of {kind:?} must be a real number"),
            )
        })
    };
    Ok(match kind.as_str() {
        "fixed" => Distribution::Fixed(real(1)?),
        "uniform" => Distribution::Uniform {
            low: real(1)?,
            high: real(2)?,
        },
        "normal" => Distribution::Normal {
            mean: real(1)?,
            std: real(2)?,
        },
        "lognormal" => Distribution::LogNormal {
            mu: real(1)?,
            sigma: real(2)?,
        },
        "signed_uniform" => Distribution::SignedUniform {
            low: real(1)?,
            high: real(2)?,
        },
        "choice" => Distribution::Choice(
            tuple
                .get_item(1)?
                .extract::<Vec<f64>>()
                .map_err(|_| shape_error(path, "'choice' takes a list of real numbers"))?,
        ),
        _ => Distribution::Truncated {
            inner: Box::new(distribution(path, &tuple.get_item(1)?)?),
            low: real(2)?,
            high: real(3)?,
        },
    })
}

/// An attribute of the sweep object, by name.
fn item<'py, T: for<'a> FromPyObject<'a, 'py>>(
    args: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<T> {
    args.getattr(name)?.extract::<T>().map_err(|_| {
        PyTypeError::new_err(format!(
            "sweep.{name} has the wrong type (see ppr.monte_carlo.SweepSpec)"
        ))
    })
}

/// The sweep of a `ppr.monte_carlo.SweepSpec`, read by attribute name: `plant`,
/// `core_controller` (a Python controller's stand-in), `reference`, `duration`,
/// `sample_rate`, `substep`, `seed`, `tolerance`, `stuck_band`, `varied`, `grid`, `stepper`,
/// `step_tolerance`, `computation_delay`.
fn spec(args: &Bound<'_, PyAny>) -> PyResult<SweepSpec> {
    let stepper: String = item(args, "stepper")?;
    let stepper = no_panic(|| ppr_core::Stepper::from_name(&stepper).map_err(CoreError))?;
    let varied = item::<Vec<(String, Bound<'_, PyAny>)>>(args, "varied")
        .map_err(|_| PyTypeError::new_err("varied must be a list of (path, distribution) pairs"))?
        .into_iter()
        .map(|(path, d)| Ok((path.clone(), distribution(&path, &d)?)))
        .collect::<PyResult<Vec<_>>>()?;
    let grid = item::<Vec<(String, Vec<f64>)>>(args, "grid").map_err(|_| {
        PyTypeError::new_err("grid must be a list of (path, [value, ...]) pairs of real numbers")
    })?;
    let stuck_band: (f64, f64) = item(args, "stuck_band")?;
    Ok(SweepSpec {
        plant: convert::plant(&args.getattr("plant")?)?,
        controller: convert::controller(&args.getattr("core_controller")?)?,
        reference: item(args, "reference")?,
        config: SimulationConfig {
            duration: item(args, "duration")?,
            sample_rate: item(args, "sample_rate")?,
            substep: item(args, "substep")?,
            seed: 0,
            computation_delay: item(args, "computation_delay")?,
            stepper,
            step_tolerance: item(args, "step_tolerance")?,
        },
        tolerance: item(args, "tolerance")?,
        stuck_band: ppr_core::metrics::StuckBand {
            low: stuck_band.0,
            high: stuck_band.1,
        },
        seed: item(args, "seed")?,
        varied,
        grid,
    })
}

/// Every parameter path of `plant` and `controller`.
#[pyfunction]
pub fn sweep_paths(
    plant: &Bound<'_, PyAny>,
    controller: &Bound<'_, PyAny>,
) -> PyResult<Vec<String>> {
    let p = convert::plant(plant)?;
    let c = convert::controller(controller)?;
    Ok(monte_carlo::valid_paths(&p, &c))
}

/// Checks a sweep; raises `InvalidParameter`.
#[pyfunction]
pub fn sweep_validate(spec: &Bound<'_, PyAny>) -> PyResult<()> {
    let s = self::spec(spec)?;
    no_panic(|| s.validate().map_err(CoreError))
}

/// The swept values of one trial, grid then varied: `[(path, value), ...]`.
#[pyfunction]
pub fn sweep_trial_values(spec: &Bound<'_, PyAny>, trial: u64) -> PyResult<Vec<(String, f64)>> {
    let s = self::spec(spec)?;
    no_panic(|| monte_carlo::trial_values(&s, trial).map_err(CoreError))
}

/// The sensor-noise seed of one trial (for replaying it with `simulate`).
#[pyfunction]
pub fn sweep_trial_seed(seed: u64, trial: u64) -> u64 {
    monte_carlo::trial_sensor_seed(seed, trial)
}

/// Runs trials `start..stop`; returns a dict of numpy columns (see `_core.pyi`).
#[pyfunction]
#[pyo3(signature = (spec, start, stop, threads))]
pub fn sweep_run<'py>(
    py: Python<'py>,
    spec: &Bound<'py, PyAny>,
    start: u64,
    stop: u64,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = self::spec(spec)?;
    // the trials run on a worker; this thread looks for Ctrl-C (which sets the cancel flag)
    let table = signals::on_worker(py, |cancel| {
        no_panic(|| monte_carlo::run_range(&s, start, stop, threads, cancel).map_err(CoreError))
    })?;
    let out = PyDict::new(py);
    out.set_item("trial", PyArray1::from_slice(py, &table.trial))?;
    out.set_item("status", PyArray1::from_slice(py, &table.status))?;
    for (path, column) in &table.values {
        out.set_item(path, PyArray1::from_slice(py, column))?;
    }
    for (name, column) in table.real_columns() {
        out.set_item(name, PyArray1::from_slice(py, column))?;
    }
    for (name, column) in table.count_columns() {
        out.set_item(name, PyArray1::from_slice(py, column))?;
    }
    Ok(out)
}
