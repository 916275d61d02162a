"""The GMS options of issue 22: a position-dependent friction field (random texture and the
screw's periodic part, :class:`ppr.FrictionVariation`), dwell stiction and the reference
simulator's constant-rate lag law; their defaults are today's model to the bit."""

from __future__ import annotations

import dataclasses
import hashlib
import math

import numpy as np
import pytest

import ppr
from ppr import presets
from ppr.fidelity import recording
from ppr.parameter_description import DESCRIPTION, units

#: Digests of runs made with main at 4b4f4c6 (before these options): the defaults must
#: reproduce them bit for bit. ``searched_ppr`` (the adaptive GMS stepper) re-recorded twice in
#: issue 23: when its all-stuck steps became RODAS3's (main at e463167 gives 5b41799c18d66e4c),
#: and when its slipping steps did too, with breakaways inside a step located (main at 0892922
#: gives 4bf843002b686490), and when it advanced the all-stuck contact exactly below the
#: elements' guards (main at 03d2e76 gives ac6989254ee6a341; 9795c77, its guard speeds not yet
#: on rungs, 04ef0e224f0138e0).
MAIN_DIGESTS = {"searched_ppr": "38f914e5bf554dcd", "paper_pid_fixed": "7b68f8d649bc17f4"}


def digest(run: ppr.SimulationResult) -> str:
    h = hashlib.sha256()
    for a in (run.position, run.friction_torque, run.speed):
        h.update(np.ascontiguousarray(a, dtype=np.float64).tobytes())
    return h.hexdigest()[:16]


def searched_ppr(friction: ppr.GMS | None = None) -> ppr.SimulationResult:
    plant = presets.get("gms_keeps_table1")
    if friction is not None:
        plant = dataclasses.replace(plant, friction=friction)
    return ppr.simulate(plant, ppr.PPR.paper(), reference=0.05, duration=0.4)


def paper_pid_fixed(friction: ppr.GMS = ppr.GMS.paper()) -> ppr.SimulationResult:
    plant = dataclasses.replace(ppr.Plant.paper(), friction=friction)
    return ppr.simulate(plant, ppr.PID.paper(), reference=-0.1, duration=0.4, stepper="fixed")


def test_defaults_reproduce_main_bit_for_bit():
    assert digest(searched_ppr()) == MAIN_DIGESTS["searched_ppr"]
    assert digest(paper_pid_fixed()) == MAIN_DIGESTS["paper_pid_fixed"]


def test_zero_amplitude_zero_gain_and_the_default_law_change_nothing():
    g = presets.get("gms_keeps_table1").friction
    neutral = [
        dataclasses.replace(g, variation=ppr.FrictionVariation(start_position=2.0, seed=3, period=3.0)),
        dataclasses.replace(g, dwell=ppr.DwellStiction(gain=0.0, time_constant=0.3, initial_dwell=1.0)),
        dataclasses.replace(g, lag_law="lampaert", relaxation_rate=55.0),
    ]
    for friction in neutral:
        assert digest(searched_ppr(friction)) == MAIN_DIGESTS["searched_ppr"], friction
    switched = [
        dataclasses.replace(g, variation=ppr.FrictionVariation(periodic_amplitude=0.05)),
        dataclasses.replace(g, dwell=ppr.DwellStiction(gain=0.3, time_constant=0.3, initial_dwell=1.0)),
        dataclasses.replace(g, lag_law="constant_rate"),
    ]
    for friction in switched:
        assert digest(searched_ppr(friction)) != MAIN_DIGESTS["searched_ppr"], friction


def ramp_peak(friction: ppr.GMS) -> tuple[float, float]:
    """The friction peak (N m) of a slow open-loop voltage ramp to 1.6 T_s before the table
    has moved 20 um, and the position there (mm)."""
    plant = dataclasses.replace(ppr.Plant.paper(), friction=friction)
    k = plant.amplifier_gain * plant.torque_constant / plant.resistance
    n = 2500
    u = 1.6 * friction.static_forward / k * np.arange(n) / n
    run = ppr.simulate(plant, ppr.OpenLoop(u), reference=0.0, duration=n / 250.0)
    early = run.position < 0.02
    i = int(np.argmax(np.where(early, run.friction_torque, -np.inf)))
    return float(run.friction_torque[i]), float(run.position[i])


def test_breakaway_follows_the_periodic_level_at_the_start_position():
    g = dataclasses.replace(ppr.GMS.paper(), stribeck_velocity=10.0)  # s(v) = T_s when creeping
    nominal, _ = ramp_peak(g)
    # T_s, plus the bristle damping's share at the 4 ms voltage steps
    assert nominal == pytest.approx(g.static_forward, rel=1e-2)
    a, phase = 0.08, 0.5
    for start in (0.0, 1.0, 2.5):
        v = ppr.FrictionVariation(periodic_amplitude=a, periodic_phase=phase, start_position=start)
        peak, at = ramp_peak(dataclasses.replace(g, variation=v))
        y = start + at
        closed = 1.0 + a * math.cos(2.0 * math.pi * y / 4.0 + phase)
        assert abs(closed - 1.0) > 0.01
        assert peak / nominal == pytest.approx(closed, rel=2e-3), start
        # one period on, the same
        again, _ = ramp_peak(dataclasses.replace(g, variation=dataclasses.replace(v, start_position=start + 4.0)))
        assert again == pytest.approx(peak, rel=1e-9)


