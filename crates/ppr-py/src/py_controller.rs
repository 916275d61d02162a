//! A controller written in Python, run by the core's loop: `simulate_python`.
//!
//! The run holds the GIL throughout (the callback needs it at every sample). The core asks
//! its cancel question at every sample and between chunks of sub-steps; here that is
//! [`signals::polled`]'s, as for the built-in controllers, so Ctrl-C stops the run as it
//! does for them. An exception raised by the
//! callback, or an output that is not a finite number, stops the run at that sample: the
//! controller returns NaN, which the loop's per-sample check stops on, and the exception
//! (with the sample and time as a note) replaces the loop's error.

use crate::errors::{CoreError, no_panic};
use crate::{convert, signals};
use ppr_core::controller::Controller;
use ppr_core::error::Error;
use ppr_core::simulation::simulate_with;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::cell::RefCell;

/// The Python callable behind a run, as the core's [`Controller`].
struct PyController<'a, 'py> {
    /// `f(time, reference, measured)` or the bound method `step(reference, measured)`.
    call: &'a Bound<'py, PyAny>,
    /// Whether `call` takes the sample time first.
    takes_time: bool,
    /// The object whose integer attribute `region` is read after each step, if any.
    region_of: Option<&'a Bound<'py, PyAny>>,
    /// Sample period, s.
    period: f64,
    /// Index of the next sample.
    sample: usize,
    region: i8,
    /// The first error of the callback; the run stops at it.
    failed: &'a RefCell<Option<PyErr>>,
}

impl PyController<'_, '_> {
    /// The voltage (V) of sample `k` at time `t` (s), or the error to raise.
    fn call_user(&mut self, k: usize, t: f64, reference: f64, measured: f64) -> PyResult<f64> {
        let py = self.call.py();
        let out = if self.takes_time {
            self.call.call1((t, reference, measured))
        } else {
            self.call.call1((reference, measured))
        }
        .map_err(|e| with_note(py, e, k, t))?;
        let at = |shown: String| {
            Error::invalid_text(
                "controller",
                format!("{shown} (its output at sample {k}, t = {t:?} s)"),
                "a finite real number (the voltage, V)",
            )
        };
        let u = convert::real(&out, "controller", "a real number (V)").map_err(|_| {
            let shown = out
                .repr()
                .map(|r| r.to_string())
                .unwrap_or_else(|_| "?".into());
            PyErr::from(CoreError(at(shown)))
        })?;
        if !u.is_finite() {
            return Err(CoreError(at(format!("{u}"))).into());
        }
        if let Some(obj) = self.region_of {
            let region = obj.getattr("region").map_err(|e| with_note(py, e, k, t))?;
            self.region = if region.is_none() {
                -1
            } else {
                region.extract::<i8>().map_err(|_| {
                    let shown = region.repr().map(|r| r.to_string()).unwrap_or_default();
                    PyErr::from(CoreError(Error::invalid_text(
                        "controller.region",
                        format!("{shown} (after sample {k}, t = {t:?} s)"),
                        "an integer in -128..=127 or None",
                    )))
                })?
            }
        }
        Ok(u)
    }
}

impl Controller for PyController<'_, '_> {
    fn step(&mut self, reference: f64, measured: f64) -> f64 {
        let k = self.sample;
        self.sample += 1;
        // the time the core records for sample k, bit for bit
        let t = k as f64 * self.period;
        match self.call_user(k, t, reference, measured) {
            Ok(u) => u,
            Err(e) => {
                self.failed.borrow_mut().get_or_insert(e);
                f64::NAN
            }
        }
    }

    fn region(&self) -> i8 {
        self.region
    }

    /// Not used by the loop; the Python side calls the object's own `reset()` before a run.
    fn reset(&mut self) {
        self.sample = 0;
        self.region = -1;
    }
}

/// `e` with the note "raised by the controller at sample k (t = ... s)" (PEP 678).
fn with_note(py: Python<'_>, e: PyErr, k: usize, t: f64) -> PyErr {
    let note = format!("raised by the controller at sample {k} (t = {t:?} s)");
    // an exception without add_note (not a BaseException) cannot exist; ignore failure
    let _ = e.value(py).call_method1("add_note", (note,));
    e
}

/// Simulates the closed loop with a Python controller `controller`, called as
/// `call(time, reference, measured)` (`takes_time`) or `call(reference, measured)`, the
/// region read from `region_of.region` after each step if given. Returns the dict of
/// `simulate`.
#[pyfunction]
#[pyo3(signature = (plant, controller, call, takes_time, region_of, reference, duration, sample_rate, substep, seed, computation_delay, stepper = "auto", step_tolerance = None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate_python<'py>(
    py: Python<'py>,
    plant: &Bound<'py, PyAny>,
    controller: &Bound<'py, PyAny>,
    call: &Bound<'py, PyAny>,
    takes_time: bool,
    region_of: Option<Bound<'py, PyAny>>,
    reference: &Bound<'py, PyAny>,
    duration: &Bound<'py, PyAny>,
    sample_rate: &Bound<'py, PyAny>,
    substep: &Bound<'py, PyAny>,
    seed: u64,
    computation_delay: bool,
    stepper: &str,
    step_tolerance: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let length = crate::run_length(duration, sample_rate, substep)?;
    let core_plant = convert::plant(plant)?;
    let reference = crate::reference_values(reference)?;
    let config = crate::run_config(length, seed, computation_delay, stepper, step_tolerance)?;
    let failed = RefCell::new(None);
    let stepped = PyController {
        call,
        takes_time,
        region_of: region_of.as_ref(),
        period: 1.0 / config.sample_rate,
        sample: 0,
        region: -1,
        failed: &failed,
    };
    let run = signals::polled(|poll| {
        no_panic(|| {
            simulate_with(&core_plant, stepped, &reference, &config, poll).map_err(CoreError)
        })
    });
    // the user's error first: the loop's own (the NaN it stopped on) is its consequence
    if let Some(e) = failed.into_inner() {
        return Err(e);
    }
    let inputs = crate::result::RunInputs {
        plant,
        controller,
        sample_rate: length.1,
        substep: length.2,
        seed,
    };
    crate::result::result_dict(py, run?, inputs)
}
