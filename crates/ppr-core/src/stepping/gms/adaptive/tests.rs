//! Tests of the adaptive GMS stepper against the fixed sub-step one: the paper's six steps
//! under PPR, open-loop pulses, breakaway at `T_s`, convergence, never-hang.

use super::*;
use crate::config::{DEFAULT_STEP_TOLERANCE, Stepper};
use crate::controller::{ControllerSpec, PprParams};
use crate::dynamics::ANGLE;
use crate::friction::{ElementLaw, Friction};
use crate::plant::Plant;
use crate::simulation::{run_loop, simulate};
use crate::stepping::adaptive::tests::config;
use crate::trajectory::Trajectory;
use std::sync::atomic::AtomicBool;

pub(super) const PERIOD: f64 = 4e-3;

/// The equal-force GMS of the tests: four elements, asperities redrawn at every stick.
fn equal_force() -> Gms {
    Gms {
        element_law: ElementLaw::EqualForce,
        asperity_spread: 0.2,
        seed: 5,
        ..Gms::paper()
    }
}

pub(super) fn gms_plant(model: Gms) -> Plant {
    Plant {
        friction: Friction::Gms(model),
        ..Plant::paper()
    }
}

/// A 2 s PPR step of `step` mm on the fixed sub-step `h` (below the 1 us a configuration
/// accepts too: the loop is run on the stepper directly).
fn fixed(model: Gms, step: f64, h: f64) -> Trajectory {
    let plant = gms_plant(model);
    let c = config(Stepper::FixedStep, h, DEFAULT_STEP_TOLERANCE);
    let ppr = ControllerSpec::Ppr(PprParams::paper())
        .build(PERIOD)
        .unwrap();
    let stepper = GmsStepper::new(Motor::new(&plant), model, h);
    run_loop(stepper, ppr, &plant, &[step], &c, &AtomicBool::new(false)).unwrap()
}

/// The same step on the adaptive stepper at `tolerance` (mm).
pub(super) fn adaptive(model: Gms, step: f64, tolerance: f64) -> Trajectory {
    let c = config(Stepper::Adaptive, 10e-6, tolerance);
    let ppr = ControllerSpec::Ppr(PprParams::paper());
    simulate(&gms_plant(model), &ppr, &[step], &c).unwrap()
}

/// `(final, peak)` position errors of `run` against `reference`, mm (the peak along the step).
fn errors(run: &Trajectory, reference: &Trajectory, step: f64) -> (f64, f64) {
    let peak = |t: &Trajectory| {
        t.position
            .iter()
            .map(|y| y * step.signum())
            .fold(f64::MIN, f64::max)
    };
    let last = |t: &Trajectory| *t.position.last().unwrap();
    (
        (last(run) - last(reference)).abs(),
        (peak(run) - peak(reference)).abs(),
    )
}

/// The paper's six steps on `model`: the adaptive stepper at the default tolerance has final
/// and peak errors at most the fixed 10 us step's, against the fixed step at 0.25 us (`fine`
/// for the steps listed in it), and needs fewer steps than the fixed step's 200 000.
fn paper_steps_meet_the_bar(model: Gms, fine: &[(f64, f64)]) {
    for step in [0.05, 0.1, 0.2, -0.05, -0.1, -0.2] {
        let h = fine
            .iter()
            .find(|(s, _)| *s == step)
            .map_or(0.25e-6, |f| f.1);
        let reference = fixed(model, step, h);
        let coarse = errors(&fixed(model, step, 10e-6), &reference, step);
        let a = adaptive(model, step, DEFAULT_STEP_TOLERANCE);
        let got = errors(&a, &reference, step);
        println!(
            "{:?} {step:+} mm (reference {h:e} s): adaptive final {:.2e} peak {:.2e} mm \
             ({} steps, {} rejected), fixed 10 us final {:.2e} peak {:.2e} mm",
            model.element_law, got.0, got.1, a.steps, a.refinements, coarse.0, coarse.1
        );
        assert!(got.0 <= coarse.0, "{step}: final {got:?} vs {coarse:?}");
        assert!(got.1 <= coarse.1, "{step}: peak {got:?} vs {coarse:?}");
        assert!(a.steps < 200_000, "{step}: {} steps", a.steps);
    }
}

