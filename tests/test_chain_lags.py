"""The measurement and actuation chain's lags (issue 22): the amplifier's
``Plant.amplifier_time_constant`` and the sensor's ``Sensor.time_constant`` (s), on the adaptive
steppers: closed forms, zero gives the plain plant's bits, bad input refused by name, sweeps
bit-identical across threads, plant files keep them (``ppr.Axis`` gives ``simulate``'s bits:
``tests/test_axis.py``)."""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest

import ppr
from ppr import presets

SIGNALS = ("position", "measured", "control", "current", "speed", "friction_torque")


def same_run(a: ppr.SimulationResult, b: ppr.SimulationResult) -> bool:
    return all(getattr(a, s).tobytes() == getattr(b, s).tobytes() for s in SIGNALS)


def lagged(plant: ppr.Plant, tau_a: float = 0.0, tau_s: float = 0.0) -> ppr.Plant:
    return dataclasses.replace(plant, amplifier_time_constant=tau_a,
                               sensor=dataclasses.replace(plant.sensor, time_constant=tau_s))


def test_the_amplifier_lag_matches_its_closed_form_in_open_loop():
    # no friction, algebraic current, forward damping: dw/dt = b u_a - c w, u_a = u (1 - e^{-t/tau})
    p = dataclasses.replace(ppr.Plant.paper(), friction=None, inductance=0.0,
                            sensor=ppr.Sensor(resolution=0.0))
    tau, u = 3e-4, 0.2
    r = ppr.simulate(lagged(p, tau_a=tau), ppr.OpenLoop([u]), reference=0.0, duration=0.02,
                     step_tolerance=1e-12)
    b = p.torque_constant * p.amplifier_gain / (p.resistance * p.inertia)
    c = (p.torque_constant * p.back_emf_constant / p.resistance + p.damping_forward) / p.inertia
    a = 1.0 / tau
    t = r.time
    k, cc = -b * u / (c - a), b * u / (c - a) - b * u / c
    theta = b * u * t / c + k * (1 - np.exp(-a * t)) / a + cc * (1 - np.exp(-c * t)) / c
    y = p.screw_ratio * theta
    assert np.max(np.abs(r.position[1:] - y[1:]) / y[1:]) < 1e-8
    # the current seen is that of the amplifier's output u_a, not of the held u
    ua = u * (1 - np.exp(-a * t))
    current = (p.amplifier_gain * ua - p.back_emf_constant * r.speed) / p.resistance
    assert np.max(np.abs(r.current[1:] - current[1:])) < 1e-8 * np.max(np.abs(current))


def test_the_sensor_reads_the_lagged_position_and_records_the_table():
    p = dataclasses.replace(ppr.Plant.paper(), friction=None, inductance=0.0,
                            sensor=ppr.Sensor(resolution=0.0))
    tau, u = 5e-4, 0.2
    plain = ppr.simulate(p, ppr.OpenLoop([u]), reference=0.0, duration=0.02, step_tolerance=1e-12)
    r = ppr.simulate(lagged(p, tau_s=tau), ppr.OpenLoop([u]), reference=0.0, duration=0.02,
                     step_tolerance=1e-12)
    # the table moves as without the lag; the sensor reads the first-order lag of it
    assert np.max(np.abs(r.position - plain.position)) < 1e-9
    b = p.torque_constant * p.amplifier_gain / (p.resistance * p.inertia)
    c = (p.torque_constant * p.back_emf_constant / p.resistance + p.damping_forward) / p.inertia
    s, t = 1.0 / tau, r.time
    big_a, big_b = b * u / c, b * u / c**2
    lag_t = t - tau * (1 - np.exp(-s * t))
    lag_1 = 1 - np.exp(-s * t)
    lag_e = s / (s - c) * (np.exp(-c * t) - np.exp(-s * t))
    expected = p.screw_ratio * (big_a * lag_t - big_b * (lag_1 - lag_e))
    assert np.max(np.abs(r.measured[1:] - expected[1:]) / expected[1:]) < 1e-8
    assert np.all(r.measured[1:] < r.position[1:])


@pytest.mark.parametrize("plant", [ppr.Plant.paper(), presets.get(presets.GMS_KEEPS_TABLE1)],
                         ids=["paper", "gms_keeps_table1"])
