//! Python parameter objects (the frozen dataclasses of `ppr`) to core types and back, read
//! from the core's parameter descriptions ([`ppr_core::parameters`]): one generic walk, no
//! field written here. Conversion only: every range check lives in `ppr-core`.
//!
//! A Python object names its type in `_kind` (`"lugre"`, `"ppr"`, `"plant"`); its fields
//! are the description's, flat (a flattened part's fields are the object's own).

use crate::attribute_names;
use crate::errors::CoreError;
use ppr_core::parameters::{
    Described, DynDescribed, Entry, Field, ModelSlot, OptionalSlot, Range, Slot,
};
use ppr_core::{ControllerSpec, Error, Friction, Plant, Sensor};
use pyo3::exceptions::PyTypeError;
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};

/// `value` as a real number, for the argument `name`: a bool, a string or any other non-number
/// is an `InvalidParameter` naming it, its value and `allowed` (the range is the core's).
pub fn real(value: &Bound<'_, PyAny>, name: &str, allowed: &str) -> PyResult<f64> {
    let not_a_number = || {
        let text = value
            .repr()
            .map(|r| r.to_string())
            .unwrap_or_else(|_| "?".into());
        CoreError(Error::invalid_text(name, text, allowed)).into()
    };
    if value.is_exact_instance_of::<pyo3::types::PyFloat>()
        || value.is_exact_instance_of::<pyo3::types::PyInt>()
    {
        return value.extract::<f64>().map_err(|_| not_a_number());
    }
    if value.is_instance_of::<pyo3::types::PyBool>()
        || value.is_instance_of::<pyo3::types::PyString>()
        || value.is_instance_of::<pyo3::types::PyBytes>()
    {
        return Err(not_a_number());
    }
    // numpy arrays and scalars convert through `__float__` whatever they hold ("0.1", True):
    // only integer and floating-point dtypes are numbers
    if let Some(dtype) = value.getattr_opt("dtype")? {
        let kind = dtype.getattr("kind").and_then(|k| k.extract::<String>());
        if !matches!(kind.as_deref(), Ok("i" | "u" | "f")) {
            return Err(not_a_number());
        }
    }
    value.extract::<f64>().map_err(|_| not_a_number())
}

/// The `_kind` of `obj`, named `what` in the error when it has none (or not a string).
fn kind<'py>(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<Bound<'py, PyString>> {
    obj.getattr(intern!(obj.py(), "_kind"))
        .ok()
        .and_then(|k| k.cast_into::<PyString>().ok())
        .ok_or_else(|| {
            let type_name = obj
                .get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_else(|_| "?".into());
            PyTypeError::new_err(format!(
                "{what} must be a ppr parameter object, got {type_name}"
            ))
        })
}

fn repr(value: &Bound<'_, PyAny>) -> String {
    value.repr().map(|r| r.to_string()).unwrap_or_default()
}

/// The real field `name` of a Python object: None is accepted where the range admits
/// infinity (the voltage limit: none), which it then is.
fn real_field(value: &Bound<'_, PyAny>, name: impl Fn() -> String, range: &Range) -> PyResult<f64> {
    if value.is_none() && range.contains(f64::INFINITY) {
        return Ok(f64::INFINITY);
    }
    value
        .extract::<f64>()
        .map_err(|_| PyTypeError::new_err(format!("{} must be a real number", name())))
}

/// An integer field: a bool or a value out of `[low, high]` is an `InvalidParameter`.
fn integer_field(
    value: &Bound<'_, PyAny>,
    name: impl Fn() -> String,
    low: u64,
    high: u64,
) -> PyResult<u64> {
    let refuse = || {
        let allowed = if high == u64::MAX {
            format!("an integer in [{low}, 2**64)")
        } else {
            format!("an integer in [{low}, {high}]")
        };
        CoreError(Error::invalid_text(name(), repr(value), allowed)).into()
    };
    if value.is_instance_of::<pyo3::types::PyBool>() {
        return Err(refuse());
    }
    match value.extract::<u64>() {
        Ok(n) if (low..=high).contains(&n) => Ok(n),
        _ => Err(refuse()),
    }
}

/// Checks that `obj`'s `_kind` is `expected`, for the object named `what`.
fn expect_kind(obj: &Bound<'_, PyAny>, expected: &str, what: &str) -> PyResult<()> {
    let got = kind(obj, what)?;
    if got.to_str()? == expected {
        Ok(())
    } else {
        Err(PyTypeError::new_err(format!(
            "{what} must be a parameter object of kind {expected:?}, got kind {:?}",
            got.to_str()?
        )))
    }
}

