//! End-to-end checks of the core through its public API.

use ppr_core::controller::{PidParams, PprParams, RampOnSignChange};
use ppr_core::friction::{Coulomb, ElastoPlastic, Gms, LuGre, StictionSpring};
use ppr_core::metrics::{StuckBand, step_metrics};
use ppr_core::{ControllerSpec, Friction, Plant, SimulationConfig, Stepper, analysis, simulate};

const STEPS: [f64; 6] = [0.05, 0.1, 0.2, -0.05, -0.1, -0.2];

#[test]
fn ppr_meets_the_paper_claims_on_all_six_steps() {
    let plant = Plant::paper();
    let spec = ControllerSpec::Ppr(PprParams::paper());
    let config = SimulationConfig::paper(2.0);
    for step in STEPS {
        let run = simulate(&plant, &spec, &[step], &config).unwrap();
        let m = step_metrics(
            &run.time,
            &run.reference,
            &run.position,
            &run.measured,
            &run.region,
            1e-3,
            StuckBand::paper(),
        )
        .unwrap();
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

fn spring_plant() -> Plant {
    Plant {
        friction: Friction::StictionSpring(StictionSpring::paper()),
        ..Plant::paper()
    }
}

fn with_stepper(duration: f64, stepper: Stepper, substep: f64) -> SimulationConfig {
    SimulationConfig {
        stepper,
        substep,
        ..SimulationConfig::paper(duration)
    }
}

#[test]
fn the_exact_stepper_runs_only_the_piecewise_affine_models() {
    let spec = ControllerSpec::Ppr(PprParams::paper());
    let exact = with_stepper(0.2, Stepper::Exact, 10e-6);
    for friction in [
        Friction::LuGre(LuGre::paper()),
        Friction::ElastoPlastic(ElastoPlastic::paper()),
        Friction::Coulomb(Coulomb::paper()),
    ] {
        let plant = Plant {
            friction,
            ..Plant::paper()
        };
        let err = simulate(&plant, &spec, &[0.1], &exact).unwrap_err();
        assert_eq!(err.parameter(), "stepper");
        assert!(err.to_string().contains("StictionSpring"), "{err}");
    }
    for friction in [Friction::None, spring_plant().friction] {
        let plant = Plant {
            friction,
            ..Plant::paper()
        };
        simulate(&plant, &spec, &[0.1], &exact).unwrap();
    }
    assert_eq!(
        Stepper::from_name("rk4").unwrap_err().parameter(),
        "stepper"
    );
}

/// Open-loop voltages per sample (250 Hz) for 0.6 s: a sine of 1.6 times the forward
/// breakaway voltage, then rest: stick, slip both ways, restick.
fn open_loop_profile() -> Vec<f64> {
    let u_m = 0.44 / Plant::paper().torque_per_volt();
    (0..150)
        .map(|k| {
            if k < 100 {
                1.6 * u_m * (2.0 * std::f64::consts::PI * k as f64 / 50.0).sin()
            } else {
                0.0
            }
        })
        .collect()
}

#[test]
fn fixed_step_stiction_spring_converges_to_the_exact_stepper() {
    let plant = spring_plant();
    let spec = ControllerSpec::OpenLoop(open_loop_profile());
    let exact = simulate(
        &plant,
        &spec,
        &[0.0],
        &with_stepper(0.6, Stepper::Exact, 10e-6),
    )
    .unwrap();
    let substeps = [40e-6, 20e-6, 10e-6, 5e-6, 2.5e-6, 1.25e-6];
    let errors: Vec<f64> = substeps
        .iter()
        .map(|&h| {
            let run = simulate(
                &plant,
                &spec,
                &[0.0],
                &with_stepper(0.6, Stepper::FixedStep, h),
            )
            .unwrap();
            run.position
                .iter()
                .zip(&exact.position)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        })
        .collect();
    // least-squares slope of log(error) against log(h)
    let xs: Vec<f64> = substeps.iter().map(|h| h.ln()).collect();
    let ys: Vec<f64> = errors.iter().map(|e| e.ln()).collect();
    let (mx, my) = (xs.iter().sum::<f64>() / 6.0, ys.iter().sum::<f64>() / 6.0);
    let order = xs
        .iter()
        .zip(&ys)
        .map(|(x, y)| (x - mx) * (y - my))
        .sum::<f64>()
        / xs.iter().map(|x| (x - mx).powi(2)).sum::<f64>();
    println!("errors {errors:?} order {order}");
    // the switches are placed inside the sub-step by linear interpolation: second order
    // (measured 2.00; 5.4e-7 mm at 10 us)
    assert!(
        (1.8..2.3).contains(&order),
        "order {order}, errors {errors:?}"
    );
    assert!(errors[2] < 1e-6, "error at 10 us: {} mm", errors[2]);
}

/// The first sample where two runs read different sensor counts, if any.
fn first_difference(a: &ppr_core::Trajectory, b: &ppr_core::Trajectory) -> Option<usize> {
    a.measured.iter().zip(&b.measured).position(|(x, y)| x != y)
}

#[test]
fn closed_loop_ppr_sensor_sequences_fixed_step_against_exact() {
    // On the six paper steps (2 s, Table 2), with the switches placed inside the sub-step,
    // the fixed 10 us and 1 us steps read the same sequence as the exact stepper on 6 of 6.
    // Where two runs would part, it must be by one count at a boundary between positions
    // that agree to 50 nm.
    let plant = spring_plant();
    let spec = ControllerSpec::Ppr(PprParams::paper());
    let resolution = plant.sensor.resolution;
    let (mut agree_10us, mut agree_1us) = (0, 0);
    for step in STEPS {
        let run =
            |stepper, h| simulate(&plant, &spec, &[step], &with_stepper(2.0, stepper, h)).unwrap();
        let exact = run(Stepper::Exact, 10e-6);
        let fixed = run(Stepper::FixedStep, 10e-6);
        let fine = run(Stepper::FixedStep, 1e-6);
        agree_1us += usize::from(first_difference(&fine, &exact).is_none());
        match first_difference(&fixed, &exact) {
            None => agree_10us += 1,
            Some(k) => {
                let (a, b) = (fixed.position[k], exact.position[k]);
                assert!(
                    (a - b).abs() < 5e-5,
                    "step {step}, sample {k}: {a} vs {b} mm"
                );
                let boundary = ((a.max(b) / resolution - 0.5).floor() + 0.5) * resolution;
                assert!(
                    a.min(b) < boundary && boundary <= a.max(b),
                    "step {step}: {a} {b}"
                );
                let counts = (fixed.measured[k] - exact.measured[k]).abs() / resolution;
                assert_eq!(counts.round(), 1.0, "step {step}, sample {k}");
            }
        }
    }
    assert_eq!((agree_10us, agree_1us), (6, 6));
}

fn gms_plant(model: Gms) -> Plant {
    Plant {
        friction: Friction::Gms(model),
        ..Plant::paper()
    }
}

/// Open-loop voltages per sample: `pulses` (start sample, length in samples) at 1.5 times the
/// forward breakaway voltage, rest otherwise, over `samples`.
fn pulses(samples: usize, pulses: &[(usize, usize)]) -> Vec<f64> {
    let u_m = 0.44 / Plant::paper().torque_per_volt();
    (0..samples)
        .map(|k| {
            let on = pulses.iter().any(|&(s, n)| (s..s + n).contains(&k));
            if on { 1.5 * u_m } else { 0.0 }
        })
        .collect()
}

#[test]
fn gms_substep_convergence() {
    // a 0.2 s open-loop run: a 20 ms pulse, then rest
    let plant = gms_plant(Gms::paper());
    let spec = ControllerSpec::OpenLoop(pulses(50, &[(0, 5)]));
    let substeps = [20e-6, 10e-6, 5e-6, 2.5e-6, 1.25e-6];
    let finals: Vec<f64> = substeps
        .iter()
        .map(|&h| {
            let run = simulate(
                &plant,
                &spec,
                &[0.0],
                &with_stepper(0.2, Stepper::FixedStep, h),
            );
            *run.unwrap().position.last().unwrap()
        })
        .collect();
    let diffs: Vec<f64> = finals.windows(2).map(|w| (w[0] - w[1]).abs()).collect();
    let orders: Vec<f64> = diffs.windows(2).map(|d| (d[0] / d[1]).log2()).collect();
    println!("final positions {finals:?} mm, differences {diffs:?}, orders {orders:?}");
    for d in diffs.windows(2) {
        assert!(d[1] < d[0], "{diffs:?}");
    }
    // measured differences 8.5e-6, 3.5e-6, 8.9e-7, 4.4e-7 mm: orders 1.28, 1.97, 1.01, mean
    // 1.42 (between 1 and 2: the breakaways are clamped at the end of their sub-step, the
    // stops are located inside it)
    assert!(orders.iter().all(|o| *o > 0.8), "{orders:?}");
    assert!(diffs[0] < 1e-5, "20 us against 10 us: {} mm", diffs[0]);
}

#[test]
fn gms_runs_repeat_bit_for_bit_and_zero_asperity_spread_is_the_deterministic_model() {
    let spec = ControllerSpec::Ppr(PprParams::paper());
    let config = SimulationConfig::paper(0.5);
    let run = |m: Gms| simulate(&gms_plant(m), &spec, &[0.1], &config).unwrap();
    let a = run(Gms::paper());
    assert_eq!(a, run(Gms::paper()));
    // with a = 0 the seed cannot matter: every multiplier is exactly 1
    assert_eq!(
        a,
        run(Gms {
            seed: 99,
            ..Gms::paper()
        })
    );
    let noisy = Gms {
        asperity_spread: 0.3,
        seed: 5,
        ..Gms::paper()
    };
    assert_eq!(run(noisy), run(noisy));
    assert_ne!(run(noisy).position, a.position);
}

#[test]
fn gms_asperities_make_identical_pulses_move_differently() {
    // four identical 12 ms pulses, 0.2 s apart
    let starts = [0, 50, 100, 150];
    let spec = ControllerSpec::OpenLoop(pulses(200, &starts.map(|s| (s, 3))));
    let moves = |m: Gms| -> Vec<f64> {
        let run = simulate(&gms_plant(m), &spec, &[0.0], &SimulationConfig::paper(0.8)).unwrap();
        let at = |k: usize| run.position[k];
        starts.iter().map(|&s| at(s + 49) - at(s)).collect()
    };
    let plain = moves(Gms::paper());
    let rough = moves(Gms {
        asperity_spread: 0.3,
        seed: 11,
        ..Gms::paper()
    });
    let spread = |d: &[f64]| {
        d.iter().cloned().fold(f64::MIN, f64::max) - d.iter().cloned().fold(f64::MAX, f64::min)
    };
    println!("displacements, a = 0: {plain:?}; a = 0.3: {rough:?} mm");
    println!("spreads {} {} mm", spread(&plain), spread(&rough));
    assert!(
        spread(&rough) > 5.0 * spread(&plain).max(1e-6),
        "{plain:?} {rough:?}"
    );
}

#[test]
fn the_exact_stepper_refuses_gms_by_name() {
    let err = simulate(
        &gms_plant(Gms::paper()),
        &ControllerSpec::Ppr(PprParams::paper()),
        &[0.1],
        &with_stepper(0.2, Stepper::Exact, 10e-6),
    )
    .unwrap_err();
    assert_eq!(err.parameter(), "stepper");
    assert!(err.to_string().contains("GMS"), "{err}");
    let bad = gms_plant(Gms {
        elements: 17,
        ..Gms::paper()
    });
    let err = simulate(
        &bad,
        &ControllerSpec::Ppr(PprParams::paper()),
        &[0.1],
        &SimulationConfig::paper(0.1),
    )
    .unwrap_err();
    assert_eq!(err.parameter(), "plant.friction.elements");
}

/// FNV-1a over the bits of `position` and `control` of Table 2 PPR on the six paper steps.
fn table_2_digest(spec: &ControllerSpec) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for step in [0.05, -0.05, 0.1, -0.1, 0.2, -0.2] {
        let run = simulate(
            &Plant::paper(),
            spec,
            &[step],
            &SimulationConfig {
                stepper: ppr_core::Stepper::FixedStep,
                ..SimulationConfig::paper(2.0)
            },
        )
        .unwrap();
        for x in run.position.iter().chain(&run.control) {
            for b in x.to_bits().to_le_bytes() {
                h ^= u64::from(b);
                h = h.wrapping_mul(0x0100_0000_01b3);
            }
        }
    }
    h
}

#[test]
fn table_2_ppr_runs_keep_their_recorded_digest() {
    // The digest of the six Table 2 runs with PPR's fixed pulse level (recorded at commit
    // 93c3601, when the ramp unwound on a sign change, Eq. 19): the pulse-level law
    // (`PulseLevel`) and the ramp rules leave them bit for bit.
    let unwind = PprParams {
        ramp_on_sign_change: RampOnSignChange::Unwind,
        ..PprParams::paper()
    };
    let spec = ControllerSpec::Ppr(unwind);
    assert_eq!(table_2_digest(&spec), 0xfcf2_6164_8a2b_7fae);
    // and the variable law with a constant level is the same machine
    let constant = ppr_core::controller::VariablePprParams {
        base: unwind,
        pulse_start: unwind.pulse_level,
        pulse_growth: 0.0,
    };
    assert_eq!(
        table_2_digest(&ControllerSpec::VariablePpr(constant)),
        0xfcf2_6164_8a2b_7fae
    );
}

#[test]
fn variable_ppr_removes_the_overshoot_of_table_2_at_30_um() {
    // +30 um is the largest overshoot of Table 2 over the steps 5 um - 0.5 mm
    // (benches/tune_pulse.py); the growing level stays within the 1 um band there.
    let config = SimulationConfig::paper(2.0);
    let over = |spec: &ControllerSpec| {
        let run = simulate(&Plant::paper(), spec, &[0.03], &config).unwrap();
        let m = run.step_metrics(1e-3, StuckBand::paper()).unwrap();
        (m.overshoot_abs, m.settling_time)
    };
    let (fixed, fixed_time) = over(&ControllerSpec::Ppr(PprParams::paper()));
    let (grown, grown_time) = over(&ControllerSpec::VariablePpr(
        ppr_core::controller::VariablePprParams::paper_tuned(),
    ));
    assert!(fixed > 5e-3, "{fixed}");
    assert!(grown < 1e-3, "{grown}");
    assert!(grown_time < fixed_time, "{grown_time} vs {fixed_time}");
}

#[test]
fn impulsive_control_settles_where_its_pd_law_stalls() {
    use ppr_core::controller::ImpulsiveParams;
    let c = ImpulsiveParams::paper_tuned();
    let pd = ControllerSpec::Pid(PidParams {
        kp: c.kp,
        kd: c.kd,
        ..PidParams::proportional(c.kp)
    });
    let config = SimulationConfig::paper(2.0);
    for step in STEPS {
        let final_error = |spec: &ControllerSpec| {
            let run = simulate(&Plant::paper(), spec, &[step], &config).unwrap();
            (step - run.position.last().unwrap(), run.region)
        };
        let (stalled, _) = final_error(&pd);
        assert!(stalled.abs() > 1e-3, "step {step}: PD alone {stalled}");
        let (error, region) = final_error(&ControllerSpec::Impulsive(c));
        assert!(error.abs() <= 1e-3, "step {step}: {error}");
        assert!(region.contains(&1), "step {step}: no pulse");
    }
}
