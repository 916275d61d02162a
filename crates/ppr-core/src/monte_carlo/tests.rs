//! Tests of whole sweeps: determinism across threads and ranges, statuses, grid order.

use super::*;
use crate::controller::PprParams;
use std::sync::atomic::AtomicBool;

/// A short sweep: 0.2 s PPR steps with inertia and pulse level drawn, a 2 x 2 grid.
pub(super) fn spec() -> SweepSpec {
    SweepSpec {
        plant: Plant::paper(),
        controller: ControllerSpec::Ppr(PprParams::paper()),
        reference: 0.1,
        config: SimulationConfig {
            substep: 40e-6,
            ..SimulationConfig::paper(0.2)
        },
        tolerance: 1e-3,
        stuck_band: crate::metrics::StuckBand::paper(),
        seed: 11,
        varied: vec![
            (
                "plant.inertia".into(),
                Distribution::Truncated {
                    inner: Box::new(Distribution::Normal {
                        mean: 2.02e-3,
                        std: 2e-4,
                    }),
                    low: 1e-3,
                    high: 3e-3,
                },
            ),
            (
                "controller.pulse_level".into(),
                Distribution::Uniform {
                    low: 0.05,
                    high: 0.2,
                },
            ),
        ],
        grid: vec![
            ("reference".into(), vec![0.05, 0.1]),
            ("controller.kp".into(), vec![1.0, 2.0]),
        ],
    }
}

pub(super) fn run(spec: &SweepSpec, start: u64, stop: u64, threads: Option<usize>) -> SweepTable {
    run_range(spec, start, stop, threads, &AtomicBool::new(false)).unwrap()
}

/// Bitwise equality (NaN equals NaN of the same bits).
fn assert_identical(a: &SweepTable, b: &SweepTable) {
    let bits = |v: &Vec<f64>| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(a.trial, b.trial);
    assert_eq!(a.status, b.status);
    assert_eq!(a.values.len(), b.values.len());
    for ((pa, va), (pb, vb)) in a.values.iter().zip(&b.values) {
        assert_eq!(pa, pb);
        assert_eq!(bits(va), bits(vb), "{pa}");
    }
    for ((name, ca), (_, cb)) in a.real_columns().into_iter().zip(b.real_columns()) {
        assert_eq!(bits(ca), bits(cb), "{name}");
    }
    assert_eq!(a.count_columns(), b.count_columns());
}

#[test]
fn tables_are_bit_identical_across_threads_and_ranges() {
    let s = spec();
    let one = run(&s, 0, 8, Some(1));
    let two = run(&s, 0, 8, Some(2));
    assert_identical(&one, &two);
    let mut halves = run(&s, 0, 3, Some(2));
    halves.append(run(&s, 3, 8, None));
    assert_identical(&one, &halves);
    assert_eq!(one.len(), 8);
    assert!(
        one.status.iter().all(|s| *s == STATUS_OK),
        "{:?}",
        one.status
    );
    assert!(one.settling_time.iter().any(|t| t.is_finite()));
    // a trial depends on (seed, i, spec) only: a range starting elsewhere agrees
    let late = run(&s, 5, 6, Some(1));
    assert_eq!(late.trial, vec![5]);
    assert_eq!(
        late.settling_time[0].to_bits(),
        one.settling_time[5].to_bits()
    );
    assert_eq!(late.values[2].1[0], one.values[2].1[5]);
}

#[test]
fn the_grid_is_row_major_and_draws_follow_the_seed() {
    let s = spec();
    let t = run(&s, 0, 5, Some(2));
    assert_eq!(t.values[0].0, "reference");
    assert_eq!(t.values[0].1, vec![0.05, 0.05, 0.1, 0.1, 0.05]);
    assert_eq!(t.values[1].0, "controller.kp");
    assert_eq!(t.values[1].1, vec![1.0, 2.0, 1.0, 2.0, 1.0]);
    let inertia = &t.values[2].1;
    assert!(inertia.iter().all(|j| (1e-3..=3e-3).contains(j)));
    assert_ne!(inertia[0], inertia[1]);
    // the table's values are the replay's
    for i in 0..5 {
        let replay = trial_values(&s, i).unwrap();
        let names: Vec<&str> = replay.iter().map(|(p, _)| p.as_str()).collect();
        assert_eq!(
            names,
            [
                "reference",
                "controller.kp",
                "plant.inertia",
                "controller.pulse_level"
            ]
        );
        for (k, (_, v)) in replay.iter().enumerate() {
            assert_eq!(*v, t.values[k].1[i as usize]);
        }
    }
    let other = SweepSpec { seed: 12, ..spec() };
    assert_ne!(
        trial_values(&other, 0).unwrap()[2],
        trial_values(&s, 0).unwrap()[2]
    );
}

