//! Parameter paths: the dotted names (`plant.inertia`, `plant.friction.static_forward`,
//! `controller.kp`, `reference`) of the numeric fields a sweep can set. They are read from
//! the parameter descriptions ([`crate::parameters`]): every real, seed and count field of
//! the plant and controller in use is a path, and nothing else is.

use crate::controller::ControllerSpec;
use crate::error::{Error, Result};
use crate::parameters::{Described, Range, Slot, numeric_paths};
use crate::plant::Plant;

/// The plant, controller and step size of one trial: what the paths address.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    pub plant: Plant,
    pub controller: ControllerSpec,
    /// Step size, mm.
    pub reference: f64,
}

crate::describe! {
    Target: "target", template = Target {
        plant: Plant::paper(),
        controller: ControllerSpec::Ppr(crate::controller::PprParams::paper()),
        reference: 0.1,
    };
    plant: nested(Plant) { doc: "the plant" },
    controller: model(ControllerSpec) { doc: "the controller" },
    reference: real { unit: "mm", range: Range::finite(), doc: "the step size" },
}

/// Every path of `plant` and `controller`, in description order (the plant's fields, its
/// friction's, its sensor's, the controller's), then `reference`.
pub fn valid_paths(plant: &Plant, controller: &ControllerSpec) -> Vec<String> {
    let target = Target {
        plant: plant.clone(),
        controller: controller.clone(),
        reference: 0.0,
    };
    numeric_paths(&target)
        .into_iter()
        .map(|(path, _)| path)
        .collect()
}

/// The error for a path that `target` does not have; `name` is how the caller refers to it.
pub fn unknown_path(target: &Target, name: &str, path: &str) -> Error {
    Error::invalid_text(
        name,
        format!("{path:?}"),
        format!(
            "a parameter path of this plant and controller, one of: {}",
            valid_paths(&target.plant, &target.controller).join(", ")
        ),
    )
}

/// The numeric slot at `path`, if `target` has one.
fn numeric_slot<'a>(target: &'a mut Target, path: &str) -> Option<Slot<'a>> {
    match target.slot(path)? {
        slot @ (Slot::Real(..) | Slot::Seed(_) | Slot::Count(_)) => Some(slot),
        _ => None,
    }
}

/// Whether `target` has `path`.
pub fn has_path(target: &Target, path: &str) -> bool {
    // the slot lookup needs `&mut`; a clone keeps this a query
    numeric_slot(&mut target.clone(), path).is_some()
}

/// Sets the field at `path` to `value`. An unknown path is an error listing the valid ones;
/// an integer field given a value that is not a non-negative integer (below 2^53) is an
/// error named `path`. Range checks are the plant's and controller's `validate`.
pub fn set(target: &mut Target, path: &str, value: f64) -> Result<()> {
    let Some(slot) = numeric_slot(target, path) else {
        return Err(unknown_path(target, path, path));
    };
    let integer = || {
        if value.is_finite() && value >= 0.0 && value.fract() == 0.0 && value < 2f64.powi(53) {
            Ok(value as u64)
        } else {
            Err(Error::invalid(
                path,
                value,
                "a non-negative integer below 2^53",
            ))
        }
    };
    match slot {
        Slot::Real(x) => *x = value,
        Slot::Seed(s) => *s = integer()?,
        Slot::Count(n) => *n = integer()? as usize,
        _ => unreachable!("numeric_slot returns numeric slots only"),
    }
    Ok(())
}

