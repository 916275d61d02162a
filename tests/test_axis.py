"""`ppr.Axis`: the plant stepped from the user's own loop reproduces `ppr.simulate` bit for
bit, and keeps its never-hang guarantees."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import ppr

DURATION = 1.0


def by_hand(plant: ppr.Plant, controller, reference: float, **options) -> dict[str, np.ndarray]:
    """The documented loop over an Axis, recording what `simulate` records."""
    axis = ppr.Axis(plant, **options)
    c = controller.stepper(axis.sample_rate)
    samples = round(DURATION * axis.sample_rate)
    rows: dict[str, list[float]] = {"time": [], "position": [], "measured": [], "control": [],
                                    "current": [], "speed": [], "friction_torque": []}
    y = axis.measured  # sample 0, at t = 0
    for k in range(samples + 1):
        u = c.step(reference, y)
        state = axis.state
        for name, value in [("time", axis.time), ("position", axis.position), ("measured", y),
                            ("control", u), ("current", state.current), ("speed", state.speed),
                            ("friction_torque", state.friction_torque)]:
            rows[name].append(value)
        if k < samples:
            y = axis.step(u)
    return {name: np.array(values) for name, values in rows.items()}


def assert_same_as_simulate(plant, controller, reference, **options):
    want = ppr.simulate(plant, controller, reference=reference, duration=DURATION, **options)
    got = by_hand(plant, controller, reference, **options)
    for name, values in got.items():
        assert np.array_equal(values, getattr(want, name)), name


@pytest.mark.parametrize("reference", [0.1, -0.05, 0.02, 0.3])
@pytest.mark.parametrize("controller", [ppr.PPR.paper(), ppr.PID(kp=1.0, ki=10.0, kd=0.003)],
                         ids=["PPR", "PID"])
def test_the_users_loop_is_simulate_bit_for_bit(controller, reference):
    assert_same_as_simulate(ppr.Plant.paper(), controller, reference)


def test_a_noisy_seeded_sensor_delay_and_limit_follow_simulate():
    plant = dataclasses.replace(ppr.Plant.paper(), voltage_limit=4.0,
                                sensor=ppr.Sensor(resolution=1e-3, noise_std=1.5e-3))
    for seed in (3, 2005):
        assert_same_as_simulate(plant, ppr.PPR.paper(), 0.1, seed=seed, computation_delay=True)
    # the noise is really drawn: another seed reads differently
    assert ppr.Axis(plant, seed=3).measured != ppr.Axis(plant, seed=4).measured or \
        ppr.Axis(plant, seed=3).step(1.0) != ppr.Axis(plant, seed=4).step(1.0)


@pytest.mark.parametrize("friction", ["lugre", "gms"])
def test_the_amplifier_and_sensor_lags_follow_simulate(friction):
    plant = ppr.Plant.paper() if friction == "lugre" else dataclasses.replace(
        ppr.Plant.paper(), friction=ppr.GMS.paper())
    plant = dataclasses.replace(plant, amplifier_time_constant=1.6e-4,
                                sensor=dataclasses.replace(plant.sensor, time_constant=2.5e-4))
    assert_same_as_simulate(plant, ppr.PID(kp=1.0, ki=10.0, kd=0.003), 0.1)


def test_the_exact_stepper_follows_simulate():
    plant = dataclasses.replace(ppr.Plant.paper(), friction=ppr.StictionSpring.paper())
    assert_same_as_simulate(plant, ppr.PPR.paper(), 0.1, stepper="exact")


def test_time_state_and_reset():
    axis = ppr.Axis(ppr.Plant.paper(), sample_rate=500.0)
    assert (axis.time, axis.position, axis.measured, axis.samples) == (0.0, 0.0, 0.0, 0)
    first = [axis.step(2.0) for _ in range(50)]
    assert axis.time == 50 / 500.0 and axis.samples == 50
    assert axis.applied == 2.0
    state = axis.state
    assert isinstance(state, ppr.AxisState)
    assert state.angle * ppr.Plant.paper().screw_ratio == axis.position
    with pytest.raises(dataclasses.FrozenInstanceError):
        state.current = 0.0  # type: ignore[misc]
    axis.reset()
    assert (axis.time, axis.position) == (0.0, 0.0)
    assert [axis.step(2.0) for _ in range(50)] == first


@pytest.mark.parametrize("voltage", [float("nan"), float("inf"), "1.0", None, True])
def test_a_bad_voltage_names_it(voltage):
    axis = ppr.Axis(ppr.Plant.paper())
    axis.step(1.0)
    before = (axis.time, axis.position)
    with pytest.raises(ppr.InvalidParameter) as info:
        axis.step(voltage)
    assert info.value.name == "voltage"
    assert (axis.time, axis.position) == before


def test_a_runaway_raises_diverged_at_its_sample_until_reset():
    axis = ppr.Axis(ppr.Plant.paper())
    with pytest.raises(ppr.SimulationDiverged) as info:
        for _ in range(10_000):
            axis.step(1e11)
    assert 0.0 < info.value.time <= axis.time + 1 / 250.0
    with pytest.raises(ppr.SimulationDiverged):
        axis.step(0.0)
    axis.reset()
    assert axis.step(0.0) == 0.0


@pytest.mark.parametrize("options, name", [
    ({"sample_rate": 0.0}, "sample_rate"),
    ({"sample_rate": "fast"}, "sample_rate"),
    ({"substep": 1.0}, "substep"),
    ({"seed": -1}, "seed"),
    ({"stepper": "exact"}, "stepper"),  # the exact stepper does not run LuGre
    ({"stepper": "rk4"}, "stepper"),
])
def test_bad_options_are_refused_by_name(options, name):
    with pytest.raises(ppr.InvalidParameter) as info:
        ppr.Axis(ppr.Plant.paper(), **options)
    assert info.value.name == name
