"""``ppr.MonteCarlo(computation_delay=True)``: every trial is ``ppr.simulate(...,
computation_delay=True)`` of the same trial, bit for bit, whatever the stepper, lanes,
threads, chunks, executor or controller (core or Python); the default is the sweep as it
was; the TOML configuration, the dataset record and the claims' evidence carry it."""

from __future__ import annotations

import dataclasses
import warnings
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

import ppr
from ppr.monte_carlo.config import ConfigError, parse_config
from ppr.monte_carlo import paths
from ppr.monte_carlo.dataset import spec_record

LUGRE = ppr.Plant.paper()
SPRING = dataclasses.replace(ppr.Plant.table1(), friction=ppr.StictionSpring.paper())
GMS = dataclasses.replace(ppr.Plant.table1(), friction=ppr.GMS.paper())
#: 9 trials: the first 8 share a batch of lanes on the fixed step, the 9th runs alone.
TRIALS = 9


def sweep(plant: ppr.Plant = LUGRE, controller=None, **kw) -> ppr.MonteCarlo:
    return ppr.MonteCarlo(plant, ppr.PPR.paper() if controller is None else controller,
                          vary={"reference": ppr.SignedUniform(0.02, 0.2),
                                "plant.inertia": ppr.Normal(2.02e-3, 4e-5)},
                          duration=0.3, substep=20e-6, seed=7, **kw)


def assert_rows_are_single_runs(spec: ppr.MonteCarlo, data: np.ndarray, trials=range(TRIALS)) -> None:
    from ppr.monte_carlo.replay import metrics_row

    for i in trials:
        row = data[i]
        assert row["status"] == 0, i
        plant, controller, reference = paths.apply(
            spec.plant, spec.controller, spec.reference, spec.trial_values(i))
        run = ppr.simulate(plant, controller, reference=reference, duration=spec.duration,
                           substep=spec.substep, seed=spec.trial_seed(i), stepper=spec.stepper,
                           computation_delay=True)
        for name, value in metrics_row(run, spec).items():
            assert np.asarray(row[name]).tobytes() == np.asarray(value, row[name].dtype).tobytes(), (i, name)


@pytest.mark.parametrize("plant,stepper", [(LUGRE, "auto"), (LUGRE, "fixed"), (LUGRE, "adaptive"),
                                           (LUGRE, "split"), (SPRING, "exact"), (SPRING, "fixed"),
                                           (GMS, "auto")],
                         ids=["lugre-auto", "lugre-fixed", "lugre-adaptive", "lugre-split",
                              "spring-exact", "spring-fixed", "gms-auto"])
def test_a_delayed_trial_is_the_delayed_simulate_on_every_stepper(plant, stepper):
    spec = sweep(plant, stepper=stepper, computation_delay=True)
    one = spec.run(TRIALS, threads=1, progress=False).data
    assert_rows_are_single_runs(spec, one)
    for other in (spec.run(TRIALS, threads=2, progress=False).data,
                  spec.run(TRIALS, threads=2, chunk_size=4, progress=False).data):
        assert other.tobytes() == one.tobytes()
    undelayed = dataclasses.replace(spec, computation_delay=False).run(TRIALS, threads=2, progress=False).data
    assert undelayed["peak"].tobytes() != one["peak"].tobytes()


def test_a_process_pool_runs_the_delay():
    spec = sweep(stepper="fixed", computation_delay=True)
    one = spec.run(TRIALS, threads=1, progress=False).data
    with ProcessPoolExecutor(2) as pool:
        assert spec.run(TRIALS, executor=pool, chunk_size=4, progress=False).data.tobytes() == one.tobytes()


def kp(t: float, r: float, y: float) -> float:
    """A proportional controller written in Python, V/mm (module level: picklable)."""
    return 1.0 * (r - y)


def test_a_python_controllers_workers_run_the_delay():
    spec = sweep(controller=kp, stepper="fixed", computation_delay=True)
    here = spec.run(4, threads=1, progress=False).data
    assert_rows_are_single_runs(spec, here, range(4))
    assert spec.run(4, threads=2, progress=False).data.tobytes() == here.tobytes()
    assert dataclasses.replace(spec, computation_delay=False).run(
        4, threads=1, progress=False).data["peak"].tobytes() != here["peak"].tobytes()


def test_replay_runs_the_delay():
    spec = sweep(stepper="fixed", computation_delay=True)
    result = spec.run(3, threads=1, progress=False)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a ReplayMismatch fails
        run = result.replay(2)
    plant, controller, reference = paths.apply(spec.plant, spec.controller, spec.reference,
                                               spec.trial_values(2))
    alone = dict(reference=reference, duration=spec.duration, substep=spec.substep,
                 seed=spec.trial_seed(2), stepper="fixed")
    assert run.position.tobytes() == ppr.simulate(plant, controller, computation_delay=True,
                                                  **alone).position.tobytes()
    assert run.position.tobytes() != ppr.simulate(plant, controller, **alone).position.tobytes()


def test_the_default_is_no_delay_and_leaves_the_record_as_it_was():
    spec = sweep()
    assert spec.computation_delay is False
    assert spec.run(TRIALS, threads=2, progress=False).data.tobytes() == \
        sweep(computation_delay=False).run(TRIALS, threads=2, progress=False).data.tobytes()
    assert "computation_delay" not in spec_record(spec, 10, 5)
    assert spec_record(sweep(computation_delay=True), 10, 5)["computation_delay"] is True
    assert hash(spec) != hash(sweep(computation_delay=True))


@pytest.mark.parametrize("bad", [1, 0, "yes", None, 1.0])
def test_anything_but_a_bool_is_refused_naming_computation_delay(bad):
    with pytest.raises(ppr.InvalidParameter, match="computation_delay") as info:
        sweep(computation_delay=bad)
    assert info.value.name == "computation_delay"


def test_the_toml_base_takes_computation_delay():
    doc = {"base": {"plant": "paper", "controller": "ppr", "duration": 0.3, "computation_delay": True},
           "vary": {"reference": {"grid": [0.05, 0.1]}}}
    assert parse_config(doc).spec.computation_delay is True
    del doc["base"]["computation_delay"]
    assert parse_config(doc).spec.computation_delay is False
    doc["base"]["computation_delay"] = "yes"
    with pytest.raises(ConfigError) as info:
        parse_config(doc)
    assert info.value.key == "base.computation_delay"


def test_the_claims_evidence_runs_its_steps_with_the_delay():
    from ppr.fidelity import evidence

    steps = (0.01, 0.1)
    plain = evidence.gather(LUGRE, ("ppr_steps", "pid_steps"), steps=steps)
    delayed = evidence.gather(LUGRE, ("ppr_steps", "pid_steps"), steps=steps, computation_delay=True)
    assert plain == evidence.gather(LUGRE, ("ppr_steps", "pid_steps"), steps=steps, computation_delay=False)
    for rows, controller, duration in ((delayed.ppr, ppr.PPR.paper(), evidence.PPR_DURATION),
                                       (delayed.pid, ppr.PID.paper(), evidence.PID_DURATION)):
        for row, step in zip(rows, steps):
            run = ppr.simulate(LUGRE, controller, reference=step, duration=duration,
                               computation_delay=True, seed=ppr.MonteCarlo(LUGRE, controller).trial_seed(
                                   steps.index(step)))
            m = run.step_metrics(evidence.COUNT)
            assert (row.settling_time, row.overshoot_abs) == (m.settling_time, m.overshoot_abs)
    assert delayed.ppr != plain.ppr and delayed.pid != plain.pid
