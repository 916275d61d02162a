//! What a run returns to Python: the fields of a `ppr.SimulationResult`, by name, in one
//! dict (filled into the frozen result as its `__dict__`), and the run's peak command.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use pyo3::{intern, types::PyString};

/// The inputs of a run that its result keeps: the parameter objects as given and the
/// numbers as the run used them.
pub struct RunInputs<'a, 'py> {
    pub plant: &'a Bound<'py, PyAny>,
    pub controller: &'a Bound<'py, PyAny>,
    /// `F_s`, Hz.
    pub sample_rate: f64,
    /// The sub-step asked for, s.
    pub substep: f64,
    pub seed: u64,
}

/// The fields of a `ppr.SimulationResult` by name, in its field order: the per-sample
/// arrays (read-only), the counts, then `inputs`; and `"peak_voltage"`, the largest
/// `|control|` (V; 0 for no sample), which is no field (its `RangeWarning` check).
pub fn result_dict<'py>(
    py: Python<'py>,
    trajectory: ppr_core::Trajectory,
    inputs: RunInputs<'_, 'py>,
) -> PyResult<Bound<'py, PyDict>> {
    let peak = peak_voltage(&trajectory.control);
    let out = PyDict::new(py);
    let set = |key: &Bound<'py, PyString>, value: Bound<'py, PyAny>| out.set_item(key, value);
    set(intern!(py, "time"), readonly(py, trajectory.time))?;
    set(intern!(py, "reference"), readonly(py, trajectory.reference))?;
    set(intern!(py, "position"), readonly(py, trajectory.position))?;
    set(intern!(py, "measured"), readonly(py, trajectory.measured))?;
    set(intern!(py, "control"), readonly(py, trajectory.control))?;
    set(intern!(py, "region"), readonly(py, trajectory.region))?;
    set(
        intern!(py, "velocity_estimate"),
        readonly(py, trajectory.velocity_estimate),
    )?;
    set(intern!(py, "current"), readonly(py, trajectory.current))?;
    set(intern!(py, "speed"), readonly(py, trajectory.speed))?;
    set(
        intern!(py, "friction_torque"),
        readonly(py, trajectory.friction_torque),
    )?;
    out.set_item(intern!(py, "refinements"), trajectory.refinements)?;
    out.set_item(intern!(py, "capped_samples"), trajectory.capped_samples)?;
    out.set_item(intern!(py, "steps"), trajectory.steps)?;
    out.set_item(intern!(py, "plant"), inputs.plant)?;
    out.set_item(intern!(py, "controller"), inputs.controller)?;
    out.set_item(intern!(py, "sample_rate"), inputs.sample_rate)?;
    out.set_item(intern!(py, "substep"), inputs.substep)?;
    out.set_item(intern!(py, "seed"), inputs.seed)?;
    out.set_item(intern!(py, "peak_voltage"), peak)?;
    Ok(out)
}

/// `max |u|` over `control`, V; 0 for none. The result holds only finite numbers (the core
/// stops a run on any other), so this is numpy's `max(abs(control))` bit for bit.
fn peak_voltage(control: &[f64]) -> f64 {
    control.iter().fold(0.0, |peak: f64, u| peak.max(u.abs()))
}

/// Up to this many samples (16 s at 250 Hz) a result's arrays are copied into memory numpy
/// allocates, which is quicker to make and to free than an array over the core's buffer; a
/// longer run's arrays take over the core's buffers instead of copying them.
const COPIED_UP_TO: usize = 4096;

/// `values` as a read-only 1-d numpy array (a result is immutable, like the frozen Python
/// object that holds it).
fn readonly<T: numpy::Element>(py: Python<'_>, values: Vec<T>) -> Bound<'_, PyAny> {
    use numpy::PyUntypedArrayMethods;
    let array = if values.len() <= COPIED_UP_TO {
        PyArray1::from_slice(py, &values)
    } else {
        PyArray1::from_vec(py, values)
    };
    // SAFETY: `array` is a fresh array that nothing else references yet; clearing the
    // WRITEABLE flag is what numpy's own PyArray_CLEARFLAGS does.
    unsafe {
        (*array.as_array_ptr()).fields.flags &= !numpy::npyffi::flags::NPY_ARRAY_WRITEABLE;
    }
    array.into_any()
}
