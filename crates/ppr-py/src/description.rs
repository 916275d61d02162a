//! The core's parameter descriptions for Python (`_core.parameter_description`), the core's
//! `paper()` presets as dicts (`_core.core_presets`, a parity probe for the Python presets),
//! and a parameter object converted to the core and back (`_core.parameters_of`).

use crate::convert;
use ppr_core::controller::{PidParams, PprParams};
use ppr_core::friction::{
    Coulomb, DwellStiction, ElastoPlastic, FrictionVariation, Gms, LuGre, StictionSpring,
};
use ppr_core::parameters::{Described, DynDescribed, Entry, Field, ModelSlot, flat_fields};
use ppr_core::{Plant, Sensor};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// One field as a dict: `name`, `slot` (`real`, `seed`, `count`, `choice`, `sequence`,
/// `optional`, `nested`, `model`), `doc`, and as they apply `unit`, `low`, `low_closed`,
/// `high`, `high_closed`, `allowed` (the range in words), `choices`, `kinds`.
fn field<'py>(py: Python<'py>, field: &Field) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("name", field.name)?;
    let range = |out: &Bound<'py, PyDict>, r: ppr_core::parameters::Range| {
        out.set_item("low", r.low)?;
        out.set_item("low_closed", r.low_closed)?;
        out.set_item("high", r.high)?;
        out.set_item("high_closed", r.high_closed)
    };
    let (slot, doc) = match field.entry {
        Entry::Real {
            unit,
            range: r,
            doc,
        } => {
            out.set_item("unit", unit)?;
            range(&out, r)?;
            out.set_item("allowed", r.describe(unit))?;
            ("real", doc)
        }
        Entry::Seed { doc } => {
            out.set_item("allowed", "an integer in [0, 2**64)")?;
            ("seed", doc)
        }
        Entry::Count { range: r, doc } => {
            range(&out, r)?;
            out.set_item("allowed", format!("an integer {}", r.describe("1")))?;
            ("count", doc)
        }
        Entry::Choice { names, doc } => {
            out.set_item("choices", PyList::new(py, names)?)?;
            ("choice", doc)
        }
        Entry::Sequence { unit, doc } => {
            out.set_item("unit", unit)?;
            ("sequence", doc)
        }
        Entry::Optional { kind, doc, .. } => {
            out.set_item("kinds", PyList::new(py, [kind])?)?;
            ("optional", doc)
        }
        Entry::Nested { kind, doc, .. } => {
            out.set_item("kinds", PyList::new(py, [kind])?)?;
            ("nested", doc)
        }
        Entry::Model { kinds, doc } => {
            out.set_item("kinds", PyList::new(py, kinds.iter().map(|(k, _)| *k))?)?;
            ("model", doc)
        }
        Entry::Flatten(_) => unreachable!("flat_fields expands flattened parts"),
    };
    out.set_item("slot", slot)?;
    out.set_item("doc", doc)?;
    Ok(out)
}

fn add_kind(
    py: Python<'_>,
    out: &Bound<'_, PyDict>,
    kind: &str,
    fields: &'static [Field],
) -> PyResult<()> {
    let list = PyList::empty(py);
    for f in flat_fields(fields) {
        list.append(field(py, f)?)?;
    }
    out.set_item(kind, list)
}

/// Every described parameter type of the core: `{kind: [field, ...]}` with the fields flat
/// (a flattened part's fields in its place), in description order.
#[pyfunction]
pub fn parameter_description(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let out = PyDict::new(py);
    add_kind(py, &out, Plant::KIND, Plant::FIELDS)?;
    add_kind(py, &out, Sensor::KIND, Sensor::FIELDS)?;
    let variation = FrictionVariation::FIELDS;
    add_kind(py, &out, FrictionVariation::KIND, variation)?;
    add_kind(py, &out, DwellStiction::KIND, DwellStiction::FIELDS)?;
    let models = ppr_core::Friction::None;
    let controllers = ppr_core::ControllerSpec::OpenLoop(Vec::new());
    for (kind, fields) in models.kinds().iter().chain(controllers.kinds()) {
        if *kind != "none" {
            add_kind(py, &out, kind, fields)?;
        }
    }
    let target = ppr_core::monte_carlo::Target::FIELDS;
    add_kind(py, &out, ppr_core::monte_carlo::Target::KIND, target)?;
    Ok(out)
}

/// The core's `paper()` presets (`Plant::paper()`, each friction model's, PID's, PPR's,
/// the sensor's) as dicts, by kind: what Python's `paper()` presets must equal.
#[pyfunction]
pub fn core_presets(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let out = PyDict::new(py);
    let mut presets: [Box<dyn DynDescribed>; 9] = [
        Box::new(Plant::paper()),
        Box::new(Sensor::paper()),
        Box::new(LuGre::paper()),
        Box::new(ElastoPlastic::paper()),
        Box::new(Coulomb::paper()),
        Box::new(StictionSpring::paper()),
        Box::new(Gms::paper()),
        Box::new(PidParams::paper()),
        Box::new(PprParams::paper()),
    ];
    for preset in presets.iter_mut() {
        let kind = preset.kind();
        out.set_item(kind, convert::object(py, preset.as_mut())?)?;
    }
    Ok(out)
}

/// `obj` (a plant, sensor, friction model or controller of `ppr`) converted to the core and
/// back: a dict of its fields and `_kind`, nested objects as dicts.
#[pyfunction]
pub fn parameters_of<'py>(
    py: Python<'py>,
    obj: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let kind = obj
        .getattr("_kind")
        .and_then(|k| k.extract::<String>())
        .unwrap_or_default();
    match kind.as_str() {
        "plant" => convert::object(py, &mut convert::plant(obj)?),
        "sensor" => convert::object(py, &mut convert::sensor(obj)?),
        "friction_variation" => {
            let mut v: FrictionVariation = convert::described(obj, "variation")?;
            convert::object(py, &mut v)
        }
        "dwell_stiction" => {
            let mut d: DwellStiction = convert::described(obj, "dwell")?;
            convert::object(py, &mut d)
        }
        _ => {
            let friction_kinds = ppr_core::Friction::None.kinds();
            if friction_kinds.iter().any(|(k, _)| *k == kind) {
                let mut f = convert::friction(obj)?;
                let model = f.model().expect("a friction kind other than none");
                convert::object(py, model)
            } else {
                let mut c = convert::controller(obj)?;
                let model = c.model().expect("every controller kind has parameters");
                convert::object(py, model)
            }
        }
    }
}
