//! Python parameter objects (the frozen dataclasses of `ppr`) to core types. Conversion
//! only: every range check lives in `ppr-core`.

use crate::errors::CoreError;
use ppr_core::controller::{AntiHuntPidParams, IntegratorReset, LuGreObserverPidParams};
use ppr_core::controller::{
    DerivativeOn, ImpulsiveParams, PidParams, PprParams, RampReset, VariablePprParams,
};
use ppr_core::controller::{DitherPidParams, DitherWave};
use ppr_core::friction::{
    Coulomb, DwellStiction, ElastoPlastic, ElementLaw, FrictionVariation, Gms, Levels, LuGre,
    StictionSpring,
};
use ppr_core::{ControllerSpec, Error, Friction, Plant, Sensor};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;

fn number(obj: &Bound<'_, PyAny>, owner: &str, field: &str) -> PyResult<f64> {
    obj.getattr(field)?
        .extract::<f64>()
        .map_err(|_| PyTypeError::new_err(format!("{owner}.{field} must be a real number")))
}

/// `value` as a real number, for the argument `name`: a bool, a string or any other non-number
/// is an `InvalidParameter` naming it, its value and `allowed` (the range is the core's).
pub fn real(value: &Bound<'_, PyAny>, name: &str, allowed: &str) -> PyResult<f64> {
    let not_a_number = || {
        let text = value
            .repr()
            .map(|r| r.to_string())
            .unwrap_or_else(|_| "?".into());
        CoreError(Error::invalid_text(name, text, allowed)).into()
    };
    if value.is_exact_instance_of::<pyo3::types::PyFloat>()
        || value.is_exact_instance_of::<pyo3::types::PyInt>()
    {
        return value.extract::<f64>().map_err(|_| not_a_number());
    }
    if value.is_instance_of::<pyo3::types::PyBool>()
        || value.is_instance_of::<pyo3::types::PyString>()
        || value.is_instance_of::<pyo3::types::PyBytes>()
    {
        return Err(not_a_number());
    }
    // numpy arrays and scalars convert through `__float__` whatever they hold ("0.1", True):
    // only integer and floating-point dtypes are numbers
    if let Some(dtype) = value.getattr_opt("dtype")? {
        let kind = dtype.getattr("kind").and_then(|k| k.extract::<String>());
        if !matches!(kind.as_deref(), Ok("i" | "u" | "f")) {
            return Err(not_a_number());
        }
    }
    value.extract::<f64>().map_err(|_| not_a_number())
}

fn kind(obj: &Bound<'_, PyAny>) -> PyResult<String> {
    obj.getattr("_kind")
        .and_then(|k| k.extract::<String>())
        .map_err(|_| {
            let type_name = obj
                .get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_else(|_| "?".into());
            PyTypeError::new_err(format!("expected a ppr parameter object, got {type_name}"))
        })
}

fn levels(obj: &Bound<'_, PyAny>) -> PyResult<Levels> {
    let o = "plant.friction";
    Ok(Levels {
        coulomb_forward: number(obj, o, "coulomb_forward")?,
        coulomb_backward: number(obj, o, "coulomb_backward")?,
        static_forward: number(obj, o, "static_forward")?,
        static_backward: number(obj, o, "static_backward")?,
    })
}

fn integer<T: for<'a, 'py> FromPyObject<'a, 'py>>(
    obj: &Bound<'_, PyAny>,
    owner: &str,
    field: &str,
    range: &str,
) -> PyResult<T> {
    let value = obj.getattr(field)?;
    if value.is_instance_of::<pyo3::types::PyBool>() {
        return Err(PyTypeError::new_err(format!(
            "{owner}.{field} must be {range}"
        )));
    }
    value
        .extract::<T>()
        .map_err(|_| PyTypeError::new_err(format!("{owner}.{field} must be {range}")))
}

/// The optional attribute `field` of `obj`: `None` when it is `None` or absent.
fn optional<'py>(obj: &Bound<'py, PyAny>, field: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
    match obj.getattr_opt(field)? {
        Some(value) if !value.is_none() => Ok(Some(value)),
        _ => Ok(None),
    }
}

