//! Tests of the GMS options against their closed forms: the position field (random texture
//! and the screw's periodic part), dwell stiction and the constant-rate lag law; and the
//! defaults (no field, no dwell, Lampaert's law) bit-identical to the uniform model.

use super::adaptive::AdaptiveGmsStepper;
use super::*;
use crate::config::{SimulationConfig, Stepper};
use crate::controller::{ControllerSpec, PprParams};
use crate::friction::{DwellStiction, Friction, FrictionVariation, LagLaw};
use crate::plant::Plant;
use std::f64::consts::TAU;

fn periodic(amplitude: f64, phase: f64, start: f64) -> FrictionVariation {
    FrictionVariation {
        periodic_amplitude: amplitude,
        periodic_phase: phase,
        start_position: start,
        ..FrictionVariation::none()
    }
}

fn modulated(model: Gms, plant: &Plant) -> GmsStepper<crate::friction::Modulated> {
    model.validate().unwrap();
    let md = model.modulation(plant.screw_ratio).unwrap();
    GmsStepper::with_modulation(Motor::new(plant), model, md, 10e-6)
}

#[test]
fn periodic_levels_are_their_closed_form_with_the_screws_period_and_mean_one() {
    let plant = Plant::paper();
    let (a, phase, start) = (0.05, 1.0, 0.7);
    let model = Gms {
        variation: Some(periodic(a, phase, start)),
        ..Gms::paper()
    };
    let s = modulated(model, &plant);
    let g = plant.screw_ratio;
    let nominal = Levels::paper();
    for y in [0.0, 1.0, 2.0, 3.3, -5.1, 40.0] {
        let l = s.levels_at((y - start) / g);
        let p = 1.0 + a * (TAU * y / 4.0 + phase).cos();
        let close = |got: f64, want: f64| (got / want - 1.0).abs() < 1e-13;
        assert!(
            close(l.static_forward, nominal.static_forward * p),
            "{y}: {l:?}"
        );
        assert!(close(l.static_backward, nominal.static_backward * p), "{y}");
        assert!(close(l.coulomb_forward, nominal.coulomb_forward * p), "{y}");
        assert!(
            close(l.coulomb_backward, nominal.coulomb_backward * p),
            "{y}"
        );
    }
    // the peak at y = -phase P / (2 pi) (mod P), the trough half a period on
    let peak = -phase * 4.0 / TAU + 4.0;
    let top = s.levels_at((peak - start) / g).static_forward;
    assert!(
        (top / (nominal.static_forward * (1.0 + a)) - 1.0).abs() < 1e-14,
        "{top}"
    );
    let low = s.levels_at((peak + 2.0 - start) / g).static_forward;
    assert!(
        (low / (nominal.static_forward * (1.0 - a)) - 1.0).abs() < 1e-14,
        "{low}"
    );
    // period 4 mm and mean 1 over a period (equally spaced samples: exact for a cosine)
    let samples = 1000;
    let mut mean = 0.0;
    for k in 0..samples {
        let y = 0.3 + 4.0 * k as f64 / samples as f64;
        let here = s.levels_at((y - start) / g).static_forward;
        let next = s.levels_at((y + 4.0 - start) / g).static_forward;
        assert!((here - next).abs() < 1e-14, "{y}: {here} {next}");
        mean += here / 0.44 / samples as f64;
    }
    assert!((mean - 1.0).abs() < 1e-14, "{mean}");
}

#[test]
fn texture_and_periodic_part_multiply_and_keep_coulomb_below_static() {
    let plant = Plant::paper();
    let v = FrictionVariation {
        static_amplitude: 0.1,
        coulomb_amplitude: 0.2,
        periodic_amplitude: 0.04,
        seed: 9,
        ..FrictionVariation::none()
    };
    let s = modulated(
        Gms {
            variation: Some(v),
            ..Gms::paper()
        },
        &plant,
    );
    let [fs, fc, _] = v.fields();
    let (lowest_forward, lowest_backward) = Gms {
        variation: Some(v),
        ..Gms::paper()
    }
    .lowest_coulomb();
    let mut texture_mean = 0.0;
    let n = 20_000;
    for k in 0..n {
        let angle = k as f64 * 0.05 / plant.screw_ratio;
        let y = plant.screw_ratio * angle;
        let l = s.levels_at(angle);
        let p = v.periodic_factor(y);
        let ts = 0.44 * ((1.0 + 0.1 * fs.value(y)).max(0.1) * p);
        let tc = (0.20 * ((1.0 + 0.2 * fc.value(y)).max(0.1) * p)).min(ts);
        assert_eq!(l.static_forward, ts, "{y}");
        assert_eq!(l.coulomb_forward, tc, "{y}");
        assert!(l.coulomb_backward <= l.static_backward);
        assert!(l.coulomb_forward >= lowest_forward && l.coulomb_backward >= lowest_backward);
        texture_mean += fs.value(y) / n as f64;
    }
    // the texture's spatial mean over 1 m of travel (l = 0.1 mm): about 0
    assert!(texture_mean.abs() < 0.05, "{texture_mean}");
}

