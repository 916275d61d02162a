//! The checks of one run's inputs, before its loop starts: plant, configuration, the
//! stepper against the friction model, the reference; and the controller built.

use crate::config::SimulationConfig;
use crate::controller::{AnyController, ControllerSpec};
use crate::error::{Error, Result};
use crate::plant::Plant;

/// Checks the inputs of one run and builds its controller.
pub(crate) fn check_run(
    plant: &Plant,
    controller: &ControllerSpec,
    reference: &[f64],
    config: &SimulationConfig,
) -> Result<AnyController> {
    check_inputs(plant, reference, config)?;
    controller.build(1.0 / config.sample_rate)
}

/// Checks plant, reference and configuration of one run.
pub(crate) fn check_inputs(
    plant: &Plant,
    reference: &[f64],
    config: &SimulationConfig,
) -> Result<()> {
    plant.validate()?;
    config.validate()?;
    config.stepper.check_plant(plant, config.substeps().1)?;
    let samples = config.intervals() + 1;
    if reference.len() != 1 && reference.len() != samples {
        return Err(Error::invalid_text(
            "reference",
            format!("{} values", reference.len()),
            format!("one value or one per sample ({samples} for this duration and sample rate)"),
        ));
    }
    if let Some((k, r)) = reference.iter().enumerate().find(|(_, r)| !r.is_finite()) {
        return Err(Error::invalid(format!("reference[{k}]"), *r, "finite (mm)"));
    }
    Ok(())
}
