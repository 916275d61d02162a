//! The chain's lags against closed forms, its block solve against the dense LU, its order,
//! and the refusals.

use super::*;
use crate::config::{SimulationConfig, Stepper};
use crate::controller::{ControllerSpec, PprParams};
use crate::friction::{Coulomb, Friction, Gms, LuGre, NoFriction};
use crate::simulation::simulate;
use crate::stepping::PlantStepper;
use crate::stepping::adaptive::AdaptiveStepper;
use crate::stepping::gms::adaptive::AdaptiveGmsStepper;

/// Table 1 without friction and inductance (the current algebraic), forward damping only
/// (the speed stays positive), with the lags `tau_a`, `tau_s` (s).
fn frictionless(tau_a: f64, tau_s: f64) -> Plant {
    let mut plant = Plant {
        inductance: 0.0,
        amplifier_time_constant: tau_a,
        friction: Friction::None,
        ..Plant::paper()
    };
    plant.sensor.time_constant = tau_s;
    plant
}

/// An adaptive stepper on `plant` at step tolerance `tolerance` (mm), steps up to 1 ms.
fn stepper(plant: &Plant, tolerance: f64) -> AdaptiveStepper<NoFriction> {
    let motor = Motor::new(plant);
    let chain = Chain::new(plant, &motor);
    AdaptiveStepper::new(motor, NoFriction, tolerance, plant.screw_ratio, 1e-3, 1e-3)
        .with_chain(chain)
}

/// `dw/dt = b u_a - c w`: `b = K_T K_A / (R J)`, `c = (K_T K_B / R + D) / J`.
fn coefficients(plant: &Plant) -> (f64, f64) {
    let b = plant.torque_constant * plant.amplifier_gain / (plant.resistance * plant.inertia);
    let c = (plant.torque_constant * plant.back_emf_constant / plant.resistance
        + plant.damping_forward)
        / plant.inertia;
    (b, c)
}

#[test]
fn the_amplifier_lag_follows_its_closed_form() {
    let tau = 2e-4;
    let plant = frictionless(tau, 0.0);
    let (b, c) = coefficients(&plant);
    let a = 1.0 / tau;
    let u = 0.3;
    let mut s = stepper(&plant, 1e-12);
    let mut worst_angle: f64 = 0.0;
    let mut worst_voltage: f64 = 0.0;
    for k in 1..=20 {
        s.advance(u, 1);
        let t = k as f64 * 1e-3;
        // u_a = u (1 - e^{-a t}); w' + c w = b u_a from rest
        let amplifier = u * (1.0 - (-a * t).exp());
        let big_k = -b * u / (c - a);
        let big_c = b * u / (c - a) - b * u / c;
        let theta =
            b * u * t / c + big_k * (1.0 - (-a * t).exp()) / a + big_c * (1.0 - (-c * t).exp()) / c;
        worst_angle = worst_angle.max((s.state()[ANGLE] - theta).abs() / theta.abs());
        worst_voltage = worst_voltage.max((s.chain_state()[0] - amplifier).abs() / u);
    }
    assert!(worst_angle < 1e-8, "angle: relative {worst_angle:e}");
    assert!(worst_voltage < 1e-8, "u_a: relative {worst_voltage:e}");
    // the observed current is that of the amplifier's output, not of the held command
    let o = s.observe(u);
    let expected = (plant.amplifier_gain * s.chain_state()[0]
        - plant.back_emf_constant * s.state()[SPEED])
        / plant.resistance;
    assert!(
        (o.current - expected).abs() < 1e-12 * expected.abs(),
        "{} {expected}",
        o.current
    );
}

#[test]
fn the_sensor_lag_follows_its_closed_form() {
    let tau = 5e-4;
    let plant = frictionless(0.0, tau);
    let (b, c) = coefficients(&plant);
    let s_rate = 1.0 / tau;
    let u = 0.3;
    let g = plant.screw_ratio;
    let mut s = stepper(&plant, 1e-12);
    assert_eq!(s.sensed_position(), Some(0.0));
    let mut worst: f64 = 0.0;
    for k in 1..=20 {
        s.advance(u, 1);
        let t = k as f64 * 1e-3;
        // theta = A t - B (1 - e^{-c t}); the lag's responses to t, 1 and e^{-c t}
        let (big_a, big_b) = (b * u / c, b * u / (c * c));
        let lag_t = t - tau * (1.0 - (-s_rate * t).exp());
        let lag_1 = 1.0 - (-s_rate * t).exp();
        let lag_exp = s_rate / (s_rate - c) * ((-c * t).exp() - (-s_rate * t).exp());
        let sensed = g * (big_a * lag_t - big_b * (lag_1 - lag_exp));
        let got = s.sensed_position().unwrap();
        worst = worst.max((got - sensed).abs() / sensed.abs());
        // the plant itself is the plant without the sensor's lag
        let theta = big_a * t - big_b * (1.0 - (-c * t).exp());
        assert!((s.state()[ANGLE] - theta).abs() < 1e-8 * theta, "{k}");
    }
    assert!(worst < 1e-8, "sensed position: relative {worst:e}");
}

