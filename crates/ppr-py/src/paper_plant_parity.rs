//! A parity probe, not a preset: the Rust core's `Plant::paper()` as numbers
//! (`_core.paper_plant`), so that Python's tests can check that `ppr.Plant.paper()` is the
//! same plant.

use ppr_core::{Friction, Plant};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `Plant::paper()` as a dict of dotted field names (those of `ppr.Plant`) to values in the
/// fields' units; `voltage_limit` is None when unlimited.
#[pyfunction]
pub fn paper_plant<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
    let p = Plant::paper();
    let out = PyDict::new(py);
    for (name, value) in [
        ("inertia", p.inertia),
        ("damping_forward", p.damping_forward),
        ("damping_backward", p.damping_backward),
        ("screw_ratio", p.screw_ratio),
        ("amplifier_gain", p.amplifier_gain),
        ("back_emf_constant", p.back_emf_constant),
        ("torque_constant", p.torque_constant),
        ("inductance", p.inductance),
        ("resistance", p.resistance),
        ("sensor.resolution", p.sensor.resolution),
        ("sensor.noise_std", p.sensor.noise_std),
    ] {
        out.set_item(name, value)?;
    }
    let limit = p.voltage_limit.is_finite().then_some(p.voltage_limit);
    out.set_item("voltage_limit", limit)?;
    let Friction::LuGre(f) = p.friction else {
        return Err(PyRuntimeError::new_err(
            "Plant::paper() friction is not LuGre",
        ));
    };
    out.set_item("friction.kind", "lugre")?;
    for (name, value) in [
        ("friction.stiffness_forward", f.stiffness_forward),
        ("friction.stiffness_backward", f.stiffness_backward),
        ("friction.coulomb_forward", f.levels.coulomb_forward),
        ("friction.coulomb_backward", f.levels.coulomb_backward),
        ("friction.static_forward", f.levels.static_forward),
        ("friction.static_backward", f.levels.static_backward),
        ("friction.stribeck_velocity", f.stribeck_velocity),
        ("friction.bristle_damping", f.bristle_damping),
        ("friction.viscous", f.viscous),
    ] {
        out.set_item(name, value)?;
    }
    out.set_item("friction.variation", f.variation.is_some())?;
    out.set_item("friction.dwell", f.dwell.is_some())?;
    Ok(out)
}
