"""``stepper="adaptive"``: ROS2 with error-controlled step lengths, against independent oracles
and the fixed step.

* LuGre open loop against the tight ``solve_ivp`` reference of ``test_accuracy`` (the plant
  written out again there, no library code), and the error falling with the tolerance.
* The six paper steps under Table 2's PPR at the default tolerance: against the fixed ROS2
  step at 1 us, true positions within ``STEP_TOL`` (issue 12's 0.2 nm) and sensor readings
  identical; the headline metrics (settling time, overshoot) the fixed step's to the printed
  precision. (``benches/accuracy_replay.py --stepper adaptive`` replays the voltages into a
  tight LSODA reference: BENCHMARKS.md.)
* Bit-identity: repeated runs, ``simulate`` vs ``Axis`` vs a one-trial ``MonteCarlo``.
* Bad ``step_tolerance`` and unsupported friction models are refused by name.

Run with ``pytest -s`` to see the measured differences.
"""

import dataclasses

import numpy as np
import pytest
from test_accuracy import DURATION, POS_TOL, SAMPLE_RATE, T, _lugre, _max_err, _plant
from test_accuracy import reference, voltages  # noqa: F401  (the module's fixtures)

import ppr

STEPS = (0.05, 0.1, 0.2, -0.05, -0.1, -0.2)  # mm, the paper's six steps
STEP_TOL = 0.2e-6  # mm (0.2 nm, the bar of issue 12): adaptive vs fixed at 1 us


def _open_loop(voltages, step_tolerance):
    return ppr.simulate(_plant(_lugre()), ppr.OpenLoop(list(voltages)), reference=0.0,
                        duration=DURATION, sample_rate=SAMPLE_RATE, stepper="adaptive",
                        step_tolerance=step_tolerance)


def test_adaptive_open_loop_matches_solve_ivp(voltages, reference):  # noqa: F811
    run = _open_loop(voltages, ppr.simulation.DEFAULT_STEP_TOLERANCE)
    err, k = _max_err(run, reference["y"])
    print(f"\nadaptive, LuGre open loop: max |y - y_ref| = {err:.3e} mm at t = {k * T:.3f} s, "
          f"{run.steps} steps, {run.refinements} rejected")
    assert err <= POS_TOL, f"{err:.3e} mm at sample {k}"
    assert 0 < run.steps < 200_000


def test_adaptive_error_falls_with_the_tolerance(voltages, reference):  # noqa: F811
    tolerances = [1e-6, 1e-7, 1e-8]
    runs = [_open_loop(voltages, tol) for tol in tolerances]
    errs = [_max_err(r, reference["y"])[0] for r in runs]
    steps = [r.steps for r in runs]
    print(f"\nadaptive errors {errs} mm, steps {steps} at tolerances {tolerances} mm")
    assert errs[0] > errs[1] > errs[2] > 0, errs
    assert steps[0] < steps[1] < steps[2], steps


def _step(step, stepper, substep=10e-6):
    return ppr.simulate(ppr.Plant.paper(), ppr.PPR.paper(), reference=step, duration=2.0,
                        substep=substep, stepper=stepper)


@pytest.mark.parametrize("step", STEPS)
def test_adaptive_six_steps_match_the_fixed_step_at_one_microsecond(step):
    fixed = _step(step, "fixed", 1e-6)
    adaptive = _step(step, "adaptive")
    diff = float(np.abs(np.asarray(adaptive.position) - np.asarray(fixed.position)).max())
    print(f"\nstep {step:+} mm: adaptive vs fixed 1 us, max |dy| = {diff * 1e6:.4f} nm, "
          f"{adaptive.steps} steps, {adaptive.refinements} rejected")
    np.testing.assert_array_equal(adaptive.measured, fixed.measured)
    assert diff <= STEP_TOL, f"{diff:.3e} mm"
    # the headline: the same settling time and overshoot as the default fixed step
    default = _step(step, "fixed").step_metrics()
    m = adaptive.step_metrics()
    assert m.settling_time == default.settling_time
    assert f"{m.overshoot_abs * 1e3:.2f}" == f"{default.overshoot_abs * 1e3:.2f}"
    assert m.settling_time <= 0.5 and m.overshoot_abs <= 1.5e-3