#[test]
fn the_block_solve_equals_the_dense_lu_of_the_chained_matrix() {
    let lugre = LuGre::paper().prepared();
    let mut worst: f64 = 0.0;
    for inductance in [1.1e-3, 0.0] {
        let mut plant = Plant {
            inductance,
            amplifier_time_constant: 1.6e-4,
            ..Plant::paper()
        };
        plant.sensor.time_constant = 8e-5;
        let motor = Motor::new(&plant);
        let chain = Chain::new(&plant, &motor);
        for &omega in &[0.0, 2e-3, -0.4, 30.0] {
            for h in [1e-6, 1e-4, 1e-3] {
                let x = State::new(0.4, 0.1, omega, 2e-3);
                let fe = lugre.evaluate(x[ANGLE], x[SPEED], x[BRISTLE]);
                let jac = motor.sparse_jacobian(&x, &fe);
                let a = 0.5 * h;
                // the chained Jacobian, dense
                let mut full = nalgebra::SMatrix::<f64, 6, 6>::zeros();
                full.fixed_view_mut::<4, 4>(0, 0).copy_from(&jac.dense());
                full.fixed_view_mut::<4, 1>(0, AMPLIFIER)
                    .copy_from(&motor.input_column());
                full[(AMPLIFIER, AMPLIFIER)] = -1.0 / plant.amplifier_time_constant;
                full[(SENSOR, ANGLE)] = plant.screw_ratio / plant.sensor.time_constant;
                full[(SENSOR, SENSOR)] = -1.0 / plant.sensor.time_constant;
                let w = nalgebra::SMatrix::<f64, 6, 6>::identity() - full * a;
                let r = ChainedState::new(3.0, -0.2, 7.0, 1e-3, 0.7, -2e-3);
                let dense = w.lu().solve(&r).unwrap();
                let factor = Ros2Factor::new(&jac, a).unwrap();
                let fast = chain.solve(a, &r, |f| factor.solve(f));
                for j in 0..6 {
                    worst = worst.max((fast[j] - dense[j]).abs() / (1.0 + dense[j].abs()));
                }
            }
        }
    }
    assert!(worst < 1e-13, "worst relative difference {worst:e}");
}

#[test]
fn the_chained_steps_keep_their_order() {
    // a fixed step length on the frictionless plant with both lags: RODAS3 third order,
    // ROS2 second, against a fine RODAS3 reference
    let plant = frictionless(3e-4, 2e-4);
    let motor = Motor::new(&plant);
    let chain = Chain::new(&plant, &motor);
    let run = |third: bool, h: f64| {
        let mut z = ChainedState::zeros();
        for _ in 0..(0.004 / h).round() as usize {
            z = if third {
                chain.rodas3_step(&motor, &NoFriction, &z, 0.5, h).0
            } else {
                chain.ros2_step(&motor, &NoFriction, &z, 0.5, h).0
            };
        }
        z
    };
    let reference = run(true, 0.25e-6);
    for (third, expected) in [(true, 2.7..3.4), (false, 1.8..2.3)] {
        for j in [ANGLE, AMPLIFIER, SENSOR] {
            let e1 = (run(third, 40e-6)[j] - reference[j]).abs();
            let e2 = (run(third, 20e-6)[j] - reference[j]).abs();
            let order = (e1 / e2).log2();
            assert!(
                expected.contains(&order),
                "third order {third}, entry {j}: order {order} ({e1:e}, {e2:e})"
            );
        }
    }
}

