"""Controllers written in Python (issue 13, section 1): in simulate and in sweeps."""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import signal
import threading
import time

import numpy as np
import pytest

import ppr

SIGNALS = ("time", *ppr.SIGNALS)


def p_controller(t: float, r: float, y: float) -> float:
    """The P controller of Eq. (10) with K_p = 1 V/mm, in Python."""
    return 1.0 * (r - y)


def refuses_negative_steps(t: float, r: float, y: float) -> float:
    """A P controller that raises on a negative reference (for the failing-trial test)."""
    if r < 0:
        raise ValueError("negative reference")
    return 1.0 * (r - y)


def assert_same_run(a: ppr.SimulationResult, b: ppr.SimulationResult) -> None:
    for name in SIGNALS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype, name
        assert x.tobytes() == y.tobytes(), name  # bit for bit, signed zeros included
    assert (a.refinements, a.capped_samples) == (b.refinements, b.capped_samples)


# -- simulate ------------------------------------------------------------------------------


def test_pid_p_arithmetic_is_the_python_expression() -> None:
    # PID(kp=1) computes kp*e + ki*I + kd*D with ki = kd = 0: 1.0*e plus signed zeros, which
    # leave a nonzero e unchanged; only e = -0.0 (r = -0.0, y = +0.0) would give +0.0 where
    # Python's 1.0*(r - y) gives -0.0. A step from rest never has r = -0.0.
    c = ppr.PID(kp=1.0).stepper()
    for r, y in [(0.1, 0.0), (0.1, 0.097), (0.1, 0.1), (-0.05, 0.013), (0.0, -1e-3)]:
        assert np.float64(c.step(r, y)).tobytes() == np.float64(p_controller(0.0, r, y)).tobytes()


@pytest.mark.parametrize("delay", [False, True])
def test_python_p_controller_is_bit_identical_to_pid(delay: bool) -> None:
    plant = ppr.Plant.paper()
    run = dict(reference=0.1, duration=2.0, seed=3, computation_delay=delay)
    a = ppr.simulate(plant, lambda t, r, y: 1.0 * (r - y), **run)
    b = ppr.simulate(plant, ppr.PID(kp=1.0), **run)
    assert_same_run(a, b)
    assert np.count_nonzero(a.control) > 400 and (a.region == -1).all()
    same = lambda x, y: x == y or (x != x and y != y)  # noqa: E731  (NaN: never settled)
    ma, mb = a.step_metrics(), b.step_metrics()
    assert all(same(getattr(ma, f), getattr(mb, f)) for f in vars(ma)), (ma, mb)


def test_the_function_gets_the_recorded_time_and_sensor_value() -> None:
    seen: list[tuple[float, float, float]] = []

    def controller(t: float, r: float, y: float) -> float:
        seen.append((t, r, y))
        return 0.5 * (r - y)

    reference = lambda t: 0.1 * (t > 0.1)  # noqa: E731
    out = ppr.simulate(ppr.Plant.paper(), controller, reference=reference, duration=0.5, seed=1)
    t, r, y = (np.array(v) for v in zip(*seen))
    assert t.tobytes() == out.time.tobytes()
    assert r.tobytes() == out.reference.tobytes()
    assert y.tobytes() == out.measured.tobytes()
    assert out.control.tobytes() == (0.5 * (r - y)).tobytes()


def test_an_object_with_step_reset_and_region_runs_like_the_built_in_ppr() -> None:
    plant = ppr.Plant.paper()
    stepper = ppr.PPR.paper().stepper()  # step, reset and region: a Python-side object
    stepper.step(0.1, 0.0)  # state that reset() must clear
    a = ppr.simulate(plant, stepper, reference=0.1, duration=2.0)
    b = ppr.simulate(plant, ppr.PPR.paper(), reference=0.1, duration=2.0)
    assert_same_run(a, b)
    assert set(np.unique(a.region)) == {0, 1, 2, 3}


class Counting:
    """An object controller: ``reset()`` counts, ``region`` is the sample's parity."""

    def __init__(self) -> None:
        self.resets = 0
        self.calls = 0
        self.region: int | None = None

    def reset(self) -> None:
        self.resets += 1
        self.calls = 0

    def step(self, reference: float, measured: float) -> float:
        self.region = self.calls % 2
        self.calls += 1
        return reference - measured


