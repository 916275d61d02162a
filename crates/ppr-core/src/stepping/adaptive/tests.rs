use super::*;
use crate::config::{DEFAULT_STEP_TOLERANCE, SUBSTEP_CHUNK, SimulationConfig, Stepper};
use crate::controller::{ControllerSpec, PprParams};
use crate::dynamics::ANGLE;
use crate::error::Error;
use crate::friction::{
    Coulomb, DwellStiction, ElastoPlastic, Friction, FrictionVariation, Gms, LuGre, NoFriction,
    StictionSpring,
};
use crate::plant::Plant;
use crate::simulation::{run_loop, simulate};
use crate::stepping::BristleStepper;
use std::sync::atomic::AtomicBool;

const PERIOD: f64 = 4e-3;

/// A 2 s run at 250 Hz on `stepper` with sub-step `substep` (s) and step tolerance
/// `tolerance` (mm).
pub(crate) fn config(stepper: Stepper, substep: f64, tolerance: f64) -> SimulationConfig {
    SimulationConfig {
        substep,
        stepper,
        step_tolerance: tolerance,
        ..SimulationConfig::paper(2.0)
    }
}

fn paper_run(plant: &Plant, step: f64, config: &SimulationConfig) -> crate::Trajectory {
    simulate(
        plant,
        &ControllerSpec::Ppr(PprParams::paper()),
        &[step],
        config,
    )
    .unwrap()
}

