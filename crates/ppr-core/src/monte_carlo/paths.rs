//! Parameter paths: the dotted names (`plant.inertia`, `plant.friction.static_forward`,
//! `controller.kp`, `reference`) of the numeric fields a sweep can set.

use crate::controller::{ControllerSpec, PidParams, PprParams};
use crate::error::{Error, Result};
use crate::friction::{DwellStiction, Friction, FrictionVariation, Levels, LuGre};
use crate::plant::Plant;

const PLANT: [&str; 10] = [
    "inertia",
    "damping_forward",
    "damping_backward",
    "screw_ratio",
    "amplifier_gain",
    "back_emf_constant",
    "torque_constant",
    "inductance",
    "resistance",
    "voltage_limit",
];
const LEVELS: [&str; 4] = [
    "coulomb_forward",
    "coulomb_backward",
    "static_forward",
    "static_backward",
];
const CONTACT: [&str; 5] = [
    "stiffness_forward",
    "stiffness_backward",
    "stribeck_velocity",
    "bristle_damping",
    "viscous",
];
const SPRING: [&str; 3] = ["stiffness_forward", "stiffness_backward", "bristle_damping"];
const GMS: [&str; 14] = [
    "stiffness_forward",
    "stiffness_backward",
    "coulomb_forward",
    "coulomb_backward",
    "static_forward",
    "static_backward",
    "stribeck_velocity",
    "stribeck_shape",
    "elements",
    "spread",
    "attraction",
    "bristle_damping",
    "viscous",
    "asperity_spread",
];
const VARIATION: [&str; 7] = [
    "static_amplitude",
    "coulomb_amplitude",
    "stiffness_amplitude",
    "correlation_length",
    "seed",
    "modes",
    "start_position",
];
const DWELL: [&str; 4] = ["gain", "time_constant", "stuck_speed", "initial_dwell"];
const PID: [&str; 3] = ["kp", "ki", "kd"];
const PPR: [&str; 6] = [
    "kp",
    "stick_velocity",
    "pulse_error_limit",
    "target_tolerance",
    "pulse_level",
    "ramp_slope",
];
const IMPULSIVE: [&str; 8] = [
    "kp",
    "kd",
    "switch_error",
    "tolerance",
    "pulse_height",
    "model_gain",
    "model_offset",
    "stop_time",
];
/// The fields the compensators add to [`PID`] or [`PPR`].
const VARIABLE_PPR: [&str; 2] = ["pulse_start", "pulse_growth"];
const ANTI_HUNT_PID: [&str; 2] = ["integration_band", "integral_limit"];
const LUGRE_OBSERVER_PID: [&str; 6] = [
    "observer_gain",
    "velocity_time_constant",
    "screw_ratio",
    "amplifier_gain",
    "torque_constant",
    "resistance",
];
const DITHER_PID: [&str; 2] = ["dither_amplitude", "dither_frequency"];

/// The plant, controller and step size of one trial: what the paths address.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    pub plant: Plant,
    pub controller: ControllerSpec,
    /// Step size, mm.
    pub reference: f64,
}

/// Every path of `plant` and `controller`, in a fixed order (plant, friction, variation,
/// dwell, sensor, controller, reference).
pub fn valid_paths(plant: &Plant, controller: &ControllerSpec) -> Vec<String> {
    let mut out: Vec<String> = PLANT.iter().map(|f| format!("plant.{f}")).collect();
    let friction = |f: &str| format!("plant.friction.{f}");
    match &plant.friction {
        Friction::None => {}
        Friction::LuGre(_) => out.extend(CONTACT.iter().chain(&LEVELS).map(|f| friction(f))),
        Friction::ElastoPlastic(_) => out.extend(
            CONTACT
                .iter()
                .chain(&LEVELS)
                .chain(&["breakaway_ratio"])
                .map(|f| friction(f)),
        ),
        Friction::Coulomb(_) => out.extend(LEVELS.iter().map(|f| friction(f))),
        Friction::StictionSpring(_) => {
            out.extend(SPRING.iter().chain(&LEVELS).map(|f| friction(f)))
        }
        Friction::Gms(_) => out.extend(GMS.iter().chain(&["seed"]).map(|f| friction(f))),
    }
    if plant.friction.variation().is_some() {
        out.extend(
            VARIATION
                .iter()
                .map(|f| friction(&format!("variation.{f}"))),
        );
    }
    if plant.friction.dwell().is_some() {
        out.extend(DWELL.iter().map(|f| friction(&format!("dwell.{f}"))));
    }
    out.push("plant.sensor.resolution".into());
    out.push("plant.sensor.noise_std".into());
    // (the base controller's fields, the compensator's own)
    let (base, extra): (&[&str], &[&str]) = match controller {
        ControllerSpec::Pid(_) => (&PID, &[]),
        ControllerSpec::Ppr(_) => (&PPR, &[]),
        ControllerSpec::OpenLoop(_) => (&[], &[]),
        ControllerSpec::VariablePpr(_) => (&PPR, &VARIABLE_PPR),
        ControllerSpec::Impulsive(_) => (&IMPULSIVE, &[]),
        ControllerSpec::AntiHuntPid(_) => (&PID, &ANTI_HUNT_PID),
        ControllerSpec::LuGreObserverPid(_) => (&PID, &LUGRE_OBSERVER_PID),
        ControllerSpec::DitherPid(_) => (&PID, &DITHER_PID),
    };
    out.extend(base.iter().chain(extra).map(|f| format!("controller.{f}")));
    if let ControllerSpec::LuGreObserverPid(_) = controller {
        let nominal = CONTACT.iter().chain(&LEVELS);
        out.extend(nominal.map(|f| format!("controller.friction.{f}")));
    }
    out.push("reference".into());
    out
}

