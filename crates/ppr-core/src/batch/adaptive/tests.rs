use super::*;
use crate::config::SimulationConfig;
use crate::controller::{ControllerSpec, PidParams, PprParams};
use crate::friction::{ElastoPlastic, FrictionVariation, Levels, LuGre};
use crate::simulation::simulate;

/// Trial `i` of a mixed set: friction levels and stiffness, damping, both step signs, PPR
/// and PID, with a computation delay, a D/A resolution or a torque ripple on some.
fn plant(i: usize) -> Plant {
    let s = 1.0 + 0.04 * (i % 7) as f64 - 0.12;
    let paper = LuGre::paper();
    Plant {
        damping_forward: 50.46e-3 * (0.9 + 0.03 * (i % 5) as f64),
        ripple_amplitude: if i % 6 == 5 { 0.02 } else { 0.0 },
        command_resolution: if i % 5 == 3 { 1.0 / 1024.0 } else { 0.0 },
        friction: Friction::LuGre(LuGre {
            stiffness_forward: paper.stiffness_forward * s,
            levels: Levels {
                coulomb_backward: paper.levels.coulomb_backward * (2.0 - s),
                static_forward: paper.levels.static_forward * s,
                ..paper.levels
            },
            ..paper
        }),
        ..Plant::paper()
    }
}

fn controller(i: usize) -> ControllerSpec {
    if i % 3 == 1 {
        ControllerSpec::Pid(PidParams::paper())
    } else {
        ControllerSpec::Ppr(PprParams::paper())
    }
}

fn config(i: usize, duration: f64) -> SimulationConfig {
    SimulationConfig {
        seed: i as u64,
        computation_delay: i % 4 == 2,
        ..SimulationConfig::paper(duration)
    }
}

fn reference(i: usize) -> [f64; 1] {
    [[0.1, -0.05, 0.2, -0.15, 0.07][i % 5] * (1.0 + 0.1 * (i / 5) as f64)]
}

/// The batch of `plants`, `controllers`, `references` and `configs`, and each single run.
fn batch_and_singles(
    plants: &[Plant],
    controllers: &[ControllerSpec],
    references: &[[f64; 1]],
    configs: &[SimulationConfig],
) -> (Vec<Option<Trajectory>>, Vec<Result<Trajectory>>) {
    let lanes: Vec<Lane<'_>> = (0..plants.len())
        .map(|i| Lane {
            plant: &plants[i],
            controller: &controllers[i],
            reference: &references[i],
            config: &configs[i],
        })
        .collect();
    let batch = simulate_adaptive_batch(&lanes, &AtomicBool::new(false))
        .expect("batchable")
        .unwrap();
    let singles = (0..plants.len())
        .map(|i| simulate(&plants[i], &controllers[i], &references[i], &configs[i]))
        .collect();
    (batch, singles)
}

/// Bit for bit: every recorded value, the step and refinement counts.
fn assert_bits(a: &Trajectory, b: &Trajectory, i: usize) {
    let columns = |t: &Trajectory| {
        [
            t.time.clone(),
            t.position.clone(),
            t.measured.clone(),
            t.control.clone(),
            t.velocity_estimate.clone(),
            t.current.clone(),
            t.speed.clone(),
            t.friction_torque.clone(),
        ]
    };
    for (x, y) in columns(a).iter().zip(columns(b).iter()) {
        let bits = |v: &Vec<f64>| v.iter().map(|v| v.to_bits()).collect::<Vec<u64>>();
        assert_eq!(bits(x), bits(y), "trial {i}");
    }
    assert_eq!(a, b, "trial {i}");
    assert!(a.steps > 0);
}

#[test]
fn every_trial_equals_its_single_run_bit_for_bit() {
    // more trials than lanes: the lanes take the next trial as theirs end
    let n = 2 * LANES + 3;
    let plants: Vec<Plant> = (0..n).map(plant).collect();
    let controllers: Vec<ControllerSpec> = (0..n).map(controller).collect();
    let references: Vec<[f64; 1]> = (0..n).map(reference).collect();
    // different durations: lanes end at different times
    let configs: Vec<SimulationConfig> =
        (0..n).map(|i| config(i, [0.4, 0.3, 0.5][i % 3])).collect();
    let (batch, singles) = batch_and_singles(&plants, &controllers, &references, &configs);
    for i in 0..n {
        let single = singles[i].as_ref().unwrap();
        assert_bits(batch[i].as_ref().expect("ran on the lanes"), single, i);
    }
}