def test_zero_lags_give_the_bits_of_the_plain_plant_and_lags_change_the_run(plant):
    run = dict(reference=0.1, duration=0.5)
    base = ppr.simulate(plant, ppr.PPR.paper(), **run)
    assert same_run(base, ppr.simulate(lagged(plant), ppr.PPR.paper(), **run))
    for tau_a, tau_s in [(1.6e-4, 0.0), (0.0, 1.6e-4)]:
        changed = ppr.simulate(lagged(plant, tau_a, tau_s), ppr.PPR.paper(), **run)
        assert not same_run(base, changed)
        assert same_run(changed, ppr.simulate(lagged(plant, tau_a, tau_s), ppr.PPR.paper(), **run))


@pytest.mark.parametrize("field, value", [("amplifier_time_constant", -1e-4),
                                          ("amplifier_time_constant", math.nan),
                                          ("amplifier_time_constant", math.inf)])
def test_bad_amplifier_lags_are_refused_naming_the_field(field, value):
    with pytest.raises(ppr.InvalidParameter) as err:
        dataclasses.replace(ppr.Plant.paper(), **{field: value})
    assert err.value.name == f"plant.{field}"


@pytest.mark.parametrize("value", [-1e-4, math.nan, math.inf])
def test_bad_sensor_lags_are_refused_naming_the_field(value):
    with pytest.raises(ppr.InvalidParameter) as err:
        ppr.Sensor(time_constant=value)
    assert err.value.name.endswith("time_constant")


@pytest.mark.parametrize("name, plant", [
    ("plant.amplifier_time_constant", lagged(ppr.Plant.paper(), tau_a=1e-4)),
    ("plant.sensor.time_constant", lagged(ppr.Plant.paper(), tau_s=1e-4))])
@pytest.mark.parametrize("stepper, friction", [("fixed", None), ("split", None),
                                               ("auto", ppr.Coulomb.paper()),
                                               ("exact", ppr.StictionSpring.paper())])
def test_the_steppers_without_the_chain_refuse_a_lag_naming_it(name, plant, stepper, friction):
    if friction is not None:
        plant = dataclasses.replace(plant, friction=friction)
    with pytest.raises(ppr.InvalidParameter, match="adaptive") as err:
        ppr.simulate(plant, ppr.PPR.paper(), reference=0.1, duration=0.05, stepper=stepper)
    assert err.value.name == name
    with pytest.raises(ppr.InvalidParameter) as err:
        ppr.Axis(plant, stepper=stepper)
    assert err.value.name == name


def test_a_sweep_over_the_lags_is_bit_identical_across_threads_and_replays():
    mc = ppr.MonteCarlo(
        plant=ppr.Plant.paper(), controller=ppr.PPR.paper(),
        vary={"plant.amplifier_time_constant": ppr.Uniform(0.0, 3e-4),
              "plant.sensor.time_constant": ppr.Choice([0.0, 1e-4, 4e-4]),
              "reference": ppr.Choice([-0.1, 0.05, 0.1])},
        duration=0.3, seed=11)
    first = mc.run(trials=16, threads=1, progress=False)
    one = first.data
    two = mc.run(trials=16, threads=2, chunk_size=3, progress=False).data
    assert one.tobytes() == two.tobytes()
    assert len(np.unique(one["plant.amplifier_time_constant"])) == 16
    with warnings.catch_warnings():
        warnings.simplefilter("error", ppr.monte_carlo.ReplayMismatch)
        for t in (0, 5, 13):
            r = first.replay(t)
            assert r.plant.amplifier_time_constant == one["plant.amplifier_time_constant"][t]
            assert r.plant.sensor.time_constant == one["plant.sensor.time_constant"][t]


def test_a_plant_file_keeps_the_lags(tmp_path):
    p = lagged(ppr.Plant.paper(), 1.6e-4, 2.5e-4)
    path = tmp_path / "plant.toml"
    p.save(path)
    assert ppr.Plant.load(path) == p
    loaded = ppr.Plant.load(path)
    assert (loaded.amplifier_time_constant, loaded.sensor.time_constant) == (1.6e-4, 2.5e-4)
