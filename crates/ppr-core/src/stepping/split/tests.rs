use super::*;
use crate::config::SimulationConfig;
use crate::config::Stepper;
use crate::controller::{ControllerSpec, PidParams, PprParams};
use crate::friction::{Coulomb, DwellStiction, FrictionVariation, LuGre};
use crate::simulation::simulate;
use crate::stepping::BristleStepper;

/// Drives the axis open loop with `+-0.2 V` reversals every 40 ms (10 segments, 4 ms
/// samples) at sub-step `h`; returns the motor angle, rad, at every 4 ms.
fn reversals<S: PlantStepper>(mut stepper: S, h: f64) -> (S, Vec<f64>) {
    let per_sample = (4e-3 / h).round() as usize;
    let mut angles = Vec::new();
    for k in 0..100 {
        let u = if (k / 10) % 2 == 0 { 0.2 } else { -0.2 };
        stepper.advance(u, per_sample);
        angles.push(stepper.observe(0.0).angle);
    }
    (stepper, angles)
}

/// Largest difference of two angle records, rad.
fn worst(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn split(plant: &Plant, h: f64) -> Vec<f64> {
    let motor = Motor::new(plant);
    match plant.friction {
        Friction::LuGre(m) => reversals(SplitStepper::new(motor, m.prepared(), h), h).1,
        _ => reversals(SplitStepper::new(motor, NoFriction, h), h).1,
    }
}

#[test]
fn relaxation_mean_matches_libm() {
    let mut x: f64 = 1e-12;
    while x < 800.0 {
        let exact = -(-x).exp_m1() / x;
        let e = (relaxation_mean(x) - exact).abs() / exact;
        assert!(e < 1e-14, "x = {x}: {e:e}");
        x *= 1.01;
    }
    assert_eq!(relaxation_mean(0.0), 1.0);
}

#[test]
fn the_bristle_relaxation_is_exact_for_a_frozen_speed_across_the_zero_crossing() {
    // the exact flow composes: one step of h equals two of h/2, also where z changes side
    let m = LuGre {
        stiffness_forward: 50.0,
        stiffness_backward: 400.0,
        ..LuGre::paper()
    }
    .prepared();
    let h = 1e-3;
    let mut crossings = 0;
    for &(z0, v) in &[
        (-1.5e-3, 0.05),
        (3e-3, -0.2),
        (-1e-5, 0.05),
        (2e-5, -0.2),
        (1e-3, 1e-3),
        (0.0, -0.02),
        (-5e-4, 0.0),
    ] {
        let (one, mean_one) = m.relax(z0, v, h, 1.0 / h);
        let (half, mean_a) = m.relax(z0, v, 0.5 * h, 2.0 / h);
        let (two, mean_b) = m.relax(half, v, 0.5 * h, 2.0 / h);
        crossings += (z0 * one < 0.0) as i32;
        assert!(
            (one - two).abs() <= 1e-15 + 1e-12 * one.abs(),
            "{z0} {v}: {one} vs {two}"
        );
        // the sigma1 part of the mean is exact, the trapezoid of sigma0 z second order
        let error = (mean_one - 0.5 * (mean_a + mean_b)).abs();
        assert!(
            error < 0.05 * (mean_one.abs() + 1e-3),
            "{z0} {v}: {mean_one} vs {error}"
        );
    }
    assert!(crossings >= 2, "{crossings}");
    // at rest z holds
    assert_eq!(m.relax(-5e-4, 0.0, h, 1.0 / h).0, -5e-4);
}

#[test]
fn split_step_is_second_order_with_and_without_inductance() {
    for inductance in [1.1e-3, 0.0] {
        for friction in [Friction::LuGre(LuGre::paper()), Friction::None] {
            let plant = Plant {
                inductance,
                friction,
                ..Plant::paper()
            };
            let reference = split(&plant, 0.25e-6);
            let errors: Vec<f64> = [40e-6, 20e-6, 10e-6]
                .iter()
                .map(|&h| worst(&split(&plant, h), &reference))
                .collect();
            for pair in errors.windows(2) {
                let ratio = pair[0] / pair[1];
                assert!(
                    (3.2..5.0).contains(&ratio),
                    "L = {inductance}, {friction:?}: errors {errors:?} rad, ratio {ratio}"
                );
            }
        }
    }
}

#[test]
fn split_step_follows_ros2_at_one_microsecond() {
    let plant = Plant::paper();
    let motor = Motor::new(&plant);
    let m = LuGre::paper().prepared();
    let (_, ros2) = reversals(BristleStepper::new(motor, m, 1e-6), 1e-6);
    let (_, fine) = reversals(SplitStepper::new(motor, m, 1e-6), 1e-6);
    let (_, default) = reversals(SplitStepper::new(motor, m, 10e-6), 10e-6);
    // rad; 1e-8 rad is 6 pm at the table
    let (fine, default) = (worst(&fine, &ros2), worst(&default, &ros2));
    assert!(fine < 1e-8, "{fine:e} rad");
    assert!(default < 1e-6, "{default:e} rad");
}

fn paper_run(
    plant: &Plant,
    controller: &ControllerSpec,
    step: f64,
    stepper: Stepper,
    h: f64,
) -> crate::Trajectory {
    let config = SimulationConfig {
        substep: h,
        stepper,
        ..SimulationConfig::paper(2.0)
    };
    simulate(plant, controller, &[step], &config).unwrap()
}

#[test]
fn closed_loop_readings_equal_those_of_the_fixed_step_at_one_microsecond() {
    let plant = Plant::paper();
    let ppr = ControllerSpec::Ppr(PprParams::paper());
    for step in [0.1, -0.2] {
        let fixed = paper_run(&plant, &ppr, step, Stepper::FixedStep, 1e-6);
        let split = paper_run(&plant, &ppr, step, Stepper::Split, 10e-6);
        assert_eq!(split.measured, fixed.measured, "step {step} mm");
        let worst = split
            .position
            .iter()
            .zip(&fixed.position)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        // mm: 0.5 nm
        assert!(worst < 5e-7, "step {step} mm: {worst:e} mm");
    }
}

#[test]
fn repeat_runs_are_bit_identical() {
    let plant = Plant::paper();
    let pid = ControllerSpec::Pid(PidParams::paper());
    let a = paper_run(&plant, &pid, 0.1, Stepper::Split, 10e-6);
    let b = paper_run(&plant, &pid, 0.1, Stepper::Split, 10e-6);
    assert_eq!(a, b);
    let fixed = paper_run(&plant, &pid, 0.1, Stepper::FixedStep, 10e-6);
    assert_ne!(a.position, fixed.position, "split is its own stepper");
}

#[test]
fn a_stiff_contact_at_a_long_substep_is_refused_by_name() {
    let stiff = Plant {
        friction: Friction::LuGre(LuGre {
            stiffness_forward: 1e5,
            stiffness_backward: 1e5,
            ..LuGre::paper()
        }),
        ..Plant::paper()
    };
    let err = check_stable(&stiff, 1e-3).unwrap_err();
    assert_eq!(err.parameter(), "substep");
    let text = err.to_string();
    assert!(
        text.contains("h sqrt(K_s / J)") && text.contains("plant.friction.stiffness_forward"),
        "{text}"
    );
    assert!(text.contains("<= 0.5"), "{text}");
    // through simulate too, and the same contact at 10 us runs and stays finite
    let ppr = ControllerSpec::Ppr(PprParams::paper());
    let config = SimulationConfig {
        substep: 1e-3,
        stepper: Stepper::Split,
        ..SimulationConfig::paper(0.1)
    };
    assert_eq!(
        simulate(&stiff, &ppr, &[0.1], &config)
            .unwrap_err()
            .parameter(),
        "substep"
    );
    check_stable(&stiff, 10e-6).unwrap();
    let run = paper_run(&stiff, &ppr, 0.1, Stepper::Split, 10e-6);
    assert!(run.position.iter().all(|p| p.is_finite()));
    // the paper's contact is accepted at every allowed sub-step
    check_stable(&Plant::paper(), 1e-3).unwrap();
}

#[test]
fn too_little_or_too_much_damping_is_refused_by_name() {
    let undamped = Plant {
        damping_forward: 0.0,
        damping_backward: 0.0,
        friction: Friction::LuGre(LuGre {
            stiffness_forward: 1e5,
            stiffness_backward: 1e5,
            bristle_damping: 0.0,
            ..LuGre::paper()
        }),
        ..Plant::paper()
    };
    let err = check_stable(&undamped, 20e-6).unwrap_err();
    assert_eq!(err.parameter(), "plant.friction.bristle_damping");
    let heavy = Plant {
        friction: Friction::LuGre(LuGre {
            bristle_damping: 5.0,
            ..LuGre::paper()
        }),
        ..Plant::paper()
    };
    let err = check_stable(&heavy, 1e-3).unwrap_err();
    assert_eq!(err.parameter(), "substep");
    assert!(err.to_string().contains("h c / J"), "{err}");
    check_stable(&heavy, 100e-6).unwrap();
}

#[test]
fn other_friction_models_are_refused_by_name() {
    let varied = LuGre {
        variation: Some(FrictionVariation {
            static_amplitude: 0.1,
            ..FrictionVariation::none()
        }),
        ..LuGre::paper()
    };
    let dwell = LuGre {
        dwell: Some(DwellStiction {
            gain: 0.3,
            time_constant: 0.5,
            stuck_speed: 1e-3,
            initial_dwell: 0.0,
        }),
        ..LuGre::paper()
    };
    for (friction, word) in [
        (Friction::Coulomb(Coulomb::paper()), "Coulomb"),
        (Friction::LuGre(varied), "plant.friction.variation"),
        (Friction::LuGre(dwell), "plant.friction.dwell"),
    ] {
        let err = Stepper::Split.check(&friction).unwrap_err();
        assert_eq!(err.parameter(), "stepper");
        assert!(err.to_string().contains(word), "{err}");
    }
    Stepper::Split.check(&Friction::None).unwrap();
    Stepper::Split
        .check(&Friction::LuGre(LuGre::paper()))
        .unwrap();
    assert_eq!(Stepper::from_name("split").unwrap(), Stepper::Split);
}