def test_adaptive_runs_are_bit_identical_in_simulate_axis_and_monte_carlo():
    plant, c = ppr.Plant.paper(), ppr.PPR.paper()
    a, b = _step(0.1, "adaptive"), _step(0.1, "adaptive")
    for field in ("position", "measured", "control", "current", "speed", "friction_torque"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
    assert a.steps == b.steps > 0
    # Axis, stepped from Python with the same controller
    axis = ppr.Axis(plant, stepper="adaptive")
    stepper = c.stepper()
    y, positions = axis.measured, [axis.position]
    for _ in range(len(a.time) - 1):
        y = axis.step(stepper.step(0.1, y))
        positions.append(axis.position)
    np.testing.assert_array_equal(np.asarray(positions), a.position)
    assert axis.steps == a.steps
    # one sweep trial that varies nothing but the (fixed) reference: the single run's rows
    sweep = ppr.MonteCarlo(plant=plant, controller=c, vary={"reference": ppr.Fixed(0.1)},
                           duration=2.0, stepper="adaptive")
    out = sweep.run(trials=2, threads=2, chunk_size=1, progress=False)
    replay = out.replay(0)
    m = replay.step_metrics()
    assert out.data["settling_time"][0] == m.settling_time
    assert out.data["overshoot_abs"][0] == m.overshoot_abs
    one = sweep.run(trials=2, threads=1, progress=False)
    assert one.data.tobytes() == out.data.tobytes()
    fixed = dataclasses.replace(sweep, stepper="fixed").run(trials=2, progress=False)
    assert fixed.data["overshoot_abs"][0] != out.data["overshoot_abs"][0]


@pytest.mark.parametrize("bad", [0.0, -1e-8, 1e-2, float("nan"), float("inf")])
def test_bad_step_tolerance_is_refused_by_name(bad):
    with pytest.raises(ppr.InvalidParameter, match=r"step_tolerance.*1e-12") as info:
        ppr.simulate(ppr.Plant.paper(), ppr.PPR.paper(), reference=0.1, duration=0.1,
                     stepper="adaptive", step_tolerance=bad)
    assert info.value.name == "step_tolerance"
    with pytest.raises(ppr.InvalidParameter, match="step_tolerance"):
        ppr.Axis(ppr.Plant.paper(), stepper="adaptive", step_tolerance=bad)
    with pytest.raises(ppr.InvalidParameter, match="step_tolerance"):
        ppr.MonteCarlo(plant=ppr.Plant.paper(), controller=ppr.PPR.paper(),
                       stepper="adaptive", step_tolerance=bad)


def test_a_string_tolerance_is_not_read():
    with pytest.raises(ppr.InvalidParameter, match="step_tolerance"):
        ppr.simulate(ppr.Plant.paper(), ppr.PPR.paper(), reference=0.1, duration=0.1,
                     stepper="adaptive", step_tolerance="1e-8")


@pytest.mark.parametrize("friction", [ppr.Coulomb.paper(), ppr.StictionSpring.paper()])
def test_adaptive_refuses_friction_it_does_not_run_by_name(friction):
    plant = dataclasses.replace(ppr.Plant.paper(), friction=friction)
    with pytest.raises(ppr.InvalidParameter, match="adaptive") as info:
        ppr.simulate(plant, ppr.PPR.paper(), reference=0.1, duration=0.1, stepper="adaptive")
    assert info.value.name == "stepper"


def test_adaptive_runs_elastoplastic_and_modulated_contacts():
    plant = ppr.Plant.paper()
    for friction in [ppr.ElastoPlastic.paper(), None,
                     dataclasses.replace(ppr.LuGre.paper(), dwell=ppr.DwellStiction(
                         gain=0.3, time_constant=0.5, stuck_speed=1e-3))]:
        p = dataclasses.replace(plant, friction=friction)
        fixed = ppr.simulate(p, ppr.PPR.paper(), reference=0.1, duration=1.0, substep=1e-6)
        a = ppr.simulate(p, ppr.PPR.paper(), reference=0.1, duration=1.0, stepper="adaptive")
        diff = float(np.abs(a.position - fixed.position).max())
        assert diff < 1e-6, (friction, diff)


def test_cli_runs_the_adaptive_stepper(capsys):
    import ppr.cli

    code = ppr.cli.main(["simulate", "--stepper", "adaptive"])
    out = capsys.readouterr().out
    assert code == 0
    expected = _step(0.1, "adaptive").step_metrics()
    assert f"{expected.settling_time:.4g}" in out
    assert ppr.cli.main(["simulate", "--stepper", "adaptive", "--step-tolerance", "0"]) != 0
    assert ppr.cli.main(["simulate", "--stepper", "adaptive", "--friction", "coulomb"]) != 0


# -- never-hang (issue 14) on the adaptive stepper ----------------------------------------


@pytest.mark.parametrize("run", [
    "ppr.simulate(plant, ppr.PID(kp=1.0, ki=1e12, kd=0.003), reference=0.1, duration=0.2, "
    "stepper='adaptive')",
    "ppr.simulate(plant, ppr.PID(kp=1.0, ki=1e300, kd=0.003), reference=0.1, sample_rate=1.0, "
    "substep=1e-6, duration=0.2, stepper='adaptive')",
])
def test_runaway_adaptive_runs_end_within_5_s_as_diverged(run):
    import subprocess
    import sys
    import time

    code = ("import ppr\nplant = ppr.Plant.paper()\ntry:\n    " + run + "\n"
            "except ppr.SimulationDiverged as e:\n    assert 'voltage_limit' in str(e)\n"
            "    print('diverged')\n")
    start = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=30)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "diverged", out.stdout
    assert time.perf_counter() - start < 5.0