#[test]
fn trials_that_diverge_or_run_out_of_budget_are_left_to_run_alone() {
    let n = LANES + 2;
    let plants: Vec<Plant> = (0..n).map(plant).collect();
    let mut controllers: Vec<ControllerSpec> = (0..n).map(controller).collect();
    let references: Vec<[f64; 1]> = (0..n).map(reference).collect();
    let mut configs: Vec<SimulationConfig> = (0..n).map(|i| config(i, 0.3)).collect();
    // integral gain 1e12 with no voltage limit: the state overflows within 0.2 s
    controllers[1] = ControllerSpec::Pid(PidParams {
        ki: 1e12,
        ..PidParams::proportional(1.0)
    });
    // a bang-bang loop at the tightest tolerance and a 1 ms sub-step: the steps needed pass
    // the work budget of 4 sub-steps a sample
    controllers[6] = ControllerSpec::Pid(PidParams {
        kp: 1e4,
        ..PidParams::proportional(1.0)
    });
    configs[6] = SimulationConfig {
        step_tolerance: 1e-12,
        substep: 1e-3,
        ..configs[6]
    };
    let mut plants = plants;
    plants[6].voltage_limit = 10.0;
    // an input that fails its checks
    plants[8].inertia = -1.0;
    let (batch, singles) = batch_and_singles(&plants, &controllers, &references, &configs);
    for i in 0..n {
        match i {
            1 | 6 => {
                assert!(batch[i].is_none(), "trial {i}");
                let err = singles[i].as_ref().unwrap_err();
                assert!(matches!(err, Error::Diverged { .. }), "{err:?}");
                if i == 6 {
                    assert!(err.to_string().contains("budget"), "{err}");
                }
            }
            8 => {
                assert!(batch[i].is_none());
                assert!(singles[i].is_err());
            }
            _ => assert_bits(batch[i].as_ref().unwrap(), singles[i].as_ref().unwrap(), i),
        }
    }
}

#[test]
fn other_plants_and_steppers_are_not_batched_here() {
    let check = |plant: Plant, config: SimulationConfig| {
        let controller = controller(0);
        let lanes = [Lane {
            plant: &plant,
            controller: &controller,
            reference: &[0.1],
            config: &config,
        }];
        simulate_adaptive_batch(&lanes, &AtomicBool::new(false)).is_none()
    };
    let fixed = SimulationConfig {
        stepper: Stepper::FixedStep,
        ..SimulationConfig::paper(0.1)
    };
    assert!(check(Plant::paper(), fixed));
    let paper = SimulationConfig::paper(0.1);
    assert!(!check(Plant::paper(), paper));
    let algebraic = Plant {
        inductance: 0.0,
        ..Plant::paper()
    };
    assert!(check(algebraic, paper));
    let elastic = Plant {
        friction: Friction::ElastoPlastic(ElastoPlastic::paper()),
        ..Plant::paper()
    };
    assert!(check(elastic, paper));
    let varied = Plant {
        friction: Friction::LuGre(LuGre {
            variation: Some(FrictionVariation {
                static_amplitude: 0.2,
                seed: 3,
                ..FrictionVariation::none()
            }),
            ..LuGre::paper()
        }),
        ..Plant::paper()
    };
    assert!(check(varied, paper));
}

#[test]
fn a_set_cancel_flag_stops_the_batch() {
    let plant = Plant::paper();
    let controller = controller(0);
    let config = SimulationConfig::paper(0.5);
    let lanes = [Lane {
        plant: &plant,
        controller: &controller,
        reference: &[0.1],
        config: &config,
    }; 3];
    let result = simulate_adaptive_batch(&lanes, &AtomicBool::new(true)).unwrap();
    assert_eq!(result.unwrap_err(), Error::Cancelled);
}
