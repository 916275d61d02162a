"""`ppr.pid_compensators`: the compensators on the PID, in the core, through every layer."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import ppr
from ppr.experiments.common import COUNT, STEPS
from test_axis import assert_same_as_simulate

PLANT = ppr.Plant.paper()


def hunting(controller, step: float, duration: float = 4.0) -> tuple[float, int]:
    """Peak-to-peak true position after 1 s (mm) and reversals of the measured position."""
    r = ppr.simulate(PLANT, controller, reference=step, duration=duration)
    late = r.time >= 1.0
    moves = np.diff(r.measured[late])
    signs = np.sign(moves[moves != 0])
    return float(np.ptp(r.position[late])), int(np.sum(signs[1:] != signs[:-1]))


def worst_settling(controller) -> float:
    times = [ppr.simulate(PLANT, controller, reference=s, duration=2.0).step_metrics(COUNT).settling_time
             for s in STEPS]
    return max(times) if all(math.isfinite(t) for t in times) else math.nan


def assert_rejected(controller, field: str, value) -> None:
    """``controller`` with ``field = value`` raises InvalidParameter naming the field."""
    with pytest.raises(ppr.InvalidParameter, match=f"controller.{field}") as info:
        dataclasses.replace(controller, **{field: value})
    assert info.value.name == f"controller.{field}"


# -- AntiHuntPID ---------------------------------------------------------------------------

@pytest.mark.parametrize("field, value", [("kp", -1.0), ("ki", math.nan), ("kd", -0.1),
                                          ("integration_band", -1e-3), ("integral_limit", 0.0),
                                          ("integral_limit", math.nan), ("reset", "sometimes"),
                                          ("derivative", "both")])
def test_anti_hunt_bad_input_names_the_field(field, value):
    assert_rejected(ppr.AntiHuntPID.paper_tuned(), field, value)


def test_anti_hunt_without_a_remedy_is_the_pid_bit_for_bit():
    pid = ppr.PID.paper()
    same = ppr.AntiHuntPID(kp=pid.kp, ki=pid.ki, kd=pid.kd)
    for step in (0.05, -0.1):
        a = ppr.simulate(PLANT, pid, reference=step, duration=1.0)
        b = ppr.simulate(PLANT, same, reference=step, duration=1.0)
        assert np.array_equal(a.control, b.control) and np.array_equal(a.position, b.position)


@pytest.mark.parametrize("reset", ["velocity_reversal", "error_crossing"])
@pytest.mark.parametrize("reference", [0.05, -0.1])
def test_anti_hunt_stepper_loop_is_simulate_bit_for_bit(reset, reference):
    c = dataclasses.replace(ppr.AntiHuntPID.paper_tuned(), reset=reset, integral_limit=0.1)
    assert_same_as_simulate(PLANT, c, reference)


def test_the_reset_removes_the_hunting_of_the_papers_pid():
    """The paper's PID (1, 10, 0.003) hunts after the 0.05 mm step (the measured position
    reverses again and again, a limit cycle of about a count); the same gains with the reset
    at velocity reversal do not, and settle all six steps sooner."""
    pid = ppr.PID.paper()
    remedy = ppr.AntiHuntPID(kp=pid.kp, ki=pid.ki, kd=pid.kd, reset="velocity_reversal")
    p2p, reversals = hunting(pid, 0.05)
    assert reversals >= 4 and p2p >= 0.5 * COUNT
    for step in STEPS:
        assert hunting(remedy, step)[1] == 0, step
    assert worst_settling(remedy) < worst_settling(pid)


def test_paper_tuned_is_the_searched_optimum_and_beats_the_plain_pid():
    """The tuned default settles all six steps faster than the plain PID with its gains and
    than the best plain PID of the paper's grid (the report's PID search), and it reverses
    after 1 s less than that plain PID, which hunts."""
    tuned = ppr.AntiHuntPID.paper_tuned()
    plain = ppr.PID(kp=tuned.kp, ki=tuned.ki, kd=tuned.kd)
    worst = worst_settling(tuned)
    assert worst < worst_settling(plain)
    assert worst < worst_settling(ppr.PID(kp=3.0, ki=20.0, kd=0.005))  # the grid's best PID
    assert sum(hunting(tuned, s)[1] for s in STEPS) < sum(hunting(plain, s)[1] for s in STEPS)


def test_anti_hunt_sweeps_over_its_dotted_paths():
    """The core sets the fields its rows name: each row's metrics are those of a direct run of
    the controller with that row's values."""
    base = ppr.AntiHuntPID.paper_tuned()
    sweep = ppr.MonteCarlo(plant=PLANT, controller=base, duration=0.6, reference=0.05,
                           vary={"controller.integral_limit": ppr.Grid([0.01, 0.2]),
                                 "controller.ki": ppr.Uniform(5.0, 20.0)})
    assert {"controller.integration_band", "controller.integral_limit"} <= set(sweep.paths())
    rows = sweep.run(trials=4).data
    finals = set()
    for row in rows:
        c = dataclasses.replace(base, integral_limit=float(row["controller.integral_limit"]),
                                ki=float(row["controller.ki"]))
        r = ppr.simulate(PLANT, c, reference=0.05, duration=0.6)
        assert row["final_error"] == r.step_metrics().final_error
        finals.add(float(row["final_error"]))
    assert len(finals) > 1  # the values reached the controller


