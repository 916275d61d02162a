//! The attribute names of a parameter description as interned Python strings, made once per
//! description and kept for the life of the process: the conversion of a parameter object
//! reads every field by name on every call (`ppr.simulate` in an optimiser's loop), and a
//! fresh string per field costs an allocation, a hash and a miss of Python's attribute cache.

use ppr_core::parameters::Field;
use pyo3::prelude::*;
use pyo3::types::PyString;
use std::sync::Mutex;

/// The names of one description: its fields' slice (address and length) and their strings.
type Names = (usize, usize, &'static [Py<PyString>]);

/// Every description's names made so far (a few dozen: one per described type and
/// flattened part).
static MADE: Mutex<Vec<Names>> = Mutex::new(Vec::new());

/// The names of `fields`, one per field in order (a flattened part's entry too, unused), as
/// interned Python strings.
pub fn of(py: Python<'_>, fields: &'static [Field]) -> &'static [Py<PyString>] {
    let key = (fields.as_ptr() as usize, fields.len());
    if let Some(names) = find(key) {
        return names;
    }
    // made without the lock held (making a string runs Python's allocator); a slice another
    // thread made in the meantime is as good, and is the one kept
    let made: Vec<Py<PyString>> = fields
        .iter()
        .map(|f| PyString::intern(py, f.name).unbind())
        .collect();
    let mut all = MADE.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(&(_, _, names)) = all.iter().find(|(p, n, _)| (*p, *n) == key) {
        return names;
    }
    let names: &'static [Py<PyString>] = Box::leak(made.into_boxed_slice());
    all.push((key.0, key.1, names));
    names
}

fn find(key: (usize, usize)) -> Option<&'static [Py<PyString>]> {
    let all = MADE.lock().unwrap_or_else(|e| e.into_inner());
    all.iter()
        .find(|(p, n, _)| (*p, *n) == key)
        .map(|&(_, _, names)| names)
}
