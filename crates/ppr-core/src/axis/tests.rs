use super::*;
use crate::config::Stepper;
use crate::controller::{Controller, ControllerSpec, PidParams, PprParams};
use crate::friction::{Friction, StictionSpring};
use crate::sensor::Sensor;
use crate::simulation::simulate;
use crate::trajectory::Trajectory;

/// `simulate`'s record, rebuilt from a loop over an [`Axis`] driven by the same controller.
fn by_hand(plant: &Plant, spec: &ControllerSpec, r: f64, config: &SimulationConfig) -> Trajectory {
    let mut axis = Axis::new(plant, config).unwrap();
    let mut c = spec.build(axis.period()).unwrap();
    let mut out = Trajectory::default();
    let mut y = axis.measured();
    for k in 0..=config.intervals() {
        let s = axis.state();
        let u = c.step(r, y);
        out.time.push(axis.time());
        out.position.push(axis.position());
        out.measured.push(y);
        out.control.push(u);
        out.current.push(s.current);
        out.speed.push(s.speed);
        out.friction_torque.push(s.friction_torque);
        if k < config.intervals() {
            y = axis.step(u).unwrap();
        }
    }
    out
}

fn check_same(plant: &Plant, spec: &ControllerSpec, r: f64, config: &SimulationConfig) {
    let want = simulate(plant, spec, &[r], config).unwrap();
    let got = by_hand(plant, spec, r, config);
    assert_eq!(got.time, want.time);
    assert_eq!(got.position, want.position, "position, step {r}");
    assert_eq!(got.measured, want.measured, "measured, step {r}");
    assert_eq!(got.control, want.control, "control, step {r}");
    assert_eq!(got.current, want.current);
    assert_eq!(got.speed, want.speed);
    assert_eq!(got.friction_torque, want.friction_torque);
}

#[test]
fn a_loop_over_the_axis_is_simulate_bit_for_bit() {
    let plant = Plant::paper();
    let config = SimulationConfig::paper(0.6);
    for r in [0.1, -0.02, 0.005] {
        check_same(&plant, &ControllerSpec::Ppr(PprParams::paper()), r, &config);
        check_same(
            &plant,
            &ControllerSpec::Pid(PidParams::proportional(2.0)),
            r,
            &config,
        );
    }
}

#[test]
fn noise_delay_limit_and_other_steppers_follow_simulate() {
    let mut noisy = Plant::paper();
    noisy.sensor = Sensor {
        resolution: 1e-3,
        noise_std: 2e-3,
        time_constant: 0.0,
    };
    noisy.voltage_limit = 3.0;
    let config = SimulationConfig {
        seed: 11,
        computation_delay: true,
        ..SimulationConfig::paper(0.4)
    };
    check_same(
        &noisy,
        &ControllerSpec::Ppr(PprParams::paper()),
        0.05,
        &config,
    );
    let mut spring = Plant::paper();
    spring.friction = Friction::StictionSpring(StictionSpring::paper());
    let exact = SimulationConfig {
        stepper: Stepper::Exact,
        ..SimulationConfig::paper(0.3)
    };
    check_same(
        &spring,
        &ControllerSpec::Ppr(PprParams::paper()),
        0.1,
        &exact,
    );
    let split = SimulationConfig {
        stepper: Stepper::Split,
        substep: 2e-6,
        ..SimulationConfig::paper(0.3)
    };
    check_same(
        &Plant::paper(),
        &ControllerSpec::Ppr(PprParams::paper()),
        0.1,
        &split,
    );
}

#[test]
fn the_adaptive_gms_axis_follows_simulate() {
    use crate::friction::{ElementLaw, Gms};
    for model in [
        Gms::paper(),
        Gms {
            element_law: ElementLaw::EqualForce,
            asperity_spread: 0.2,
            seed: 5,
            ..Gms::paper()
        },
    ] {
        let plant = Plant {
            friction: Friction::Gms(model),
            ..Plant::paper()
        };
        let config = SimulationConfig {
            stepper: Stepper::Adaptive,
            ..SimulationConfig::paper(0.4)
        };
        check_same(
            &plant,
            &ControllerSpec::Ppr(PprParams::paper()),
            0.1,
            &config,
        );
    }
}

#[test]
fn a_bad_voltage_names_it_and_leaves_the_axis_alone() {
    let mut axis = Axis::new(&Plant::paper(), &SimulationConfig::paper(1.0)).unwrap();
    axis.step(1.0).unwrap();
    let before = (axis.time(), axis.state(), axis.measured());
    for v in [f64::NAN, f64::INFINITY] {
        assert_eq!(axis.step(v).unwrap_err().parameter(), "voltage");
    }
    assert_eq!(before, (axis.time(), axis.state(), axis.measured()));
    assert!(axis.step(1.0).is_ok());
}

#[test]
fn a_runaway_raises_diverged_where_it_shows_and_sticks_until_reset() {
    let mut axis = Axis::new(&Plant::paper(), &SimulationConfig::paper(1.0)).unwrap();
    let err = axis.step(1e13).unwrap_err();
    assert!(
        matches!(err, Error::Diverged { time, .. } if time == 0.0),
        "{err:?}"
    );
    let mut axis = Axis::new(&Plant::paper(), &SimulationConfig::paper(1.0)).unwrap();
    let mut shown = None;
    for _ in 0..1000 {
        match axis.step(1e11) {
            Ok(_) => {}
            Err(e) => {
                shown = Some(e);
                break;
            }
        }
    }
    let shown = shown.expect("1e11 V runs away");
    let Error::Diverged { time, .. } = shown else {
        panic!("{shown:?}")
    };
    assert!(time > 0.0 && time <= axis.time() + axis.period(), "{time}");
    assert_eq!(axis.step(0.0).unwrap_err(), shown);
    axis.reset();
    assert_eq!((axis.time(), axis.position()), (0.0, 0.0));
    assert!(axis.step(0.0).is_ok());
}

#[test]
fn reset_replays_the_noise_from_the_seed() {
    let mut plant = Plant::paper();
    plant.sensor.noise_std = 1e-3;
    let config = SimulationConfig {
        seed: 5,
        ..SimulationConfig::paper(1.0)
    };
    let mut axis = Axis::new(&plant, &config).unwrap();
    let run = |axis: &mut Axis| {
        let mut ys = vec![axis.measured()];
        ys.extend((0..20).map(|_| axis.step(2.0).unwrap()));
        ys
    };
    let first = run(&mut axis);
    axis.reset();
    assert_eq!(run(&mut axis), first);
    let other = Axis::new(&plant, &SimulationConfig { seed: 6, ..config }).unwrap();
    assert_ne!(other.measured(), first[0]);
}

#[test]
fn bad_configuration_is_refused_by_name() {
    let bad = SimulationConfig {
        sample_rate: 0.0,
        ..SimulationConfig::paper(1.0)
    };
    assert_eq!(
        Axis::new(&Plant::paper(), &bad).unwrap_err().parameter(),
        "sample_rate"
    );
    let bad = SimulationConfig {
        stepper: Stepper::Exact,
        ..SimulationConfig::paper(1.0)
    };
    assert_eq!(
        Axis::new(&Plant::paper(), &bad).unwrap_err().parameter(),
        "stepper"
    );
}