/// `ppr.FrictionVariation` or `None` (the `variation` of a friction model).
fn variation(model: &Bound<'_, PyAny>) -> PyResult<Option<FrictionVariation>> {
    let Some(obj) = optional(model, "variation")? else {
        return Ok(None);
    };
    let o = "plant.friction.variation";
    expect_kind(&obj, "friction_variation", o)?;
    Ok(Some(FrictionVariation {
        static_amplitude: number(&obj, o, "static_amplitude")?,
        coulomb_amplitude: number(&obj, o, "coulomb_amplitude")?,
        stiffness_amplitude: number(&obj, o, "stiffness_amplitude")?,
        correlation_length: number(&obj, o, "correlation_length")?,
        seed: integer(&obj, o, "seed", "an integer in [0, 2**64)")?,
        modes: integer(&obj, o, "modes", "a positive integer")?,
        start_position: number(&obj, o, "start_position")?,
    }))
}

/// `ppr.DwellStiction` or `None` (the `dwell` of a friction model).
fn dwell(model: &Bound<'_, PyAny>) -> PyResult<Option<DwellStiction>> {
    let Some(obj) = optional(model, "dwell")? else {
        return Ok(None);
    };
    let o = "plant.friction.dwell";
    expect_kind(&obj, "dwell_stiction", o)?;
    Ok(Some(DwellStiction {
        gain: number(&obj, o, "gain")?,
        time_constant: number(&obj, o, "time_constant")?,
        stuck_speed: number(&obj, o, "stuck_speed")?,
        initial_dwell: number(&obj, o, "initial_dwell")?,
    }))
}

/// The integer field `plant.friction.<field>` as `T`: a value out of `T`'s range (from
/// `low`) is an `InvalidParameter` naming it (the core checks the model's own range).
fn ranged_integer<T: TryFrom<i128>>(
    obj: &Bound<'_, PyAny>,
    field: &str,
    low: i128,
    range: &str,
) -> PyResult<T> {
    let name = format!("plant.friction.{field}");
    let value: i128 = integer(obj, "plant.friction", field, range)?;
    let out_of_range = || CoreError(Error::invalid_text(&name, value.to_string(), range));
    if value < low {
        return Err(out_of_range().into());
    }
    T::try_from(value).map_err(|_| out_of_range().into())
}

/// `ppr.LuGre`, `ppr.ElastoPlastic`, `ppr.Coulomb`, `ppr.StictionSpring`, `ppr.GMS` or `None`.
pub fn friction(obj: &Bound<'_, PyAny>) -> PyResult<Friction> {
    if obj.is_none() {
        return Ok(Friction::None);
    }
    let o = "plant.friction";
    let k = kind(obj)?;
    let lugre = |obj: &Bound<'_, PyAny>| -> PyResult<LuGre> {
        Ok(LuGre {
            stiffness_forward: number(obj, o, "stiffness_forward")?,
            stiffness_backward: number(obj, o, "stiffness_backward")?,
            levels: levels(obj)?,
            stribeck_velocity: number(obj, o, "stribeck_velocity")?,
            bristle_damping: number(obj, o, "bristle_damping")?,
            viscous: number(obj, o, "viscous")?,
            variation: variation(obj)?,
            dwell: dwell(obj)?,
        })
    };
    match k.as_str() {
        "lugre" => Ok(Friction::LuGre(lugre(obj)?)),
        "elastoplastic" => Ok(Friction::ElastoPlastic(ElastoPlastic {
            contact: lugre(obj)?,
            breakaway_ratio: number(obj, o, "breakaway_ratio")?,
        })),
        "coulomb" => Ok(Friction::Coulomb(Coulomb {
            levels: levels(obj)?,
            variation: variation(obj)?,
            dwell: dwell(obj)?,
        })),
        "stiction_spring" => Ok(Friction::StictionSpring(StictionSpring {
            stiffness_forward: number(obj, o, "stiffness_forward")?,
            stiffness_backward: number(obj, o, "stiffness_backward")?,
            levels: levels(obj)?,
            bristle_damping: number(obj, o, "bristle_damping")?,
        })),
        "gms" => Ok(Friction::Gms(Gms {
            stiffness_forward: number(obj, o, "stiffness_forward")?,
            stiffness_backward: number(obj, o, "stiffness_backward")?,
            levels: levels(obj)?,
            stribeck_velocity: number(obj, o, "stribeck_velocity")?,
            stribeck_shape: number(obj, o, "stribeck_shape")?,
            elements: ranged_integer(obj, "elements", 0, "an integer in [1, 16]")?,
            element_law: element_law(obj)?,
            spread: number(obj, o, "spread")?,
            attraction: number(obj, o, "attraction")?,
            bristle_damping: number(obj, o, "bristle_damping")?,
            viscous: number(obj, o, "viscous")?,
            asperity_spread: number(obj, o, "asperity_spread")?,
            seed: ranged_integer(obj, "seed", 0, "an integer in [0, 2**64)")?,
        })),
        other => Err(PyTypeError::new_err(format!(
            "plant.friction must be ppr.LuGre, ppr.ElastoPlastic, ppr.Coulomb, ppr.StictionSpring, ppr.GMS or None, got kind {other:?}"
        ))),
    }
}

