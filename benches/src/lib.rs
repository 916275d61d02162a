//! Fixed workloads of the criterion benches, so every change is measured on the same work.

use ppr_core::controller::PprParams;
use ppr_core::{ControllerSpec, Plant, SimulationConfig};

/// W1: the 2 s closed-loop PPR step of +0.1 mm, paper presets (LuGre, with inductance),
/// 10 us sub-step (200 000 sub-steps).
pub fn w1() -> (Plant, ControllerSpec, Vec<f64>, SimulationConfig) {
    (
        Plant::paper(),
        ControllerSpec::Ppr(PprParams::paper()),
        vec![0.1],
        SimulationConfig::paper(2.0),
    )
}