/// The value at `path`, if `target` has it.
pub fn get(target: &Target, path: &str) -> Option<f64> {
    let mut copy = target.clone();
    match numeric_slot(&mut copy, path)? {
        Slot::Real(x) => Some(*x),
        Slot::Seed(s) => Some(*s as f64),
        Slot::Count(n) => Some(*n as f64),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::{PidParams, PprParams};
    use crate::friction::{
        Coulomb, DwellStiction, ElastoPlastic, Friction, FrictionVariation, Gms, LuGre,
        StictionSpring,
    };

    fn target(friction: Friction, controller: ControllerSpec) -> Target {
        Target {
            plant: Plant {
                friction,
                ..Plant::paper()
            },
            controller,
            reference: 0.1,
        }
    }

    fn all_targets() -> Vec<Target> {
        let varied = LuGre {
            variation: Some(FrictionVariation::none()),
            dwell: Some(DwellStiction {
                gain: 0.1,
                time_constant: 1.0,
                stuck_speed: 1e-3,
                initial_dwell: 0.0,
            }),
            ..LuGre::paper()
        };
        vec![
            target(Friction::None, ControllerSpec::Pid(PidParams::paper())),
            target(
                Friction::LuGre(LuGre::paper()),
                ControllerSpec::Ppr(PprParams::paper()),
            ),
            target(Friction::LuGre(varied), ControllerSpec::OpenLoop(vec![1.0])),
            target(
                Friction::ElastoPlastic(ElastoPlastic {
                    contact: varied,
                    ..ElastoPlastic::paper()
                }),
                ControllerSpec::Ppr(PprParams::paper()),
            ),
            target(
                Friction::Coulomb(Coulomb {
                    variation: Some(FrictionVariation::none()),
                    ..Coulomb::paper()
                }),
                ControllerSpec::Pid(PidParams::paper()),
            ),
            target(
                Friction::StictionSpring(StictionSpring::paper()),
                ControllerSpec::Ppr(PprParams::paper()),
            ),
            target(
                Friction::Gms(Gms::paper()),
                ControllerSpec::Ppr(PprParams::paper()),
            ),
            target(
                Friction::LuGre(LuGre::paper()),
                ControllerSpec::VariablePpr(crate::controller::VariablePprParams::paper_tuned()),
            ),
            target(
                Friction::LuGre(LuGre::paper()),
                ControllerSpec::Impulsive(crate::controller::ImpulsiveParams::paper_tuned()),
            ),
            target(
                Friction::LuGre(LuGre::paper()),
                ControllerSpec::AntiHuntPid(crate::controller::AntiHuntPidParams {
                    pid: PidParams::paper(),
                    integration_band: 0.0,
                    integral_limit: f64::INFINITY,
                    reset: crate::controller::IntegratorReset::VelocityReversal,
                }),
            ),
            target(
                Friction::None,
                ControllerSpec::LuGreObserverPid(crate::controller::LuGreObserverPidParams {
                    pid: PidParams::paper(),
                    friction: LuGre::paper(),
                    screw_ratio: 0.6,
                    amplifier_gain: 20.0,
                    torque_constant: 0.3,
                    resistance: 0.5,
                    observer_gain: 1.0,
                    velocity_time_constant: 0.0,
                }),
            ),
            target(
                Friction::LuGre(LuGre::paper()),
                ControllerSpec::DitherPid(crate::controller::DitherPidParams {
                    pid: PidParams::paper(),
                    dither_amplitude: 0.1,
                    dither_frequency: 50.0,
                    dither_wave: crate::controller::DitherWave::Square,
                }),
            ),
        ]
    }

    #[test]
    fn every_listed_path_can_be_read_and_set() {
        for t in all_targets() {
            let paths = valid_paths(&t.plant, &t.controller);
            for path in &paths {
                let mut copy = t.clone();
                set(&mut copy, path, 3.0).unwrap();
                assert_eq!(get(&copy, path), Some(3.0), "{path}");
                assert_ne!(copy, t, "{path} changed nothing");
            }
        }
        let t = &all_targets()[3];
        let paths = valid_paths(&t.plant, &t.controller);
        assert!(paths.contains(&"plant.friction.breakaway_ratio".to_string()));
        assert!(paths.contains(&"plant.friction.dwell.gain".to_string()));
        assert!(paths.contains(&"controller.ramp_slope".to_string()));
        let t = &all_targets()[6];
        let paths = valid_paths(&t.plant, &t.controller);
        for f in [
            "stiffness_forward",
            "coulomb_forward",
            "stribeck_shape",
            "elements",
            "spread",
            "attraction",
            "asperity_spread",
            "seed",
        ] {
            assert!(paths.contains(&format!("plant.friction.{f}")), "{f}");
        }
        let t = &all_targets()[5];
        let paths = valid_paths(&t.plant, &t.controller);
        for f in ["stiffness_forward", "bristle_damping", "static_backward"] {
            assert!(paths.contains(&format!("plant.friction.{f}")), "{f}");
        }
        assert!(!paths.contains(&"plant.friction.stribeck_velocity".to_string()));
    }

    #[test]
    fn unknown_paths_list_the_valid_ones() {
        for t in all_targets() {
            for bad in [
                "plant.nope",
                "plant.friction.breakaway_ratio_x",
                "controller.kd_",
                "x",
            ] {
                let err = set(&mut t.clone(), bad, 1.0).unwrap_err();
                assert_eq!(err.parameter(), bad);
                assert!(err.to_string().contains("plant.inertia, "), "{err}");
            }
        }
        // paths of a model not in use are unknown
        let t = &all_targets()[0];
        assert!(!has_path(t, "plant.friction.static_forward"));
        assert!(!has_path(t, "controller.pulse_level"));
        assert!(!has_path(
            &all_targets()[1],
            "plant.friction.variation.seed"
        ));
    }

    #[test]
    fn integer_fields_take_integers_only() {
        let mut t = all_targets()[2].clone();
        set(&mut t, "plant.friction.variation.seed", 12.0).unwrap();
        assert_eq!(t.plant.friction.variation().unwrap().seed, 12);
        let err = set(&mut t, "plant.friction.variation.modes", 2.5).unwrap_err();
        assert_eq!(err.parameter(), "plant.friction.variation.modes");
    }
    /// A target of every friction kind with every controller kind (from the descriptions'
    /// kinds), the optional parts present.
    fn every_kind() -> Vec<Target> {
        use crate::parameters::{ModelSlot, Models, Slot};
        let mut out = Vec::new();
        for (friction, _) in Friction::KINDS {
            for (controller, _) in ControllerSpec::KINDS {
                let mut t = Target::template();
                t.plant.friction.set_kind(friction, "f").unwrap();
                t.controller.set_kind(controller, "c").unwrap();
                for part in ["plant.friction.variation", "plant.friction.dwell"] {
                    if let Some(Slot::Optional(o)) = t.slot(part) {
                        o.fill();
                    }
                }
                out.push(t);
            }
        }
        out
    }

    #[test]
    fn every_kind_has_a_valid_template() {
        for t in every_kind() {
            t.plant.validate().unwrap();
            t.controller.validate().unwrap();
        }
    }

    /// A value just outside `range` below (`low`) or above, if there is one.
    fn outside(range: Range, low: bool) -> Option<f64> {
        let (end, closed, away) = if low {
            (range.low, range.low_closed, -1.0)
        } else {
            (range.high, range.high_closed, 1.0)
        };
        match (end.is_finite(), closed) {
            (true, true) => Some(end + away * end.abs().max(1.0)),
            (true, false) => Some(end),
            (false, false) => Some(end), // an open infinite end: infinity is refused
            (false, true) => None,
        }
    }

    #[test]
    fn every_described_field_is_a_path_and_refused_out_of_range_by_its_name() {
        use crate::parameters::{Entry, numeric_paths};
        let mut checked = 0;
        for t in every_kind() {
            let paths = valid_paths(&t.plant, &t.controller);
            for (path, field) in numeric_paths(&t) {
                assert!(paths.contains(&path), "{path}");
                if path == "reference" {
                    continue; // checked by the loop (a finite reference), not by `validate`
                }
                let (range, integer) = match field.entry {
                    Entry::Real { range, .. } => (range, false),
                    Entry::Count { range, .. } => (range, true),
                    _ => continue,
                };
                for low in [true, false] {
                    let Some(value) = outside(range, low) else {
                        continue;
                    };
                    if integer && value < 0.0 {
                        continue; // a count below 0 is no count: `set` refuses it
                    }
                    let mut bad = t.clone();
                    set(&mut bad, &path, value).unwrap();
                    let err = bad
                        .plant
                        .validate()
                        .and_then(|_| bad.controller.validate())
                        .err()
                        .unwrap_or_else(|| panic!("{path} = {value} accepted"));
                    assert_eq!(err.parameter(), path, "{path} = {value}: {err}");
                    checked += 1;
                }
            }
        }
        assert!(checked > 1000, "{checked}");
    }
}
