//! Fixed workloads of the benches (criterion here, `benches/*.py` through the bindings), so
//! every change is measured on the same work.

use ppr_core::controller::PprParams;
use ppr_core::monte_carlo::{Distribution, SweepSpec};
use ppr_core::{ControllerSpec, Plant, SimulationConfig};

/// W1: the 2 s closed-loop PPR step of +0.1 mm, paper presets (LuGre, with inductance), the
/// default stepper (`Stepper::Auto`: error-controlled ROS2 here; the fixed step takes
/// 200 000 sub-steps of 10 us).
pub fn w1() -> (Plant, ControllerSpec, Vec<f64>, SimulationConfig) {
    (
        Plant::paper(),
        ControllerSpec::Ppr(PprParams::paper()),
        vec![0.1],
        SimulationConfig::paper(2.0),
    )
}

/// The paths W2 draws within +-10 % of their Table 1 value: friction levels, `K_s`, `D`.
pub const W2_VARIED: [(&str, f64); 8] = [
    ("plant.friction.coulomb_forward", 0.20),
    ("plant.friction.coulomb_backward", 0.41),
    ("plant.friction.static_forward", 0.44),
    ("plant.friction.static_backward", 0.67),
    ("plant.friction.stiffness_forward", 72.0),
    ("plant.friction.stiffness_backward", 79.0),
    ("plant.damping_forward", 50.46e-3),
    ("plant.damping_backward", 13.85e-3),
];

/// Seed of W2.
pub const W2_SEED: u64 = 2005;

/// Trials of W2.
pub const W2_TRIALS: u64 = 1000;

/// W2: Monte Carlo of [`W2_TRIALS`] trials of W1 with the friction levels, `K_s` and `D`
/// drawn uniformly within +-10 % ([`W2_VARIED`]) and the step drawn from +-(0.05..0.2) mm,
/// seed [`W2_SEED`].
pub fn w2() -> SweepSpec {
    let (plant, controller, _, config) = w1();
    let mut varied: Vec<(String, Distribution)> = W2_VARIED
        .iter()
        .map(|(path, nominal)| {
            (
                path.to_string(),
                Distribution::Uniform {
                    low: 0.9 * nominal,
                    high: 1.1 * nominal,
                },
            )
        })
        .collect();
    varied.push((
        "reference".into(),
        Distribution::SignedUniform {
            low: 0.05,
            high: 0.2,
        },
    ));
    SweepSpec {
        plant,
        controller,
        reference: 0.1,
        config,
        tolerance: 1e-3,
        stuck_band: ppr_core::metrics::StuckBand::paper(),
        seed: W2_SEED,
        varied,
        grid: vec![],
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn w2_is_valid_and_its_nominals_are_table_1() {
        let spec = super::w2();
        spec.validate().unwrap();
        let plant = ppr_core::Plant::paper();
        assert_eq!(super::W2_VARIED[6].1, plant.damping_forward);
        assert_eq!(super::W2_VARIED[7].1, plant.damping_backward);
        let levels = plant.friction.levels().unwrap();
        assert_eq!(super::W2_VARIED[0].1, levels.coulomb_forward);
        assert_eq!(super::W2_VARIED[3].1, levels.static_backward);
        assert_eq!(plant.friction.stiffness(), Some((72.0, 79.0)));
    }
}