/// Every element slipping forward at `speed` (far above `v_s`: `|s(v)| = T_c` exactly) on a
/// table of inertia 1e9 N m s^2 (its speed held); the element forces after `t` s on the
/// fixed 10 us step (`tolerance` `None`) or the adaptive one at that step tolerance (mm).
fn relaxed_forces(model: Gms, speed: f64, t: f64, tolerance: Option<f64>) -> [f64; MAX_ELEMENTS] {
    let plant = Plant {
        inertia: 1e9,
        ..Plant::paper()
    };
    model.validate().unwrap();
    let set = |c: &mut GmsStepper| {
        c.x[SPEED] = speed;
        c.slip[..c.n].fill(1.0);
    };
    if let Some(tolerance) = tolerance {
        let mut s = AdaptiveGmsStepper::new(
            Motor::new(&plant),
            model,
            tolerance,
            plant.screw_ratio,
            1e-3,
            10e-6,
        );
        set(s.contact_mut());
        s.advance(0.0, (t / 10e-6).round() as usize);
        s.contact().force
    } else {
        let mut s = GmsStepper::new(Motor::new(&plant), model, 10e-6);
        set(&mut s);
        s.advance(0.0, (t / 10e-6).round() as usize);
        s.force
    }
}

#[test]
fn constant_rate_relaxation_is_its_exponential_with_the_table_speed_held() {
    let constant = Gms {
        lag_law: LagLaw::ConstantRate,
        relaxation_rate: 300.0,
        ..Gms::paper()
    };
    let lampaert = Gms {
        attraction: 80.0,
        ..Gms::paper()
    };
    let t = 0.012;
    for (model, rate) in [(constant, 300.0), (lampaert, 80.0 / 0.20)] {
        let alpha = model.alphas();
        // F_i(t) = alpha_i T_c (1 - e^(-rate t)) from F_i(0) = 0; the worst relative error
        let off = |tolerance: Option<f64>| {
            let f = relaxed_forces(model, 0.5, t, tolerance);
            (0..4)
                .map(|i| {
                    let closed = alpha[i] * 0.20 * (1.0 - (-rate * t).exp());
                    (f[i] - closed).abs() / (alpha[i] * 0.20)
                })
                .fold(0.0, f64::max)
        };
        // the fixed step relaxes by the exact exponential
        let fixed = off(None);
        assert!(fixed < 1e-9, "{:?} fixed: {fixed:e}", model.lag_law);
        // the adaptive step (RODAS3 with the forces in the state) converges to it with the
        // step tolerance: the force error, as the deflection of the contact's springs it
        // leaves once the element sticks (`dF / K_s`, on the screw), within the tolerance
        let plant = Plant::paper();
        let stiffness = model.stiffness_forward.min(model.stiffness_backward);
        let mut last = f64::INFINITY;
        for tolerance in [1e-7, 1e-9, 1e-11] {
            let error = off(Some(tolerance));
            let deflection = error * alpha[0] * 0.20 / stiffness * plant.screw_ratio;
            println!(
                "{:?} adaptive {tolerance:e} mm: relative {error:e}, {deflection:e} mm",
                model.lag_law
            );
            assert!(
                deflection < tolerance,
                "{:?} {tolerance:e}: {deflection:e} mm",
                model.lag_law
            );
            assert!(
                error < 0.2 * last,
                "{:?} {tolerance:e}: {error:e} vs {last:e}",
                model.lag_law
            );
            last = error;
        }
    }
}

