//! `ppr._core.Axis`: the core's [`ppr_core::axis::Axis`], stepped from Python. Converts and
//! maps errors only.

use crate::errors::{CoreError, no_panic};
use crate::{convert, signals};
use ppr_core::axis::Axis as CoreAxis;
use pyo3::prelude::*;

/// A simulated axis stepped one sample at a time: `step(volts) -> measured_mm`.
#[pyclass(module = "ppr._core")]
pub struct Axis {
    axis: CoreAxis,
}

#[pymethods]
impl Axis {
    #[new]
    #[pyo3(signature = (plant, sample_rate, substep, seed, computation_delay, stepper = "auto", step_tolerance = None))]
    fn new(
        plant: &Bound<'_, PyAny>,
        sample_rate: &Bound<'_, PyAny>,
        substep: &Bound<'_, PyAny>,
        seed: u64,
        computation_delay: bool,
        stepper: &str,
        step_tolerance: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let sample_rate = convert::real(sample_rate, "sample_rate", "a real number (Hz)")?;
        let substep = convert::real(substep, "substep", "a real number (s)")?;
        let plant = convert::plant(plant)?;
        // the duration is not an axis's: `Axis::new` uses one sample's
        let config = crate::run_config(
            (0.0, sample_rate, substep),
            seed,
            computation_delay,
            stepper,
            step_tolerance,
        )?;
        let axis = no_panic(|| CoreAxis::new(&plant, &config).map_err(CoreError))?;
        Ok(Axis { axis })
    }

    /// Holds `voltage` (V) over one sample period; returns the next measurement, mm.
    fn step(&mut self, voltage: &Bound<'_, PyAny>) -> PyResult<f64> {
        let voltage = convert::real(voltage, "voltage", "a finite real number (V)")?;
        let axis = &mut self.axis;
        // one sample is short: the GIL stays held, the signal handlers run between chunks
        signals::polled(|poll| no_panic(|| axis.step_cancellable(voltage, poll).map_err(CoreError)))
    }

    /// Back to t = 0 at rest, the noise restarted from the seed.
    fn reset(&mut self) -> PyResult<()> {
        let axis = &mut self.axis;
        no_panic(|| {
            axis.reset();
            Ok(())
        })
    }

    /// `k T`, s.
    #[getter]
    fn time(&self) -> f64 {
        self.axis.time()
    }

    /// Samples stepped since the start or reset.
    #[getter]
    fn samples(&self) -> u64 {
        self.axis.samples()
    }

    /// True table position, mm.
    #[getter]
    fn position(&self) -> f64 {
        self.axis.position()
    }

    /// The sensor's reading at this sample, mm.
    #[getter]
    fn measured(&self) -> f64 {
        self.axis.measured()
    }

    /// `(current A, angle rad, speed rad/s, friction torque N m, bristle deflection rad)`.
    #[getter]
    fn state(&self) -> (f64, f64, f64, f64, f64) {
        let s = self.axis.state();
        (s.current, s.angle, s.speed, s.friction_torque, s.bristle)
    }

    /// The voltage held over the last interval (limit and delay applied), V.
    #[getter]
    fn applied(&self) -> f64 {
        self.axis.applied()
    }

    /// Sub-steps split by the refinement test so far.
    #[getter]
    fn refinements(&self) -> u64 {
        self.axis.refinements()
    }

    /// Samples where the exact stepper hit its cap of mode switches so far.
    #[getter]
    fn capped_samples(&self) -> u64 {
        self.axis.capped_samples()
    }

    /// Steps the adaptive stepper accepted so far (0 for the other steppers).
    #[getter]
    fn steps(&self) -> u64 {
        self.axis.steps()
    }

    /// The sample period, s.
    #[getter]
    fn period(&self) -> f64 {
        self.axis.period()
    }
}
