//! The ripple's closed forms: its torque and stiffness at chosen angles; on a frictionless
//! plant (friction none, or Coulomb at zero) its static equilibrium under a constant command
//! and its small-oscillation frequency, on every stepper that runs the plant; zero amplitude
//! bit-identical to no ripple.

use super::*;
use crate::config::{SimulationConfig, Stepper};
use crate::controller::ControllerSpec;
use crate::friction::{Coulomb, Friction, Levels};
use crate::simulation::simulate;
use crate::trajectory::Trajectory;
use std::f64::consts::{PI, TAU};

fn rippled(amplitude: f64, slots: f64, phase: f64) -> Plant {
    Plant {
        ripple_amplitude: amplitude,
        ripple_period: TAU / slots,
        ripple_phase: phase,
        ..Plant::paper()
    }
}

#[test]
fn the_torque_at_chosen_angles_is_the_closed_form() {
    let r = Ripple::new(&rippled(0.03, 24.0, 0.0));
    let p = TAU / 24.0;
    // a quarter period: the peak; half: zero; three quarters: the trough
    assert!((r.torque(0.25 * p) - 0.03).abs() < 1e-16);
    assert!(r.torque(0.5 * p).abs() < 1e-16);
    assert!((r.torque(0.75 * p) + 0.03).abs() < 1e-16);
    assert!(r.torque(0.0).abs() < 1e-17);
    let shifted = Ripple::new(&rippled(0.03, 24.0, PI / 2.0));
    assert!((shifted.torque(0.0) - 0.03).abs() < 1e-16);
    for i in -500..500 {
        let theta = i as f64 * 0.0137 + 3.0;
        for (a, slots, phase) in [(0.03, 24.0, 0.4), (-0.1, 7.0, -2.0), (0.5, 1.0, 10.0)] {
            let r = Ripple::new(&rippled(a, slots, phase));
            let arg = TAU * theta / (TAU / slots) + phase;
            let t = a * arg.sin();
            let k = a * slots * arg.cos();
            assert!(
                (r.torque(theta) - t).abs() <= 1e-13 * a.abs(),
                "{theta} {a}"
            );
            assert!((r.stiffness(theta) - k).abs() <= 1e-12 * (a * slots).abs());
        }
    }
}

#[test]
fn the_stiffness_is_the_derivative_of_the_torque() {
    let r = Ripple::new(&rippled(0.05, 36.0, 0.3));
    for i in 0..200 {
        let theta = i as f64 * 3.1e-3 - 0.2;
        let h = 1e-7;
        let fd = (r.torque(theta + h) - r.torque(theta - h)) / (2.0 * h);
        assert!((fd - r.stiffness(theta)).abs() < 1e-6, "{theta}");
    }
    assert_eq!(r.peak_stiffness(), 0.05 * 36.0);
}

#[test]
fn zero_amplitude_is_no_ripple() {
    assert!(!Ripple::new(&Plant::paper()).is_active());
    assert!(!Ripple::none().is_active());
    assert!(Ripple::new(&rippled(1e-3, 24.0, 0.0)).is_active());
}

/// `K_A K_T u / R`, N m: the motor torque at standstill under `u` V (the current settled).
fn stall_torque(plant: &Plant, u: f64) -> f64 {
    plant.amplifier_gain * plant.torque_constant * u / plant.resistance
}

/// The frictionless models of the closed forms, with the steppers that run them.
fn frictionless() -> Vec<(&'static str, Friction, Vec<Stepper>)> {
    let zero = Levels {
        coulomb_forward: 0.0,
        coulomb_backward: 0.0,
        static_forward: 0.0,
        static_backward: 0.0,
    };
    vec![
        (
            "none",
            Friction::None,
            vec![Stepper::FixedStep, Stepper::Adaptive, Stepper::Split],
        ),
        (
            "coulomb at zero",
            Friction::Coulomb(Coulomb {
                levels: zero,
                ..Coulomb::paper()
            }),
            vec![Stepper::FixedStep],
        ),
    ]
}

fn open_loop(plant: &Plant, u: f64, duration: f64, rate: f64, stepper: Stepper) -> Trajectory {
    let config = SimulationConfig {
        sample_rate: rate,
        stepper,
        ..SimulationConfig::paper(duration)
    };
    simulate(plant, &ControllerSpec::OpenLoop(vec![u]), &[0.0], &config).unwrap()
}

#[test]
fn a_constant_command_rests_where_the_ripple_balances_the_motor() {
    // phi = pi: T_r = -A sin(2 pi theta / p), a restoring well at theta = 0; the motor's
    // K_A K_T u / R moves the rest to theta* = p asin(T_m / A) / (2 pi)
    let (a, slots) = (0.05, 24.0);
    for (name, friction, steppers) in frictionless() {
        for stepper in steppers {
            for u in [3e-3, -2e-3] {
                let plant = Plant {
                    friction,
                    ripple_amplitude: a,
                    ripple_period: TAU / slots,
                    ripple_phase: PI,
                    ..Plant::paper()
                };
                let rest = (stall_torque(&plant, u) / a).asin() / slots;
                let want = plant.screw_ratio * rest;
                let out = open_loop(&plant, u, 4.0, 250.0, stepper);
                let got = *out.position.last().unwrap();
                assert!(
                    (got - want).abs() <= 1e-6 * want.abs(),
                    "{name} {stepper:?} u={u}: {got} mm, closed form {want} mm"
                );
                assert!(out.speed.last().unwrap().abs() < 1e-6);
            }
        }
    }
}