fn run(friction: Gms, stepper: Stepper) -> crate::Trajectory {
    let plant = Plant {
        friction: Friction::Gms(friction),
        ..Plant::paper()
    };
    let config = SimulationConfig {
        stepper,
        ..SimulationConfig::paper(0.3)
    };
    let reference = vec![0.05; 76];
    crate::simulate(
        &plant,
        &ControllerSpec::Ppr(PprParams::paper()),
        &reference,
        &config,
    )
    .unwrap()
}

fn bits(t: &crate::Trajectory) -> Vec<u64> {
    t.position
        .iter()
        .chain(&t.friction_torque)
        .chain(&t.speed)
        .map(|x| x.to_bits())
        .collect()
}

#[test]
fn zero_amplitudes_zero_gain_and_the_default_law_are_the_uniform_model_bit_for_bit() {
    let base = Gms {
        attraction: 80.0,
        element_law: ElementLaw::EqualForce,
        ..Gms::paper()
    };
    let neutral = [
        Gms {
            variation: Some(FrictionVariation {
                start_position: 1.3,
                seed: 4,
                ..FrictionVariation::none()
            }),
            ..base
        },
        Gms {
            dwell: Some(DwellStiction {
                gain: 0.0,
                time_constant: 0.2,
                stuck_speed: 1e-3,
                initial_dwell: 0.5,
            }),
            ..base
        },
        Gms {
            lag_law: LagLaw::Lampaert,
            relaxation_rate: 17.0,
            ..base
        },
    ];
    for stepper in [Stepper::Adaptive, Stepper::FixedStep] {
        let reference = bits(&run(base, stepper));
        for model in neutral {
            assert_eq!(
                bits(&run(model, stepper)),
                reference,
                "{stepper:?} {model:?}"
            );
        }
        // and each option, switched on, changes the run
        let on = [
            Gms {
                variation: Some(periodic(0.05, 0.0, 0.0)),
                ..base
            },
            Gms {
                dwell: Some(DwellStiction {
                    gain: 0.3,
                    ..neutral[1].dwell.unwrap()
                }),
                ..base
            },
            Gms {
                lag_law: LagLaw::ConstantRate,
                ..base
            },
        ];
        for model in on {
            assert_ne!(
                bits(&run(model, stepper)),
                reference,
                "{stepper:?} {model:?}"
            );
        }
    }
}

/// The friction peak of a slow forward torque ramp to 1.6 T_s on the adaptive stepper before
/// the table has moved 20 um (the breakaway; afterwards it slides along the field), N m, and
/// the dwell time at the ramp's end.
fn ramp_peak(model: Gms) -> (f64, f64, f64) {
    let plant = Plant::paper();
    model.validate().unwrap();
    let md = model.modulation(plant.screw_ratio);
    let u_top = 1.6 * model.levels.static_forward / plant.torque_per_volt();
    let blocks = 2000;
    let (mut peak, mut at): (f64, f64) = (0.0, 0.0);
    let mut drive = |s: &mut dyn FnMut(f64) -> (f64, f64)| {
        for k in 0..=blocks {
            let (friction, angle) = s(u_top * k as f64 / blocks as f64);
            if angle * plant.screw_ratio < 0.02 && friction > peak {
                (peak, at) = (friction, angle * plant.screw_ratio);
            }
        }
    };
    let config = SimulationConfig {
        step_tolerance: 1e-6,
        substep: 10e-6,
        ..SimulationConfig::paper(1.0)
    };
    let g = plant.screw_ratio;
    match md {
        None => {
            let mut s = AdaptiveGmsStepper::for_run(Motor::new(&plant), model, &config, g);
            drive(&mut |u| {
                s.advance(u, 100);
                let c = s.contact();
                (c.forces().iter().sum::<f64>(), c.state()[ANGLE])
            });
            (peak, at, 0.0)
        }
        Some(md) => {
            let mut s = AdaptiveGmsStepper::for_run_with(Motor::new(&plant), model, md, &config, g);
            drive(&mut |u| {
                s.advance(u, 100);
                let c = s.contact();
                (c.forces().iter().sum::<f64>(), c.state()[ANGLE])
            });
            (peak, at, s.contact().modulation().dwell_time())
        }
    }
}