#[test]
fn a_lag_of_zero_is_the_ideal_element() {
    // with one lag on, the other element's state is not stepped and the plant sees u
    let plant = frictionless(0.0, 1e-4);
    let mut s = stepper(&plant, 2e-9);
    s.advance(0.3, 5);
    assert_eq!(s.chain_state()[0], 0.0);
    let plain_plant = frictionless(0.0, 0.0);
    let mut plain = stepper(&plain_plant, 2e-9);
    plain.advance(0.3, 5);
    // the sensor's state is in the error norm, so the steps may differ: the plant agrees to
    // the tolerance
    assert!((s.state()[ANGLE] - plain.state()[ANGLE]).abs() < 1e-8);
    assert_eq!(plain.sensed_position(), None);
    let amplifier_only = frictionless(1e-4, 0.0);
    let mut a = stepper(&amplifier_only, 2e-9);
    a.advance(0.3, 5);
    assert_eq!(a.sensed_position(), None);
    assert!(a.chain_state()[0] > 0.29);
}

#[test]
fn the_lags_run_in_simulate_and_are_refused_elsewhere_by_name() {
    let config = SimulationConfig::paper(0.3);
    let ppr = ControllerSpec::Ppr(PprParams::paper());
    let mut plant = Plant {
        amplifier_time_constant: 1.6e-4,
        ..Plant::paper()
    };
    plant.sensor.time_constant = 1.6e-4;
    let lagged = simulate(&plant, &ppr, &[0.1], &config).unwrap();
    let plain = simulate(&Plant::paper(), &ppr, &[0.1], &config).unwrap();
    assert_ne!(lagged.measured, plain.measured);
    // the same bits again
    assert_eq!(
        simulate(&plant, &ppr, &[0.1], &config).unwrap().position,
        lagged.position
    );
    for (name, p) in [
        (
            "plant.amplifier_time_constant",
            Plant {
                amplifier_time_constant: 1e-4,
                ..Plant::paper()
            },
        ),
        ("plant.sensor.time_constant", {
            let mut p = Plant::paper();
            p.sensor.time_constant = 1e-4;
            p
        }),
    ] {
        for (stepper, friction) in [
            (Stepper::FixedStep, p.friction),
            (Stepper::Split, p.friction),
            (Stepper::FixedStep, Friction::Gms(Gms::paper())),
            (Stepper::Auto, Friction::Coulomb(Coulomb::paper())),
        ] {
            let q = Plant {
                friction,
                ..p.clone()
            };
            let c = SimulationConfig { stepper, ..config };
            let err = simulate(&q, &ppr, &[0.1], &c).unwrap_err().to_string();
            assert!(err.contains(name), "{err}");
            assert!(err.contains("adaptive"), "{err}");
        }
    }
}

#[test]
fn on_gms_the_amplifier_follows_its_closed_form_and_the_sensor_lags() {
    // the amplifier is upstream of the plant: u_a = u (1 - e^{-t / tau}) whatever the contact
    let tau = 2e-4;
    let mut plant = Plant {
        amplifier_time_constant: tau,
        friction: Friction::Gms(Gms::paper()),
        ..Plant::paper()
    };
    plant.sensor.time_constant = 3e-4;
    let motor = Motor::new(&plant);
    let chain = Chain::new(&plant, &motor);
    let mut s = AdaptiveGmsStepper::new(motor, Gms::paper(), 1e-12, plant.screw_ratio, 1e-3, 1e-3)
        .with_chain(chain);
    let u = 0.5;
    let mut worst: f64 = 0.0;
    for k in 1..=10 {
        s.advance(u, 1);
        let t = k as f64 * 1e-3;
        let ua = u * (1.0 - (-t / tau).exp());
        worst = worst.max((s.contact().chain_state()[0] - ua).abs() / u);
    }
    assert!(worst < 1e-8, "u_a: relative {worst:e}");
    // the sensor lags the table: moving forward, it reads behind
    let table = plant.screw_ratio * s.contact().state()[ANGLE];
    let sensed = s.sensed_position().unwrap();
    assert!(
        table > 0.0 && sensed < table && sensed > 0.0,
        "{table} {sensed}"
    );
    // in simulate: runs, the same bits twice, differs from the plain GMS plant
    let config = SimulationConfig::paper(0.3);
    let ppr = ControllerSpec::Ppr(PprParams::paper());
    let lagged = simulate(&plant, &ppr, &[0.1], &config).unwrap();
    assert_eq!(
        simulate(&plant, &ppr, &[0.1], &config).unwrap().measured,
        lagged.measured
    );
    let plain = Plant {
        amplifier_time_constant: 0.0,
        sensor: crate::sensor::Sensor::paper(),
        ..plant.clone()
    };
    assert_ne!(
        simulate(&plain, &ppr, &[0.1], &config).unwrap().position,
        lagged.position
    );
}
