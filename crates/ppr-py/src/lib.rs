//! `ppr._core`: thin pyo3 bindings of `ppr-core`. They convert Python parameter objects to
//! core types (a non-number where a number belongs is an `ppr.InvalidParameter`, see
//! `convert::real`), release the GIL around long work and look for Ctrl-C between its chunks
//! (`signals`, the one helper every long call uses) and map core errors to
//! `ppr.InvalidParameter`; all range validation is the core's.

mod attribute_names;
mod axis;
mod convert;
mod description;
mod errors;
mod py_controller;
mod result;
mod signals;
mod stepper;
mod sweep;

use errors::{CoreError, no_panic};
use numpy::{PyArray1, PyReadonlyArray1};
use ppr_core::{SimulationConfig, Stepper, analysis, metrics};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Checks a `ppr.Plant` (with its friction and sensor); raises `InvalidParameter`.
#[pyfunction]
fn validate_plant(plant: &Bound<'_, PyAny>) -> PyResult<()> {
    let p = convert::plant(plant)?;
    no_panic(|| p.validate().map_err(CoreError))
}

/// Checks a friction object (or None); raises `InvalidParameter`.
#[pyfunction]
fn validate_friction(friction: &Bound<'_, PyAny>) -> PyResult<()> {
    let f = convert::friction(friction)?;
    no_panic(|| f.validate().map_err(CoreError))
}

/// Checks a `ppr.Sensor`; raises `InvalidParameter`.
#[pyfunction]
fn validate_sensor(sensor: &Bound<'_, PyAny>) -> PyResult<()> {
    let s = convert::sensor(sensor)?;
    no_panic(|| s.validate().map_err(CoreError))
}

/// Checks a controller object; raises `InvalidParameter`.
#[pyfunction]
fn validate_controller(controller: &Bound<'_, PyAny>) -> PyResult<()> {
    let c = convert::controller(controller)?;
    no_panic(|| c.validate().map_err(CoreError))
}

/// Simulates the closed loop; returns the fields of its `SimulationResult` by name
/// ([`result::result_dict`]). `reference`: a float (one constant value) or a float64 array.
#[pyfunction]
#[pyo3(signature = (plant, controller, reference, duration, sample_rate, substep, seed, computation_delay, stepper = "auto", step_tolerance = None))]
#[allow(clippy::too_many_arguments)]
fn simulate<'py>(
    py: Python<'py>,
    plant: &Bound<'py, PyAny>,
    controller: &Bound<'py, PyAny>,
    reference: &Bound<'py, PyAny>,
    duration: &Bound<'py, PyAny>,
    sample_rate: &Bound<'py, PyAny>,
    substep: &Bound<'py, PyAny>,
    seed: u64,
    computation_delay: bool,
    stepper: &str,
    step_tolerance: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let length = run_length(duration, sample_rate, substep)?;
    let core_plant = convert::plant(plant)?;
    let spec = convert::controller(controller)?;
    let reference = reference_values(reference)?;
    let config = run_config(length, seed, computation_delay, stepper, step_tolerance)?;
    // on this thread without the GIL, taking it back every SIGNAL_POLL for signal handlers
    let trajectory = signals::detached(py, |poll| {
        no_panic(|| {
            ppr_core::simulation::simulate_cancellable(
                &core_plant,
                &spec,
                &reference,
                &config,
                poll,
            )
            .map_err(CoreError)
        })
    })?;
    let inputs = result::RunInputs {
        plant,
        controller,
        sample_rate: length.1,
        substep: length.2,
        seed,
    };
    result::result_dict(py, trajectory, inputs)
}

/// The reference values of a run, mm: a Python float is the one constant value, anything
/// else a 1-d float64 array (the values are checked by the core).
fn reference_values(reference: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    if let Ok(value) = reference.cast_exact::<pyo3::types::PyFloat>() {
        return Ok(vec![value.value()]);
    }
    Ok(reference
        .extract::<PyReadonlyArray1<'_, f64>>()?
        .as_array()
        .to_vec())
}

