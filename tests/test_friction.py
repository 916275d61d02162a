"""Simulation against the paper's analysis: breakaway, presliding and the P-control band."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import ppr

TORQUE_RAMP = 0.0065  # N m/s: creep stays far below the Stribeck velocity (quasi-static)


def _torque_ramp(model, direction: int, static: float):
    """Open-loop voltage ramp giving a motor torque rising at TORQUE_RAMP until past T_s."""
    plant = dataclasses.replace(ppr.Plant.table1(), friction=model, sensor=ppr.Sensor(resolution=0.0))
    per_volt = plant.amplifier_gain * plant.torque_constant / plant.resistance
    rate = 1000.0
    duration = 1.05 * static / TORQUE_RAMP
    t = np.arange(int(round(duration * rate)) + 1) / rate
    run = ppr.simulate(plant, ppr.OpenLoop(direction * TORQUE_RAMP * t / per_volt),
                       reference=0.0, duration=duration, sample_rate=rate)
    return plant, run


@pytest.mark.parametrize("direction, static, index", [(1, 0.44, 0), (-1, 0.67, 1)])
def test_elastoplastic_breaks_away_at_static_friction_after_eq24_presliding(direction, static, index):
    model = ppr.ElastoPlastic.paper()
    plant, run = _torque_ramp(model, direction, static)
    expected = ppr.analysis.presliding_range(plant)[index]
    peak = int(np.argmax(np.abs(run.friction_torque)))
    peak_torque = abs(run.friction_torque[peak])
    presliding = abs(run.position[peak])
    print(f"direction {direction:+d}: peak friction {peak_torque:.4f} N m "
          f"({peak_torque / static:.4f} T_s) after {presliding * 1e3:.3f} um (Eq. 24: {expected * 1e3:.3f} um)")
    # Elastic up to breakaway_ratio (98 %) of the steady-state deflection, so the peak lies
    # within that 2 % yield zone of T_s, and so does the displacement around Eq. (24)'s.
    yield_zone = 1.0 - model.breakaway_ratio
    assert (1.0 - yield_zone) * static <= peak_torque <= static
    assert abs(presliding - expected) <= yield_zone * expected
    # after the peak the axis slides: it travels far beyond the presliding range
    assert abs(run.position[-1]) > 10 * expected
    # below breakaway the contact is a spring: displacement proportional to torque (Eq. 22)
    half = int(np.argmax(np.abs(run.friction_torque) >= 0.5 * static))
    stiffness = model.stiffness_forward if direction > 0 else model.stiffness_backward
    angle = run.position[half] / plant.screw_ratio
    assert run.friction_torque[half] / angle == pytest.approx(stiffness, rel=1e-3)


def _load_and_hold(model, fraction: float):
    """Torque raised over 2 s (slowly: presliding speeds stay below the Stribeck velocity)
    to ``fraction`` of T_s forward, then held for 4 s."""
    plant = dataclasses.replace(ppr.Plant.table1(), friction=model, sensor=ppr.Sensor(resolution=0.0))
    per_volt = plant.amplifier_gain * plant.torque_constant / plant.resistance
    t = np.arange(1501) / 250.0
    u = np.minimum(t / 2.0, 1.0) * fraction * 0.44 / per_volt
    run = ppr.simulate(plant, ppr.OpenLoop(u), reference=0.0, duration=6.0)
    return plant, run.position[run.time >= 3.0]


def test_elastoplastic_does_not_drift_below_breakaway():
    model = ppr.ElastoPlastic.paper()
    plant, held = _load_and_hold(model, 0.8)
    assert np.ptp(held) < 1e-10, np.ptp(held)  # mm: no creep under a constant force
    spring = plant.screw_ratio * 0.8 * model.static_forward / model.stiffness_forward
    assert held[-1] == pytest.approx(spring, rel=1e-6)  # Eq. (22): a linear spring


def test_lugre_drifts_below_breakaway_where_elastoplastic_does_not():
    """The known LuGre artefact that motivates the elasto-plastic model."""
    _, held = _load_and_hold(ppr.LuGre.paper(), 0.8)
    assert held[-1] - held[0] > 1e-6  # mm: creeps on under a constant force


FRICTION = {
    "lugre": ppr.LuGre.paper(),
    "elastoplastic": ppr.ElastoPlastic.paper(),
    "coulomb": ppr.Coulomb.paper(),
}


@pytest.mark.parametrize("name", sorted(FRICTION))
@pytest.mark.parametrize("step", [-0.2, -0.1, 0.1, 0.2])
def test_p_control_stalls_inside_the_eq11_band(name, step):
    plant = dataclasses.replace(ppr.Plant.table1(), friction=FRICTION[name])
    run = ppr.simulate(plant, ppr.PID(kp=1.0), reference=step, duration=2.0)
    e_n, e_p = ppr.analysis.steady_state_error_band(plant, 1.0)
    error = step - run.position[-1]
    print(f"{name} step {step:+}: stalled with e = {error * 1e3:+.1f} um, band [{e_n * 1e3:.1f}, {e_p * 1e3:.1f}] um")
    assert e_n <= error <= e_p
    # stalled: the sensor count does not change over the last half second
    assert np.ptp(run.measured[run.time >= 1.5]) == 0.0
    # and the error is not already inside the target: friction matters
    assert abs(error) > 3e-3


def test_coulomb_stick_slip_does_not_chatter():
    plant = dataclasses.replace(ppr.Plant.table1(), friction=ppr.Coulomb.paper(), sensor=ppr.Sensor(resolution=0.0))
    run = ppr.simulate(plant, ppr.PID(kp=1.0), reference=0.1, duration=2.0, substep=1e-6)
    late = run.time >= 1.0
    assert np.all(run.speed[late] == 0.0)
    assert np.ptp(run.position[late]) == 0.0
    # at rest the friction torque balances the motor torque and stays within T_s
    torque = plant.torque_constant * run.current[late]
    np.testing.assert_allclose(run.friction_torque[late], torque, rtol=1e-12)
    assert np.all(np.abs(torque) <= 0.44)