/// Sets every field of `target` (its `fields`, flattened parts included) from the same-named
/// attributes of `obj`; `owner` names `obj` in errors (a field's name is made only for an
/// error, or for a part's own errors).
fn fill(
    obj: &Bound<'_, PyAny>,
    target: &mut dyn DynDescribed,
    fields: &'static [Field],
    owner: &str,
) -> PyResult<()> {
    let names = attribute_names::of(obj.py(), fields);
    for (field, attribute) in fields.iter().zip(names) {
        if let Entry::Flatten(inner) = field.entry {
            fill(obj, target, inner, owner)?;
            continue;
        }
        let value = obj.getattr(attribute.bind(obj.py()))?;
        let name = || format!("{owner}.{}", field.name);
        let Some(slot) = target.slot_dyn(field.name) else {
            unreachable!("a described field has a slot");
        };
        match (slot, field.entry) {
            (Slot::Real(x), Entry::Real { range, .. }) => *x = real_field(&value, name, &range)?,
            (Slot::Seed(s), _) => *s = integer_field(&value, name, 0, u64::MAX)?,
            (Slot::Count(n), Entry::Count { range, .. }) => {
                // the description's range, which also keeps the count within `usize`
                let (low, high) = (range.low.max(0.0) as u64, range.high.min(1e18) as u64);
                *n = integer_field(&value, name, low, high)? as usize
            }
            (Slot::Choice(c), Entry::Choice { names, .. }) => {
                let text = value.cast::<PyString>().ok().and_then(|t| t.to_str().ok());
                let Some(text) = text else {
                    let names: Vec<String> = names.iter().map(|n| format!("'{n}'")).collect();
                    let allowed = format!("one of {}", names.join(", "));
                    return Err(
                        CoreError(Error::invalid_text(name(), repr(&value), allowed)).into(),
                    );
                };
                c.set(text, &name()).map_err(CoreError)?
            }
            (Slot::Sequence(v), Entry::Sequence { unit, .. }) => {
                *v = value.extract::<Vec<f64>>().map_err(|_| {
                    PyTypeError::new_err(format!(
                        "{} must be a sequence of real numbers ({unit})",
                        name()
                    ))
                })?
            }
            (Slot::Optional(o), _) => optional(&value, o, &name())?,
            (Slot::Nested(n), _) => nested(&value, n, &name())?,
            (Slot::Model(m), _) => model(&value, m, &name())?,
            _ => unreachable!("a slot of the field's kind"),
        }
    }
    Ok(())
}

fn optional(value: &Bound<'_, PyAny>, slot: &mut dyn OptionalSlot, name: &str) -> PyResult<()> {
    if value.is_none() {
        slot.clear();
        return Ok(());
    }
    nested(value, slot.fill(), name)
}

fn nested(value: &Bound<'_, PyAny>, target: &mut dyn DynDescribed, name: &str) -> PyResult<()> {
    expect_kind(value, target.kind(), name)?;
    let fields = target.fields();
    fill(value, target, fields, name)
}

fn model(value: &Bound<'_, PyAny>, slot: &mut dyn ModelSlot, name: &str) -> PyResult<()> {
    let kind = if value.is_none() {
        None
    } else {
        Some(kind(value, name)?)
    };
    let k = match &kind {
        Some(k) => k.to_str()?,
        None => "none",
    };
    if slot.set_kind(k, name).is_err() {
        let kinds: Vec<&str> = slot.kinds().iter().map(|(k, _)| *k).collect();
        return Err(PyTypeError::new_err(format!(
            "{name} must be a parameter object of one of the kinds {kinds:?}{}, got kind {k:?}",
            if kinds.contains(&"none") {
                " (none: None)"
            } else {
                ""
            },
        )));
    }
    match slot.model() {
        Some(target) => {
            let fields = target.fields();
            fill(value, target, fields, name)
        }
        None => Ok(()),
    }
}

/// A core value of type `T` from the Python object `obj` named `what`.
pub fn described<T: Described>(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<T> {
    let mut out = T::template();
    nested(obj, &mut out, what)?;
    Ok(out)
}

/// `ppr.Plant`.
pub fn plant(obj: &Bound<'_, PyAny>) -> PyResult<Plant> {
    described(obj, "plant")
}

/// `ppr.Sensor`.
pub fn sensor(obj: &Bound<'_, PyAny>) -> PyResult<Sensor> {
    described(obj, "plant.sensor")
}

/// A friction model of `ppr` (`ppr.LuGre`, `ppr.GMS`, ...) or `None`.
pub fn friction(obj: &Bound<'_, PyAny>) -> PyResult<Friction> {
    let mut out = Friction::None;
    model(obj, &mut out, "plant.friction")?;
    Ok(out)
}

/// A controller of `ppr` (`ppr.PID`, `ppr.PPR`, `ppr.OpenLoop`, the compensators).
pub fn controller(obj: &Bound<'_, PyAny>) -> PyResult<ControllerSpec> {
    let mut out = ControllerSpec::OpenLoop(Vec::new());
    model(obj, &mut out, "controller")?;
    Ok(out)
}

/// `value` (its `fields`, flattened parts included) into the dict `out`: reals as floats
/// (the voltage limit's none as infinity), integers as ints,
/// choices as names, parts as dicts with their `_kind`.
fn export(
    py: Python<'_>,
    value: &mut dyn DynDescribed,
    fields: &'static [Field],
    out: &Bound<'_, PyDict>,
) -> PyResult<()> {
    for field in fields {
        if let Entry::Flatten(inner) = field.entry {
            export(py, value, inner, out)?;
            continue;
        }
        let Some(slot) = value.slot_dyn(field.name) else {
            unreachable!("a described field has a slot");
        };
        match slot {
            Slot::Real(x) => out.set_item(field.name, *x)?,
            Slot::Seed(s) => out.set_item(field.name, *s)?,
            Slot::Count(n) => out.set_item(field.name, *n)?,
            Slot::Choice(c) => out.set_item(field.name, c.current())?,
            Slot::Sequence(v) => out.set_item(field.name, PyList::new(py, v.iter())?)?,
            Slot::Optional(o) => match o.present() {
                Some(child) => out.set_item(field.name, object(py, child)?)?,
                None => out.set_item(field.name, py.None())?,
            },
            Slot::Nested(n) => out.set_item(field.name, object(py, n)?)?,
            Slot::Model(m) => match m.model() {
                Some(child) => out.set_item(field.name, object(py, child)?)?,
                None => out.set_item(field.name, py.None())?,
            },
        }
    }
    Ok(())
}

/// A described core value as a dict of its fields and `_kind`.
pub fn object<'py>(py: Python<'py>, value: &mut dyn DynDescribed) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("_kind", value.kind())?;
    let fields = value.fields();
    export(py, value, fields, &out)?;
    Ok(out)
}
