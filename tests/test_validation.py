"""Bad input raises ``ppr.InvalidParameter`` naming the parameter, its value and its range;
no input whatever lets a Rust panic reach Python.

``ppr.InvalidParameter`` is a ``ValueError`` with ``.name`` (the public name, e.g.
``plant.inertia``), ``.value`` (the offending value as text) and ``.allowed`` (the range in
words, with units); its message must contain all three. The hypothesis sweeps at the end feed
random and hostile values (NaN, +-inf, huge, tiny, negative, zero) to every public entry point
and accept only a result, ``InvalidParameter`` or ``TypeError``: a ``pyo3_runtime.PanicException``
(a ``BaseException``), the bindings' "internal error" ``RuntimeError`` or anything else fails.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Callable

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st

import ppr

NAN = float("nan")
INF = float("inf")

settings.register_profile(
    "ppr-validation",
    deadline=None,
    max_examples=40,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
PROFILE = settings.get_profile("ppr-validation")

PAPER = ppr.Plant.table1()
LUGRE = dataclasses.asdict(ppr.LuGre.paper())
ELASTO = dataclasses.asdict(ppr.ElastoPlastic.paper())
COULOMB = dataclasses.asdict(ppr.Coulomb.paper())
SPRING = dataclasses.asdict(ppr.StictionSpring.paper())
GMS = dataclasses.asdict(ppr.GMS.paper())
PPR_PAPER = dataclasses.asdict(ppr.PPR.paper())


def check_invalid(
    call: Callable[[], Any], name: str, value: str | None, allowed: str | tuple[str, ...]
) -> ppr.InvalidParameter:
    """``call()`` raises InvalidParameter for ``name``; the message names it, the value, the range."""
    with pytest.raises(ppr.InvalidParameter) as info:
        call()
    err = info.value
    assert isinstance(err, ValueError)
    message = str(err)
    assert err.name == name, message
    assert name in message, message
    if value is not None:
        assert err.value == value, message
    assert err.value and err.value in message, message
    assert err.allowed and err.allowed in message, message
    for fragment in (allowed,) if isinstance(allowed, str) else allowed:
        assert fragment in err.allowed, message
    return err


def simulate(**kwargs: Any) -> ppr.SimulationResult:
    args: dict[str, Any] = dict(reference=0.1, duration=0.1)
    args.update(kwargs)
    plant = args.pop("plant", PAPER)
    controller = args.pop("controller", ppr.PPR.paper())
    return ppr.simulate(plant, controller, **args)


# --------------------------------------------------------------------------------------------
# Plant, sensor
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("bad, text", [(-1.0, "-1.0"), (0.0, "0.0"), (NAN, "NaN"), (INF, "inf"),
                                       (-2.02e-3, "-0.00202")])
def test_inertia_must_be_positive_and_finite(bad, text):
    err = check_invalid(lambda: dataclasses.replace(PAPER, inertia=bad), "plant.inertia", text,
                        ("> 0", "N m s^2"))
    assert str(err) == f"invalid parameter plant.inertia = {text}: must be finite and > 0 N m s^2"


@pytest.mark.parametrize("field, bad, text, allowed", [
    ("damping_forward", -1e-3, "-0.001", ">= 0 N m/(rad/s)"),
    ("damping_backward", NAN, "NaN", ">= 0 N m/(rad/s)"),
    ("screw_ratio", 0.0, "0.0", "> 0 mm/rad"),
    ("amplifier_gain", -19.88, "-19.88", "> 0"),
    ("back_emf_constant", -0.278, "-0.278", ">= 0 V/(rad/s)"),
    ("torque_constant", INF, "inf", "> 0 N m/A"),
    ("inductance", -1.1e-3, "-0.0011", ">= 0 H"),
    ("resistance", 0.0, "0.0", "> 0 ohm"),
    ("voltage_limit", 0.0, "0.0", "> 0 V"),
    ("voltage_limit", -10.0, "-10.0", "> 0 V"),
    ("voltage_limit", NAN, "NaN", "> 0 V"),
])
def test_every_plant_field_is_checked(field, bad, text, allowed):
    check_invalid(lambda: dataclasses.replace(PAPER, **{field: bad}), f"plant.{field}", text,
                  allowed)


def test_limits_at_the_edge_of_their_range_are_accepted():
    dataclasses.replace(PAPER, inductance=0.0, back_emf_constant=0.0, damping_forward=0.0,
                        damping_backward=0.0, voltage_limit=None)
    dataclasses.replace(PAPER, voltage_limit=INF)
    ppr.Sensor(resolution=0.0, noise_std=0.0)


@pytest.mark.parametrize("field, bad, text", [("resolution", -1e-3, "-0.001"),
                                              ("noise_std", NAN, "NaN"),
                                              ("noise_std", -1.0, "-1.0")])
def test_sensor_fields_are_checked(field, bad, text):
    check_invalid(lambda: ppr.Sensor(**{"resolution": 1e-3, "noise_std": 0.0, field: bad}),
                  f"plant.sensor.{field}", text, ">= 0 mm")


# --------------------------------------------------------------------------------------------
# Friction
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("model, base", [(ppr.LuGre, LUGRE), (ppr.ElastoPlastic, ELASTO),
                                         (ppr.Coulomb, COULOMB), (ppr.GMS, GMS)])
@pytest.mark.parametrize("side, static, text, coulomb", [("forward", 0.1, "0.1", "0.2 N m"),
                                                         ("backward", 0.3, "0.3", "0.41 N m")])
def test_static_friction_below_coulomb_is_rejected(model, base, side, static, text, coulomb):
    check_invalid(lambda: model(**{**base, f"static_{side}": static}),
                  f"plant.friction.static_{side}", text, ("Coulomb level", coulomb))


@pytest.mark.parametrize("model, base", [(ppr.LuGre, LUGRE), (ppr.ElastoPlastic, ELASTO),
                                         (ppr.Coulomb, COULOMB), (ppr.GMS, GMS)])
def test_a_nan_static_level_is_refused_by_its_range(model, base):
    check_invalid(lambda: model(**{**base, "static_forward": NAN}),
                  "plant.friction.static_forward", "NaN", "finite and >= 0 N m")


@pytest.mark.parametrize("model, base", [(ppr.LuGre, LUGRE), (ppr.ElastoPlastic, ELASTO),
                                         (ppr.Coulomb, COULOMB), (ppr.GMS, GMS)])
def test_static_equal_to_coulomb_is_accepted(model, base):
    model(**{**base, "static_forward": base["coulomb_forward"],
             "static_backward": base["coulomb_backward"]})


@pytest.mark.parametrize("model, base", [(ppr.LuGre, LUGRE), (ppr.ElastoPlastic, ELASTO),
                                         (ppr.StictionSpring, SPRING), (ppr.GMS, GMS)])
@pytest.mark.parametrize("side", ["forward", "backward"])
@pytest.mark.parametrize("bad, text", [(1.5e5, "150000.0"), (1e9, "1000000000.0"),
                                       (1.0000001e5, "100000.01"), (0.0, "0.0"),
                                       (-72.0, "-72.0"), (NAN, "NaN"), (INF, "inf")])
def test_stiffness_must_lie_in_its_range(model, base, side, bad, text):
    check_invalid(lambda: model(**{**base, f"stiffness_{side}": bad}),
                  f"plant.friction.stiffness_{side}", text, ("1e5", "N m/rad"))


@pytest.mark.parametrize("model, base", [(ppr.LuGre, LUGRE), (ppr.ElastoPlastic, ELASTO),
                                         (ppr.StictionSpring, SPRING), (ppr.GMS, GMS)])
def test_stiffness_of_1e5_is_the_largest_accepted(model, base):
    model(**{**base, "stiffness_forward": 1e5, "stiffness_backward": 1e5})


@pytest.mark.parametrize("bad, text", [(0.0, "0.0"), (1.0, "1.0"), (-0.5, "-0.5"),
                                       (1.5, "1.5"), (NAN, "NaN"), (INF, "inf")])
def test_breakaway_ratio_must_lie_in_the_open_unit_interval(bad, text):
    check_invalid(lambda: ppr.ElastoPlastic(**{**ELASTO, "breakaway_ratio": bad}),
                  "plant.friction.breakaway_ratio", text, "(0, 1)")


@pytest.mark.parametrize("model, base", [(ppr.LuGre, LUGRE), (ppr.ElastoPlastic, ELASTO)])
@pytest.mark.parametrize("field, bad, text, allowed", [
    ("coulomb_forward", 0.0, "0.0", "> 0 N m for LuGre"),
    ("coulomb_backward", -0.41, "-0.41", ">= 0 N m"),
    ("stribeck_velocity", 0.0, "0.0", "> 0 rad/s"),
    ("bristle_damping", -1.0, "-1.0", ">= 0 N m s/rad"),
    ("viscous", NAN, "NaN", ">= 0 N m s/rad"),
])
def test_bristle_model_fields_are_checked(model, base, field, bad, text, allowed):
    check_invalid(lambda: model(**{**base, field: bad}), f"plant.friction.{field}", text, allowed)


def test_coulomb_model_accepts_zero_levels_but_not_negative_ones():
    ppr.Coulomb(0.0, 0.0, 0.0, 0.0)
    check_invalid(lambda: ppr.Coulomb(-0.2, 0.41, 0.44, 0.67), "plant.friction.coulomb_forward",
                  "-0.2", ">= 0 N m")


# --------------------------------------------------------------------------------------------
# Controllers
# --------------------------------------------------------------------------------------------


def test_target_tolerance_above_pulse_error_limit_is_rejected():
    err = check_invalid(lambda: ppr.PPR(**{**PPR_PAPER, "target_tolerance": 4e-3}),
                        "controller.target_tolerance", "0.004",
                        ("pulse_error_limit", "0.003 mm", "E_II <= E_I"))
    assert "E_II" in str(err)
    # E_II == E_I is allowed (Fig. 6 only needs E_II <= E_I)
    ppr.PPR(**{**PPR_PAPER, "target_tolerance": 3e-3})


@pytest.mark.parametrize("field, bad, text, unit", [
    ("kp", -1.0, "-1.0", "V/mm"),
    ("stick_velocity", -0.05, "-0.05", "mm/s"),
    ("pulse_error_limit", NAN, "NaN", "mm"),
    ("target_tolerance", -5e-4, "-0.0005", "mm"),
    ("pulse_level", -0.1, "-0.1", "V"),
    ("ramp_slope", INF, "inf", "V/sample"),
])
def test_ppr_parameters_are_checked(field, bad, text, unit):
    check_invalid(lambda: ppr.PPR(**{**PPR_PAPER, field: bad}), f"controller.{field}", text,
                  (">= 0", unit))


@pytest.mark.parametrize("gains, name, text, unit", [
    (dict(kp=-1.0), "controller.kp", "-1.0", "V/mm"),
    (dict(kp=1.0, ki=-10.0), "controller.ki", "-10.0", "V/(mm s)"),
    (dict(kp=1.0, ki=10.0, kd=-0.003), "controller.kd", "-0.003", "V s/mm"),
    (dict(kp=INF), "controller.kp", "inf", "V/mm"),
    (dict(kp=1.0, ki=NAN), "controller.ki", "NaN", "V/(mm s)"),
])
def test_negative_or_non_finite_pid_gains_are_rejected(gains, name, text, unit):
    check_invalid(lambda: ppr.PID(**gains), name, text, (">= 0", unit))


def test_zero_gains_are_accepted():
    ppr.PID(kp=0.0, ki=0.0, kd=0.0)
    ppr.PPR(**{**PPR_PAPER, "kp": 0.0, "pulse_level": 0.0, "ramp_slope": 0.0})


@pytest.mark.parametrize("bad", ["sometimes", "Pulse", "", "motion "])
def test_unknown_ramp_reset_rule_is_rejected(bad):
    check_invalid(lambda: ppr.PPR(**{**PPR_PAPER, "ramp_reset": bad}), "controller.ramp_reset",
                  repr(bad).replace("'", '"'), "one of 'pulse', 'motion', 'never'")


@pytest.mark.parametrize("bad", ["reverse", "Restart", "", "pulse"])
def test_unknown_ramp_on_sign_change_rule_is_rejected(bad):
    check_invalid(lambda: ppr.PPR(**{**PPR_PAPER, "ramp_on_sign_change": bad}),
                  "controller.ramp_on_sign_change", repr(bad).replace("'", '"'),
                  "one of 'unwind', 'restart', 'flip'")
    check_invalid(lambda: ppr.VariablePPR(ramp_on_sign_change=bad), "controller.ramp_on_sign_change",
                  repr(bad).replace("'", '"'), "one of 'unwind', 'restart', 'flip'")


@pytest.mark.parametrize("bad", ["foo", "Measurement", "derivative"])
def test_unknown_derivative_choice_is_rejected(bad):
    check_invalid(lambda: ppr.PID(kp=1.0, kd=0.003, derivative=bad), "controller.derivative",
                  f'"{bad}"', "one of 'measurement', 'error'")


@pytest.mark.parametrize("rule", ["pulse", "motion", "never"])
def test_the_three_ramp_reset_rules_are_accepted(rule):
    assert ppr.PPR(**{**PPR_PAPER, "ramp_reset": rule}).ramp_reset == rule


def test_open_loop_needs_at_least_one_finite_voltage():
    check_invalid(lambda: ppr.OpenLoop([]), "controller.voltages", "an empty sequence",
                  "at least one voltage (V)")
    check_invalid(lambda: ppr.OpenLoop(np.array([])), "controller.voltages", None,
                  "at least one voltage")
    check_invalid(lambda: ppr.OpenLoop([0.0, NAN]), "controller.voltages[1]", "NaN", "finite (V)")
    check_invalid(lambda: ppr.OpenLoop([0.1, 0.2, -INF]), "controller.voltages[2]", "-inf",
                  "finite (V)")
    assert ppr.OpenLoop([0.5]).voltages == (0.5,)


# --------------------------------------------------------------------------------------------
# simulate
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("rate, text", [(0.0, "0.0"), (-250.0, "-250.0"), (NAN, "NaN"),
                                        (INF, "inf"), (2e6, "2000000.0")])
def test_sample_rate_must_be_positive_and_finite(rate, text):
    check_invalid(lambda: simulate(sample_rate=rate), "sample_rate", text, ("1e-3", "1e6", "Hz"))


def test_substep_longer_than_the_sample_period_is_rejected():
    # 2 kHz: the period is 0.5 ms, so 0.8 ms (inside [1 us, 1 ms]) is still too long
    err = check_invalid(lambda: simulate(sample_rate=2000.0, substep=8e-4), "substep", "0.0008",
                        ("5e-4", "sample period"))
    assert "s" in err.allowed
    simulate(sample_rate=2000.0, substep=5e-4, duration=0.01)


@pytest.mark.parametrize("substep, text", [(1e-7, "1e-7"), (9.99e-7, "9.99e-7"),
                                           (2e-3, "0.002"), (1.01e-3, "0.00101"), (0.0, "0.0"),
                                           (-1e-5, "-1e-5"), (NAN, "NaN"), (INF, "inf")])
def test_substep_must_lie_between_1_us_and_1_ms(substep, text):
    check_invalid(lambda: simulate(substep=substep), "substep", text, ("1e-6", "1e-3", "s"))


def test_substep_range_ends_are_accepted():
    simulate(substep=1e-6, duration=0.01)
    simulate(substep=1e-3, duration=0.01)


@pytest.mark.parametrize("duration, text", [(0.0, "0.0"), (-1.0, "-1.0"), (NAN, "NaN"),
                                            (INF, "inf"), (1e9, "1000000000.0"),
                                            (3600.5, "3600.5")])
def test_duration_must_be_positive_and_at_most_an_hour(duration, text):
    check_invalid(lambda: simulate(duration=duration), "duration", text, ("> 0", "3600 s"))


def test_more_than_1e7_samples_is_rejected():
    # 200 s is within the hour, but at 100 kHz it is 2e7 samples
    err = check_invalid(lambda: simulate(duration=200.0, sample_rate=1e5, substep=1e-5),
                        "duration", "200.0", ("1e7 samples", "100000 Hz"))
    assert "1e2 s" in err.allowed


def test_callable_reference_is_not_sampled_beyond_the_sample_limit():
    """A callable reference with ``duration * sample_rate`` above the 1e7-sample limit must be
    rejected before the Python layer builds (and evaluates the callable on) the whole time axis:
    at 3600 s and 1 MHz that axis would be 3.6e9 floats (29 GB). Here 1100 s at 10 kHz
    (1.1e7 samples, 88 MB) shows whether the axis is built at all."""
    lengths: list[int] = []

    def reference(t: np.ndarray) -> np.ndarray:
        lengths.append(len(t))
        return np.zeros_like(t)

    check_invalid(lambda: simulate(reference=reference, duration=1100.0, sample_rate=1e4,
                                   substep=1e-4), "duration", "1100.0", "1e7 samples")
    assert all(n <= 1e7 + 1 for n in lengths), (
        f"the reference callable was evaluated on {lengths} sample times, above the 1e7 limit")


def test_reference_with_the_wrong_length_is_rejected():
    # 0.1 s at 250 Hz: 25 intervals, 26 samples
    err = check_invalid(lambda: simulate(reference=[0.0, 0.1]), "reference", "2 values",
                        ("one value or one per sample", "26"))
    assert "26" in str(err)
    check_invalid(lambda: simulate(reference=np.full(25, 0.1)), "reference", "25 values", "26")
    check_invalid(lambda: simulate(reference=np.full(27, 0.1)), "reference", "27 values", "26")
    check_invalid(lambda: simulate(reference=[]), "reference", "0 values", "26")
    check_invalid(lambda: simulate(reference=np.zeros((26, 1))), "reference", None, "1-d")
    assert len(simulate(reference=np.full(26, 0.1)).time) == 26


@pytest.mark.parametrize("bad, text", [(NAN, "NaN"), (INF, "inf"), (-INF, "-inf")])
def test_non_finite_reference_is_rejected_with_its_index(bad, text):
    check_invalid(lambda: simulate(reference=bad), "reference[0]", text, "finite (mm)")
    values = np.full(26, 0.1)
    values[7] = bad
    check_invalid(lambda: simulate(reference=values), "reference[7]", text, "finite (mm)")
    check_invalid(lambda: simulate(reference=lambda t: np.where(t >= 0.05, bad, 0.1)),
                  "reference[13]", text, "finite (mm)")


@pytest.mark.parametrize("seed, text", [(-1, "-1"), (-(2**70), repr(-(2**70))),
                                        (2**64, repr(2**64)), (1.5, "1.5"), ("7", "'7'")])
def test_seed_must_be_an_unsigned_64_bit_integer(seed, text):
    check_invalid(lambda: simulate(seed=seed), "seed", text, "[0, 2**64)")


def test_seed_range_ends_are_accepted():
    simulate(seed=0, duration=0.01)
    simulate(seed=2**64 - 1, duration=0.01)
    simulate(seed=np.uint64(2**64 - 1), duration=0.01)


# --------------------------------------------------------------------------------------------
# Metrics, stepper, analysis
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("tolerance, text", [(0.0, "0.0"), (-1e-3, "-0.001"), (NAN, "NaN"),
                                             (INF, "inf")])
def test_step_metrics_tolerance_must_be_positive(tolerance, text):
    run = simulate(duration=0.1)
    check_invalid(lambda: run.step_metrics(tolerance=tolerance), "tolerance", text, "> 0 mm")


@pytest.mark.parametrize("controller", [ppr.PPR.paper(), ppr.PID.paper(), ppr.OpenLoop([0.1])])
def test_stepper_rejects_non_finite_positions_and_keeps_its_state(controller):
    stepper = controller.stepper(sample_rate=250.0)
    fresh = controller.stepper(sample_rate=250.0)
    stepper.step(0.1, 0.0)
    fresh.step(0.1, 0.0)
    for reference, measured, name, text in [(NAN, 0.0, "reference", "NaN"),
                                            (0.1, INF, "measured", "inf"),
                                            (-INF, 0.0, "reference", "-inf"),
                                            (0.1, NAN, "measured", "NaN")]:
        check_invalid(lambda: stepper.step(reference, measured), name, text, "finite (mm)")
    # the rejected samples left no trace
    for k in range(1, 6):
        assert stepper.step(0.1, 1e-3 * k) == fresh.step(0.1, 1e-3 * k)
        assert stepper.region == fresh.region


@pytest.mark.parametrize("rate, text", [(0.0, "0.0"), (-250.0, "-250.0"), (NAN, "NaN"),
                                        (INF, "inf"), (1e-320, "1e-320"), (2e6, "2000000.0")])
def test_stepper_sample_rate_is_in_the_simulator_range(rate, text):
    """The stepper takes the sample rates ``simulate`` takes: 1e-3 to 1e6 Hz."""
    check_invalid(lambda: ppr.PPR.paper().stepper(sample_rate=rate), "sample_rate", text,
                  "in [1e-3, 1e6] Hz")


@pytest.mark.parametrize("function, name", [
    (ppr.analysis.p_loop, "kp"),
    (ppr.analysis.steady_state_error_band, "kp"),
    (ppr.analysis.stick_time_constant, "ki"),
])
@pytest.mark.parametrize("gain, text", [(0.0, "0.0"), (-1.0, "-1.0"), (NAN, "NaN"),
                                        (INF, "inf")])
def test_analysis_needs_a_positive_gain(function, name, gain, text):
    check_invalid(lambda: function(PAPER, gain), name, text, "> 0")


NO_FRICTION = dataclasses.replace(PAPER, friction=None)
COULOMB_PLANT = dataclasses.replace(PAPER, friction=ppr.Coulomb.paper())


@pytest.mark.parametrize("call", [
    lambda p: ppr.analysis.breakaway_voltage(p),
    lambda p: ppr.analysis.steady_state_error_band(p, 1.0),
    lambda p: ppr.analysis.presliding_range(p),
], ids=["breakaway_voltage", "steady_state_error_band", "presliding_range"])
def test_analysis_without_friction_names_the_friction(call):
    check_invalid(lambda: call(NO_FRICTION), "plant.friction", "None",
                  "a friction model with static friction levels")
    check_invalid(lambda: ppr.analysis.stick_time_constant(NO_FRICTION, 10.0), "plant.friction",
                  None, ("LuGre, ElastoPlastic or StictionSpring", "K_s"))


@pytest.mark.parametrize("call", [
    lambda p: ppr.analysis.presliding_range(p),
    lambda p: ppr.analysis.stick_time_constant(p, 10.0),
], ids=["presliding_range", "stick_time_constant"])
def test_analysis_that_needs_stiffness_rejects_coulomb_friction(call):
    check_invalid(lambda: call(COULOMB_PLANT), "plant.friction", None,
                  ("LuGre, ElastoPlastic or StictionSpring", "K_s"))


def test_coulomb_friction_has_levels_for_the_other_formulas():
    assert ppr.analysis.breakaway_voltage(COULOMB_PLANT) == ppr.analysis.breakaway_voltage(PAPER)
    assert (ppr.analysis.steady_state_error_band(COULOMB_PLANT, 1.0)
            == ppr.analysis.steady_state_error_band(PAPER, 1.0))
    # p_loop neglects friction: it works without one
    assert ppr.analysis.p_loop(NO_FRICTION, 1.0) == ppr.analysis.p_loop(PAPER, 1.0)


# --------------------------------------------------------------------------------------------
# Wrong types: TypeError, not AttributeError or a panic
# --------------------------------------------------------------------------------------------


# (a non-number in a numeric field, inertia="heavy" or kp=None, is an InvalidParameter since
# issue 20: tests/test_numeric_fields.py)
@pytest.mark.parametrize("call", [
    lambda: dataclasses.replace(PAPER, friction="lugre"),
    lambda: dataclasses.replace(PAPER, sensor=None),
    # a controller that is none (a str): InvalidParameter naming controller, since issue 13
    # (tests/test_python_controller.py::test_something_that_is_no_controller_is_refused)
    lambda: ppr.simulate(None, ppr.PPR.paper(), reference=0.1, duration=0.1),
    lambda: ppr.ControllerStepper("ppr", 250.0),
    lambda: simulate(computation_delay="no"),
], ids=["friction-str", "sensor-None", "plant-None", "stepper-str", "delay-str"])
def test_wrong_types_raise_type_error(call):
    with pytest.raises(TypeError):
        call()


@pytest.mark.parametrize("call,name,names", [
    (lambda: ppr.PID(kp=1.0, derivative=3), "controller.derivative", ("measurement", "error")),
    (lambda: ppr.PPR(**{**PPR_PAPER, "ramp_reset": None}), "controller.ramp_reset", ("pulse", "motion", "never")),
    (lambda: ppr.PPR(**{**PPR_PAPER, "ramp_on_sign_change": None}), "controller.ramp_on_sign_change",
     ("unwind", "restart", "flip")),
], ids=["derivative-int", "ramp_reset-None", "ramp_on_sign_change-None"])
def test_a_choice_that_is_no_name_is_refused_naming_it_and_the_names(call, name, names):
    with pytest.raises(ppr.InvalidParameter) as info:
        call()
    assert info.value.name == name and all(f"'{n}'" in info.value.allowed for n in names)


# --------------------------------------------------------------------------------------------
# A non-number for a number argument: InvalidParameter (a string is not read, a bool is no number)
# --------------------------------------------------------------------------------------------

RUN = simulate(duration=0.2)
STEPPER = ppr.PPR.paper().stepper()
NUMBER_ARGUMENTS: dict[str, Callable[[Any], Any]] = {
    "reference": lambda v: simulate(reference=v),
    "duration": lambda v: simulate(duration=v),
    "sample_rate": lambda v: simulate(sample_rate=v),
    "substep": lambda v: simulate(substep=v),
    "tolerance": lambda v: RUN.step_metrics(tolerance=v),
    "stuck_band.low": lambda v: RUN.step_metrics(stuck_band=(v, 4e-3)),
    "kp": lambda v: ppr.analysis.p_loop(PAPER, v),
    "ki": lambda v: ppr.analysis.stick_time_constant(PAPER, v),
    "stepper.sample_rate": lambda v: ppr.PPR.paper().stepper(v),
    "step.reference": lambda v: STEPPER.step(v, 0.0),
    "step.measured": lambda v: STEPPER.step(0.1, v),
    "MonteCarlo.reference": lambda v: ppr.MonteCarlo(PAPER, ppr.PPR.paper(), reference=v),
    "MonteCarlo.duration": lambda v: ppr.MonteCarlo(PAPER, ppr.PPR.paper(), duration=v),
    "MonteCarlo.tolerance": lambda v: ppr.MonteCarlo(PAPER, ppr.PPR.paper(), tolerance=v),
}
NON_NUMBERS = ["0.1", b"1", True, False, np.True_, None, 1 + 0j, np.array("0.1"), np.array(True)]


@pytest.mark.parametrize("bad", NON_NUMBERS, ids=repr)
@pytest.mark.parametrize("argument", NUMBER_ARGUMENTS)
def test_a_non_number_is_an_invalid_parameter(argument, bad):
    name = argument.split(".", 1)[1] if argument.startswith(("step", "MonteCarlo")) else argument
    with pytest.raises(ppr.InvalidParameter) as info:
        NUMBER_ARGUMENTS[argument](bad)
    err = info.value
    assert err.name == name and name in str(err), str(err)
    assert err.value and err.value in str(err) and err.allowed and err.allowed in str(err)


def test_the_reference_string_is_rejected_not_read():
    err = check_invalid(lambda: simulate(reference="0.1"), "reference", "'0.1'", "a number")
    assert "mm" in err.allowed
    # the same for an array of strings, and for a function of time returning strings
    check_invalid(lambda: simulate(reference=["0.1", "0.2"]), "reference", None, "a number")
    check_invalid(lambda: simulate(reference=lambda t: np.full(t.shape, "0.1")), "reference", None,
                  "a number")


@pytest.mark.parametrize("good", [0.1, 1, np.float64(0.1), np.float32(0.1), np.int64(1), np.array(0.1)],
                         ids=repr)
def test_numpy_numbers_are_numbers(good):
    assert simulate(reference=good).reference[-1] == pytest.approx(float(good))
    assert simulate(duration=good).time[-1] == pytest.approx(float(good), abs=4e-3)
    assert isinstance(ppr.PID.paper().stepper(250 * good).step(good, 0.0), float)
    if not isinstance(good, np.ndarray):  # a sweep's base values are scalars
        assert ppr.MonteCarlo(PAPER, ppr.PPR.paper(), reference=good).reference == pytest.approx(float(good))


# --------------------------------------------------------------------------------------------
# No panic reaches Python: hypothesis sweeps over hostile values
# --------------------------------------------------------------------------------------------

HOSTILE = [NAN, INF, -INF, 0.0, -0.0, 1e300, -1e300, 1e-300, 5e-324, -1.0, 1e5, 1e5 * (1 + 1e-15),
           1.0, 2.0**53, -1e-9]


HOSTILE_VALUE = st.one_of(st.sampled_from(HOSTILE), st.floats(allow_nan=True, allow_infinity=True))


def hostile_or(value: float) -> st.SearchStrategy[float]:
    """``value``, a value near it, or a hostile one."""
    near = st.floats(min_value=0.5 * value, max_value=2 * value) if value > 0 else st.just(value)
    return st.one_of(st.just(value), near, HOSTILE_VALUE)


def perturbed(draw: Any, base: dict[str, float]) -> dict[str, float]:
    """``base`` with up to two fields hostile and the others nominal or near nominal."""
    bad = draw(st.sets(st.sampled_from(sorted(base)), max_size=2))
    out = {}
    for key, value in base.items():
        if not isinstance(value, (int, float)):  # optional sub-objects (variation, dwell)
            out[key] = draw(HOSTILE_VALUE) if key in bad else value
            continue
        near = (st.floats(min_value=0.5 * value, max_value=2 * value) if value > 0
                else st.just(value))
        out[key] = draw(HOSTILE_VALUE if key in bad else st.one_of(st.just(value), near))
    return out


def outcome(call: Callable[[], Any]) -> Any:
    """The result of ``call()``, or the InvalidParameter / TypeError / SimulationDiverged it raised; anything else
    (a pyo3 PanicException, the bindings' internal-error RuntimeError, ...) fails the test."""
    try:
        return call()
    except ppr.InvalidParameter as err:
        assert err.name and err.name in str(err), str(err)
        assert err.allowed and err.allowed in str(err), str(err)
        return err
    except TypeError as err:
        return err
    except ppr.SimulationDiverged as err:  # valid inputs that run away (issue 14)
        assert "diverged at t =" in str(err), str(err)
        return err
    except (KeyboardInterrupt, SystemExit):
        raise
    except BaseException as err:  # PanicException derives from BaseException
        pytest.fail(f"{type(err).__module__}.{type(err).__qualname__} reached Python: {err!r}")


def unvalidated(cls: type, **fields: Any) -> Any:
    """A frozen parameter object built without ``__post_init__``: what a caller who bypasses the
    dataclass (``object.__setattr__``) hands the core, which must validate it again."""
    obj = object.__new__(cls)
    for key, value in fields.items():
        object.__setattr__(obj, key, value)
    return obj


@st.composite
def hostile_friction(draw: Any) -> tuple[type | None, dict[str, float]]:
    kind = draw(st.sampled_from([ppr.LuGre, ppr.ElastoPlastic, ppr.Coulomb, ppr.StictionSpring,
                                 None]))
    if kind is None:
        return None, {}
    base = {ppr.LuGre: LUGRE, ppr.ElastoPlastic: ELASTO, ppr.Coulomb: COULOMB,
            ppr.StictionSpring: SPRING}[kind]
    return kind, perturbed(draw, base)


PLANT_FIELDS = {f.name: getattr(PAPER, f.name) for f in dataclasses.fields(ppr.Plant)
                if f.name not in ("friction", "sensor", "voltage_limit")}


@st.composite
def hostile_plant(draw: Any) -> Any:
    fields = perturbed(draw, PLANT_FIELDS)
    kind, friction_fields = draw(hostile_friction())
    sensor_fields = perturbed(draw, dict(resolution=1e-3, noise_std=1e-4))
    limit = draw(st.one_of(st.none(), hostile_or(10.0)))
    friction = outcome(lambda: kind(**friction_fields)) if kind else None
    if isinstance(friction, Exception):
        friction = unvalidated(kind, **friction_fields)
    sensor = outcome(lambda: ppr.Sensor(**sensor_fields))
    if isinstance(sensor, Exception):
        sensor = unvalidated(ppr.Sensor, **sensor_fields)
    plant = outcome(lambda: ppr.Plant(**fields, friction=friction, sensor=sensor,
                                      voltage_limit=limit))
    if isinstance(plant, Exception):
        plant = unvalidated(ppr.Plant, **fields, friction=friction, sensor=sensor,
                            voltage_limit=limit)
    return plant


@st.composite
def hostile_controller(draw: Any) -> Any:
    kind = draw(st.sampled_from(["ppr", "pid", "open_loop"]))
    if kind == "ppr":
        rules = ("ramp_reset", "ramp_on_sign_change")
        fields = perturbed(draw, {k: v for k, v in PPR_PAPER.items() if k not in rules})
        fields["ramp_reset"] = draw(st.sampled_from(["pulse", "motion", "never", "sometimes"]))
        fields["ramp_on_sign_change"] = draw(st.sampled_from(["unwind", "restart", "flip", "reverse"]))
        cls = ppr.PPR
    elif kind == "pid":
        fields = perturbed(draw, dict(kp=1.0, ki=10.0, kd=0.003))
        fields["derivative"] = draw(st.sampled_from(["measurement", "error", "both"]))
        cls = ppr.PID
    else:
        voltages = draw(st.lists(hostile_or(0.1), min_size=0, max_size=4))
        made = outcome(lambda: ppr.OpenLoop(voltages))
        return made if not isinstance(made, Exception) else unvalidated(
            ppr.OpenLoop, voltages=tuple(voltages))
    made = outcome(lambda: cls(**fields))
    return made if not isinstance(made, Exception) else unvalidated(cls, **fields)


def check_result(result: Any) -> None:
    event(f"simulate -> {type(result).__name__}")
    if isinstance(result, ppr.SimulationResult):
        n = len(result.time)
        assert n >= 2
        for name in ppr.SIGNALS:
            assert len(getattr(result, name)) == n, name
        assert set(np.unique(result.region)) <= {-1, 0, 1, 2, 3}


@settings(PROFILE, max_examples=150)
@given(plant=hostile_plant(), controller=hostile_controller(),
       substep=st.sampled_from([1e-3, 2e-4]), delay=st.booleans(),
       gain=hostile_or(1.0), tolerance=hostile_or(1e-3),
       stepper=st.sampled_from(["fixed", "exact", "exact", "bogus"]))
def test_no_panic_for_hostile_plants_and_controllers(plant, controller, substep, delay, gain,
                                                     tolerance, stepper):
    # short runs: a plant that diverges to NaN makes the integrator refine every sub-step
    result = outcome(lambda: ppr.simulate(plant, controller, reference=0.1, duration=0.02,
                                          substep=substep, computation_delay=delay,
                                          stepper=stepper))
    check_result(result)
    if isinstance(result, ppr.SimulationResult):
        outcome(lambda: result.step_metrics(tolerance=tolerance))
    for call in (lambda: ppr.analysis.p_loop(plant, gain),
                 lambda: ppr.analysis.steady_state_error_band(plant, gain),
                 lambda: ppr.analysis.presliding_range(plant),
                 lambda: ppr.analysis.stick_time_constant(plant, gain),
                 lambda: ppr.analysis.breakaway_voltage(plant)):
        outcome(call)


@settings(PROFILE, max_examples=150)
@given(controller=hostile_controller(), rate=hostile_or(250.0),
       samples=st.lists(st.tuples(hostile_or(0.1), hostile_or(0.05)), min_size=1, max_size=12))
def test_no_panic_for_hostile_steppers(controller, rate, samples):
    stepper = outcome(lambda: ppr.ControllerStepper(controller, rate))
    if isinstance(stepper, Exception):
        return
    for reference, measured in samples:
        u = outcome(lambda: stepper.step(reference, measured))
        if isinstance(u, ppr.InvalidParameter):
            assert not (math.isfinite(reference) and math.isfinite(measured))
        else:
            assert isinstance(u, float)
        region = stepper.region
        assert region in ((0, 1, 2, 3) if isinstance(controller, ppr.PPR) else (-1,))
    outcome(stepper.reset)


def _documented_valid(duration: float, rate: float, substep: float) -> bool:
    return (0 < duration <= 3600 and 1e-3 <= rate <= 1e6 and 1e-6 <= substep <= min(1e-3, 1 / rate)
            and duration * rate <= 1e7)


@settings(PROFILE, max_examples=200)
@given(duration=st.one_of(st.sampled_from([0.05, 0.1, 1e-9, 3600.0, 1e9]), hostile_or(0.05)),
       rate=st.one_of(st.sampled_from([250.0, 1e-3, 1e6, 1e7]), hostile_or(250.0)),
       substep=st.one_of(st.sampled_from([1e-6, 1e-3, 1e-5, 4e-3]), hostile_or(1e-4)),
       seed=st.one_of(st.integers(min_value=-(2**70), max_value=2**70),
                      st.sampled_from([-1, 0, 2**64 - 1, 2**64])),
       reference=st.one_of(hostile_or(0.1),
                           st.lists(hostile_or(0.1), min_size=0, max_size=30).map(np.array)),
       delay=st.booleans(),
       controller=st.sampled_from([ppr.PPR.paper(), ppr.PID.paper(), ppr.OpenLoop([0.05, -0.05])]))
def test_no_panic_for_hostile_run_settings(duration, rate, substep, seed, reference, delay,
                                           controller):
    valid = all(map(math.isfinite, (duration, rate, substep))) and _documented_valid(
        duration, rate, substep)
    if valid:
        work = max(round(duration * rate), 1) * math.ceil(1 / rate / substep)
        assume(work <= 3e5)  # a valid but long run is not what this sweep is about
    noisy = dataclasses.replace(PAPER, sensor=ppr.Sensor(resolution=1e-3, noise_std=1e-4))
    result = outcome(lambda: ppr.simulate(noisy, controller, reference=reference,
                                          duration=duration, sample_rate=rate, substep=substep,
                                          seed=seed, computation_delay=delay))
    check_result(result)
    if not valid:
        assert isinstance(result, ppr.InvalidParameter), (duration, rate, substep)