def test_reset_is_called_once_per_run_and_region_is_recorded() -> None:
    c = Counting()
    for run in range(2):
        out = ppr.simulate(ppr.Plant.paper(), c, reference=0.1, duration=0.2)
        assert c.resets == run + 1 and c.calls == 51
        assert out.region.dtype == np.int8
        assert out.region.tolist() == [k % 2 for k in range(51)]
        assert out.controller is c


def test_a_region_of_none_reads_minus_one_and_a_bad_one_is_refused() -> None:
    class NoRegion:
        region = None

        def step(self, r: float, y: float) -> float:
            return 0.0

    out = ppr.simulate(ppr.Plant.paper(), NoRegion(), reference=0.1, duration=0.1)
    assert (out.region == -1).all()
    NoRegion.region = "one"
    with pytest.raises(ppr.InvalidParameter, match="sample 0") as e:
        ppr.simulate(ppr.Plant.paper(), NoRegion(), reference=0.1, duration=0.1)
    assert e.value.name == "controller.region"


def test_an_exception_propagates_unchanged_with_the_sample_and_time() -> None:
    class Boom(Exception):
        pass

    raised = Boom("boom")

    def controller(t: float, r: float, y: float) -> float:
        if t >= 0.5:
            raise raised
        return r - y

    with pytest.raises(Boom) as e:
        ppr.simulate(ppr.Plant.paper(), controller, reference=0.1, duration=2.0)
    assert e.value is raised
    assert e.value.__notes__ == ["raised by the controller at sample 125 (t = 0.5 s)"]


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_a_non_finite_voltage_names_the_sample_and_time(bad: float) -> None:
    def controller(t: float, r: float, y: float) -> float:
        return bad if t > 1.0 else r - y

    with pytest.raises(ppr.InvalidParameter) as e:
        ppr.simulate(ppr.Plant.paper(), controller, reference=0.1, duration=2.0)
    assert e.value.name == "controller"
    assert "sample 251" in str(e.value) and "t = 1.004 s" in str(e.value)
    assert "finite" in str(e.value)


def test_a_voltage_that_is_not_a_number_is_refused() -> None:
    with pytest.raises(ppr.InvalidParameter, match="sample 0") as e:
        ppr.simulate(ppr.Plant.paper(), lambda t, r, y: "1.0", reference=0.1, duration=0.1)
    assert e.value.name == "controller"


@pytest.mark.parametrize("bad", [3, "pid", None, Counting, type("S", (), {"step": 1})()])
def test_something_that_is_no_controller_is_refused(bad: object) -> None:
    with pytest.raises(ppr.InvalidParameter, match="controller") as e:
        ppr.simulate(ppr.Plant.paper(), bad, reference=0.1, duration=0.1)
    assert e.value.name == "controller"


def test_bad_inputs_are_refused_before_the_first_call() -> None:
    calls: list[float] = []
    with pytest.raises(ppr.InvalidParameter) as e:
        ppr.simulate(ppr.Plant.paper(), lambda t, r, y: calls.append(t) or 0.0,
                     reference=0.1, duration=-1.0)
    assert e.value.name == "duration" and calls == []


def test_a_runaway_with_a_python_controller_is_still_caught() -> None:
    with pytest.raises(ppr.SimulationDiverged):
        ppr.simulate(ppr.Plant.paper(), lambda t, r, y: 1e9 * (r - y), reference=0.1, duration=0.2)


def test_sigint_stops_a_long_run_with_a_python_controller_within_0_2_s() -> None:
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    start = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        ppr.simulate(ppr.Plant.paper(), p_controller, reference=0.1, duration=3000.0)
    elapsed = time.perf_counter() - start
    timer.join()
    assert elapsed < 0.3 + 0.2, elapsed


# -- sweeps --------------------------------------------------------------------------------


def _sweep(controller: object) -> ppr.MonteCarlo:
    return ppr.MonteCarlo(
        plant=ppr.Plant.paper(), controller=controller, duration=0.5, seed=7,
        vary={"plant.inertia": ppr.Uniform(-0.5e-3, 3e-3),  # some trials invalid (status 1)
              "reference": ppr.SignedUniform(0.05, 0.2)})


