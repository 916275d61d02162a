"""Running a sweep (:class:`~ppr.MonteCarlo`) in chunks, locally or on an executor."""

from __future__ import annotations

import concurrent.futures as cf
import operator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .._core import sweep_run as _sweep_run
from ..controllers import is_builtin
from ..errors import InvalidParameter, PprError, SweepChunkFailed
from ..progress import make_progress
from . import python_trials as _py
from . import workers as _workers
from .dataset import chunk_bounds
from .result import DIAGNOSTICS, METRICS, SweepResult

if TYPE_CHECKING:  # pragma: no cover
    from .spec import SweepSpec

__all__ = ["run", "run_chunk", "DEFAULT_CHUNK", "Plan", "plan"]

#: Trials per ``_sweep_run`` call (each call runs its trials on all threads).
DEFAULT_CHUNK = 1000


def run_chunk(spec: "SweepSpec", start: int, stop: int, threads: int | None = None) -> dict[str, np.ndarray]:
    """Trials ``start`` to ``stop - 1`` of ``spec``: the columns as numpy arrays.

    Module-level and fed only picklable arguments, so any ``concurrent.futures.Executor``
    (a process pool, dask's ``Client.get_executor()``) can run it.
    """
    return _sweep_run(spec, int(start), int(stop), threads)


def _count(name: str, value: Any, minimum: int) -> int:
    try:
        n = operator.index(value)
    except TypeError:
        n = None
    if n is None or isinstance(value, bool) or n < minimum:
        raise InvalidParameter(f"invalid parameter {name} = {value!r}: must be an integer >= {minimum}",
                               name, repr(value), f"an integer >= {minimum}")
    return n


def _dtype(spec: "SweepSpec", chunk: dict[str, np.ndarray]) -> np.dtype:
    names = ["trial", "status", *spec.columns, *METRICS, *DIAGNOSTICS]
    missing = [n for n in names if n not in chunk]
    if missing:
        raise RuntimeError(f"ppr._core.sweep_run returned no column(s) {missing}")
    return np.dtype([(n, np.asarray(chunk[n]).dtype) for n in names])


def _chunk_result(future: cf.Future, k: int, bounds: list[tuple[int, int]],
                  outcome: str = "the other chunks were cancelled and nothing was returned") -> Any:
    """What chunk ``k``'s finished job returned, or :class:`SweepChunkFailed` naming the
    chunk and ``outcome`` (the spec's own errors, ``PprError``, and interrupts pass unchanged)."""
    try:
        return future.result()
    except (PprError, KeyboardInterrupt):
        raise
    except Exception as exc:
        if _py.raised_by_trial(exc):  # a Python controller's error in a trial
            raise
        start, stop = bounds[k]
        text = " ".join(str(exc).split()).rstrip(".")
        cause = f"{type(exc).__name__}: {text}" if text else type(exc).__name__
        raise SweepChunkFailed(
            f"sweep chunk {k + 1} of {len(bounds)} (trials {start}..{stop - 1}) failed on the "
            f"executor: {cause}; {outcome}",
            start, stop, k, len(bounds)) from exc


@dataclass(frozen=True)
class Plan:
    """How a sweep runs: its checked counts, and where its chunks go.

    Attributes
    ----------
    trials, keep, chunk : int
        Trials, trajectories to keep, trials per chunk.
    threads : int or None
        Threads (or worker processes) as given.
    python : bool
        Whether the controller is written in Python.
    executor : Executor or None
        Where the chunks run (None: in this process, one after the other).
    local : Executor or None
        The worker processes started for this sweep (a Python controller's), to stop on failure.
    shipped : bytes or None
        The sweep pickled by value, for jobs that leave this process (a Python controller's).
    """

    trials: int
    keep: int
    threads: int | None
    python: bool
    executor: Any
    local: Any
    shipped: bytes | None
    chunk: int

    @property
    def bounds(self) -> list[tuple[int, int]]:
        """``(start, stop)`` of each chunk, in trial order."""
        return chunk_bounds(self.trials, self.chunk)

    @property
    def job_threads(self) -> int | None:
        """The ``threads`` of each chunk's ``_sweep_run`` call: as given, and 1 when None on an
        executor (which provides the parallelism)."""
        return 1 if self.threads is None and self.executor is not None else self.threads


