//! A controller stepping sample by sample against a real axis.

use crate::convert;
use crate::errors::{CoreError, no_panic};
use ppr_core::config::check_sample_rate;
use ppr_core::controller::{AnyController, Controller};
use ppr_core::error::Error;
use pyo3::prelude::*;

/// The controller of a `ppr.PID`, `ppr.PPR`, `ppr.OpenLoop` or a compensator of
/// `ppr.pulse_compensators` or `ppr.pid_compensators`, at a sample rate (Hz):
/// `step(reference_mm, measured_mm) -> volts`, the same Rust code as in simulation.
#[pyclass(module = "ppr._core")]
pub struct ControllerStepper {
    controller: AnyController,
    sample_rate: f64,
}

#[pymethods]
impl ControllerStepper {
    #[new]
    fn new(controller: &Bound<'_, PyAny>, sample_rate: &Bound<'_, PyAny>) -> PyResult<Self> {
        let spec = convert::controller(controller)?;
        let sample_rate = convert::real(sample_rate, "sample_rate", "a real number (Hz)")?;
        let built = no_panic(|| {
            check_sample_rate(sample_rate).map_err(CoreError)?;
            spec.build(1.0 / sample_rate).map_err(CoreError)
        })?;
        Ok(ControllerStepper {
            controller: built,
            sample_rate,
        })
    }

    /// The voltage (V) for reference and measured position (mm) at this sample.
    fn step(&mut self, reference: &Bound<'_, PyAny>, measured: &Bound<'_, PyAny>) -> PyResult<f64> {
        let reference = convert::real(reference, "reference", "a finite real number (mm)")?;
        let measured = convert::real(measured, "measured", "a finite real number (mm)")?;
        for (name, value) in [("reference", reference), ("measured", measured)] {
            if !value.is_finite() {
                return Err(CoreError(Error::invalid(name, value, "finite (mm)")).into());
            }
        }
        Ok(self.controller.step(reference, measured))
    }

    /// Back to the state before the first sample.
    fn reset(&mut self) {
        self.controller.reset();
    }

    /// Region of the last step: 0-3 for PPR and the pulse compensators, -1 otherwise.
    #[getter]
    fn region(&self) -> i8 {
        self.controller.region()
    }

    /// The PPR ramp command `u_r` (V), or None for other controllers.
    #[getter]
    fn ramp(&self) -> Option<f64> {
        match &self.controller {
            AnyController::Ppr(c) => Some(c.ramp()),
            AnyController::VariablePpr(c) => Some(c.ramp()),
            _ => None,
        }
    }

    /// Sample rate, Hz.
    #[getter]
    fn sample_rate(&self) -> f64 {
        self.sample_rate
    }
}