/// Where a path points.
enum Slot<'a> {
    Real(&'a mut f64),
    /// An integer field (`variation.seed`, `variation.modes`, GMS `elements`): set from an
    /// integer value.
    Integer(IntegerSlot<'a>),
}

enum IntegerSlot<'a> {
    Seed(&'a mut u64),
    /// A count: the modes of a variation (`variation.modes`) or the elements of GMS
    /// (`elements`).
    Count(&'a mut usize),
}

fn levels_slot<'a>(levels: &'a mut Levels, field: &str) -> Option<&'a mut f64> {
    Some(match field {
        "coulomb_forward" => &mut levels.coulomb_forward,
        "coulomb_backward" => &mut levels.coulomb_backward,
        "static_forward" => &mut levels.static_forward,
        "static_backward" => &mut levels.static_backward,
        _ => return None,
    })
}

fn contact_slot<'a>(m: &'a mut LuGre, field: &str) -> Option<Slot<'a>> {
    if let Some(rest) = field.strip_prefix("variation.") {
        return m.variation.as_mut().and_then(|v| variation_slot(v, rest));
    }
    if let Some(rest) = field.strip_prefix("dwell.") {
        return m.dwell.as_mut().and_then(|d| dwell_slot(d, rest));
    }
    Some(Slot::Real(match field {
        "stiffness_forward" => &mut m.stiffness_forward,
        "stiffness_backward" => &mut m.stiffness_backward,
        "stribeck_velocity" => &mut m.stribeck_velocity,
        "bristle_damping" => &mut m.bristle_damping,
        "viscous" => &mut m.viscous,
        other => levels_slot(&mut m.levels, other)?,
    }))
}

fn variation_slot<'a>(v: &'a mut FrictionVariation, field: &str) -> Option<Slot<'a>> {
    Some(match field {
        "static_amplitude" => Slot::Real(&mut v.static_amplitude),
        "coulomb_amplitude" => Slot::Real(&mut v.coulomb_amplitude),
        "stiffness_amplitude" => Slot::Real(&mut v.stiffness_amplitude),
        "correlation_length" => Slot::Real(&mut v.correlation_length),
        "start_position" => Slot::Real(&mut v.start_position),
        "seed" => Slot::Integer(IntegerSlot::Seed(&mut v.seed)),
        "modes" => Slot::Integer(IntegerSlot::Count(&mut v.modes)),
        _ => return None,
    })
}

fn dwell_slot<'a>(d: &'a mut DwellStiction, field: &str) -> Option<Slot<'a>> {
    Some(Slot::Real(match field {
        "gain" => &mut d.gain,
        "time_constant" => &mut d.time_constant,
        "stuck_speed" => &mut d.stuck_speed,
        "initial_dwell" => &mut d.initial_dwell,
        _ => return None,
    }))
}

