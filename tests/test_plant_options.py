"""The plant's options of issue 22: the motor's torque ripple (cogging) and the D/A resolution
of the command. Closed forms, bit-identity when off, refusals by name, every controller path
(core, Python, ppr.Axis) and sweeps across thread counts."""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest

import ppr

STEP = 2.0 ** -10  # a D/A step whose multiples are exact binary fractions, V


def frictionless(**changes) -> ppr.Plant:
    return dataclasses.replace(ppr.Plant.paper(), friction=None, **changes)


def stall_torque(plant: ppr.Plant, u: float) -> float:
    """``K_A K_T u / R``, N m."""
    return plant.amplifier_gain * plant.torque_constant * u / plant.resistance


@pytest.mark.parametrize("stepper", ["fixed", "adaptive", "split"])
@pytest.mark.parametrize("u", [3e-3, -2e-3])
def test_the_ripple_balances_a_constant_command_where_the_closed_form_says(stepper, u):
    # phi = pi: T_r = -A sin(2 pi theta / p) is a well at 0; rest at p asin(T_m / A) / (2 pi)
    a, slots = 0.05, 24
    plant = frictionless(ripple_amplitude=a, ripple_period=2 * math.pi / slots, ripple_phase=math.pi)
    want = plant.screw_ratio * math.asin(stall_torque(plant, u) / a) / slots
    r = ppr.simulate(plant, ppr.OpenLoop([u]), reference=0.0, duration=4.0, stepper=stepper)
    assert r.position[-1] == pytest.approx(want, rel=1e-6)
    # the Axis, stepped from Python, rests there too
    axis = ppr.Axis(plant, stepper=stepper)
    for _ in range(1000):
        axis.step(u)
    assert axis.position == pytest.approx(want, rel=1e-6)


def test_the_ripple_well_oscillates_at_its_small_oscillation_frequency():
    a, slots, u = 0.05, 24, 1e-4
    plant = frictionless(damping_forward=0.0, damping_backward=0.0, back_emf_constant=0.0,
                         ripple_amplitude=a, ripple_period=2 * math.pi / slots, ripple_phase=math.pi)
    phase = math.asin(stall_torque(plant, u) / a)
    rest = plant.screw_ratio * phase / slots
    omega0 = math.sqrt(a * slots * math.cos(phase) / plant.inertia)
    r = ppr.simulate(plant, ppr.OpenLoop([u]), reference=0.0, duration=3.0, sample_rate=1000.0)
    e = r.position - rest
    k = np.nonzero((e[:-1] < 0) & (e[1:] >= 0))[0]
    crossings = r.time[k] + 1e-3 * e[k] / (e[k] - e[k + 1])
    assert len(crossings) >= 10
    measured = 2 * math.pi * (len(crossings) - 1) / (crossings[-1] - crossings[0])
    assert measured == pytest.approx(omega0, rel=5e-4)


def test_the_exact_stepper_refuses_a_ripple_naming_the_field():
    plant = frictionless(ripple_amplitude=0.01)
    with pytest.raises(ppr.InvalidParameter, match='stepper="exact"') as err:
        ppr.simulate(plant, ppr.OpenLoop([0.1]), reference=0.0, duration=0.1, stepper="exact")
    assert err.value.name == "plant.ripple_amplitude"
    with pytest.raises(ppr.InvalidParameter) as err:
        ppr.Axis(plant, stepper="exact")
    assert err.value.name == "plant.ripple_amplitude"


@pytest.mark.parametrize("field, value", [
    ("ripple_amplitude", math.nan), ("ripple_amplitude", math.inf), ("ripple_period", 0.0),
    ("ripple_period", -0.1), ("ripple_period", math.inf), ("ripple_phase", math.nan),
    ("command_resolution", -1e-3), ("command_resolution", math.inf)])
def test_bad_values_are_refused_naming_the_field(field, value):
    with pytest.raises(ppr.InvalidParameter) as err:
        dataclasses.replace(ppr.Plant.paper(), **{field: value})
    assert err.value.name == f"plant.{field}"