#[test]
fn invalid_draws_and_hopeless_truncations_get_their_status() {
    let mut s = spec();
    s.grid.clear();
    s.varied = vec![
        (
            "plant.inertia".into(),
            Distribution::Normal {
                mean: 0.0,
                std: 1e-3,
            },
        ),
        (
            "controller.kp".into(),
            Distribution::Truncated {
                inner: Box::new(Distribution::Normal {
                    mean: 0.0,
                    std: 1.0,
                }),
                low: 9.0,
                high: 10.0,
            },
        ),
    ];
    let t = run(&s, 0, 6, Some(2));
    assert!(t.status.iter().all(|s| *s == STATUS_GAVE_UP));
    assert!(t.values[1].1.iter().all(|v| v.is_nan()));
    s.varied.pop();
    let t = run(&s, 0, 12, Some(2));
    for (k, j) in t.values[0].1.iter().enumerate() {
        let expected = if *j > 0.0 { STATUS_OK } else { STATUS_INVALID };
        assert_eq!(t.status[k], expected, "inertia {j}");
        assert_eq!(t.settling_time[k].is_nan() && t.peak[k].is_nan(), *j <= 0.0);
        if *j <= 0.0 {
            assert_eq!(t.region_samples[0][k], 0);
        }
    }
    assert!(t.status.contains(&STATUS_OK) && t.status.contains(&STATUS_INVALID));
}