def assert_same_rows(a: ppr.SweepResult, b: ppr.SweepResult) -> None:
    assert a.data.dtype == b.data.dtype
    for name in a.data.dtype.names:
        assert a.data[name].tobytes() == b.data[name].tobytes(), name


@pytest.fixture(scope="module")
def rust_rows() -> ppr.SweepResult:
    return _sweep(ppr.PID(kp=1.0)).run(trials=10, progress=False)


def test_a_python_sweep_in_this_process_is_bit_identical_to_the_rust_sweep(rust_rows) -> None:
    statuses = set(rust_rows.data["status"].tolist())
    assert statuses == {0, 1}, statuses  # both kinds of rows are compared
    assert_same_rows(_sweep(p_controller).run(trials=10, threads=1, progress=False), rust_rows)
    # a lambda runs in this process
    lam = _sweep(lambda t, r, y: 1.0 * (r - y)).run(trials=10, threads=1, progress=False)
    assert_same_rows(lam, rust_rows)


def test_a_python_sweep_in_worker_processes_is_bit_identical(rust_rows) -> None:
    spec = _sweep(p_controller)
    assert_same_rows(spec.run(trials=10, threads=2, progress=False), rust_rows)
    ctx = multiprocessing.get_context("spawn")
    with cf.ProcessPoolExecutor(1, mp_context=ctx) as pool:
        assert_same_rows(spec.run(trials=10, executor=pool, chunk_size=3, progress=False),
                         rust_rows)


def test_a_replayed_python_trial_reproduces_its_row() -> None:
    spec = _sweep(Counting())
    rows = spec.run(trials=4, threads=1, progress=False, keep_trajectories=4)
    i = int(np.flatnonzero(rows.data["status"] == 0)[0])
    assert rows.trajectories[i].region.tolist()[:4] == [0, 1, 0, 1]
    assert spec.controller.resets == 0  # each trial ran a copy
    run = rows.replay(i)
    m = run.step_metrics()
    names = ("settling_time", "final_error", "peak", "pulse_count")
    assert np.array_equal([getattr(m, n) for n in names], [rows.data[n][i] for n in names],
                          equal_nan=True)
    assert run.region.tolist() == rows.trajectories[i].region.tolist()


def test_a_python_controller_has_no_sweep_paths() -> None:
    with pytest.raises(ppr.InvalidParameter, match="no parameter paths"):
        ppr.MonteCarlo(plant=ppr.Plant.paper(), controller=p_controller,
                       vary={"controller.kp": ppr.Uniform(0.5, 1.5)})
    with pytest.raises(ppr.InvalidParameter) as e:
        ppr.MonteCarlo(plant=ppr.Plant.paper(), controller=42)
    assert e.value.name == "controller"


@pytest.mark.parametrize("threads", [1, 2])
def test_a_failing_trial_fails_the_sweep_naming_the_trial(threads: int) -> None:
    spec = ppr.MonteCarlo(plant=ppr.Plant.paper(), controller=refuses_negative_steps,
                          duration=0.2, vary={"reference": ppr.Grid([0.1, 0.2, -0.1, 0.3])})
    with pytest.raises(ValueError, match="negative reference") as e:
        spec.run(trials=8, threads=threads, chunk_size=2, progress=False)
    notes = e.value.__notes__
    assert notes[0] == "raised by the controller at sample 0 (t = 0.0 s)"
    assert notes[1].startswith("raised in sweep trial 2 ") or notes[1].startswith(
        "raised in sweep trial 6 "), notes  # the first to fail of the chunks that ran
    assert not isinstance(e.value, ppr.SweepChunkFailed)


def test_a_non_finite_voltage_in_a_trial_fails_the_sweep() -> None:
    spec = ppr.MonteCarlo(plant=ppr.Plant.paper(), controller=lambda t, r, y: float("inf") if r > 0.15 else 0.0,
                          duration=0.2, vary={"reference": ppr.Grid([0.1, 0.2])})
    with pytest.raises(ppr.InvalidParameter) as e:
        spec.run(trials=2, threads=1, progress=False)
    assert e.value.name == "controller"
    assert any(n.startswith("raised in sweep trial 1 ") for n in e.value.__notes__)
