use super::*;
use crate::config::{REFINEMENT_BUDGET, REFINEMENT_FLOOR, SUBSTEP_CHUNK};
use crate::controller::{PidParams, PprParams};
use crate::divergence::refinement_budget;
use crate::friction::Friction;
use crate::stepping::Observation;
#[test]
fn runs_are_bit_identical_and_sized() {
    let plant = Plant::paper();
    let spec = ControllerSpec::Ppr(PprParams::paper());
    let config = SimulationConfig::paper(0.5);
    let a = simulate(&plant, &spec, &[0.1], &config).unwrap();
    let b = simulate(&plant, &spec, &[0.1], &config).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.len(), 126);
    assert_eq!(a.time[125], 0.5);
}

#[test]
fn varied_runs_are_seeded_and_bit_identical() {
    use crate::friction::{DwellStiction, FrictionVariation, LuGre};
    let with_seed = |seed| {
        let mut plant = Plant::paper();
        plant.friction = Friction::LuGre(LuGre {
            variation: Some(FrictionVariation {
                static_amplitude: 0.3,
                coulomb_amplitude: 0.3,
                stiffness_amplitude: 0.3,
                seed,
                ..FrictionVariation::none()
            }),
            dwell: Some(DwellStiction {
                gain: 0.3,
                time_constant: 0.5,
                stuck_speed: 1e-3,
                initial_dwell: 0.0,
            }),
            ..LuGre::paper()
        });
        let spec = ControllerSpec::Ppr(PprParams::paper());
        simulate(&plant, &spec, &[0.1], &SimulationConfig::paper(0.5)).unwrap()
    };
    let a = with_seed(1);
    assert_eq!(a, with_seed(1));
    assert_ne!(a.friction_torque, with_seed(2).friction_torque);
}

#[test]
fn a_runaway_state_is_caught_at_its_sample() {
    // integral gain 1e12 with no voltage limit: the state overflows within 0.2 s
    let spec = ControllerSpec::Pid(PidParams {
        ki: 1e12,
        ..PidParams::proportional(1.0)
    });
    let err = simulate(
        &Plant::paper(),
        &spec,
        &[0.1],
        &SimulationConfig::paper(0.2),
    );
    match err {
        Err(Error::Diverged { time, reason, .. }) => {
            assert!(time > 0.0 && time <= 0.2, "{time}");
            assert!(!reason.is_empty());
        }
        other => panic!("expected Diverged, got {other:?}"),
    }
}

/// A plant that refines `per_substep` times in every sub-step, and counts its calls.
struct Splitter {
    per_substep: u64,
    refinements: u64,
    calls: usize,
}

impl PlantStepper for Splitter {
    fn advance(&mut self, _u: f64, substeps: usize) {
        assert!(substeps <= SUBSTEP_CHUNK);
        self.calls += 1;
        self.refinements += self.per_substep * substeps as u64;
    }
    fn observe(&self, _u: f64) -> Observation {
        Observation {
            angle: 0.0,
            speed: 0.0,
            current: 0.0,
            friction_torque: 0.0,
            bristle: 0.0,
        }
    }
    fn refinements(&self) -> u64 {
        self.refinements
    }
}

fn run_splitter(per_substep: u64, cancel: &dyn Cancel) -> (Result<Trajectory>, u64) {
    let plant = Plant::paper();
    let config = SimulationConfig::paper(1.0);
    let controller = ControllerSpec::Pid(PidParams::proportional(1.0))
        .build(1.0 / config.sample_rate)
        .unwrap();
    let budget = refinement_budget(&config);
    let stepper = Splitter {
        per_substep,
        refinements: 0,
        calls: 0,
    };
    (
        run_loop(stepper, controller, &plant, &[0.1], &config, cancel),
        budget,
    )
}

