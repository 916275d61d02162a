"""Your own Python controller in a sweep, as users write it (issue 20, part 3).

A plain function defined in a script without an ``if __name__ == "__main__":`` guard, or in
``python -c``, goes to the worker processes by value (loky's reusable executor, cloudpickle)
and gives the rows of the in-process run bit for bit; one that cannot be pickled at all is
refused naming ``controller`` before the sweep starts; Ctrl-C stops the sweep and its
workers; the workers exit after their idle time and with the process.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
import uuid
from pathlib import Path

import numpy as np
import pytest

import ppr
from ppr.monte_carlo import workers

#: The sweep of the user guide's example (docs/user_guide/own_controller.rst), small: what the
#: scripts below run, and the tests here.
SWEEP = dict(vary={"plant.inertia": ppr.Normal(2.02e-3, 4e-5),
                   "reference": ppr.SignedUniform(0.05, 0.2)}, duration=0.2, seed=5)
TRIALS = 6
#: The same sweep as the users' scripts write it (``p`` is theirs, in their ``__main__``).
SCRIPT = textwrap.dedent("""\
    import sys
    import numpy as np
    import ppr

    KP = 1.0  # V/mm

    def p(t, r, y):
        return KP * (r - y)

    class P:
        def step(self, r, y):
            return KP * (r - y)

    for name, controller in [("function", p), ("object", P())]:
        rows = ppr.MonteCarlo(plant=ppr.Plant.paper(), controller=controller,
                              vary={"plant.inertia": ppr.Normal(2.02e-3, 4e-5),
                                    "reference": ppr.SignedUniform(0.05, 0.2)},
                              duration=0.2, seed=5).run(trials=6, threads=2, progress=False)
        np.save(f"{sys.argv[1]}/{name}.npy", rows.data)
    """)


def p(t: float, r: float, y: float) -> float:
    """The scripts' ``p`` (and ``P.step``), here."""
    return 1.0 * (r - y)


def _rows_here() -> np.ndarray:
    return ppr.MonteCarlo(plant=ppr.Plant.paper(), controller=p, **SWEEP).run(
        TRIALS, threads=1, progress=False).data


def _with_marker(marker: str) -> list[int]:
    """The processes whose environment holds ``PPR_TEST_MARKER=marker`` (a run's and its
    workers', which inherit it)."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                if f"PPR_TEST_MARKER={marker}".encode() in (entry / "environ").read_bytes():
                    found.append(int(entry.name))
            except OSError:  # gone, or not ours to read
                pass
    return found


def _gone(pids: list[int], within: float) -> bool:
    end = time.monotonic() + within
    while time.monotonic() < end:
        if not any(Path(f"/proc/{pid}").exists() for pid in pids):
            return True
        time.sleep(0.05)
    return False


def _env(marker: str) -> dict[str, str]:
    """This environment (``PYTHONPATH`` included: the same ppr), marked."""
    return {**os.environ, "PPR_TEST_MARKER": marker}


@pytest.mark.skipif(not Path("/proc/self/environ").exists(), reason="reads /proc")
@pytest.mark.parametrize("how", ["script without a main guard", "python -c"])
def test_the_readme_sweep_with_a_plain_function_runs_as_users_write_it(tmp_path, how) -> None:
    marker = uuid.uuid4().hex
    if how == "python -c":
        command = [sys.executable, "-c", SCRIPT, str(tmp_path)]
    else:
        (tmp_path / "sweep.py").write_text(SCRIPT)
        command = [sys.executable, str(tmp_path / "sweep.py"), str(tmp_path)]
    done = subprocess.run(command, env=_env(marker), capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-3000:]
    assert done.stderr == ""
    here = _rows_here()
    for name in ("function", "object"):  # each with the global KP of its __main__
        assert np.load(tmp_path / f"{name}.npy").tobytes() == here.tobytes(), name
    assert _gone(_with_marker(marker), within=5.0)  # no worker outlives the script


def test_worker_counts_give_the_same_bits_as_this_process() -> None:
    here = _rows_here()
    assert set(here["status"].tolist()) == {0}
    lam = lambda t, r, y: 1.0 * (r - y)  # noqa: E731  (a lambda goes by value too)
    spec = ppr.MonteCarlo(plant=ppr.Plant.paper(), controller=lam, **SWEEP)
    for threads, chunk in [(1, None), (2, None), (2, 1), (1, 4)]:
        rows = spec.run(TRIALS, threads=threads, chunk_size=chunk, progress=False).data
        assert rows.tobytes() == here.tobytes(), (threads, chunk)


class RefusesPickling:
    """A controller whose pickling raises."""

    calls = 0

    def step(self, r: float, y: float) -> float:
        RefusesPickling.calls += 1
        return 1.0 * (r - y)

    def __reduce__(self):
        raise RuntimeError("not to be pickled")

    def __deepcopy__(self, memo: dict) -> "RefusesPickling":  # each trial's copy, in this process
        return RefusesPickling()


_LOCK = threading.Lock()


@pytest.mark.parametrize("controller", [lambda t, r, y: _LOCK.locked() or 1.0 * (r - y),
                                        RefusesPickling()], ids=["a lambda with a lock", "pickling raises"])
def test_a_controller_that_cannot_be_shipped_is_refused_before_the_sweep(controller) -> None:
    spec = ppr.MonteCarlo(plant=ppr.Plant.paper(), controller=controller, **SWEEP)
    seen: list[int] = []
    RefusesPickling.calls = 0
    with pytest.raises(ppr.InvalidParameter, match="cloudpickle") as e:
        spec.run(TRIALS, threads=2, progress=lambda done, total: seen.append(done))
    assert e.value.name == "controller" and "threads=1" in str(e.value)
    assert seen == [] and RefusesPickling.calls == 0
    # in this process it runs
    assert spec.run(TRIALS, threads=1, progress=False).data.tobytes() == _rows_here().tobytes()


class SaysWhereItRuns:
    """A P controller that leaves the pid of each process it runs in, as a file in ``folder``."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder

    def step(self, r: float, y: float) -> float:
        mark = self.folder / str(os.getpid())
        if not mark.exists():
            mark.write_text("")
        return 1.0 * (r - y)


