"""Issue 14: every run ends, can be interrupted, and returns only finite numbers."""

from __future__ import annotations

import dataclasses
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import ppr

SIGNALS = ("time", "reference", "position", "measured", "control", "velocity_estimate",
           "current", "speed", "friction_torque")


def _finite(result: ppr.SimulationResult) -> bool:
    return all(np.isfinite(np.asarray(getattr(result, s), dtype=float)).all() for s in SIGNALS)


_REPRODUCTIONS = {
    "ki_1e6": "ppr.simulate(plant, ppr.PID(kp=1.0, ki=1e6, kd=0.003), reference=0.1, duration=2.0)",
    "ki_1e12": "ppr.simulate(plant, ppr.PID(kp=1.0, ki=1e12, kd=0.003), reference=0.1, duration=0.2)",
    "ki_1e300": "ppr.simulate(plant, ppr.PID(kp=1.0, ki=1e300, kd=0.003), reference=0.1, duration=0.2)",
    "ki_1e300_slow": textwrap.dedent("""\
        small = dataclasses.replace(plant, inertia=plant.inertia / 10, screw_ratio=plant.screw_ratio / 10)
        ppr.simulate(small, ppr.PID(kp=1.0, ki=1e300, kd=0.003), reference=1e6, sample_rate=1.0,
                     substep=1e-6, duration=0.2)"""),
    "ki_1e300_1hz": textwrap.dedent("""\
        ppr.simulate(plant, ppr.PID(kp=1.0, ki=1e300, kd=0.003), reference=0.1, sample_rate=1.0,
                     substep=1e-6, duration=0.2)"""),
}


@pytest.mark.parametrize("name", sorted(_REPRODUCTIONS))
def test_issue_reproductions_end_within_5_s(name: str) -> None:
    # in a subprocess, so that a hang fails the test instead of hanging CI
    code = textwrap.dedent("""\
        import dataclasses, sys, numpy as np, ppr
        plant = ppr.Plant.paper()
        try:
            r = {run}
        except ppr.SimulationDiverged as e:
            assert e.time >= 0 and e.reason, e
            assert "voltage_limit" in str(e), e
            print("diverged")
        else:
            sig = ("position", "measured", "control", "current", "speed", "friction_torque")
            assert all(np.isfinite(getattr(r, s)).all() for s in sig)
            print("finite")
        """).replace("{run}", _REPRODUCTIONS[name].replace("\n", "\n    "))
    start = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=30)
    elapsed = time.perf_counter() - start
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() in ("diverged", "finite")
    assert elapsed < 5.0, elapsed


def test_diverged_names_time_state_and_cure() -> None:
    with pytest.raises(ppr.SimulationDiverged) as info:
        ppr.simulate(ppr.Plant.paper(), ppr.PID(kp=1.0, ki=1e12, kd=0.003), reference=0.1, duration=0.2)
    e = info.value
    assert isinstance(e, ppr.PprError) and not isinstance(e, ppr.InvalidParameter)
    assert 0 < e.time <= 0.2
    text = str(e)
    for word in ("t = ", "position", "speed", "current", "controller output", "voltage_limit",
                 "smaller controller gains", "shorter sub-step"):
        assert word in text, text
    assert issubclass(ppr.InvalidParameter, ppr.PprError)


def test_voltage_limit_is_the_cure_for_a_large_gain() -> None:
    plant = dataclasses.replace(ppr.Plant.paper(), voltage_limit=10.0)
    r = ppr.simulate(plant, ppr.PID(kp=1e9, ki=0.0, kd=0.0), reference=0.1, duration=0.2)
    assert _finite(r)
    with pytest.raises(ppr.SimulationDiverged):
        ppr.simulate(ppr.Plant.paper(), ppr.PID(kp=1e9, ki=0.0, kd=0.0), reference=0.1, duration=0.2)