fn friction_slot<'a>(friction: &'a mut Friction, field: &str) -> Option<Slot<'a>> {
    match friction {
        Friction::None => None,
        Friction::LuGre(m) => contact_slot(m, field),
        Friction::ElastoPlastic(m) => {
            if field == "breakaway_ratio" {
                Some(Slot::Real(&mut m.breakaway_ratio))
            } else {
                contact_slot(&mut m.contact, field)
            }
        }
        Friction::Coulomb(m) => {
            if let Some(rest) = field.strip_prefix("variation.") {
                return m.variation.as_mut().and_then(|v| variation_slot(v, rest));
            }
            if let Some(rest) = field.strip_prefix("dwell.") {
                return m.dwell.as_mut().and_then(|d| dwell_slot(d, rest));
            }
            levels_slot(&mut m.levels, field).map(Slot::Real)
        }
        Friction::StictionSpring(m) => Some(Slot::Real(match field {
            "stiffness_forward" => &mut m.stiffness_forward,
            "stiffness_backward" => &mut m.stiffness_backward,
            "bristle_damping" => &mut m.bristle_damping,
            other => levels_slot(&mut m.levels, other)?,
        })),
        Friction::Gms(m) => Some(match field {
            "stiffness_forward" => Slot::Real(&mut m.stiffness_forward),
            "stiffness_backward" => Slot::Real(&mut m.stiffness_backward),
            "stribeck_velocity" => Slot::Real(&mut m.stribeck_velocity),
            "stribeck_shape" => Slot::Real(&mut m.stribeck_shape),
            "elements" => Slot::Integer(IntegerSlot::Count(&mut m.elements)),
            "spread" => Slot::Real(&mut m.spread),
            "attraction" => Slot::Real(&mut m.attraction),
            "bristle_damping" => Slot::Real(&mut m.bristle_damping),
            "viscous" => Slot::Real(&mut m.viscous),
            "asperity_spread" => Slot::Real(&mut m.asperity_spread),
            "seed" => Slot::Integer(IntegerSlot::Seed(&mut m.seed)),
            other => Slot::Real(levels_slot(&mut m.levels, other)?),
        }),
    }
}

fn pid_slot<'a>(p: &'a mut PidParams, field: &str) -> Option<&'a mut f64> {
    Some(match field {
        "kp" => &mut p.kp,
        "ki" => &mut p.ki,
        "kd" => &mut p.kd,
        _ => return None,
    })
}

fn ppr_slot<'a>(p: &'a mut PprParams, field: &str) -> Option<&'a mut f64> {
    Some(match field {
        "kp" => &mut p.kp,
        "stick_velocity" => &mut p.stick_velocity,
        "pulse_error_limit" => &mut p.pulse_error_limit,
        "target_tolerance" => &mut p.target_tolerance,
        "pulse_level" => &mut p.pulse_level,
        "ramp_slope" => &mut p.ramp_slope,
        _ => return None,
    })
}

/// `controller.<field>`: the compensators' own fields, then those of their PID or PPR.
fn controller_slot<'a>(controller: &'a mut ControllerSpec, field: &str) -> Option<&'a mut f64> {
    Some(match (controller, field) {
        (ControllerSpec::Pid(p), f) => return pid_slot(p, f),
        (ControllerSpec::Ppr(p), f) => return ppr_slot(p, f),
        (ControllerSpec::OpenLoop(_), _) => return None,
        (ControllerSpec::VariablePpr(p), "pulse_start") => &mut p.pulse_start,
        (ControllerSpec::VariablePpr(p), "pulse_growth") => &mut p.pulse_growth,
        (ControllerSpec::VariablePpr(p), f) => return ppr_slot(&mut p.base, f),
        (ControllerSpec::Impulsive(p), "kp") => &mut p.kp,
        (ControllerSpec::Impulsive(p), "kd") => &mut p.kd,
        (ControllerSpec::Impulsive(p), "switch_error") => &mut p.switch_error,
        (ControllerSpec::Impulsive(p), "tolerance") => &mut p.tolerance,
        (ControllerSpec::Impulsive(p), "pulse_height") => &mut p.pulse_height,
        (ControllerSpec::Impulsive(p), "model_gain") => &mut p.model_gain,
        (ControllerSpec::Impulsive(p), "model_offset") => &mut p.model_offset,
        (ControllerSpec::Impulsive(p), "stop_time") => &mut p.stop_time,
        (ControllerSpec::Impulsive(_), _) => return None,
        (ControllerSpec::AntiHuntPid(p), "integration_band") => &mut p.integration_band,
        (ControllerSpec::AntiHuntPid(p), "integral_limit") => &mut p.integral_limit,
        (ControllerSpec::AntiHuntPid(p), f) => return pid_slot(&mut p.pid, f),
        (ControllerSpec::LuGreObserverPid(p), "observer_gain") => &mut p.observer_gain,
        (ControllerSpec::LuGreObserverPid(p), "velocity_time_constant") => {
            &mut p.velocity_time_constant
        }
        (ControllerSpec::LuGreObserverPid(p), "screw_ratio") => &mut p.screw_ratio,
        (ControllerSpec::LuGreObserverPid(p), "amplifier_gain") => &mut p.amplifier_gain,
        (ControllerSpec::LuGreObserverPid(p), "torque_constant") => &mut p.torque_constant,
        (ControllerSpec::LuGreObserverPid(p), "resistance") => &mut p.resistance,
        (ControllerSpec::LuGreObserverPid(p), f) => return pid_slot(&mut p.pid, f),
        (ControllerSpec::DitherPid(p), "dither_amplitude") => &mut p.dither_amplitude,
        (ControllerSpec::DitherPid(p), "dither_frequency") => &mut p.dither_frequency,
        (ControllerSpec::DitherPid(p), f) => return pid_slot(&mut p.pid, f),
    })
}