def toml_sweep(controller: str, vary: str, gains: str = "") -> "ppr.monte_carlo.config.SweepConfig":
    import tomllib

    from ppr.monte_carlo.config import parse_config

    text = f"""
    [base]
    controller = "{controller}"
    {gains}
    reference = 0.05
    duration = 0.4
    [vary]
    {vary}
    """
    return parse_config(tomllib.loads(text.replace("\n    ", "\n")))


def test_anti_hunt_in_a_toml_sweep():
    config = toml_sweep("anti_hunt_pid", '"controller.integral_limit" = { grid = [0.01, 0.1] }',
                        gains='gains = { reset = "velocity_reversal" }')
    assert config.spec.controller == dataclasses.replace(ppr.AntiHuntPID.paper_tuned(),
                                                         reset="velocity_reversal")
    rows = config.spec.run().data
    assert list(rows["controller.integral_limit"]) == [0.01, 0.1]
    for row in rows:
        c = dataclasses.replace(config.spec.controller, integral_limit=float(row["controller.integral_limit"]))
        assert row["final_error"] == ppr.simulate(PLANT, c, reference=0.05, duration=0.4).step_metrics().final_error


# -- LuGreObserverPID ----------------------------------------------------------------------

@pytest.mark.parametrize("field, value", [("kp", -1.0), ("observer_gain", -1.0),
                                          ("velocity_time_constant", math.inf),
                                          ("screw_ratio", 0.0), ("amplifier_gain", -2.0),
                                          ("torque_constant", math.nan), ("resistance", 0.0),
                                          ("derivative", "both")])
def test_observer_bad_input_names_the_field(field, value):
    assert_rejected(ppr.LuGreObserverPID.paper_tuned(), field, value)


def test_observer_needs_a_uniform_lugre_model():
    tuned = ppr.LuGreObserverPID.paper_tuned()
    with pytest.raises(TypeError, match="controller.friction"):
        dataclasses.replace(tuned, friction=ppr.Coulomb.paper())
    varied = dataclasses.replace(ppr.LuGre.paper(), variation=ppr.FrictionVariation(static_amplitude=0.1))
    with pytest.raises(ppr.InvalidParameter, match="controller.friction"):
        dataclasses.replace(tuned, friction=varied)


@pytest.mark.parametrize("reference", [0.05, -0.1])
def test_observer_stepper_loop_is_simulate_bit_for_bit(reference):
    assert_same_as_simulate(PLANT, ppr.LuGreObserverPID.paper_tuned(), reference)
    assert_same_as_simulate(PLANT, ppr.LuGreObserverPID(kp=1.0, observer_gain=1.0), reference)


