//! Core errors to Python exceptions. A newtype, because neither `ppr_core::Error` nor `PyErr`
//! is ours (orphan rule).

use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError};
use pyo3::prelude::*;

pyo3::import_exception!(ppr.errors, InvalidParameter);
pyo3::import_exception!(ppr.errors, SimulationDiverged);

/// A core error on its way to Python.
pub struct CoreError(pub ppr_core::Error);

impl From<ppr_core::Error> for CoreError {
    fn from(e: ppr_core::Error) -> Self {
        CoreError(e)
    }
}

impl From<CoreError> for PyErr {
    fn from(e: CoreError) -> PyErr {
        match e.0 {
            ppr_core::Error::InvalidParameter {
                ref name,
                ref value,
                ref allowed,
            } => InvalidParameter::new_err((
                e.0.to_string(),
                name.clone(),
                value.clone(),
                allowed.clone(),
            )),
            ppr_core::Error::Diverged {
                time,
                ref reason,
                position,
                speed,
                current,
                control,
            } => SimulationDiverged::new_err((
                e.0.to_string(),
                time,
                reason.clone(),
                position,
                speed,
                current,
                control,
            )),
            ppr_core::Error::Cancelled => PyKeyboardInterrupt::new_err(e.0.to_string()),
        }
    }
}

/// Runs `f`, turning a panic (a bug: bad input is an error, never a panic) into a
/// `RuntimeError` so that no panic crosses into Python.
pub fn no_panic<T>(f: impl FnOnce() -> Result<T, CoreError>) -> PyResult<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(result) => result.map_err(PyErr::from),
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(PyRuntimeError::new_err(format!(
                "internal error in the ppr core (please report it): {what}"
            )))
        }
    }
}