fn worst(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// `+-0.2 V` reversals every 40 ms over 0.4 s, sampled every 4 ms: the angles, rad.
fn reversals<S: PlantStepper>(stepper: &mut S, per_sample: usize) -> Vec<f64> {
    (0..100)
        .map(|k| {
            let u = if (k / 10) % 2 == 0 { 0.2 } else { -0.2 };
            stepper.advance(u, per_sample);
            stepper.observe(u).angle
        })
        .collect()
}

fn adaptive<F: BristleFriction>(friction: F, tolerance: f64) -> AdaptiveStepper<F> {
    adaptive_with(friction, tolerance, 1e-3, PERIOD / 400.0)
}

/// On the paper plant, with the longest step `longest` and the sub-step `substep` (s).
fn adaptive_with<F: BristleFriction>(
    friction: F,
    tolerance: f64,
    longest: f64,
    substep: f64,
) -> AdaptiveStepper<F> {
    let plant = Plant::paper();
    AdaptiveStepper::new(
        Motor::new(&plant),
        friction,
        tolerance,
        plant.screw_ratio,
        longest,
        substep,
    )
}

#[test]
fn the_error_falls_with_the_tolerance_and_the_steps_grow() {
    // open loop on the LuGre contact against the fixed step at 0.25 us
    let plant = Plant::paper();
    let lugre = LuGre::paper().prepared();
    let mut fine = BristleStepper::new(Motor::new(&plant), lugre, PERIOD / 16_000.0);
    let reference = reversals(&mut fine, 16_000);
    let mut last = (f64::INFINITY, 0);
    for tolerance in [1e-6, 1e-7, 1e-8] {
        let mut s = adaptive(lugre, tolerance);
        let error = worst(&reversals(&mut s, 400), &reference) * plant.screw_ratio;
        // mm; the global error follows the local tolerance within a factor of 100
        assert!(
            error < 100.0 * tolerance,
            "tol {tolerance:e}: error {error:e} mm"
        );
        assert!(
            error < last.0,
            "tol {tolerance:e}: {error:e} not below {:e}",
            last.0
        );
        assert!(s.steps() > last.1, "tol {tolerance:e}: {} steps", s.steps());
        last = (error, s.steps());
    }
}

#[test]
fn the_linear_plant_converges_at_second_order_in_the_step() {
    // the no-friction plant under a step: the error against the tight run is proportional
    // to the tolerance (the controller holds the local error estimate at tol; measured: 1.00
    // decade of error per decade of tolerance)
    let plant = Plant::paper();
    let run = |tolerance| {
        let mut s = adaptive(NoFriction, tolerance);
        s.advance(0.5, 5 * 400);
        s.state()[ANGLE]
    };
    let reference = run(1e-12);
    let (e1, e2) = ((run(1e-6) - reference).abs(), (run(1e-8) - reference).abs());
    let per_decade = (e1 / e2).log10() / 2.0;
    println!("error decades per tolerance decade: {per_decade}: {e1:e} {e2:e} rad");
    assert!(
        (0.9..1.1).contains(&per_decade),
        "{per_decade}: {e1:e} {e2:e} rad"
    );
    assert!(e2 * plant.screw_ratio < 1e-8, "{e2:e} rad");
}

#[test]
fn sample_instants_are_hit_exactly_and_the_proposal_is_carried() {
    let mut s = adaptive(LuGre::paper().prepared(), DEFAULT_STEP_TOLERANCE);
    let mut exact = adaptive(LuGre::paper().prepared(), DEFAULT_STEP_TOLERANCE);
    // one advance over 0.4 s under a held voltage equals 100 samples of 4 ms only where the
    // samples are landed on: the step sequences differ, the states agree to the tolerance
    for _ in 0..100 {
        s.advance(0.2, 400);
    }
    exact.advance(0.2, 40_000);
    let (a, b) = (s.state()[ANGLE], exact.state()[ANGLE]);
    assert!((a - b).abs() < 1e-6, "{a} {b}");
    assert!(s.proposal() > 1e-5, "the step grows back: {}", s.proposal());
}

/// No friction, and a clock: the sum of the lengths of the steps taken.
#[derive(Debug, Clone, Copy, Default)]
struct Clock {
    elapsed: f64,
}

impl BristleFriction for Clock {
    fn evaluate(&self, _angle: f64, _omega: f64, _z: f64) -> crate::friction::BristleEval {
        crate::friction::BristleEval::default()
    }
    fn after_substep(&mut self, _omega: f64, h: f64) {
        self.elapsed += h;
    }
}

#[test]
fn the_steps_of_a_sample_add_up_to_the_sample_period() {
    let mut s = adaptive(Clock::default(), DEFAULT_STEP_TOLERANCE);
    for k in 1..=100 {
        let before = s.friction().elapsed;
        let u = if (k / 10) % 2 == 0 { 0.2 } else { -0.2 };
        s.advance(u, 400);
        let span = s.friction().elapsed - before;
        // to round-off of the sum (a few ulps of the elapsed time)
        assert!((span - PERIOD).abs() < 1e-15, "sample {k}: {span:e} s");
    }
    assert!(s.steps() > 100);
}

#[test]
fn runs_are_deterministic_and_differ_from_the_fixed_step() {
    let plant = Plant::paper();
    let a = paper_run(
        &plant,
        0.1,
        &config(Stepper::Adaptive, 10e-6, DEFAULT_STEP_TOLERANCE),
    );
    let b = paper_run(
        &plant,
        0.1,
        &config(Stepper::Adaptive, 10e-6, DEFAULT_STEP_TOLERANCE),
    );
    assert_eq!(a, b);
    assert!(a.steps > 0 && a.steps < 100_000, "{} steps", a.steps);
    let fixed = paper_run(&plant, 0.1, &config(Stepper::FixedStep, 10e-6, 1e-8));
    assert_eq!(fixed.steps, 0);
    assert_ne!(a.position, fixed.position);
    // the tolerance is not used by the fixed step
    assert_eq!(
        fixed,
        paper_run(&plant, 0.1, &config(Stepper::FixedStep, 10e-6, 1e-6))
    );
}

#[test]
fn closed_loop_readings_equal_those_of_the_fixed_step_at_one_microsecond() {
    let plant = Plant::paper();
    for step in [0.1, -0.2] {
        let fixed = paper_run(&plant, step, &config(Stepper::FixedStep, 1e-6, 1e-8));
        let a = paper_run(
            &plant,
            step,
            &config(Stepper::Adaptive, 10e-6, DEFAULT_STEP_TOLERANCE),
        );
        assert_eq!(a.measured, fixed.measured, "step {step} mm");
        // the axis at rest or moving smoothly most of the 2 s: far fewer steps than the
        // fixed 10 us step's 200 000
        assert!(a.steps < 50_000, "step {step} mm: {} steps", a.steps);
        let error = worst(&a.position, &fixed.position);
        // mm: 0.2 nm
        assert!(error < 2e-7, "step {step} mm: {error:e} mm");
    }
}

#[test]
fn modulated_and_elastoplastic_contacts_run_and_match_the_fixed_step() {
    let varied = Plant {
        friction: Friction::LuGre(LuGre {
            variation: Some(FrictionVariation {
                static_amplitude: 0.2,
                coulomb_amplitude: 0.2,
                stiffness_amplitude: 0.2,
                seed: 3,
                ..FrictionVariation::none()
            }),
            dwell: Some(DwellStiction {
                gain: 0.3,
                time_constant: 0.5,
                stuck_speed: 1e-3,
                initial_dwell: 0.0,
            }),
            ..LuGre::paper()
        }),
        ..Plant::paper()
    };
    let elastic = Plant {
        friction: Friction::ElastoPlastic(ElastoPlastic::paper()),
        ..Plant::paper()
    };
    let none = Plant {
        friction: Friction::None,
        ..Plant::paper()
    };
    for plant in [varied, elastic, none] {
        let fixed = paper_run(&plant, 0.1, &config(Stepper::FixedStep, 1e-6, 1e-8));
        let a = paper_run(
            &plant,
            0.1,
            &config(Stepper::Adaptive, 10e-6, DEFAULT_STEP_TOLERANCE),
        );
        let error = worst(&a.position, &fixed.position);
        // mm: 1 nm (the dwell and variation states are updated per step)
        assert!(error < 1e-6, "{:?}: {error:e} mm", plant.friction);
    }
}

#[test]
fn unsupported_friction_is_refused_by_name_and_the_tolerance_is_checked() {
    for friction in [
        Friction::Coulomb(Coulomb::paper()),
        Friction::StictionSpring(StictionSpring::paper()),
    ] {
        let err = Stepper::Adaptive.check(&friction).unwrap_err();
        assert_eq!(err.parameter(), "stepper");
        assert!(err.to_string().contains("adaptive"), "{err}");
    }
    for ok in [
        Friction::None,
        Friction::LuGre(LuGre::paper()),
        Friction::ElastoPlastic(ElastoPlastic::paper()),
        Friction::Gms(Gms::paper()),
    ] {
        Stepper::Adaptive.check(&ok).unwrap();
    }
    assert_eq!(Stepper::from_name("adaptive").unwrap(), Stepper::Adaptive);
    for bad in [0.0, -1e-8, 1e-2, f64::NAN, f64::INFINITY] {
        let err = config(Stepper::Adaptive, 10e-6, bad)
            .validate()
            .unwrap_err();
        assert_eq!(err.parameter(), "step_tolerance");
        assert!(err.to_string().contains("1e-12"), "{err}");
    }
}

#[test]
fn the_work_budget_stops_a_run_that_needs_tiny_steps() {
    // a tolerance no step can meet: every step shrinks to the minimum
    let plant = Plant::paper();
    let c = config(Stepper::Adaptive, 1e-3, 1e-12);
    let mut s = adaptive_with(LuGre::paper().prepared(), 1e-12, 1e-3, 1e-3);
    // a budget of 100 attempts: stopped within one chunk of it
    let stop = s.hold(5.0, 4, 100, &AtomicBool::new(false)).unwrap_err();
    assert!(matches!(stop, HoldStop::OutOfBudget { .. }), "{stop:?}");
    assert!(s.steps() + s.rejected() <= 100 + SUBSTEP_CHUNK as u64);
    // and through the loop: Diverged naming the budget, at a time within the run
    let controller = ControllerSpec::Ppr(PprParams::paper())
        .build(1.0 / c.sample_rate)
        .unwrap();
    let stepper = adaptive_with(LuGre::paper().prepared(), 1e-12, 1e-6, 1e-3);
    match run_loop(
        stepper,
        controller,
        &plant,
        &[0.1],
        &c,
        &AtomicBool::new(false),
    ) {
        Err(Error::Diverged { time, reason, .. }) => {
            assert!(reason.contains("budget"), "{reason}");
            // stopped early, not at the end of the run
            assert!(time < c.duration, "{time}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_minimum_step_bounds_the_work_of_a_sample() {
    // the shortest step is accepted whatever its error: a sample ends after at most
    // span / MIN_STEP accepted steps even when every step fails its test
    let mut s = adaptive_with(LuGre::paper().prepared(), 1e-12, 1e-3, 1e-7);
    s.advance(5.0, 1); // 0.1 us
    assert!(s.steps() <= (1e-7 / MIN_STEP) as u64 + 2, "{}", s.steps());
    assert!(s.state().iter().all(|v| v.is_finite()));
}

#[test]
fn cancel_is_asked_within_a_sample() {
    let mut s = adaptive(LuGre::paper().prepared(), 1e-12);
    let stop = s.hold(5.0, 400, u64::MAX, &AtomicBool::new(true));
    assert_eq!(stop, Err(HoldStop::Cancelled));
    assert!(s.steps() + s.rejected() <= SUBSTEP_CHUNK as u64);
}

#[test]
fn a_non_finite_step_ends_the_sample_and_the_run_diverges() {
    use crate::controller::PidParams;
    let spec = ControllerSpec::Pid(PidParams {
        ki: 1e12,
        ..PidParams::proportional(1.0)
    });
    let c = SimulationConfig {
        stepper: Stepper::Adaptive,
        ..SimulationConfig::paper(0.2)
    };
    match simulate(&Plant::paper(), &spec, &[0.1], &c) {
        Err(Error::Diverged { time, .. }) => assert!(time > 0.0 && time <= 0.2, "{time}"),
        other => panic!("expected Diverged, got {other:?}"),
    }
}

#[test]
fn rodas3_runs_where_the_jacobian_is_exact_and_ros2_where_the_contact_varies_with_position() {
    let g = Plant::paper().screw_ratio;
    let with = |variation: Option<FrictionVariation>, dwell: Option<DwellStiction>| {
        let m = LuGre {
            variation,
            dwell,
            ..LuGre::paper()
        };
        let exact = match m.modulation(g) {
            Some(md) => m.prepared_with(md).jacobian_is_exact(),
            None => m.prepared().jacobian_is_exact(),
        };
        let elastic = ElastoPlastic {
            contact: m,
            ..ElastoPlastic::paper()
        };
        let elastic_exact = match elastic.modulation(g) {
            Some(md) => elastic.prepared_with(md).jacobian_is_exact(),
            None => elastic.prepared().jacobian_is_exact(),
        };
        assert_eq!(exact, elastic_exact);
        exact
    };
    let varied = FrictionVariation {
        stiffness_amplitude: 0.1,
        ..FrictionVariation::none()
    };
    let dwell = DwellStiction {
        gain: 0.3,
        time_constant: 0.5,
        stuck_speed: 1e-3,
        initial_dwell: 0.0,
    };
    assert!(with(None, None));
    assert!(
        with(Some(FrictionVariation::none()), None),
        "zero amplitudes"
    );
    assert!(with(None, Some(dwell)), "a dwell is constant within a step");
    assert!(!with(Some(varied), None));
    assert!(!with(Some(varied), Some(dwell)));
    assert!(NoFriction.jacobian_is_exact());
}