def test_the_observer_removes_the_p_control_stall_band():
    """P control alone stalls inside the band of Eq. (11) on every step; the same P with the
    observer's feed-forward (ki = 0: no integrator in the loop) ends every step within one
    count of the target."""
    e_n, e_p = ppr.analysis.steady_state_error_band(PLANT, kp=1.0)
    observer = dataclasses.replace(ppr.LuGreObserverPID.paper_tuned(), kp=1.0, ki=0.0)
    for step in STEPS:
        p = ppr.simulate(PLANT, ppr.PID(kp=1.0), reference=step, duration=2.0).step_metrics(COUNT)
        assert e_n <= p.final_error <= e_p and abs(p.final_error) > 10 * COUNT, step
        m = ppr.simulate(PLANT, observer, reference=step, duration=2.0).step_metrics(COUNT)
        assert abs(m.final_error) < COUNT, step


def test_observer_sweeps_over_its_dotted_paths():
    base = ppr.LuGreObserverPID.paper_tuned()
    sweep = ppr.MonteCarlo(plant=PLANT, controller=base, duration=0.6, reference=0.05,
                           vary={"controller.observer_gain": ppr.Grid([0.0, 3.0]),
                                 "controller.friction.static_forward": ppr.Uniform(0.3, 0.6)})
    assert "controller.friction.coulomb_backward" in sweep.paths()
    rows = sweep.run(trials=4).data
    for row in rows:
        friction = dataclasses.replace(base.friction, static_forward=float(row["controller.friction.static_forward"]))
        c = dataclasses.replace(base, observer_gain=float(row["controller.observer_gain"]), friction=friction)
        assert row["final_error"] == ppr.simulate(PLANT, c, reference=0.05, duration=0.6).step_metrics().final_error
    assert len(set(rows["final_error"])) > 1


def test_observer_in_a_toml_sweep():
    config = toml_sweep("lugre_observer_pid",
                        '"controller.friction.coulomb_forward" = { grid = [0.15, 0.25] }')
    rows = config.spec.run().data
    base = ppr.LuGreObserverPID.paper_tuned()
    for row in rows:
        friction = dataclasses.replace(base.friction, coulomb_forward=float(row["controller.friction.coulomb_forward"]))
        c = dataclasses.replace(base, friction=friction)
        assert row["final_error"] == ppr.simulate(PLANT, c, reference=0.05, duration=0.4).step_metrics().final_error


# -- DitherPID -----------------------------------------------------------------------------

@pytest.mark.parametrize("field, value", [("kp", -1.0), ("dither_amplitude", -0.1),
                                          ("dither_amplitude", math.inf), ("dither_frequency", 0.0),
                                          ("dither_wave", "triangle"), ("derivative", "both")])
def test_dither_bad_input_names_the_field(field, value):
    assert_rejected(ppr.DitherPID.paper_tuned(), field, value)


def test_dither_frequency_is_at_most_half_the_sample_rate():
    c = dataclasses.replace(ppr.DitherPID.paper_tuned(), dither_frequency=126.0)
    for run in (lambda: ppr.simulate(PLANT, c, reference=0.1, duration=0.1),
                lambda: c.stepper(sample_rate=250.0)):
        with pytest.raises(ppr.InvalidParameter, match="sample_rate / 2 = 125") as info:
            run()
        assert info.value.name == "controller.dither_frequency"
    c.stepper(sample_rate=500.0)  # fine at a faster rate
    ppr.simulate(PLANT, c, reference=0.1, duration=0.1, sample_rate=500.0)
    # in a sweep, a trial above the limit is a row with status "invalid parameters"
    sweep = ppr.MonteCarlo(plant=PLANT, controller=c, duration=0.1,
                           vary={"controller.dither_frequency": ppr.Grid([100.0, 200.0])})
    assert list(sweep.run().data["status"]) == [0, 1]