/// The configuration of one run from its checked length `(duration s, sample_rate Hz,
/// substep s)` and the rest of `simulate`'s arguments.
fn run_config(
    (duration, sample_rate, substep): (f64, f64, f64),
    seed: u64,
    computation_delay: bool,
    stepper: &str,
    step_tolerance: Option<&Bound<'_, PyAny>>,
) -> PyResult<SimulationConfig> {
    let stepper = no_panic(|| Stepper::from_name(stepper).map_err(CoreError))?;
    let step_tolerance = self::step_tolerance(step_tolerance)?;
    Ok(SimulationConfig {
        duration,
        sample_rate,
        substep,
        seed,
        computation_delay,
        stepper,
        step_tolerance,
    })
}

/// The step tolerance of `stepper="adaptive"`, mm: the argument as a number, or the core's
/// default (its range is the core's).
fn step_tolerance(value: Option<&Bound<'_, PyAny>>) -> PyResult<f64> {
    value.map_or(Ok(ppr_core::config::DEFAULT_STEP_TOLERANCE), |v| {
        convert::real(v, "step_tolerance", "a real number (mm)")
    })
}

/// `(duration s, sample_rate Hz, substep s)` as numbers (their ranges are the core's).
fn run_length(
    duration: &Bound<'_, PyAny>,
    sample_rate: &Bound<'_, PyAny>,
    substep: &Bound<'_, PyAny>,
) -> PyResult<(f64, f64, f64)> {
    Ok((
        convert::real(duration, "duration", "a real number (s)")?,
        convert::real(sample_rate, "sample_rate", "a real number (Hz)")?,
        convert::real(substep, "substep", "a real number (s)")?,
    ))
}

/// The sample times (s) of a run, after checking duration and sample rate.
#[pyfunction]
fn sample_times<'py>(
    py: Python<'py>,
    duration: &Bound<'py, PyAny>,
    sample_rate: &Bound<'py, PyAny>,
    substep: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (duration, sample_rate, substep) = run_length(duration, sample_rate, substep)?;
    let config = SimulationConfig {
        duration,
        sample_rate,
        substep,
        seed: 0,
        computation_delay: false,
        stepper: Stepper::FixedStep,
        step_tolerance: ppr_core::config::DEFAULT_STEP_TOLERANCE,
    };
    let times = no_panic(|| config.sample_times().map_err(CoreError))?;
    Ok(PyArray1::from_vec(py, times))
}

/// Step metrics of a sampled response; returns a dict.
#[pyfunction]
#[allow(clippy::too_many_arguments)] // the Python signature: five signals and two bands
fn step_metrics<'py>(
    py: Python<'py>,
    time: PyReadonlyArray1<'py, f64>,
    reference: PyReadonlyArray1<'py, f64>,
    position: PyReadonlyArray1<'py, f64>,
    measured: PyReadonlyArray1<'py, f64>,
    region: PyReadonlyArray1<'py, i8>,
    tolerance: &Bound<'py, PyAny>,
    stuck_band: (Bound<'py, PyAny>, Bound<'py, PyAny>),
) -> PyResult<Bound<'py, PyDict>> {
    let tolerance = convert::real(tolerance, "tolerance", "a real number (mm)")?;
    let band = metrics::StuckBand {
        low: convert::real(&stuck_band.0, "stuck_band.low", "a real number (mm)")?,
        high: convert::real(&stuck_band.1, "stuck_band.high", "a real number (mm)")?,
    };
    let (t, r, y, ym, g) = (
        time.as_array().to_vec(),
        reference.as_array().to_vec(),
        position.as_array().to_vec(),
        measured.as_array().to_vec(),
        region.as_array().to_vec(),
    );
    let m = no_panic(|| {
        metrics::step_metrics(&t, &r, &y, &ym, &g, tolerance, band).map_err(CoreError)
    })?;
    let out = PyDict::new(py);
    out.set_item("settling_time", m.settling_time)?;
    out.set_item("overshoot", m.overshoot)?;
    out.set_item("overshoot_abs", m.overshoot_abs)?;
    out.set_item("final_error", m.final_error)?;
    out.set_item("rise_time", m.rise_time)?;
    out.set_item("peak", m.peak)?;
    out.set_item("peak_time", m.peak_time)?;
    out.set_item("region_samples", m.region_samples.to_vec())?;
    out.set_item("pulse_count", m.pulse_count)?;
    out.set_item("ramp_count", m.ramp_count)?;
    out.set_item("longest_stuck", m.longest_stuck)?;
    Ok(out)
}