fn slot<'a>(target: &'a mut Target, path: &str) -> Option<Slot<'a>> {
    if path == "reference" {
        return Some(Slot::Real(&mut target.reference));
    }
    if let Some(field) = path.strip_prefix("controller.") {
        if let Some(rest) = field.strip_prefix("friction.") {
            return match &mut target.controller {
                ControllerSpec::LuGreObserverPid(p) => contact_slot(&mut p.friction, rest),
                _ => None,
            };
        }
        return controller_slot(&mut target.controller, field).map(Slot::Real);
    }
    let field = path.strip_prefix("plant.")?;
    if let Some(rest) = field.strip_prefix("friction.") {
        return friction_slot(&mut target.plant.friction, rest);
    }
    let p = &mut target.plant;
    Some(Slot::Real(match field {
        "inertia" => &mut p.inertia,
        "damping_forward" => &mut p.damping_forward,
        "damping_backward" => &mut p.damping_backward,
        "screw_ratio" => &mut p.screw_ratio,
        "amplifier_gain" => &mut p.amplifier_gain,
        "back_emf_constant" => &mut p.back_emf_constant,
        "torque_constant" => &mut p.torque_constant,
        "inductance" => &mut p.inductance,
        "resistance" => &mut p.resistance,
        "voltage_limit" => &mut p.voltage_limit,
        "sensor.resolution" => &mut p.sensor.resolution,
        "sensor.noise_std" => &mut p.sensor.noise_std,
        _ => return None,
    }))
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

/// Whether `target` has `path`.
pub fn has_path(target: &Target, path: &str) -> bool {
    // the slot lookup needs `&mut`; a clone keeps this a query
    slot(&mut target.clone(), path).is_some()
}

/// Sets the field at `path` to `value`. An unknown path is an error listing the valid ones;
/// an integer field given a value that is not a non-negative integer (below 2^53) is an
/// error named `path`. Range checks are the plant's and controller's `validate`.
pub fn set(target: &mut Target, path: &str, value: f64) -> Result<()> {
    let Some(slot) = slot(target, path) else {
        return Err(unknown_path(target, path, path));
    };
    match slot {
        Slot::Real(x) => *x = value,
        Slot::Integer(int) => {
            if !(value.is_finite() && value >= 0.0 && value.fract() == 0.0 && value < 2f64.powi(53))
            {
                return Err(Error::invalid(
                    path,
                    value,
                    "a non-negative integer below 2^53",
                ));
            }
            match int {
                IntegerSlot::Seed(s) => *s = value as u64,
                IntegerSlot::Count(m) => *m = value as usize,
            }
        }
    }
    Ok(())
}

/// The value at `path`, if `target` has it.
pub fn get(target: &Target, path: &str) -> Option<f64> {
    let mut copy = target.clone();
    match slot(&mut copy, path)? {
        Slot::Real(x) => Some(*x),
        Slot::Integer(IntegerSlot::Seed(s)) => Some(*s as f64),
        Slot::Integer(IntegerSlot::Count(m)) => Some(*m as f64),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::{PidParams, PprParams};
    use crate::friction::{Coulomb, ElastoPlastic, Gms, StictionSpring};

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
        for f in GMS.iter().chain(&["seed"]) {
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
}
