"""Friction that varies with position and dwell time: the spread of the pulse responses of
Figs. 9-11 (``ppr.FrictionVariation``, ``ppr.DwellStiction``).

Run with ``-s`` to see the measured pulse spreads (``test_measured_pulse_spread``).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import ppr

EXACT = dataclasses.replace(ppr.Plant.table1(), sensor=ppr.Sensor(resolution=0.0))
ALL_THREE = dict(static_amplitude=0.3, coulomb_amplitude=0.3, stiffness_amplitude=0.3)
BRISTLE_MODELS = {"lugre": ppr.LuGre.paper(), "elastoplastic": ppr.ElastoPlastic.paper()}
PULSE_VOLTS = 0.1  # u_PL of Table 2, one 4 ms sample at 250 Hz
TORQUE_RAMP = 0.0065  # N m/s, as in test_friction.py: quasi-static breakaway


def _with(model, **options):
    return dataclasses.replace(model, **options)


def pulse_displacement(model, settle: float = 0.2) -> float:
    """Displacement (mm) of one 0.1 V, 4 ms pulse from rest, after ``settle`` s."""
    plant = dataclasses.replace(EXACT, friction=model)
    run = ppr.simulate(plant, ppr.OpenLoop([PULSE_VOLTS, 0.0]), reference=0.0, duration=settle)
    return float(run.position[-1])


def pulse_train(model, pulses: int = 6, gap: float = 0.3) -> np.ndarray:
    """Displacements (mm) of identical pulses, each from rest where the previous one left the
    table (one run: the positions are reached by the motion itself)."""
    per = int(round(gap * 250))
    u = np.zeros(pulses * per + 1)
    u[: pulses * per : per] = PULSE_VOLTS
    plant = dataclasses.replace(EXACT, friction=model)
    run = ppr.simulate(plant, ppr.OpenLoop(u), reference=0.0, duration=pulses * gap)
    return np.diff(run.position[::per])


# --------------------------------------------------------------------------------------------
# Parameters and validation
# --------------------------------------------------------------------------------------------


def test_defaults_leave_every_model_and_preset_unchanged():
    for model in (ppr.LuGre.paper(), ppr.ElastoPlastic.paper(), ppr.Coulomb.paper()):
        assert model.variation is None and model.dwell is None
    assert ppr.Plant.table1().friction.variation is None
    v = ppr.FrictionVariation()
    assert (v.static_amplitude, v.coulomb_amplitude, v.stiffness_amplitude) == (0.0, 0.0, 0.0)
    assert (v.correlation_length, v.seed, v.modes, v.start_position) == (0.1, 0, 32, 0.0)
    d = ppr.DwellStiction(gain=0.3, time_constant=1.0)
    assert (d.stuck_speed, d.initial_dwell) == (1e-3, 0.0)


@pytest.mark.parametrize("field, bad", [
    ("static_amplitude", 1.0), ("coulomb_amplitude", -0.1), ("stiffness_amplitude", float("nan")),
    ("correlation_length", 0.0), ("correlation_length", float("inf")), ("modes", 0),
    ("modes", 65), ("start_position", float("nan")),
])
def test_bad_variation_is_named(field, bad):
    with pytest.raises(ppr.InvalidParameter) as info:
        ppr.FrictionVariation(**{field: bad})
    assert info.value.name == f"plant.friction.variation.{field}"


@pytest.mark.parametrize("field, bad", [
    ("gain", -0.1), ("time_constant", 0.0), ("stuck_speed", float("nan")), ("initial_dwell", -1.0),
])
def test_bad_dwell_is_named(field, bad):
    with pytest.raises(ppr.InvalidParameter) as info:
        ppr.DwellStiction(**{"gain": 0.3, "time_constant": 1.0, field: bad})
    assert info.value.name == f"plant.friction.dwell.{field}"


def test_wrong_types_are_refused_and_the_stiffness_cap_holds():
    for bad in ("x", 0.3, ppr.Sensor()):
        with pytest.raises(TypeError):
            _with(ppr.LuGre.paper(), variation=bad)
        with pytest.raises(TypeError):
            _with(ppr.Coulomb.paper(), dwell=bad)
    for seed in (-1, 2**64, 1.5, True):  # InvalidParameter naming it since issue 20
        with pytest.raises(ppr.InvalidParameter, match="plant.friction.variation.seed"):
            ppr.FrictionVariation(seed=seed)
    # the stiffest contact the field can produce must stay in the integrator's tested range
    stiff = _with(ppr.LuGre.paper(), stiffness_forward=9e4)
    with pytest.raises(ppr.InvalidParameter) as info:
        _with(stiff, variation=ppr.FrictionVariation(stiffness_amplitude=0.2))
    assert info.value.name == "plant.friction.variation.stiffness_amplitude"
    # the Coulomb model has no stiffness: the amplitude is checked, not applied
    _with(ppr.Coulomb.paper(), variation=ppr.FrictionVariation(stiffness_amplitude=0.5))


def test_unvalidated_options_reach_the_core_and_are_checked_there():
    v = object.__new__(ppr.FrictionVariation)
    for key, value in dataclasses.asdict(ppr.FrictionVariation()).items():
        object.__setattr__(v, key, value)
    object.__setattr__(v, "static_amplitude", 2.0)
    model = object.__new__(ppr.LuGre)
    for key, value in dataclasses.asdict(ppr.LuGre.paper()).items():
        object.__setattr__(model, key, value)
    object.__setattr__(model, "variation", v)
    plant = object.__new__(ppr.Plant)
    for f in dataclasses.fields(ppr.Plant):
        object.__setattr__(plant, f.name, getattr(EXACT, f.name))
    object.__setattr__(plant, "friction", model)
    with pytest.raises(ppr.InvalidParameter) as info:
        ppr.simulate(plant, ppr.PPR.paper(), reference=0.1, duration=0.02)
    assert info.value.name == "plant.friction.variation.static_amplitude"


# --------------------------------------------------------------------------------------------
# Determinism and identity
# --------------------------------------------------------------------------------------------


def test_zero_amplitudes_reproduce_the_uniform_model_bit_for_bit():
    for model in (ppr.LuGre.paper(), ppr.ElastoPlastic.paper(), ppr.Coulomb.paper()):
        plant = dataclasses.replace(EXACT, friction=model)
        zero = dataclasses.replace(plant, friction=_with(model, variation=ppr.FrictionVariation(
            correlation_length=0.002, start_position=0.3)))
        a = ppr.simulate(plant, ppr.PPR.paper(), reference=0.1, duration=0.6)
        b = ppr.simulate(zero, ppr.PPR.paper(), reference=0.1, duration=0.6)
        assert a.position.tobytes() == b.position.tobytes()
        assert a.friction_torque.tobytes() == b.friction_torque.tobytes()


@pytest.mark.parametrize("name", ["lugre", "elastoplastic", "coulomb"])
def test_varied_runs_are_deterministic_for_a_seed_and_differ_for_another(name):
    model = {**BRISTLE_MODELS, "coulomb": ppr.Coulomb.paper()}[name]

    def run(seed: int) -> ppr.SimulationResult:
        varied = _with(model, variation=ppr.FrictionVariation(**ALL_THREE, seed=seed),
                       dwell=ppr.DwellStiction(gain=0.3, time_constant=0.2))
        plant = dataclasses.replace(ppr.Plant.table1(), friction=varied)
        return ppr.simulate(plant, ppr.PPR.paper(), reference=0.1, duration=0.6)

    a, b, c = run(7), run(7), run(8)
    for signal in ("position", "control", "friction_torque", "current"):
        assert getattr(a, signal).tobytes() == getattr(b, signal).tobytes(), signal
    assert a.friction_torque.tobytes() != c.friction_torque.tobytes()


# --------------------------------------------------------------------------------------------
# Pulse responses (Fig. 9: identical pulses at different positions)
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["lugre", "elastoplastic"])
def test_identical_pulses_from_rest_are_identical_without_variation(name):
    steps = pulse_train(BRISTLE_MODELS[name])
    assert steps[0] > 1e-4  # mm: the pulse moves the table (0.42 um elasto-plastic, 2.1 um LuGre)
    assert np.ptp(steps) < 1e-11, steps  # mm: the same displacement at every position


def test_identical_pulses_in_one_run_spread_with_the_variation():
    v = ppr.FrictionVariation(**ALL_THREE, correlation_length=0.002)  # 2 um: each pulse lands elsewhere
    steps = pulse_train(_with(ppr.LuGre.paper(), variation=v))
    assert np.ptp(steps) > 0.5e-3, steps  # mm


@pytest.mark.parametrize("name", ["lugre", "elastoplastic"])
def test_identical_pulses_at_different_positions_differ_with_the_variation(name):
    model = BRISTLE_MODELS[name]
    starts = np.linspace(0.0, 1.0, 8)
    varied = [pulse_displacement(_with(model, variation=ppr.FrictionVariation(
        **ALL_THREE, start_position=float(y)))) for y in starts]
    assert np.ptp(varied) > 0.2e-3, varied  # mm
    assert len(set(varied)) == len(varied)
    # the same start positions without amplitudes: one displacement, to the bit
    flat = {pulse_displacement(_with(model, variation=ppr.FrictionVariation(
        start_position=float(y)))) for y in starts}
    assert flat == {pulse_displacement(model)}


# --------------------------------------------------------------------------------------------
# Dwell time: breakaway under a slow torque ramp (elasto-plastic: clean, within 2 % of T_s)
# --------------------------------------------------------------------------------------------


def _ramp_breakaway(model, rest: float) -> tuple[float, float]:
    """(peak friction torque N m, its time s) of a torque ramp of TORQUE_RAMP starting after
    ``rest`` s at rest. 100 us sub-steps: the slow ramp is resolved (the breakaway agrees with
    10 us sub-steps to 1e-7 N m) at a tenth of the cost."""
    plant = dataclasses.replace(EXACT, friction=model)
    per_volt = plant.amplifier_gain * plant.torque_constant / plant.resistance
    rate = 1000.0
    duration = rest + 1.4 * 0.44 / TORQUE_RAMP
    t = np.arange(int(round(duration * rate)) + 1) / rate
    u = TORQUE_RAMP * np.clip(t - rest, 0.0, None) / per_volt
    run = ppr.simulate(plant, ppr.OpenLoop(u), reference=0.0, duration=duration,
                       sample_rate=rate, substep=1e-4)
    k = int(np.argmax(np.abs(run.friction_torque)))
    return float(run.friction_torque[k]), float(run.time[k])


def test_longer_rest_raises_the_breakaway_torque_as_the_law_says():
    law = ppr.DwellStiction(gain=0.3, time_constant=50.0)
    model = _with(ppr.ElastoPlastic.paper(), dwell=law)
    peaks = []
    for rest in (0.0, 40.0, 160.0):
        peak, when = _ramp_breakaway(model, rest)
        # stuck since t = 0 (rest, then presliding at ~1e-4 rad/s < stuck_speed): tau = when
        static = 0.44 * (1.0 + law.gain * when / (when + law.time_constant))
        print(f"rest {rest:5.1f} s: breakaway {peak:.4f} N m at tau {when:.1f} s, "
              f"law T_s(tau) {static:.4f} N m ({peak / static:.4f})")
        assert 0.98 * static <= peak <= static
        peaks.append(peak)
    assert peaks[0] > 1.1 * 0.44  # the rise during the 80 s ramp itself
    assert peaks[0] < peaks[1] < peaks[2]
    # an initial dwell is a rest that was not simulated
    assert _ramp_breakaway(_with(model, dwell=dataclasses.replace(law, initial_dwell=40.0)),
                           0.0)[0] == pytest.approx(peaks[1], rel=1e-6)


def test_coulomb_breakaway_follows_the_dwell_law_and_the_local_level():
    law = ppr.DwellStiction(gain=0.3, time_constant=10.0)
    model = _with(ppr.Coulomb.paper(), dwell=law)
    peak, when = _ramp_breakaway(model, 20.0)
    assert peak == pytest.approx(0.44 * (1 + law.gain * when / (when + law.time_constant)),
                                 rel=1e-3)
    v = ppr.FrictionVariation(static_amplitude=0.3, seed=3, start_position=0.5)
    peak, _ = _ramp_breakaway(_with(ppr.Coulomb.paper(), variation=v), 0.0)
    assert abs(peak / 0.44 - 1.0) > 1e-3  # the local static level, not the nominal one


# --------------------------------------------------------------------------------------------
# Measurement: spread of a single pulse's displacement over 20 positions in 1 mm
# --------------------------------------------------------------------------------------------

CASES = {
    "(a) static 0.3": dict(static_amplitude=0.3),
    "(b) stiffness 0.3": dict(stiffness_amplitude=0.3),
    "(c) coulomb 0.3": dict(coulomb_amplitude=0.3),
    "(d) all three 0.3": ALL_THREE,
}
POSITIONS = np.linspace(0.0, 1.0, 20)  # mm
RESTS = (0.0, 0.01, 0.1, 1.0, 10.0, 100.0)  # s


def _spread(values: list[float]) -> str:
    um = np.asarray(values) * 1e3
    return f"{um.min():7.3f} .. {um.max():7.3f} um, std {um.std():6.3f} um"


def test_measured_pulse_spread():
    """Prints the spread; asserts only what the models imply (see the module docstring)."""
    print()
    stds = {}
    for name, model in BRISTLE_MODELS.items():
        print(f"{name}: nominal pulse {pulse_displacement(model) * 1e3:.3f} um")
        for case, amplitudes in CASES.items():
            d = [pulse_displacement(_with(model, variation=ppr.FrictionVariation(
                **amplitudes, start_position=float(y)))) for y in POSITIONS]
            stds[name, case] = np.std(d)
            print(f"  {case:18s} {_spread(d)}")
        law = ppr.DwellStiction(gain=0.3, time_constant=1.0)
        d = [pulse_displacement(_with(model, dwell=dataclasses.replace(law, initial_dwell=r)))
             for r in RESTS]
        stds[name, "dwell"] = np.std(d)
        print(f"  (e) dwell 0.3, rest {RESTS} s (time constant 1 s): {_spread(d)}")
        print("      " + ", ".join(f"{x * 1e3:.4f}" for x in d) + " um")
        # uniform T_s +-30 %, for the exploratory study's +-0.15 um
        d = [pulse_displacement(_with(model, static_forward=0.44 * f, static_backward=0.67 * f))
             for f in (0.7, 1.0, 1.3)]
        print("  uniform T_s x 0.7 / 1 / 1.3: " + ", ".join(f"{x * 1e3:.4f}" for x in d) + " um")
    for name in BRISTLE_MODELS:
        # T_s matters only at speeds below the Stribeck velocity, which a 1 N m pulse leaves
        # at once; the sliding (Coulomb) level sets the travel
        assert stds[name, "(c) coulomb 0.3"] > stds[name, "(a) static 0.3"]
        assert stds[name, "(d) all three 0.3"] > 0.1e-3