def test_dwell_raises_the_breakaway_as_its_law():
    g = dataclasses.replace(ppr.GMS.paper(), stribeck_velocity=10.0)
    law = ppr.DwellStiction(gain=0.3, time_constant=0.5, stuck_speed=0.05, initial_dwell=1e3)
    nominal, _ = ramp_peak(g)
    peak, _ = ramp_peak(dataclasses.replace(g, dwell=law))
    assert peak / nominal == pytest.approx(1.0 + 0.3 * 1e3 / (1e3 + 0.5), rel=2e-3)


def test_constant_rate_is_what_the_lag_law_names():
    # the constant rate of the reference (300 1/s) against Lampaert's: the runs differ, and a
    # constant rate does not depend on attraction
    g = presets.get("gms_keeps_table1").friction
    a = searched_ppr(dataclasses.replace(g, lag_law="constant_rate", relaxation_rate=300.0))
    b = searched_ppr(dataclasses.replace(g, lag_law="constant_rate", relaxation_rate=300.0,
                                         attraction=g.attraction * 3.0))
    assert digest(a) == digest(b)
    c = searched_ppr(dataclasses.replace(g, lag_law="constant_rate", relaxation_rate=100.0))
    assert digest(a) != digest(c)


@pytest.mark.parametrize("change, name", [
    (dict(variation=ppr.FrictionVariation(stiffness_amplitude=0.1)), "plant.friction.variation.stiffness_amplitude"),
    (dict(relaxation_rate=0.0), "relaxation_rate"),
    (dict(relaxation_rate=math.inf), "relaxation_rate"),
    (dict(lag_law="refsim"), "lag_law"),
])
def test_bad_gms_options_are_refused_by_name(change, name):
    with pytest.raises(ppr.InvalidParameter, match=name):
        dataclasses.replace(ppr.GMS.paper(), **change)


@pytest.mark.parametrize("change, name", [
    (dict(period=0.0), "period"), (dict(periodic_amplitude=1.0), "periodic_amplitude"),
    (dict(periodic_amplitude=-0.1), "periodic_amplitude"), (dict(periodic_phase=7.0), "periodic_phase"),
])
def test_bad_periodic_parts_are_refused_by_name(change, name):
    with pytest.raises(ppr.InvalidParameter, match=name):
        ppr.FrictionVariation(**change)


def test_the_new_fields_are_described_once_with_their_units():
    gms = {f.name for f in DESCRIPTION["gms"]}
    assert {"variation", "dwell", "lag_law", "relaxation_rate"} <= gms
    assert units("gms")["relaxation_rate"] == "1/s"
    u = units("friction_variation")
    assert (u["periodic_amplitude"], u["period"], u["periodic_phase"]) == ("1", "mm", "rad")


def test_a_sweep_of_the_new_fields_is_bit_identical_across_threads():
    g = dataclasses.replace(presets.get("gms_keeps_table1").friction,
                            variation=ppr.FrictionVariation(static_amplitude=0.03, periodic_amplitude=0.03),
                            dwell=ppr.DwellStiction(gain=0.1, time_constant=0.3, initial_dwell=1.0),
                            lag_law="constant_rate")
    plant = dataclasses.replace(ppr.Plant.paper(), friction=g)
    spec = ppr.MonteCarlo(plant=plant, controller=ppr.PPR.paper(), duration=0.3, seed=5, vary={
        "plant.friction.variation.periodic_amplitude": ppr.Uniform(0.0, 0.1),
        "plant.friction.variation.start_position": ppr.Uniform(0.0, 4.0),
        "plant.friction.variation.seed": ppr.Choice([1, 2, 3]),
        "plant.friction.relaxation_rate": ppr.Uniform(150.0, 450.0),
        "plant.friction.dwell.gain": ppr.Uniform(0.0, 0.3),
        "reference": ppr.Choice([-0.1, 0.05, 0.2])})
    one = spec.run(trials=16, threads=1, progress=False).data
    two = spec.run(trials=16, threads=2, chunk_size=3, progress=False).data
    assert one.tobytes() == two.tobytes()
    assert np.all(one["status"] == 0)
    assert len(set(one["final_error"].tolist())) > 8


def test_neutral_new_fields_keep_the_recorded_fingerprints():
    assert recording.stale(recording.load()) == []
    plant = presets.get("gms_keeps_table1")
    before = recording.plant_fingerprint(plant)
    for change in (dict(lag_law="constant_rate"), dict(relaxation_rate=200.0),
                   dict(variation=ppr.FrictionVariation()),
                   dict(variation=ppr.FrictionVariation(periodic_amplitude=0.01))):
        changed = dataclasses.replace(plant, friction=dataclasses.replace(plant.friction, **change))
        assert recording.plant_fingerprint(changed) != before, change