def _tiny_steps(duration):
    # a tolerance no step of a stiff contact can meet: steps shrink towards the 1 ns floor
    plant = ppr.Plant.paper()
    friction = dataclasses.replace(plant.friction, stiffness_forward=1e5, stiffness_backward=1e5)
    return ppr.simulate(dataclasses.replace(plant, friction=friction), ppr.PID(kp=3.0),
                        reference=lambda t: 0.05 * np.sign(np.sin(2 * np.pi * 20 * t)),
                        sample_rate=100.0, substep=1e-3, duration=duration,
                        stepper="adaptive", step_tolerance=1e-12)


def test_the_work_budget_stops_an_adaptive_run_by_name():
    with pytest.raises(ppr.SimulationDiverged, match="budget") as info:
        _tiny_steps(20.0)
    assert 0 <= info.value.time < 20.0


def test_sigint_stops_an_adaptive_run_within_0_2_s():
    import os
    import signal
    import threading
    import time

    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    start = time.perf_counter()
    with pytest.raises((KeyboardInterrupt, ppr.SimulationDiverged)) as info:
        _tiny_steps(3000.0)
    elapsed = time.perf_counter() - start
    timer.join()
    assert info.type is KeyboardInterrupt, info.value
    assert elapsed < 0.3 + 0.2, elapsed


def test_a_toml_sweep_takes_the_adaptive_stepper_and_its_tolerance():
    from ppr.monte_carlo.config import parse_config

    doc = {"base": {"duration": 0.5, "seed": 7, "stepper": "adaptive", "step_tolerance": 3e-8},
           "vary": {"reference": {"uniform": [0.05, 0.1]}}}
    spec = parse_config(doc).spec
    assert (spec.stepper, spec.step_tolerance) == ("adaptive", 3e-8)
    doc["base"]["step_tolerance"] = 1.0
    with pytest.raises(Exception, match="step_tolerance"):
        parse_config(doc)