/// `plant.friction.element_law`: a name [`ElementLaw::from_name`] reads.
fn element_law(obj: &Bound<'_, PyAny>) -> PyResult<ElementLaw> {
    let value = obj.getattr("element_law")?;
    let name = value.extract::<String>().map_err(|_| {
        CoreError(Error::invalid_text(
            "plant.friction.element_law",
            value.repr().map(|r| r.to_string()).unwrap_or_default(),
            "\"equal_stiffness\" or \"equal_force\"",
        ))
    })?;
    Ok(ElementLaw::from_name(&name).map_err(CoreError)?)
}

fn expect_kind(obj: &Bound<'_, PyAny>, expected: &str, what: &str) -> PyResult<()> {
    match kind(obj) {
        Ok(k) if k == expected => Ok(()),
        _ => Err(PyTypeError::new_err(format!(
            "{what} must be a {}",
            python_class(expected)
        ))),
    }
}

fn python_class(kind: &str) -> &'static str {
    match kind {
        "plant" => "ppr.Plant",
        "friction_variation" => "ppr.FrictionVariation or None",
        "dwell_stiction" => "ppr.DwellStiction or None",
        _ => "ppr.Sensor",
    }
}

/// `ppr.Sensor`.
pub fn sensor(obj: &Bound<'_, PyAny>) -> PyResult<Sensor> {
    let o = "plant.sensor";
    expect_kind(obj, "sensor", o)?;
    Ok(Sensor {
        resolution: number(obj, o, "resolution")?,
        noise_std: number(obj, o, "noise_std")?,
    })
}

/// `ppr.Plant`.
pub fn plant(obj: &Bound<'_, PyAny>) -> PyResult<Plant> {
    let o = "plant";
    expect_kind(obj, "plant", o)?;
    let limit = obj.getattr("voltage_limit")?;
    Ok(Plant {
        inertia: number(obj, o, "inertia")?,
        damping_forward: number(obj, o, "damping_forward")?,
        damping_backward: number(obj, o, "damping_backward")?,
        screw_ratio: number(obj, o, "screw_ratio")?,
        amplifier_gain: number(obj, o, "amplifier_gain")?,
        back_emf_constant: number(obj, o, "back_emf_constant")?,
        torque_constant: number(obj, o, "torque_constant")?,
        inductance: number(obj, o, "inductance")?,
        resistance: number(obj, o, "resistance")?,
        voltage_limit: if limit.is_none() {
            f64::INFINITY
        } else {
            number(obj, o, "voltage_limit")?
        },
        friction: friction(&obj.getattr("friction")?)?,
        sensor: sensor(&obj.getattr("sensor")?)?,
    })
}

/// The PPR fields of `ppr.PPR` (and of the PPR variants).
fn ppr_params(obj: &Bound<'_, PyAny>) -> PyResult<PprParams> {
    let o = "controller";
    let name = obj.getattr("ramp_reset")?.extract::<String>()?;
    let ramp_reset = RampReset::from_name(&name).map_err(CoreError)?;
    Ok(PprParams {
        kp: number(obj, o, "kp")?,
        stick_velocity: number(obj, o, "stick_velocity")?,
        pulse_error_limit: number(obj, o, "pulse_error_limit")?,
        target_tolerance: number(obj, o, "target_tolerance")?,
        pulse_level: number(obj, o, "pulse_level")?,
        ramp_slope: number(obj, o, "ramp_slope")?,
        ramp_reset,
    })
}