/// `(natural frequency Hz, zeta forward, zeta backward)` of the P loop, Eqs. (8)-(9).
#[pyfunction]
fn p_loop(plant: &Bound<'_, PyAny>, kp: &Bound<'_, PyAny>) -> PyResult<(f64, f64, f64)> {
    let kp = convert::real(kp, "kp", "a real number (V/mm)")?;
    let p = convert::plant(plant)?;
    let m = no_panic(|| analysis::p_loop(&p, kp).map_err(CoreError))?;
    Ok((m.natural_frequency, m.damping_forward, m.damping_backward))
}

/// `(e_n, e_p)`, mm, Eq. (11).
#[pyfunction]
fn steady_state_error_band(
    plant: &Bound<'_, PyAny>,
    kp: &Bound<'_, PyAny>,
) -> PyResult<(f64, f64)> {
    let kp = convert::real(kp, "kp", "a real number (V/mm)")?;
    let p = convert::plant(plant)?;
    no_panic(|| analysis::steady_state_error_band(&p, kp).map_err(CoreError))
}

/// `(forward, backward)` presliding range, mm, Eq. (24).
#[pyfunction]
fn presliding_range(plant: &Bound<'_, PyAny>) -> PyResult<(f64, f64)> {
    let p = convert::plant(plant)?;
    no_panic(|| analysis::presliding_range(&p).map_err(CoreError))
}

/// `tau_e`, s, Eq. (27).
#[pyfunction]
fn stick_time_constant(plant: &Bound<'_, PyAny>, ki: &Bound<'_, PyAny>) -> PyResult<f64> {
    let ki = convert::real(ki, "ki", "a real number (V/(mm s))")?;
    let p = convert::plant(plant)?;
    no_panic(|| analysis::stick_time_constant(&p, ki).map_err(CoreError))
}

/// `(forward, backward)` breakaway voltage `u_m`, V, Eq. (5).
#[pyfunction]
fn breakaway_voltage(plant: &Bound<'_, PyAny>) -> PyResult<(f64, f64)> {
    let p = convert::plant(plant)?;
    no_panic(|| analysis::breakaway_voltage(&p).map_err(CoreError))
}

/// The extension module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add(
        "DEFAULT_STEP_TOLERANCE",
        ppr_core::config::DEFAULT_STEP_TOLERANCE,
    )?;
    m.add_function(wrap_pyfunction!(description::parameter_description, m)?)?;
    m.add_function(wrap_pyfunction!(description::core_presets, m)?)?;
    m.add_function(wrap_pyfunction!(description::parameters_of, m)?)?;
    m.add_function(wrap_pyfunction!(validate_plant, m)?)?;
    m.add_function(wrap_pyfunction!(validate_friction, m)?)?;
    m.add_function(wrap_pyfunction!(validate_sensor, m)?)?;
    m.add_function(wrap_pyfunction!(validate_controller, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(py_controller::simulate_python, m)?)?;
    m.add_function(wrap_pyfunction!(sample_times, m)?)?;
    m.add_function(wrap_pyfunction!(step_metrics, m)?)?;
    m.add_function(wrap_pyfunction!(p_loop, m)?)?;
    m.add_function(wrap_pyfunction!(steady_state_error_band, m)?)?;
    m.add_function(wrap_pyfunction!(presliding_range, m)?)?;
    m.add_function(wrap_pyfunction!(stick_time_constant, m)?)?;
    m.add_function(wrap_pyfunction!(breakaway_voltage, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_paths, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_validate, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_trial_values, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_trial_seed, m)?)?;
    m.add_class::<stepper::ControllerStepper>()?;
    m.add_class::<axis::Axis>()?;
    Ok(())
}
