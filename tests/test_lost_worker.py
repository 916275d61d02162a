"""A sweep on a dask ``LocalCluster`` survives a lost worker (issue 12).

A worker process killed (SIGKILL) mid-sweep either has its chunks rerun by the scheduler,
and the rows are bit-identical to an undisturbed run, or (when the scheduler allows no more
failures) the sweep fails with :class:`ppr.SweepChunkFailed` naming the chunk, and
``ppr sweep --out`` writes nothing. The kill is not timed: it is made from the progress
callback, after the first chunk came back, to a worker the scheduler says is running a
chunk. Every test is bounded by an alarm, so a hang fails instead of blocking CI.
"""

from __future__ import annotations

import dataclasses
import os
import re
import signal
from collections.abc import Callable, Iterator

import numpy as np
import pytest

import ppr
import ppr.cli

distributed = pytest.importorskip("dask.distributed")
import dask  # noqa: E402  (after the skip: dask comes with distributed)

#: Longest a test may take, s (each takes a few; a cluster starts in about 3).
TIMEOUT = 120

TRIALS, CHUNK = 96, 8  # 12 chunks of about 40 ms each on one core

CHUNK_NAME = re.compile(r"sweep chunk (\d+) of 12 \(trials (\d+)\.\.(\d+)\)")


def spec(**changes) -> ppr.MonteCarlo:
    kwargs = dict(plant=ppr.Plant.table1(), controller=ppr.PPR.paper(),
                  vary={"plant.inertia": ppr.Normal(2.02e-3, 4.04e-5),
                        "reference": ppr.Choice([-0.1, 0.05, 0.1])},
                  duration=1.0, seed=5)
    kwargs.update(changes)
    return ppr.MonteCarlo(**kwargs)


@pytest.fixture(autouse=True)
def deadline() -> Iterator[None]:
    """Fails the test with TimeoutError once it has run TIMEOUT s."""
    def expire(signum, frame):
        raise TimeoutError(f"test still running after {TIMEOUT} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.alarm(TIMEOUT)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def cluster(allowed_failures: int | None = None):
    """Two single-threaded worker processes under nannies (a killed one is restarted)."""
    config = {} if allowed_failures is None else {"distributed.scheduler.allowed-failures": allowed_failures}
    with dask.config.set(config):
        return distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                        dashboard_address=None)


def killer(client) -> tuple[Callable[[int, int], None], dict]:
    """A progress callback that, when the first chunk is back, SIGKILLs the process of a
    worker that is running a chunk; ``record`` gets its address and the trials done then."""
    client.wait_for_workers(2, timeout=60)
    pids = client.run(os.getpid)
    record: dict = {}

    def progress(done: int, total: int) -> None:
        if record:
            return
        busy = [w for w, keys in client.processing().items() if keys]
        assert busy, "no worker is running a chunk: the sweep is too short for the test"
        os.kill(pids[busy[0]], signal.SIGKILL)
        record.update(worker=busy[0], done=done, total=total)

    return progress, record


@pytest.fixture(scope="module")
def reference() -> ppr.SweepResult:
    return spec().run(TRIALS, threads=2, progress=False)


def test_a_lost_workers_chunks_are_rerun_bit_identically(reference):
    with cluster() as c, distributed.Client(c) as client:
        progress, record = killer(client)
        out = spec().run(TRIALS, executor=client.get_executor(), chunk_size=CHUNK, progress=progress)
        # the kill happened mid-sweep, and the scheduler lost chunks it was running
        assert record["done"] < TRIALS
        assert c.scheduler.task_prefixes["run_chunk"].suspicious >= 1
    assert out.data.tobytes() == reference.data.tobytes()


def test_exact_stepper_sweeps_are_bit_identical_on_a_cluster():
    exact = spec(plant=dataclasses.replace(ppr.Plant.table1(), friction=ppr.StictionSpring.paper()),
                 stepper="exact")
    local = exact.run(24, threads=1, progress=False)
    with cluster() as c, distributed.Client(c) as client:
        out = exact.run(24, executor=client.get_executor(), chunk_size=5, progress=False)
    assert (local.data["status"] == 0).all()
    assert out.data.tobytes() == local.data.tobytes()


@pytest.fixture(scope="module")
def fragile():
    """A cluster whose scheduler reruns nothing: a chunk whose worker dies fails at once."""
    with cluster(allowed_failures=0) as c, distributed.Client(c) as client:
        yield c, client


def test_a_chunk_that_is_not_rerun_fails_the_sweep_naming_it(fragile):
    c, client = fragile
    progress, record = killer(client)
    with pytest.raises(ppr.SweepChunkFailed) as info:
        spec().run(TRIALS, executor=client.get_executor(), chunk_size=CHUNK, progress=progress)
    err = info.value
    assert isinstance(err, RuntimeError) and isinstance(err.__cause__, distributed.KilledWorker)
    assert record["done"] < TRIALS
    k, start, last = map(int, CHUNK_NAME.search(str(err)).groups())
    assert (err.index, err.start, err.stop, err.chunks) == (k - 1, start, last + 1, 12)
    assert (start, last + 1) == (err.index * CHUNK, err.index * CHUNK + CHUNK)


SMALL = """
[base]
plant = "paper"
controller = "ppr"
duration = 1.0
seed = 5
trials = 96

[vary]
"plant.inertia" = { normal = [2.02e-3, 4.04e-5] }
"""


def test_ppr_sweep_writes_nothing_when_a_chunk_fails(fragile, tmp_path, capsys, monkeypatch):
    c, client = fragile
    progress, record = killer(client)
    # the command line shows no progress off a terminal: give its run the killing callback
    monkeypatch.setattr("ppr.monte_carlo.run.make_progress", lambda _progress, _total: progress)
    config = tmp_path / "sweep.toml"
    config.write_text(SMALL)
    out_file = tmp_path / "rows.npz"
    code = ppr.cli.main(["sweep", str(config), "--scheduler", c.scheduler_address,
                         "--chunk-size", str(CHUNK), "--out", str(out_file)])
    out, err = capsys.readouterr()
    assert record, "the worker was not killed"
    assert code == 1, err
    assert CHUNK_NAME.search(err) and "KilledWorker" in err and "nothing written" in err
    assert not out_file.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sweep.toml"]  # no temporary file either
    assert "yield" not in out  # no summary of a partial run
    # the same sweep undisturbed is written in full
    assert ppr.cli.main(["sweep", str(config), "--chunk-size", str(CHUNK), "--out", str(out_file)]) == 0
    assert len(np.load(out_file)["data"]) == 96
