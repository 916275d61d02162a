//! Issue 12's accuracy bar on GMS (issue 23: "the six steps replayed within 0.2 nm with
//! identical readings, for LuGre and for GMS against a fixed 0.25 us step"): the adaptive
//! stepper's closed-loop voltages of the paper's six 2 s PPR steps at the default tolerance,
//! replayed open loop, on `GMS.paper()` and on the `gms_keeps_table1` preset (read from its
//! record, `python/ppr/data/search_table1.json`).
//!
//! The reference is the replay on the adaptive stepper at 1e-11 mm, not the fixed 0.25 us
//! step: the fixed step is first order at the breakaways and its replay is itself up to
//! 1.65 nm (`GMS.paper()`, -0.2 mm; `gms_keeps_table1` 0.26 nm) from the motion it converges
//! to as its sub-step halves (0.25, 0.125, 0.0625 us: 1.65, 0.63, 0.39 nm on `GMS.paper()`
//! -0.2 mm), which is the reference's to 0.05 nm. The test checks that convergence on two
//! steps per model, so the reference is the fixed step's limit, not the adaptive stepper's
//! own.

use super::tests::{PERIOD, adaptive, adaptive_stepper, gms_plant, worst};
use crate::config::DEFAULT_STEP_TOLERANCE;
use crate::dynamics::Motor;
use crate::friction::{ElementLaw, Gms, LuGre};
use crate::stepping::PlantStepper;
use crate::stepping::gms::GmsStepper;
use crate::trajectory::Trajectory;

/// The search's record of the `gms_keeps_table1` preset.
const SEARCH_RECORD: &str = include_str!("../../../../../../python/ppr/data/search_table1.json");

/// The value of `name=` in the preset's friction (`"friction": "GMS(...)"` of the record's
/// `"preset"`).
fn recorded(name: &str) -> f64 {
    let preset = &SEARCH_RECORD[SEARCH_RECORD.find("\"preset\"").expect("a preset")..];
    let friction = &preset[preset.find("\"friction\": \"GMS(").expect("its friction")..];
    let key = [format!("({name}="), format!(" {name}=")];
    let (at, key) = key
        .iter()
        .find_map(|k| friction.find(k.as_str()).map(|at| (at, k)))
        .expect(name);
    let start = at + key.len();
    let end = start + friction[start..].find([',', ')']).expect("a value");
    friction[start..end].parse().expect(name)
}

/// The `gms_keeps_table1` preset: Table 1's levels (`Gms::paper()`'s) and its break-away
/// stiffness `K_s` (`LuGre::paper()`'s), the free parameters from the search's record.
pub(super) fn keeps_table1() -> Gms {
    let friction = &SEARCH_RECORD[SEARCH_RECORD.find("\"preset\"").unwrap()..];
    assert!(friction.contains("element_law='equal_stiffness'") && recorded("elements") == 4.0);
    let model = Gms {
        stiffness_forward: recorded("stiffness_forward"),
        stiffness_backward: recorded("stiffness_backward"),
        stribeck_velocity: recorded("stribeck_velocity"),
        stribeck_shape: recorded("stribeck_shape"),
        spread: recorded("spread"),
        attraction: recorded("attraction"),
        bristle_damping: recorded("bristle_damping"),
        asperity_spread: recorded("asperity_spread"),
        element_law: ElementLaw::EqualStiffness,
        elements: 4,
        ..Gms::paper()
    };
    // every Table 1 value kept: the levels, and K_s as the secant stiffness to the last
    // element's break-away, K N^-1 sum_i (i/N)^p (equal stiffness)
    let share: f64 = (1..=4)
        .map(|i| (i as f64 / 4.0).powf(model.spread))
        .sum::<f64>()
        / 4.0;
    let lugre = LuGre::paper();
    for (k, ks) in [
        (model.stiffness_forward, lugre.stiffness_forward),
        (model.stiffness_backward, lugre.stiffness_backward),
    ] {
        assert!((k * share / ks - 1.0).abs() < 1e-12, "{k} {share} {ks}");
    }
    assert_eq!(model.levels, LuGre::paper().levels);
    model
}

/// The positions (mm) at every sample of `run`'s voltages replayed open loop on `stepper`
/// advanced `per` sub-steps a sample.
fn replayed<S: PlantStepper>(run: &Trajectory, mut stepper: S, per: usize, screw: f64) -> Vec<f64> {
    (0..run.position.len())
        .map(|k| {
            let y = stepper.observe(0.0).angle * screw;
            if k + 1 < run.position.len() {
                stepper.advance(run.control[k], per);
            }
            y
        })
        .collect()
}

/// The six steps on `model`: every sample's true position within 0.2 nm of the replay at
/// 1e-11 mm and every sensor reading that replay's; on +0.05 and -0.2 mm the fixed step's
/// replay approaches that reference as its sub-step halves (0.25 -> 0.125 us).
fn replay_meets_the_bar(model: Gms) {
    let plant = gms_plant(model);
    let screw = plant.screw_ratio;
    for step in [0.05, 0.1, 0.2, -0.05, -0.1, -0.2] {
        let a = adaptive(model, step, DEFAULT_STEP_TOLERANCE);
        let reference = replayed(&a, adaptive_stepper(model, 1e-11), 400, screw);
        let error = worst(&a.position, &reference);
        for (k, (y, r)) in a.position.iter().zip(&reference).enumerate() {
            let (read, expected) = (plant.sensor.quantise(*y), plant.sensor.quantise(*r));
            assert_eq!(read, expected, "{step} mm: reading at sample {k}");
        }
        let mut fixed = String::new();
        if step == 0.05 || step == -0.2 {
            let off = |h: f64| {
                let s = GmsStepper::new(Motor::new(&plant), model, h);
                worst(
                    &replayed(&a, s, (PERIOD / h).round() as usize, screw),
                    &reference,
                )
            };
            let (coarse, fine) = (off(0.25e-6), off(0.125e-6));
            assert!(
                fine < 0.7 * coarse,
                "{step} mm: fixed {coarse:e}, {fine:e} mm"
            );
            fixed = format!(
                "; fixed 0.25 / 0.125 us {:.3} / {:.3} nm",
                coarse * 1e6,
                fine * 1e6
            );
        }
        println!(
            "{step:+} mm: {:.4} nm from the reference ({} steps, {} rejected){fixed}",
            error * 1e6,
            a.steps,
            a.refinements
        );
        assert!(error < 2e-7, "{step} mm: {error:e} mm");
    }
}

#[test]
fn paper_gms_replayed_is_within_the_bar_with_identical_readings() {
    replay_meets_the_bar(Gms::paper());
}

#[test]
fn table1_gms_replayed_is_within_the_bar_with_identical_readings() {
    replay_meets_the_bar(keeps_table1());
}