/// `ppr.PID`, `ppr.PPR`, `ppr.OpenLoop`, a compensator of `ppr.pulse_compensators`
/// (`VariablePPR`, `ImpulsiveControl`) or one of `ppr.pid_compensators` (`AntiHuntPID`,
/// `LuGreObserverPID`, `DitherPID`): the eight controllers.
pub fn controller(obj: &Bound<'_, PyAny>) -> PyResult<ControllerSpec> {
    let o = "controller";
    match kind(obj)?.as_str() {
        "pid" => Ok(ControllerSpec::Pid(pid_gains(obj)?)),
        "ppr" => Ok(ControllerSpec::Ppr(ppr_params(obj)?)),
        "open_loop" => Ok(ControllerSpec::OpenLoop(
            obj.getattr("voltages")?
                .extract::<Vec<f64>>()
                .map_err(|_| {
                    PyTypeError::new_err(
                        "controller.voltages must be a sequence of real numbers (V)",
                    )
                })?,
        )),
        "variable_ppr" => Ok(ControllerSpec::VariablePpr(VariablePprParams {
            base: ppr_params(obj)?,
            pulse_start: number(obj, o, "pulse_start")?,
            pulse_growth: number(obj, o, "pulse_growth")?,
        })),
        "impulsive" => Ok(ControllerSpec::Impulsive(ImpulsiveParams {
            kp: number(obj, o, "kp")?,
            kd: number(obj, o, "kd")?,
            switch_error: number(obj, o, "switch_error")?,
            tolerance: number(obj, o, "tolerance")?,
            pulse_height: number(obj, o, "pulse_height")?,
            model_gain: number(obj, o, "model_gain")?,
            model_offset: number(obj, o, "model_offset")?,
            stop_time: number(obj, o, "stop_time")?,
        })),
        "anti_hunt_pid" => Ok(ControllerSpec::AntiHuntPid(anti_hunt_pid(obj)?)),
        "lugre_observer_pid" => Ok(ControllerSpec::LuGreObserverPid(lugre_observer_pid(obj)?)),
        "dither_pid" => Ok(ControllerSpec::DitherPid(dither_pid(obj)?)),
        other => Err(PyTypeError::new_err(format!(
            "controller must be ppr.PID, ppr.PPR, ppr.OpenLoop, ppr.VariablePPR or ppr.ImpulsiveControl, got kind {other:?}"
        ))),
    }
}

/// `ppr.AntiHuntPID`.
fn anti_hunt_pid(obj: &Bound<'_, PyAny>) -> PyResult<AntiHuntPidParams> {
    let o = "controller";
    let name = obj.getattr("reset")?.extract::<String>()?;
    Ok(AntiHuntPidParams {
        pid: pid_gains(obj)?,
        integration_band: number(obj, o, "integration_band")?,
        integral_limit: number(obj, o, "integral_limit")?,
        reset: IntegratorReset::from_name(&name).map_err(CoreError)?,
    })
}

/// The PID gains of `ppr.PID` or of a compensator built on it.
fn pid_gains(obj: &Bound<'_, PyAny>) -> PyResult<PidParams> {
    let o = "controller";
    let name = obj.getattr("derivative")?.extract::<String>()?;
    Ok(PidParams {
        kp: number(obj, o, "kp")?,
        ki: number(obj, o, "ki")?,
        kd: number(obj, o, "kd")?,
        derivative: DerivativeOn::from_name(&name).map_err(CoreError)?,
    })
}

/// `ppr.LuGreObserverPID`.
fn lugre_observer_pid(obj: &Bound<'_, PyAny>) -> PyResult<LuGreObserverPidParams> {
    let o = "controller";
    let Friction::LuGre(nominal) = friction(&obj.getattr("friction")?)? else {
        return Err(PyTypeError::new_err(
            "controller.friction must be a ppr.LuGre (the observer's nominal model)",
        ));
    };
    Ok(LuGreObserverPidParams {
        pid: pid_gains(obj)?,
        friction: nominal,
        screw_ratio: number(obj, o, "screw_ratio")?,
        amplifier_gain: number(obj, o, "amplifier_gain")?,
        torque_constant: number(obj, o, "torque_constant")?,
        resistance: number(obj, o, "resistance")?,
        observer_gain: number(obj, o, "observer_gain")?,
        velocity_time_constant: number(obj, o, "velocity_time_constant")?,
    })
}

/// `ppr.DitherPID`.
fn dither_pid(obj: &Bound<'_, PyAny>) -> PyResult<DitherPidParams> {
    let o = "controller";
    let name = obj.getattr("dither_wave")?.extract::<String>()?;
    Ok(DitherPidParams {
        pid: pid_gains(obj)?,
        dither_amplitude: number(obj, o, "dither_amplitude")?,
        dither_frequency: number(obj, o, "dither_frequency")?,
        dither_wave: DitherWave::from_name(&name).map_err(CoreError)?,
    })
}