#[test]
fn the_refinement_budget_bounds_the_work_of_a_run() {
    let config = SimulationConfig::paper(1.0);
    assert_eq!(
        refinement_budget(&config),
        250 * 400 * REFINEMENT_BUDGET + REFINEMENT_FLOOR
    );
    // within the budget: the run ends normally
    let (ok, _) = run_splitter(REFINEMENT_BUDGET, &AtomicBool::new(false));
    assert_eq!(ok.unwrap().refinements, 250 * 400 * REFINEMENT_BUDGET);
    // over it: stopped within one chunk of running out, naming the budget and the time
    let (err, budget) = run_splitter(1000, &AtomicBool::new(false));
    match err.unwrap_err() {
        Error::Diverged { time, reason, .. } => {
            let substeps = budget.div_ceil(1000) as f64;
            let chunk = SUBSTEP_CHUNK as f64 * 10e-6;
            assert!((time - substeps * 10e-6).abs() <= chunk, "{time}");
            assert!(reason.contains("budget"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
}

/// Says cancel on its `n`-th question.
struct CancelAt(std::cell::Cell<usize>);

impl Cancel for CancelAt {
    fn cancelled(&self) -> bool {
        let n = self.0.get();
        self.0.set(n.saturating_sub(1));
        n == 1
    }
}

#[test]
fn cancel_is_asked_between_chunks_within_a_sample() {
    // 400 sub-steps per sample: the third question falls inside sample 0's hold
    let (err, _) = run_splitter(0, &CancelAt(std::cell::Cell::new(3)));
    assert_eq!(err.unwrap_err(), Error::Cancelled);
}

#[test]
fn a_set_cancel_flag_stops_the_run() {
    let err = simulate_cancellable(
        &Plant::paper(),
        &ControllerSpec::Ppr(PprParams::paper()),
        &[0.1],
        &SimulationConfig::paper(1.0),
        &AtomicBool::new(true),
    )
    .unwrap_err();
    assert_eq!(err, Error::Cancelled);
}

/// A P controller outside the built-in ones: `u = r - y`, region 7, counting its calls.
struct OwnP<'a>(&'a std::cell::Cell<usize>);

impl Controller for OwnP<'_> {
    fn step(&mut self, reference: f64, measured: f64) -> f64 {
        self.0.set(self.0.get() + 1);
        1.0 * (reference - measured)
    }
    fn region(&self) -> i8 {
        7
    }
    fn reset(&mut self) {}
}

#[test]
fn any_controller_runs_like_the_built_in_one() {
    let plant = Plant::paper();
    let config = SimulationConfig::paper(0.5);
    let calls = std::cell::Cell::new(0);
    let no = AtomicBool::new(false);
    let own = simulate_with(&plant, OwnP(&calls), &[0.1], &config, &no).unwrap();
    let pid = ControllerSpec::Pid(PidParams::proportional(1.0));
    let built = simulate(&plant, &pid, &[0.1], &config).unwrap();
    assert_eq!(calls.get(), 126);
    assert!(own.region.iter().all(|&g| g == 7));
    assert_eq!(own.control, built.control);
    assert_eq!(own.position, built.position);
    // the inputs are checked before the first call
    let bad = SimulationConfig {
        duration: -1.0,
        ..config
    };
    let err = simulate_with(&plant, OwnP(&calls), &[0.1], &bad, &no).unwrap_err();
    assert_eq!(err.parameter(), "duration");
    assert_eq!(calls.get(), 126);
}

#[test]
fn a_non_finite_output_of_any_controller_stops_the_run_there() {
    struct Nan(usize);
    impl Controller for Nan {
        fn step(&mut self, _: f64, _: f64) -> f64 {
            self.0 += 1;
            if self.0 == 10 { f64::NAN } else { 0.0 }
        }
        fn reset(&mut self) {}
    }
    let no = AtomicBool::new(false);
    let err = simulate_with(
        &Plant::paper(),
        Nan(0),
        &[0.1],
        &SimulationConfig::paper(1.0),
        &no,
    )
    .unwrap_err();
    match err {
        Error::Diverged { time, reason, .. } => {
            assert_eq!(time, 9.0 * (1.0 / 250.0));
            assert!(reason.contains("controller output (V) is NaN"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn reference_length_is_checked() {
    let err = simulate(
        &Plant::paper(),
        &ControllerSpec::Pid(PidParams::proportional(1.0)),
        &[0.0, 0.1],
        &SimulationConfig::paper(1.0),
    )
    .unwrap_err();
    assert_eq!(err.parameter(), "reference");
}