def plan(spec: "SweepSpec", trials: int | None, threads: int | None, executor: Any,
         chunk_size: int | None, keep_trajectories: int = 0) -> Plan:
    """Check the counts of a run of ``spec`` and choose where its chunks go (see :func:`run`);
    starts a Python controller's worker processes when it needs them."""
    if trials is None:
        if not spec.grid:
            raise InvalidParameter("invalid parameter trials = None: required when vary has no Grid",
                                   "trials", "None", "an integer >= 1")
        trials = spec.grid_size
    trials = _count("trials", trials, 1)
    keep = _count("keep_trajectories", keep_trajectories, 0)
    if threads is not None:
        threads = _count("threads", threads, 1)
    python = not is_builtin(spec.controller)
    local = None  # the worker processes of a Python controller's sweep, started here
    shipped = None  # the sweep as the bytes its jobs take (a Python controller, out of process)
    if python:
        n = _workers.count(threads)
        if chunk_size is None:
            chunk_size = max(1, min(DEFAULT_CHUNK, -(-trials // (4 * n))))
        if executor is None and n > 1:
            shipped = _workers.ship(spec)  # InvalidParameter before any worker starts
            executor = local = _workers.local(n)
        elif executor is not None and _workers.ships(executor):
            shipped = _workers.ship(spec)
    chunk = _count("chunk_size", DEFAULT_CHUNK if chunk_size is None else chunk_size, 1)

    return Plan(trials, keep, threads, python, executor, local, shipped, chunk)


def run(spec: "SweepSpec", trials: int | None = None, *, threads: int | None = None,
        executor: Any = None, chunk_size: int | None = None, progress: Any = None,
        keep_trajectories: int = 0) -> SweepResult:
    """Run trials ``0 .. trials - 1`` of ``spec``.

    Parameters
    ----------
    trials : int, optional
        Number of trials, >= 1; default: the grid size (required without a ``Grid``).
    threads : int, optional
        Threads of each ``_sweep_run`` call; None: all cores (with an ``executor``:
        1 per chunk job, the executor provides the parallelism). The GIL is released.
        The results do not depend on it, bit for bit. With a controller written in Python
        (which holds the GIL): the number of worker processes (None: one per core; 1: in
        this process; see Notes), unused with an ``executor``.
    executor : concurrent.futures.Executor, optional
        Runs the chunks as jobs ``run_chunk(spec, start, stop, threads)`` (e.g.
        ``dask.distributed.Client(...).get_executor()``; with a controller written in
        Python, ``workers.run_shipped_chunk(shipped, start, stop)``, the sweep pickled by
        value, except on a ``ThreadPoolExecutor``); results are put in trial order.
        A chunk whose worker is lost is rerun by the executor if it reruns jobs (dask
        does, see :class:`ppr.SweepChunkFailed`); as a chunk depends only on the spec and
        its trials, the result is then bit-identical to an undisturbed run. A chunk that
        does not come back fails the sweep.
    chunk_size : int, optional
        Trials per chunk (default 1000; with a Python controller, a quarter of a worker's
        share); the progress bar advances per chunk. Does not change the results.
    progress : None, bool or callable
        None: a bar on stderr when it is a terminal; True / False; or ``f(done, total)``.
    keep_trajectories : int
        Also keep the full trajectories (:class:`ppr.SimulationResult`) of the first this
        many trials, in ``SweepResult.trajectories`` (trials whose status is not 0 give
        None). Default 0: metrics only, memory O(trials x metrics). They are obtained by
        :meth:`SweepResult.replay`, bit-identical to their rows.

    Returns
    -------
    SweepResult

    Raises
    ------
    SweepChunkFailed
        With an ``executor``: a chunk's job raised, or its worker was lost more often than
        the executor reruns it. Names the chunk (trials ``start .. stop - 1``); the other
        jobs are cancelled and nothing is returned. (ppr's own errors of a job, such as
        ``InvalidParameter``, pass unchanged.)
    KeyboardInterrupt
        On Ctrl-C: the run is discarded (pending executor jobs cancelled), nothing is
        returned or written, and the interrupt is re-raised.
    InvalidParameter
        A Python controller that cannot be sent to worker processes (naming ``controller``;
        before any trial runs), or a non-finite output of it in a trial.
    Exception
        Whatever a Python controller raised in a trial, unchanged, with notes naming the
        sample and the trial; the sweep stops and returns nothing.

    Notes
    -----
    A controller written in Python (:func:`ppr.simulate`) runs trial by trial through
    :func:`ppr.simulate`, each trial on a fresh copy of it (``copy.deepcopy``), so the rows
    are bit-identical for any number of workers and chunks, and to a run in this process.
    As the GIL serialises threads, the chunks run in ``threads`` worker processes (loky's
    reusable executor, :mod:`ppr.monte_carlo.workers`) or on the ``executor``, which get the
    sweep by value (:mod:`cloudpickle`): a function, lambda or class defined in a script
    without an ``if __name__ == "__main__":`` guard, in ``python -c``, the REPL or a
    notebook runs there as it is. The workers stay
    :data:`~ppr.monte_carlo.workers.IDLE_TIMEOUT` (60) s after a sweep, so that the next
    one starts without their start-up, then exit (also when this process exits, and at once
    when a sweep is interrupted or fails). ``threads=1`` runs the sweep in this process,
    where a controller that cannot be pickled (one holding a lock, say) also runs.
    """
    p = plan(spec, trials, threads, executor, chunk_size, keep_trajectories)
    trials, keep, threads, python, executor, local, shipped = (
        p.trials, p.keep, p.job_threads, p.python, p.executor, p.local, p.shipped)

    def job(start: int, stop: int, threads: int | None) -> Any:
        if shipped is not None:
            return executor.submit(_workers.run_shipped_chunk, shipped, start, stop)
        if python:
            return executor.submit(_py.run_python_chunk, spec, start, stop)
        return executor.submit(run_chunk, spec, start, stop, threads)
    bounds = p.bounds
    bar = make_progress(progress, trials)
    data: np.ndarray | None = None
    done = 0

    def store(start: int, columns: dict[str, np.ndarray]) -> None:
        nonlocal data, done
        if data is None:
            data = np.empty(trials, dtype=_dtype(spec, columns))
        rows = data[start:start + len(columns["trial"])]
        for name in data.dtype.names:
            rows[name] = columns[name]
        done += len(rows)
        if bar is not None:
            bar(done, trials)

    try:
        if executor is None:
            for start, stop in bounds:
                store(start, _py.run_python_chunk(spec, start, stop) if python
                      else run_chunk(spec, start, stop, threads))
        else:
            jobs = {job(a, b, threads): k for k, (a, b) in enumerate(bounds)}
            try:
                for future in cf.as_completed(jobs):
                    k = jobs[future]
                    store(bounds[k][0], _chunk_result(future, k, bounds))
            except BaseException:
                for future in jobs:
                    future.cancel()
                raise
    except KeyboardInterrupt:
        if bar is not None and hasattr(bar, "close"):
            bar.close()
        raise
    finally:
        if local is not None and done < trials:  # interrupted or failed: no chunk runs on
            _workers.stop(local)
    assert data is not None
    result = SweepResult(data, spec)
    if keep:
        result.trajectories = tuple(
            result.replay(i) if data["status"][i] == 0 else None for i in range(min(keep, trials)))
    return result