#[test]
fn paper_steps_on_the_paper_gms_beat_the_fixed_ten_microsecond_step() {
    paper_steps_meet_the_bar(Gms::paper(), &[]);
}

#[test]
fn paper_steps_on_an_equal_force_gms_beat_the_fixed_ten_microsecond_step() {
    // +0.2 mm: the fixed step's readings at 0.25 and 0.125 us part from the adaptive's at
    // sample 53 (final positions 0.20038 against 0.20046 mm); at 0.0625 us they are the
    // adaptive's (final within 1.2e-7 mm). A breakaway where the threshold falls with the
    // speed is clamped to the threshold at the fixed sub-step's end, a first-order bias of
    // the element force (`a_threshold_drop_breakaway_converges_to_the_located_one`).
    paper_steps_meet_the_bar(equal_force(), &[(0.2, 0.0625e-6)]);
}

/// Open loop, from rest: pulses of `1.5 u_m` for 12 ms every 200 ms, rest between
/// (breakaway, slip, stick), `seconds` long; the angles every sample, rad.
fn pulses<S: PlantStepper>(stepper: &mut S, per_sample: usize, seconds: f64) -> Vec<f64> {
    let plant = Plant::paper();
    let u_m = 0.44 / plant.torque_per_volt();
    let samples = (seconds / PERIOD).round() as usize;
    (0..samples)
        .map(|k| {
            let u = if k % 50 < 3 { 1.5 * u_m } else { 0.0 };
            stepper.advance(u, per_sample);
            stepper.observe(u).angle
        })
        .collect()
}