def _wait_for_workers(folder: Path, n: int, within: float = 60.0) -> list[int]:
    end = time.monotonic() + within
    while time.monotonic() < end:
        pids = [int(f.name) for f in folder.iterdir()]
        if len(pids) >= n:
            return pids
        time.sleep(0.05)
    raise AssertionError(f"{n} workers did not start within {within} s")


def _long_sweep(folder: Path) -> ppr.MonteCarlo:
    return ppr.MonteCarlo(plant=ppr.Plant.paper(), controller=SaysWhereItRuns(folder),
                          vary={"reference": ppr.Grid([0.1, -0.1])}, duration=600.0)


def test_an_interrupted_sweep_stops_and_ends_its_workers(tmp_path) -> None:
    # as a notebook's "interrupt kernel": SIGINT to this process alone, the workers running
    pids: list[int] = []

    def interrupt() -> None:
        pids.extend(_wait_for_workers(tmp_path, 2))
        os.kill(os.getpid(), signal.SIGINT)
    timer = threading.Thread(target=interrupt, daemon=True)
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        _long_sweep(tmp_path).run(2, threads=2, progress=False)
    timer.join()
    assert pids and os.getpid() not in pids
    assert _gone(pids, within=5.0)  # their 600 s trials stopped with the sweep


@pytest.mark.skipif(not Path("/proc/self/environ").exists(), reason="reads /proc")
def test_ctrl_c_in_a_terminal_stops_the_sweep_writing_nothing(tmp_path) -> None:
    # a terminal's Ctrl-C: SIGINT to the whole process group, the workers included
    started, out, marker = tmp_path / "started", tmp_path / "rows.npy", uuid.uuid4().hex
    started.mkdir()
    script = tmp_path / "long.py"
    script.write_text(textwrap.dedent(f"""\
        import sys
        import numpy as np
        import ppr
        from test_sweep_workers import _long_sweep
        from pathlib import Path
        rows = _long_sweep(Path(sys.argv[2])).run(2, threads=2, progress=False)
        np.save(sys.argv[1], rows.data)
        """))
    env = {**_env(marker),
           "PYTHONPATH": os.pathsep.join([str(Path(__file__).parent), os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.Popen([sys.executable, str(script), str(out), str(started)], env=env, start_new_session=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait_for_workers(started, 2)
        everyone = _with_marker(marker)
        os.killpg(proc.pid, signal.SIGINT)
        _, stderr = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode != 0 and "KeyboardInterrupt" in stderr, stderr[-3000:]
    assert not out.exists()
    assert len(everyone) >= 3 and _gone(everyone, within=5.0)


def test_idle_workers_exit_after_their_idle_time(tmp_path, monkeypatch) -> None:
    monkeypatch.setattr(workers, "IDLE_TIMEOUT", 1.0)
    spec = ppr.MonteCarlo(plant=ppr.Plant.paper(), controller=SaysWhereItRuns(tmp_path), **SWEEP)
    spec.run(TRIALS, threads=2, chunk_size=1, progress=False)
    pids = [int(f.name) for f in tmp_path.iterdir()]
    assert pids and os.getpid() not in pids
    assert _gone(pids, within=1.0 + 5.0)


def test_a_function_of_this_session_goes_by_value_to_a_dask_cluster() -> None:
    distributed = pytest.importorskip("dask.distributed")
    here = _rows_here()
    lam = lambda t, r, y: 1.0 * (r - y)  # noqa: E731
    spec = ppr.MonteCarlo(plant=ppr.Plant.paper(), controller=lam, **SWEEP)
    with distributed.LocalCluster(n_workers=1, processes=True, threads_per_worker=1,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        rows = spec.run(TRIALS, executor=client.get_executor(), chunk_size=2, progress=False)
        assert rows.data.tobytes() == here.tobytes()
        with pytest.raises(ppr.InvalidParameter) as e:
            ppr.MonteCarlo(plant=ppr.Plant.paper(), controller=RefusesPickling(), **SWEEP).run(
                TRIALS, executor=client.get_executor(), progress=False)
        assert e.value.name == "controller"