#[test]
fn undamped_the_ripple_well_oscillates_at_its_small_oscillation_frequency() {
    // no damping, no back EMF: J theta'' = T_m + T_r(theta); about theta* the stiffness is
    // A (2 pi / p) cos(2 pi theta* / p), omega_0 = sqrt(stiffness / J)
    let (a, slots) = (0.05, 24.0);
    for (name, friction, steppers) in frictionless() {
        for stepper in steppers {
            let plant = Plant {
                friction,
                damping_forward: 0.0,
                damping_backward: 0.0,
                back_emf_constant: 0.0,
                ripple_amplitude: a,
                ripple_period: TAU / slots,
                ripple_phase: PI,
                ..Plant::paper()
            };
            let u = 1e-4; // T_m / A = 0.02: a small swing about theta*
            let phase = (stall_torque(&plant, u) / a).asin();
            let rest = plant.screw_ratio * phase / slots;
            let omega0 = (a * slots * phase.cos() / plant.inertia).sqrt();
            if stepper == Stepper::Split {
                // the split step's explicit mechanics is anti-damped: without damping it
                // refuses the ripple's spring, naming the bound
                let config = SimulationConfig {
                    stepper,
                    ..SimulationConfig::paper(0.1)
                };
                let open = ControllerSpec::OpenLoop(vec![u]);
                let err = simulate(&plant, &open, &[0.0], &config).unwrap_err();
                assert_eq!(err.parameter(), "plant.friction.bristle_damping", "{err}");
                continue;
            }
            let out = open_loop(&plant, u, 3.0, 1000.0, stepper);
            // upward crossings of the rest position, linearly interpolated
            let e: Vec<f64> = out.position.iter().map(|y| y - rest).collect();
            let crossings: Vec<f64> = (1..e.len())
                .filter(|&k| e[k - 1] < 0.0 && e[k] >= 0.0)
                .map(|k| out.time[k - 1] + 1e-3 * e[k - 1] / (e[k - 1] - e[k]))
                .collect();
            assert!(crossings.len() >= 10, "{name} {stepper:?}: {crossings:?}");
            let periods = (crossings.len() - 1) as f64;
            let period = (crossings.last().unwrap() - crossings[0]) / periods;
            let measured = TAU / period;
            assert!(
                (measured - omega0).abs() <= 5e-4 * omega0,
                "{name} {stepper:?}: {measured} rad/s, closed form {omega0} rad/s"
            );
        }
    }
}

#[test]
fn zero_amplitude_gives_the_bits_of_no_ripple_on_every_stepper() {
    use crate::friction::{Gms, LuGre, StictionSpring};
    let pid = ControllerSpec::Pid(crate::controller::PidParams::proportional(2.0));
    for (friction, steppers) in [
        (
            Friction::LuGre(LuGre::paper()),
            vec![Stepper::FixedStep, Stepper::Adaptive, Stepper::Split],
        ),
        (
            Friction::Gms(Gms::paper()),
            vec![Stepper::FixedStep, Stepper::Adaptive],
        ),
        (
            Friction::Coulomb(Coulomb::paper()),
            vec![Stepper::FixedStep],
        ),
        (
            Friction::StictionSpring(StictionSpring::paper()),
            vec![Stepper::FixedStep, Stepper::Exact],
        ),
    ] {
        for stepper in steppers {
            let config = SimulationConfig {
                stepper,
                ..SimulationConfig::paper(0.4)
            };
            let plain = Plant {
                friction,
                ..Plant::paper()
            };
            let zero = Plant {
                ripple_period: 0.37,
                ripple_phase: 1.3,
                ..plain
            };
            let a = simulate(&plain, &pid, &[0.05], &config).unwrap();
            let b = simulate(&zero, &pid, &[0.05], &config).unwrap();
            let bits = |t: &Trajectory| -> Vec<u64> {
                t.position
                    .iter()
                    .chain(&t.current)
                    .chain(&t.speed)
                    .map(|v| v.to_bits())
                    .collect()
            };
            assert_eq!(bits(&a), bits(&b), "{stepper:?}");
            // and a ripple changes the run
            let rippled = Plant {
                ripple_amplitude: 0.02,
                ..zero
            };
            if stepper != Stepper::Exact {
                let c = simulate(&rippled, &pid, &[0.05], &config).unwrap();
                assert_ne!(a.position, c.position, "{stepper:?}");
            }
        }
    }
}

#[test]
fn bad_ripple_fields_are_refused_by_name() {
    for (field, plant) in [
        (
            "plant.ripple_amplitude",
            Plant {
                ripple_amplitude: f64::NAN,
                ..Plant::paper()
            },
        ),
        (
            "plant.ripple_amplitude",
            Plant {
                ripple_amplitude: f64::INFINITY,
                ..Plant::paper()
            },
        ),
        (
            "plant.ripple_period",
            Plant {
                ripple_period: 0.0,
                ..Plant::paper()
            },
        ),
        (
            "plant.ripple_period",
            Plant {
                ripple_period: -1.0,
                ..Plant::paper()
            },
        ),
        (
            "plant.ripple_period",
            Plant {
                ripple_period: f64::INFINITY,
                ..Plant::paper()
            },
        ),
        (
            "plant.ripple_phase",
            Plant {
                ripple_phase: f64::NAN,
                ..Plant::paper()
            },
        ),
        (
            "plant.command_resolution",
            Plant {
                command_resolution: -1e-3,
                ..Plant::paper()
            },
        ),
        (
            "plant.command_resolution",
            Plant {
                command_resolution: f64::INFINITY,
                ..Plant::paper()
            },
        ),
    ] {
        let err = plant.validate().unwrap_err();
        assert_eq!(err.parameter(), field, "{err}");
    }
}