pub(super) fn worst(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

pub(super) fn adaptive_stepper(model: Gms, tolerance: f64) -> AdaptiveGmsStepper {
    let plant = Plant::paper();
    let substep = PERIOD / 400.0;
    AdaptiveGmsStepper::new(
        Motor::new(&plant),
        model,
        tolerance,
        plant.screw_ratio,
        1e-3,
        substep,
    )
}

#[test]
fn open_loop_pulses_converge_with_the_tolerance_and_the_fixed_step_converges_to_them() {
    let plant = Plant::paper();
    for model in [Gms::paper(), equal_force()] {
        let reference = pulses(&mut adaptive_stepper(model, 1e-11), 400, 0.8);
        let mut last = f64::INFINITY;
        for tolerance in [1e-6, 1e-7, 1e-8] {
            let mut s = adaptive_stepper(model, tolerance);
            let error = worst(&pulses(&mut s, 400, 0.8), &reference) * plant.screw_ratio;
            println!(
                "{:?} tol {tolerance:e}: {error:.3e} mm, {} steps",
                model.element_law,
                s.steps()
            );
            assert!(
                error < last,
                "tol {tolerance:e}: {error:e} mm not below {last:e}"
            );
            assert!(error < 100.0 * tolerance, "tol {tolerance:e}: {error:e} mm");
            last = error;
        }
        // the fixed step (first order at the breakaways) approaches the same motion
        let mut previous = f64::INFINITY;
        for h in [1e-6, 0.5e-6, 0.25e-6] {
            let per = (PERIOD / h).round() as usize;
            let mut s = GmsStepper::new(Motor::new(&plant), model, h);
            let error = worst(&pulses(&mut s, per, 0.8), &reference) * plant.screw_ratio;
            println!("{:?} fixed {h:e} s: {error:.3e} mm", model.element_law);
            assert!(
                error < 0.8 * previous,
                "h {h:e}: {error:e} vs {previous:e} mm"
            );
            previous = error;
        }
        assert!(
            last < previous,
            "adaptive 1e-8 {last:e} vs fixed 0.25 us {previous:e} mm"
        );
    }
}

#[test]
fn a_threshold_drop_breakaway_converges_to_the_located_one() {
    // the equal-force model under the voltages PPR gives it for +0.2 mm (the fixed 1 us
    // run's), open loop over the first 25 samples: the elements stick at sample 23 and break
    // away again as the speed rises and their thresholds alpha_i m_i |s(omega)| fall onto
    // their forces. The element forces at sample 25: the fixed step's differences to the
    // adaptive's at 1e-10 mm halve with its sub-step (first order; measured 4.7e-5,
    // 2.3e-5, 1.1e-5 N m), the default tolerance's (9e-7 N m) far smaller
    let plant = gms_plant(equal_force());
    let c = SimulationConfig {
        duration: 0.1,
        ..config(Stepper::FixedStep, 1e-6, DEFAULT_STEP_TOLERANCE)
    };
    let voltages = simulate(&plant, &ControllerSpec::Ppr(PprParams::paper()), &[0.2], &c)
        .unwrap()
        .control;
    let forces_adaptive = |tolerance: f64| {
        let mut s = adaptive_stepper(equal_force(), tolerance);
        for u in &voltages[..25] {
            s.advance(*u, 400);
        }
        assert_eq!(s.contact().stuck(), 0, "the elements slip again");
        assert_eq!(s.contact().sticks[..4], [1; 4], "one stick each");
        s.contact().forces().to_vec()
    };
    let located = forces_adaptive(1e-10);
    let tight = worst(&forces_adaptive(DEFAULT_STEP_TOLERANCE), &located);
    let mut previous = f64::INFINITY;
    for h in [0.25e-6, 0.125e-6, 0.0625e-6] {
        let mut s = GmsStepper::new(Motor::new(&plant), equal_force(), h);
        for u in &voltages[..25] {
            s.advance(*u, (PERIOD / h).round() as usize);
        }
        let d = worst(s.forces(), &located);
        println!("fixed {h:e} s: {d:.3e} N m; adaptive at the default tolerance {tight:.3e} N m");
        assert!(d < 0.7 * previous, "{h:e}: {d:e} vs {previous:e}");
        previous = d;
    }
    assert!(tight < 0.1 * previous, "{tight:e} vs {previous:e}");
}

#[test]
fn breakaway_peaks_at_t_s_under_a_slow_ramp() {
    // v_s large: s(v) = T_s at the ramp's crawl speeds, the virgin curve reaches T_s. The
    // friction sum F_i every 10 us until the last element slips
    for law in [ElementLaw::EqualStiffness, ElementLaw::EqualForce] {
        let model = Gms {
            element_law: law,
            stribeck_velocity: 10.0,
            ..Gms::paper()
        };
        let plant = Plant::paper();
        let u_m = 0.44 / plant.torque_per_volt();
        let mut s = adaptive_stepper(model, DEFAULT_STEP_TOLERANCE);
        let mut peak = 0.0f64;
        for k in 0..=400_000 {
            peak = peak.max(s.contact().forces().iter().sum::<f64>());
            s.advance(1.2 * u_m * k as f64 / 400_000.0, 1);
            if s.contact().stuck() == 0 {
                break;
            }
        }
        println!("{law:?}: peak {peak} N m, {} steps", s.steps());
        assert_eq!(s.contact().stuck(), 0, "{law:?}: every element slipped");
        assert!((peak / 0.44 - 1.0).abs() < 1e-3, "{law:?}: {peak}");
    }
}

#[test]
fn the_work_budget_and_cancel_stop_a_sample() {
    let mut s = adaptive_stepper(Gms::paper(), 1e-12);
    let stop = s.hold(5.0, 400, 100, &AtomicBool::new(false)).unwrap_err();
    assert!(matches!(stop, HoldStop::OutOfBudget { .. }), "{stop:?}");
    let chunk = crate::config::SUBSTEP_CHUNK as u64;
    assert!(s.steps() + s.refinements() <= 100 + chunk);
    let mut s = adaptive_stepper(Gms::paper(), 1e-12);
    let stop = s.hold(5.0, 400, u64::MAX, &AtomicBool::new(true));
    assert_eq!(stop, Err(HoldStop::Cancelled));
    assert!(s.steps() + s.refinements() <= chunk);
}

#[test]
fn sample_instants_are_hit_and_runs_repeat_bit_for_bit() {
    let mut a = adaptive_stepper(equal_force(), DEFAULT_STEP_TOLERANCE);
    let mut b = adaptive_stepper(equal_force(), DEFAULT_STEP_TOLERANCE);
    let (pa, pb) = (pulses(&mut a, 400, 0.4), pulses(&mut b, 400, 0.4));
    assert_eq!(pa, pb);
    assert_eq!(a.steps(), b.steps());
    // one long advance lands on the same instant as 100 sample-long ones, to the tolerance
    let mut held = adaptive_stepper(Gms::paper(), DEFAULT_STEP_TOLERANCE);
    let mut sampled = adaptive_stepper(Gms::paper(), DEFAULT_STEP_TOLERANCE);
    held.advance(0.3, 40_000);
    for _ in 0..100 {
        sampled.advance(0.3, 400);
    }
    let (x, y) = (
        held.contact().state()[ANGLE],
        sampled.contact().state()[ANGLE],
    );
    assert!((x - y).abs() * Plant::paper().screw_ratio < 1e-6, "{x} {y}");
    assert!(sampled.proposal() > 1e-5, "{}", sampled.proposal());
}

/// A stuck element loaded to just below its threshold at a step's start whose force rises
/// above it inside the step and falls back by the end: `crossing` finds the breakaway the
/// ends do not show, at the fraction the linear interpolation of the event function between
/// the start and the interior instant gives (here a quarter of the step): at the speed's
/// zero when the motion reverses (where the threshold is `alpha m T_s`), at the midpoint
/// otherwise.
#[test]
fn a_breakaway_inside_the_step_that_its_ends_do_not_show_is_found() {
    let h = 1e-3;
    // (omega0, omega1): a reversal slow enough that the force's rise beats the threshold's
    // drop with speed, and a slip far above v_s (the level T_c all along)
    for (omega0, omega1) in [(1e-6, -1e-6), (1.0, 0.5)] {
        let mut s = adaptive_stepper(Gms::paper(), DEFAULT_STEP_TOLERANCE);
        let c = s.contact_mut();
        let m = c.model;
        let scale = c.alpha[0] * c.multiplier[0];
        let levels = c.start_levels();
        let threshold = |omega: f64| scale * m.stribeck_pair_with(&levels, omega).side(1.0);
        // the Hermite interpolant's interior deflection with no increment over the step
        // (the speed's zero of a symmetric reversal and the midpoint are both at 0.5)
        let tau = 0.5;
        let z = (tau * tau * tau - 2.0 * tau * tau + tau) * h * omega0
            + (tau * tau * tau - tau * tau) * h * omega1;
        let rise = c.k_forward[0] * z;
        let inner = if omega1 < 0.0 {
            threshold(0.0)
        } else {
            threshold(0.5 * (omega0 + omega1))
        };
        let drop = inner - threshold(omega0);
        assert!(rise > drop && drop >= 0.0, "{rise:e} {drop:e}");
        let f0 = threshold(omega0) - 0.5 * (rise - drop);
        c.deflection[0] = f0 / c.k_forward[0];
        c.force[0] = f0;
        c.x[SPEED] = omega0;
        let mut next = c.x;
        next[SPEED] = omega1;
        next[BRISTLE] = 0.0;
        let step = FrozenStep {
            next,
            forces: c.force,
            chain: [0.0; 2],
            chain_estimate: [0.0; 2],
            estimate: crate::dynamics::State::zeros(),
            force_error: 0.0,
        };
        let (fraction, _) = s.crossing(&step, h);
        let fraction = fraction.unwrap_or_else(|| {
            panic!("{omega0} {omega1}: no breakaway; rise {rise:e} drop {drop:e} f0 {f0:e}")
        });
        assert!(
            (fraction - 0.25).abs() < 1e-6,
            "{omega0} {omega1}: {fraction}"
        );
        // the same step with the interior load short of the threshold: none
        let c = s.contact_mut();
        c.deflection[0] = (inner - 1.1 * rise) / c.k_forward[0];
        c.force[0] = c.k_forward[0] * c.deflection[0];
        let step = FrozenStep {
            forces: c.force,
            ..step
        };
        assert_eq!(s.crossing(&step, h).0, None, "{omega0} {omega1}");
    }
}