def _interrupt_after(delay: float, signum: int = signal.SIGINT) -> threading.Timer:
    timer = threading.Timer(delay, lambda: os.kill(os.getpid(), signum))
    timer.start()
    return timer


# A run that refines heavily (~8 refinements per sub-step: a stiff contact chattering at a
# 1 ms sub-step) and would last seconds.
def _long_refining_run() -> None:
    plant = ppr.Plant.paper()
    friction = dataclasses.replace(plant.friction, stiffness_forward=1e5, stiffness_backward=1e5)
    ppr.simulate(dataclasses.replace(plant, friction=friction), ppr.PID(kp=3.0),
                 reference=lambda t: 0.05 * np.sign(np.sin(2 * np.pi * 20 * t)),
                 sample_rate=100.0, substep=1e-3, duration=3000.0)


def test_sigint_stops_a_heavily_refining_run_within_0_2_s() -> None:
    timer = _interrupt_after(0.3)
    start = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        _long_refining_run()
    elapsed = time.perf_counter() - start
    timer.join()
    assert elapsed < 0.3 + 0.2, elapsed


def test_a_python_signal_handler_runs_during_a_run() -> None:
    fired: list[float] = []

    class Alarm(Exception):
        pass

    def handler(signum, frame):  # noqa: ANN001
        fired.append(time.perf_counter())
        raise Alarm

    old = signal.signal(signal.SIGALRM, handler)
    try:
        start = time.perf_counter()
        signal.setitimer(signal.ITIMER_REAL, 0.3)
        with pytest.raises(Alarm):
            _long_refining_run()
        assert fired and fired[0] - start < 0.3 + 0.2
        assert time.perf_counter() - start < 0.3 + 0.2
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def test_a_diverging_trial_is_a_row_of_the_sweep() -> None:
    ki = [10.0, 1e12, 20.0, 30.0, 1e300, 15.0, 12.0, 11.0, 9.0]
    mc = ppr.MonteCarlo(ppr.Plant.paper(), ppr.PID(kp=1.0, ki=10.0, kd=0.003),
                        vary={"controller.ki": ppr.Grid(ki)}, seed=1)
    start = time.perf_counter()
    result = mc.run(18, threads=2)
    assert time.perf_counter() - start < 10
    data = result.data
    diverged = data["status"] == 3
    expected = [i for i in range(18) if ki[i % len(ki)] >= 1e12]  # the two runaway gains
    assert list(np.flatnonzero(diverged)) == expected
    assert np.isnan(data["settling_time"][diverged]).all()
    assert np.isfinite(data["settling_time"][~diverged]).all()
    assert (data["status"][~diverged] == 0).all()
    # the good rows are those of the same trials alone (batched with a diverging lane or not)
    alone = ppr.MonteCarlo(ppr.Plant.paper(), ppr.PID(kp=1.0, ki=10.0, kd=0.003),
                           vary={"controller.ki": ppr.Grid([10.0])}, seed=1).run(1)
    assert alone.data["settling_time"][0] == data["settling_time"][0]
    for i in np.flatnonzero(~diverged):
        assert result.replay(int(i)).step_metrics().settling_time == data["settling_time"][i]
    counts = dict(result.summary().status_counts)
    assert counts["diverged"] == len(expected) and counts["ok"] == 18 - len(expected)
    assert ppr.monte_carlo.result.STATUS[3] == "diverged"


def test_sigint_stops_a_sweep_within_0_2_s() -> None:
    """The sweep path (rayon workers, the binding polling signals) stops as quickly."""
    sweep = ppr.MonteCarlo(plant=ppr.Plant.paper(), controller=ppr.PPR.paper(),
                           vary={"reference": ppr.Uniform(0.05, 0.2)}, duration=20.0, seed=1)
    timer = _interrupt_after(0.3)
    start = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        sweep.run(trials=2000, progress=False)
    elapsed = time.perf_counter() - start
    timer.join()
    assert elapsed < 0.3 + 0.2, elapsed