#[test]
fn breakaway_follows_the_level_at_the_start_position_and_the_dwell_rise() {
    // v_s large: s(v) = T_s at the crawl speeds, the peak is the local T_s
    let model = Gms {
        stribeck_velocity: 10.0,
        ..Gms::paper()
    };
    let (nominal, _, _) = ramp_peak(model);
    assert!((nominal / 0.44 - 1.0).abs() < 1e-3, "{nominal}");
    for start in [0.0, 1.0, 2.5] {
        let v = periodic(0.08, 0.5, start);
        let (peak, at, _) = ramp_peak(Gms {
            variation: Some(v),
            ..model
        });
        // the peak is the local T_s where it is reached, as the nominal peak is T_s (both
        // to the ramp's dynamic overshoot)
        let expected = 0.44 * v.periodic_factor(start + at);
        assert!(
            (peak / expected - 1.0).abs() < 1e-3,
            "{start}: {peak} vs {expected}"
        );
        assert!(
            (v.periodic_factor(start) - 1.0).abs() > 0.01,
            "{start}: a visible factor"
        );
    }
    // a long dwell before the ramp: T_s (1 + gain tau / (tau + tc)) with tau = 1e3 s (the
    // ramp's presliding creeps at about 5e-3 rad/s: stuck below 0.05 rad/s)
    let law = DwellStiction {
        gain: 0.3,
        time_constant: 0.5,
        stuck_speed: 0.05,
        initial_dwell: 1e3,
    };
    let (peak, _, dwell) = ramp_peak(Gms {
        dwell: Some(law),
        ..model
    });
    let expected = 0.44 * law.factor(1e3);
    assert!((peak / expected - 1.0).abs() < 1e-3, "{peak} vs {expected}");
    // the table slid at the end of the ramp: the dwell time was reset
    assert!(dwell < 0.2, "{dwell}");
}

#[test]
fn the_dwell_time_is_the_time_at_rest_and_raises_the_static_levels_exactly() {
    let plant = Plant::paper();
    let law = DwellStiction {
        gain: 0.3,
        time_constant: 0.5,
        stuck_speed: 1e-3,
        initial_dwell: 0.1,
    };
    let model = Gms {
        dwell: Some(law),
        ..Gms::paper()
    };
    let mut s = modulated(model, &plant);
    s.advance(0.0, 25_000); // 0.25 s at rest
    let tau = s.modulation().dwell_time();
    assert!((tau - 0.35).abs() < 1e-9, "{tau}");
    let l = s.levels_at(0.0);
    let nominal = Levels::paper();
    assert_eq!(l.static_forward, nominal.static_forward * law.factor(tau));
    assert_eq!(l.static_backward, nominal.static_backward * law.factor(tau));
    assert_eq!(l.coulomb_forward, nominal.coulomb_forward);
}

#[test]
fn bad_options_are_refused_by_name() {
    let p = Gms::paper();
    let cases = [
        (
            Gms {
                variation: Some(FrictionVariation {
                    stiffness_amplitude: 0.1,
                    ..FrictionVariation::none()
                }),
                ..p
            },
            "plant.friction.variation.stiffness_amplitude",
        ),
        (
            Gms {
                variation: Some(FrictionVariation {
                    period: 0.0,
                    ..FrictionVariation::none()
                }),
                ..p
            },
            "plant.friction.variation.period",
        ),
        (
            Gms {
                variation: Some(periodic(1.0, 0.0, 0.0)),
                ..p
            },
            "plant.friction.variation.periodic_amplitude",
        ),
        (
            Gms {
                variation: Some(periodic(0.1, 7.0, 0.0)),
                ..p
            },
            "plant.friction.variation.periodic_phase",
        ),
        (
            Gms {
                dwell: Some(DwellStiction {
                    gain: -0.1,
                    time_constant: 1.0,
                    stuck_speed: 1e-3,
                    initial_dwell: 0.0,
                }),
                ..p
            },
            "plant.friction.dwell.gain",
        ),
        (
            Gms {
                relaxation_rate: 0.0,
                ..p
            },
            "plant.friction.relaxation_rate",
        ),
    ];
    for (model, name) in cases {
        let err = model.validate().unwrap_err();
        assert_eq!(err.parameter(), name, "{err}");
    }
}