PLANT_SIGNALS = ("position", "measured", "current", "speed", "friction_torque")


def same_run(a: ppr.SimulationResult, b: ppr.SimulationResult, signals=PLANT_SIGNALS + ("control",)) -> bool:
    return all(getattr(a, s).tobytes() == getattr(b, s).tobytes() for s in signals)


@pytest.mark.parametrize("stepper", ["auto", "fixed", "split"])
def test_zero_amplitude_and_zero_resolution_give_the_bits_of_the_plain_plant(stepper):
    plain = ppr.Plant.paper()
    off = dataclasses.replace(plain, ripple_period=0.37, ripple_phase=1.3, command_resolution=0.0)
    run = dict(reference=0.1, duration=1.0, stepper=stepper)
    assert same_run(ppr.simulate(plain, ppr.PPR.paper(), **run), ppr.simulate(off, ppr.PPR.paper(), **run))
    rippled = dataclasses.replace(off, ripple_amplitude=0.02)
    assert not same_run(ppr.simulate(plain, ppr.PPR.paper(), **run),
                        ppr.simulate(rippled, ppr.PPR.paper(), **run))


@dataclasses.dataclass
class Constant:
    """A Python controller: ``step(reference, measured)`` returns ``u`` (V)."""

    u: float

    def step(self, reference: float, measured: float) -> float:
        return self.u


def test_the_d_a_converter_holds_the_nearest_step_for_every_controller():
    # the quantised command, at chosen values: 0.3 V -> 307 steps, -0.7 V -> -717 steps
    plant = frictionless(command_resolution=STEP)
    exact = frictionless()
    for u, held in [(0.3, 307 * STEP), (-0.7, -717 * STEP), (2.5 * STEP, 3 * STEP)]:
        run = dict(reference=0.0, duration=0.2)
        quantised = ppr.simulate(plant, ppr.OpenLoop([u]), **run)
        assert same_run(quantised, ppr.simulate(exact, ppr.OpenLoop([held]), **run), PLANT_SIGNALS)
        assert quantised.control[0] == u  # the record is the controller's own output
        # a Python controller's output passes the same converter
        python = ppr.simulate(plant, Constant(u), **run)
        assert python.position.tobytes() == quantised.position.tobytes()
        # and ppr.Axis's
        axis = ppr.Axis(plant)
        axis.step(u)
        assert axis.applied == held
    assert not same_run(ppr.simulate(plant, ppr.OpenLoop([0.3]), reference=0.0, duration=0.2),
                        ppr.simulate(exact, ppr.OpenLoop([0.3]), reference=0.0, duration=0.2),
                        PLANT_SIGNALS)


def test_a_sweep_over_the_options_is_bit_identical_across_threads():
    mc = ppr.MonteCarlo(
        plant=ppr.Plant.paper(), controller=ppr.PPR.paper(),
        vary={"plant.ripple_amplitude": ppr.Uniform(0.0, 0.03),
              "plant.ripple_phase": ppr.Uniform(0.0, 2 * math.pi),
              "plant.command_resolution": ppr.Choice([0.0, 1e-3, 5e-3]),
              "reference": ppr.Choice([-0.1, 0.05, 0.1])},
        duration=0.3, seed=7)
    first = mc.run(trials=24, threads=1, progress=False)
    one = first.data
    two = mc.run(trials=24, threads=2, chunk_size=5, progress=False).data
    assert one.tobytes() == two.tobytes()
    assert len(np.unique(one["plant.ripple_amplitude"])) == 24
    assert set(np.unique(one["plant.command_resolution"])) == {0.0, 1e-3, 5e-3}
    # each trial is the single run of its drawn plant (the replay checks its row)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ppr.monte_carlo.ReplayMismatch)
        for t in (0, 3, 17):
            r = first.replay(t)
            assert r.plant.ripple_amplitude == one["plant.ripple_amplitude"][t]
            assert r.plant.command_resolution == one["plant.command_resolution"][t]
