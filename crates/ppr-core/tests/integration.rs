//! End-to-end checks of the core through its public API.

use ppr_core::controller::{PidParams, PprParams};
use ppr_core::friction::{Coulomb, ElastoPlastic};
use ppr_core::metrics::step_metrics;
use ppr_core::{ControllerSpec, Friction, Plant, SimulationConfig, analysis, simulate};

const STEPS: [f64; 6] = [0.05, 0.1, 0.2, -0.05, -0.1, -0.2];

#[test]
fn ppr_meets_the_paper_claims_on_all_six_steps() {
    let plant = Plant::paper();
    let spec = ControllerSpec::Ppr(PprParams::paper());
    let config = SimulationConfig::paper(2.0);
    for step in STEPS {
        let run = simulate(&plant, &spec, &[step], &config).unwrap();
        let m = step_metrics(&run.time, &run.reference, &run.position, &run.region, 1e-3).unwrap();
        assert!(m.settling_time <= 0.5, "step {step}: {m:?}");
        assert!(m.overshoot_abs <= 1.5e-3, "step {step}: {m:?}");
        assert!(m.pulse_count >= 1, "step {step}: {m:?}");
    }
}

#[test]
fn p_control_stalls_inside_the_band_for_every_model() {
    let (e_n, e_p) = analysis::steady_state_error_band(&Plant::paper(), 1.0).unwrap();
    for friction in [
        Plant::paper().friction,
        Friction::ElastoPlastic(ElastoPlastic::paper()),
        Friction::Coulomb(Coulomb::paper()),
    ] {
        let plant = Plant {
            friction,
            ..Plant::paper()
        };
        for step in [0.1, -0.1] {
            let run = simulate(
                &plant,
                &ControllerSpec::Pid(PidParams::proportional(1.0)),
                &[step],
                &SimulationConfig::paper(2.0),
            )
            .unwrap();
            let error = step - run.position.last().unwrap();
            assert!(e_n <= error && error <= e_p, "{friction:?} {step}: {error}");
        }
    }
}

#[test]
fn noisy_runs_repeat_bit_for_bit() {
    let mut plant = Plant::paper();
    plant.sensor.noise_std = 0.5e-3;
    let spec = ControllerSpec::Pid(PidParams::paper());
    let config = SimulationConfig {
        seed: 11,
        ..SimulationConfig::paper(0.5)
    };
    let a = simulate(&plant, &spec, &[0.1], &config).unwrap();
    let b = simulate(&plant, &spec, &[0.1], &config).unwrap();
    assert_eq!(a, b);
}

#[test]
fn invalid_input_is_an_error_not_a_panic() {
    let mut plant = Plant::paper();
    plant.inertia = f64::NAN;
    let err = simulate(
        &plant,
        &ControllerSpec::Ppr(PprParams::paper()),
        &[0.1],
        &SimulationConfig::paper(1.0),
    )
    .unwrap_err();
    assert_eq!(err.parameter(), "plant.inertia");
    assert!(err.to_string().contains("NaN"), "{err}");
}