#[test]
fn bad_specs_are_rejected_before_any_trial() {
    let unknown = SweepSpec {
        varied: vec![("plant.mass".into(), Distribution::Fixed(1.0))],
        ..spec()
    };
    let err = unknown.validate().unwrap_err();
    assert_eq!(err.parameter(), r#"vary["plant.mass"]"#);
    assert!(err.to_string().contains("plant.inertia"), "{err}");
    assert!(err.to_string().contains("controller.ramp_slope"), "{err}");

    let bad_std = SweepSpec {
        varied: vec![(
            "plant.inertia".into(),
            Distribution::Normal {
                mean: 1.0,
                std: -1.0,
            },
        )],
        ..spec()
    };
    let err = run_range(&bad_std, 0, 1, Some(1), &AtomicBool::new(false)).unwrap_err();
    assert_eq!(err.parameter(), r#"vary["plant.inertia"].std"#);

    let twice = SweepSpec {
        grid: vec![("controller.pulse_level".into(), vec![0.1])],
        ..spec()
    };
    assert_eq!(
        twice.validate().unwrap_err().parameter(),
        r#"vary["controller.pulse_level"]"#
    );
    let empty = SweepSpec {
        grid: vec![("reference".into(), vec![])],
        ..spec()
    };
    assert_eq!(
        empty.validate().unwrap_err().parameter(),
        r#"grid["reference"]"#
    );
    let nan = SweepSpec {
        grid: vec![("reference".into(), vec![0.1, f64::NAN])],
        ..spec()
    };
    assert_eq!(
        nan.validate().unwrap_err().parameter(),
        r#"grid["reference"][1]"#
    );
    let tol = SweepSpec {
        tolerance: 0.0,
        ..spec()
    };
    assert_eq!(tol.validate().unwrap_err().parameter(), "tolerance");
    let base = SweepSpec {
        plant: Plant {
            inertia: -1.0,
            ..Plant::paper()
        },
        ..spec()
    };
    assert_eq!(base.validate().unwrap_err().parameter(), "plant.inertia");
    let err = run_range(&spec(), 0, 1, Some(0), &AtomicBool::new(false)).unwrap_err();
    assert_eq!(err.parameter(), "threads");
    let err = run_range(&spec(), 3, 1, None, &AtomicBool::new(false)).unwrap_err();
    assert_eq!(err.parameter(), "stop");
    assert!(run(&spec(), 4, 4, Some(1)).is_empty());
}

#[test]
fn a_set_cancel_flag_stops_the_sweep() {
    let err = run_range(&spec(), 0, 4, Some(2), &AtomicBool::new(true)).unwrap_err();
    assert_eq!(err, Error::Cancelled);
}

#[test]
fn sensor_noise_is_seeded_per_trial() {
    let mut s = spec();
    s.plant.sensor.noise_std = 2e-4;
    s.varied.clear();
    s.grid.clear();
    let t = run(&s, 0, 3, Some(2));
    assert_ne!(t.final_error[0].to_bits(), t.final_error[1].to_bits());
    assert_eq!(
        run(&s, 1, 2, Some(1)).final_error[0].to_bits(),
        t.final_error[1].to_bits()
    );
    assert_eq!(trial_sensor_seed(11, 1), trial_rng(11, 1).next_u64());
}

/// [`spec`] on the exact stepper with a degenerate stiction spring (`T_c = T_s`): its PPR
/// steps chatter between stick and slip and hit the cap of mode switches in some samples.
pub(super) fn exact_spec() -> SweepSpec {
    use crate::friction::{Friction, StictionSpring};
    let mut contact = StictionSpring::paper();
    contact.levels.coulomb_forward = contact.levels.static_forward;
    contact.levels.coulomb_backward = contact.levels.static_backward;
    let mut s = spec();
    s.plant.friction = Friction::StictionSpring(contact);
    s.config.stepper = crate::config::Stepper::Exact;
    s
}

/// Trial `trial` of `s` run alone by [`crate::simulation::simulate`].
pub(super) fn alone(s: &SweepSpec, trial: u64) -> crate::Trajectory {
    let mut target = s.base();
    for (path, value) in trial_values(s, trial).unwrap() {
        paths::set(&mut target, &path, value).unwrap();
    }
    let config = SimulationConfig {
        seed: trial_sensor_seed(s.seed, trial),
        ..s.config
    };
    crate::simulation::simulate(
        &target.plant,
        &target.controller,
        &[target.reference],
        &config,
    )
    .unwrap()
}

#[test]
fn exact_stepper_tables_are_bit_identical_and_count_capped_samples() {
    let s = exact_spec();
    let one = run(&s, 0, 10, Some(1));
    let mut parts = run(&s, 0, 3, Some(2));
    parts.append(run(&s, 3, 10, None));
    assert_identical(&one, &parts);
    assert!(
        one.status.iter().all(|s| *s == STATUS_OK),
        "{:?}",
        one.status
    );
    // each row is its trial run alone, capped samples included
    for trial in [0u64, 7] {
        let alone = alone(&s, trial);
        let k = trial as usize;
        assert!(alone.capped_samples > 0);
        assert_eq!(u64::from(one.capped_samples[k]), alone.capped_samples);
        let m = alone.step_metrics(s.tolerance, s.stuck_band).unwrap();
        assert_eq!(one.final_error[k].to_bits(), m.final_error.to_bits());
        assert_eq!(one.peak[k].to_bits(), m.peak.to_bits());
    }
    // the fixed step never caps
    assert!(
        run(&spec(), 0, 4, Some(2))
            .capped_samples
            .iter()
            .all(|c| *c == 0)
    );
}

#[test]
fn the_exact_stepper_refuses_other_friction_models_before_any_trial() {
    let mut s = exact_spec();
    s.plant.friction = crate::friction::Friction::LuGre(crate::friction::LuGre::paper());
    let err = run_range(&s, 0, 1, Some(1), &AtomicBool::new(false)).unwrap_err();
    assert_eq!(err.parameter(), "stepper");
    assert!(err.to_string().contains("StictionSpring"), "{err}");
}

/// Trials 0..6 of `s` on one thread, on two and in two parts: bit-identical, every status ok.
fn identical_across_threads_and_chunks(s: &SweepSpec) -> SweepTable {
    let one = run(s, 0, 6, Some(1));
    assert_identical(&one, &run(s, 0, 6, Some(2)));
    let mut parts = run(s, 0, 2, Some(2));
    parts.append(run(s, 2, 6, None));
    assert_identical(&one, &parts);
    assert!(
        one.status.iter().all(|s| *s == STATUS_OK),
        "{:?}",
        one.status
    );
    one
}

#[test]
fn adaptive_gms_tables_are_bit_identical_across_threads_and_equal_single_runs() {
    use crate::friction::{Friction, Gms};
    let mut s = spec();
    s.plant.friction = Friction::Gms(Gms::paper());
    s.config.stepper = crate::config::Stepper::Adaptive;
    let one = identical_across_threads_and_chunks(&s);
    for trial in [0u64, 5] {
        let alone = alone(&s, trial);
        let k = trial as usize;
        assert!(alone.steps > 0);
        let m = alone.step_metrics(s.tolerance, s.stuck_band).unwrap();
        assert_eq!(one.final_error[k].to_bits(), m.final_error.to_bits());
        assert_eq!(one.peak[k].to_bits(), m.peak.to_bits());
    }
}

#[test]
fn gms_field_dwell_and_lag_law_sweeps_are_bit_identical_across_threads() {
    use crate::friction::{DwellStiction, Friction, FrictionVariation, Gms, LagLaw};
    let mut s = spec();
    s.plant.friction = Friction::Gms(Gms {
        variation: Some(FrictionVariation {
            static_amplitude: 0.05,
            coulomb_amplitude: 0.05,
            periodic_amplitude: 0.03,
            ..FrictionVariation::none()
        }),
        dwell: Some(DwellStiction {
            gain: 0.2,
            time_constant: 0.3,
            stuck_speed: 1e-3,
            initial_dwell: 1.0,
        }),
        lag_law: LagLaw::ConstantRate,
        ..Gms::paper()
    });
    s.config.stepper = crate::config::Stepper::Adaptive;
    s.varied = vec![
        (
            "plant.friction.variation.periodic_amplitude".into(),
            Distribution::Uniform {
                low: 0.0,
                high: 0.1,
            },
        ),
        (
            "plant.friction.variation.periodic_phase".into(),
            Distribution::Uniform {
                low: 0.0,
                high: 6.0,
            },
        ),
        (
            "plant.friction.variation.start_position".into(),
            Distribution::Uniform {
                low: 0.0,
                high: 4.0,
            },
        ),
        (
            "plant.friction.relaxation_rate".into(),
            Distribution::Uniform {
                low: 150.0,
                high: 450.0,
            },
        ),
        (
            "plant.friction.dwell.gain".into(),
            Distribution::Uniform {
                low: 0.0,
                high: 0.3,
            },
        ),
    ];
    let one = identical_across_threads_and_chunks(&s);
    // the varied fields move the results: the trials differ
    let finals: Vec<u64> = one.final_error.iter().map(|x| x.to_bits()).collect();
    assert!(finals.windows(2).any(|w| w[0] != w[1]), "{finals:?}");
    for trial in [0u64, 3] {
        let alone = alone(&s, trial);
        let m = alone.step_metrics(s.tolerance, s.stuck_band).unwrap();
        let k = trial as usize;
        assert_eq!(one.final_error[k].to_bits(), m.final_error.to_bits());
        assert_eq!(one.peak[k].to_bits(), m.peak.to_bits());
    }
}

#[test]
fn adaptive_lane_sweeps_are_bit_identical_across_threads_and_chunks_and_equal_single_runs() {
    // the default stepper on uniform LuGre: the adaptive lanes, in groups of 32 trials
    let s = spec();
    assert_eq!(
        s.config.stepper.resolve(&s.plant.friction),
        crate::config::Stepper::Adaptive
    );
    let n = 70;
    let one = run(&s, 0, n, Some(1));
    assert_identical(&one, &run(&s, 0, n, Some(2)));
    let mut parts = run(&s, 0, 13, Some(2));
    parts.append(run(&s, 13, 47, Some(1)));
    parts.append(run(&s, 47, n, None));
    assert_identical(&one, &parts);
    assert!(one.status.iter().all(|s| *s == STATUS_OK));
    for trial in [0u64, 31, 32, 45, 69] {
        let alone = alone(&s, trial);
        let k = trial as usize;
        let m = alone.step_metrics(s.tolerance, s.stuck_band).unwrap();
        assert_eq!(one.final_error[k].to_bits(), m.final_error.to_bits());
        assert_eq!(one.peak[k].to_bits(), m.peak.to_bits());
        assert_eq!(one.settling_time[k].to_bits(), m.settling_time.to_bits());
        assert_eq!(one.pulse_count[k] as usize, m.pulse_count);
    }
}
