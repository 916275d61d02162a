//! When a run stops as [`Error::Diverged`]: a state or held voltage that turns non-finite
//! or passes [`ABSURD`], or a run whose sub-step refinements pass its budget
//! ([`refinement_budget`]). The closed loop ([`crate::simulation`]), [`crate::axis::Axis`]
//! and the batched loop ([`crate::batch`]) share these rules and their messages.

use crate::config::{REFINEMENT_BUDGET, REFINEMENT_FLOOR, SimulationConfig};
use crate::error::Error;
use crate::stepping::Observation;

/// Largest magnitude of a state (mm, rad/s, A, N m, rad) or held voltage (V) that is not a
/// divergence: a run whose state passes it, or turns non-finite, stops with
/// [`Error::Diverged`] at that sample.
pub const ABSURD: f64 = 1e12;

/// Refinements a run of `substeps` sub-steps in all may make ([`REFINEMENT_BUDGET`] per
/// sub-step on average, and [`REFINEMENT_FLOOR`] more); a run that needs more stops with
/// [`Error::Diverged`]. Its work is then at most about `1 + 2 REFINEMENT_BUDGET` times that
/// of its sub-steps.
pub fn refinement_budget(config: &SimulationConfig) -> u64 {
    let (substeps, _) = config.substeps();
    budget_for((config.intervals() as u64).saturating_mul(substeps as u64))
}

/// The refinement budget of `substeps` sub-steps in all (see [`refinement_budget`]).
pub(crate) fn budget_for(substeps: u64) -> u64 {
    substeps
        .saturating_mul(REFINEMENT_BUDGET)
        .saturating_add(REFINEMENT_FLOOR)
}

/// The reason of a run that ran out of its refinement budget.
pub(crate) fn out_of_budget(budget: u64) -> String {
    format!(
        "the sub-step refinement ran out of its budget of {budget} refinements (the state \
         changes faster than the sub-step can follow)"
    )
}

/// What of `values` (name, value, whether bounded by [`ABSURD`] or only required finite) ran
/// away, as the reason of an [`Error::Diverged`]; `None` when every value is sane.
#[cold]
pub(crate) fn runaway(values: &[(&str, f64, bool)]) -> Option<String> {
    let what = values
        .iter()
        .filter(|(_, v, bounded)| !v.is_finite() || (*bounded && v.abs() > ABSURD))
        .map(|(name, v, _)| format!("{name} is {v:e}"))
        .collect::<Vec<_>>();
    (!what.is_empty()).then(|| {
        format!(
            "{} (not finite, or beyond {ABSURD:e} in magnitude)",
            what.join(", ")
        )
    })
}

/// [`Error::Diverged`] at `t` (s) for `reason`, with the state `state` (position through
/// the screw ratio `screw_ratio`, mm/rad) and the controller output `control` (V).
#[cold]
pub(crate) fn diverged(
    t: f64,
    reason: String,
    screw_ratio: f64,
    state: &Observation,
    control: f64,
) -> Error {
    Error::Diverged {
        time: t,
        reason,
        position: screw_ratio * state.angle,
        speed: state.speed,
        current: state.current,
        control,
    }
}