@pytest.mark.parametrize("wave, frequency", [("square", 125.0), ("sine", 30.0)])
def test_dither_stepper_loop_is_simulate_bit_for_bit(wave, frequency):
    c = dataclasses.replace(ppr.DitherPID.paper_tuned(), dither_wave=wave, dither_frequency=frequency)
    for reference in (0.05, -0.1):
        assert_same_as_simulate(PLANT, c, reference)


def rest(controller) -> tuple[float, float, float]:
    """At rest on target (reference 0) over the last 0.5 s of 2 s: peak-to-peak position and
    reading (mm), RMS current (A)."""
    r = ppr.simulate(PLANT, controller, reference=0.0, duration=2.0)
    late = r.time >= 1.5
    return float(np.ptp(r.position[late])), float(np.ptp(r.measured[late])), \
        float(np.sqrt(np.mean(r.current[late] ** 2)))


def test_the_dither_shakes_and_heats_the_table_at_rest_for_no_better_settling():
    """Why the paper advises against dither on an electromechanical axis: on target the plain
    PID is still and draws no current; the tuned dither moves the table by more than half a
    count (which the 1 um sensor does not see), keeps at least half the current its voltage
    drives through the winding (K_A A / R) flowing, and still settles the six steps slower
    than the integrator reset of AntiHuntPID."""
    tuned = ppr.DitherPID.paper_tuned()
    plain = dataclasses.replace(tuned, dither_amplitude=0.0)
    assert rest(plain) == (0.0, 0.0, 0.0)
    moved, read, current = rest(tuned)
    assert moved > 0.5 * COUNT and read == 0.0
    assert current > 0.5 * PLANT.amplifier_gain * tuned.dither_amplitude / PLANT.resistance
    assert worst_settling(tuned) > worst_settling(ppr.AntiHuntPID.paper_tuned())


def test_dither_sweeps_over_its_dotted_paths():
    base = ppr.DitherPID.paper_tuned()
    config = toml_sweep("dither_pid", '"controller.dither_amplitude" = { grid = [0.0, 0.05, 0.2] }\n'
                        '"controller.dither_frequency" = { grid = [25.0, 125.0] }')
    rows = config.spec.run().data
    assert len(rows) == 6
    for row in rows:
        c = dataclasses.replace(base, dither_amplitude=float(row["controller.dither_amplitude"]),
                                dither_frequency=float(row["controller.dither_frequency"]))
        assert row["final_error"] == ppr.simulate(PLANT, c, reference=0.05, duration=0.4).step_metrics().final_error
    assert len(set(rows["final_error"])) > 1


@pytest.mark.parametrize("controller", [ppr.AntiHuntPID.paper_tuned(), ppr.LuGreObserverPID.paper_tuned(),
                                        ppr.DitherPID.paper_tuned()], ids=lambda c: type(c).__name__)
def test_sweeps_are_bit_identical_for_any_threads_and_chunks(controller):
    sweep = ppr.MonteCarlo(plant=PLANT, controller=controller, duration=0.3, seed=5,
                           vary={"reference": ppr.SignedUniform(0.02, 0.2),
                                 "plant.friction.static_forward": ppr.Uniform(0.35, 0.55)})
    one = sweep.run(trials=11, threads=1).data
    for other in (sweep.run(trials=11, threads=2).data, sweep.run(trials=11, threads=2, chunk_size=3).data):
        assert one.tobytes() == other.tobytes()


def test_the_observers_nominal_plant_is_table_1():
    # its defaults are typed in (the controllers layer cannot import the plant's): they must
    # stay the paper preset's
    c, plant = ppr.LuGreObserverPID(kp=1.0), ppr.Plant.paper()
    for name in ("screw_ratio", "amplifier_gain", "torque_constant", "resistance"):
        assert getattr(c, name) == getattr(plant, name), name
    assert c.friction == plant.friction
