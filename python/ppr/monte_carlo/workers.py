"""The worker processes of a sweep whose controller is written in Python.

The GIL serialises Python threads, so such a sweep runs its chunks in processes, as joblib
does: loky's reusable executor (:func:`loky.get_reusable_executor`), whose workers start as
fresh interpreters that never re-run the caller's ``__main__`` (no
``if __name__ == "__main__":`` guard is needed), and the sweep goes to them by value,
pickled by :mod:`cloudpickle` (a function or class defined in a script, the REPL or a
notebook travels as its code). The same bytes go to any other executor (dask's
``Client.get_executor()``, a ``ProcessPoolExecutor``); a ``ThreadPoolExecutor`` gets the
sweep itself.

The workers stay :data:`IDLE_TIMEOUT` seconds after their last chunk, so that the next sweep
starts at once, then exit; they also stop when this process exits, and at once when a sweep
is interrupted or fails.
"""

from __future__ import annotations

import concurrent.futures as cf
import os
from typing import TYPE_CHECKING, Any

import cloudpickle
import loky

from ..errors import InvalidParameter
from .python_trials import run_python_chunk

if TYPE_CHECKING:  # pragma: no cover
    import numpy as np

    from .spec import SweepSpec

__all__ = ["IDLE_TIMEOUT", "count", "ship", "run_shipped_chunk", "local", "stop", "ships"]

#: Seconds an idle worker process waits for the next sweep before it exits.
IDLE_TIMEOUT = 60.0


def count(threads: int | None) -> int:
    """Worker processes of a sweep: ``threads``, or one per core."""
    return threads if threads is not None else (os.cpu_count() or 1)


def ship(spec: "SweepSpec") -> bytes:
    """``spec`` as the bytes that go to a worker (:func:`cloudpickle.dumps`).

    Raises
    ------
    InvalidParameter
        Naming ``controller``, when it cannot be pickled even by value (it holds a lock, an
        open file, a generator, or its pickling raises), before any trial runs.
    """
    try:
        return cloudpickle.dumps(spec)
    except Exception as exc:
        allowed = ("a controller cloudpickle can send to worker processes (a function, lambda or "
                   "object of yours, not one holding a lock, an open file or a generator); or "
                   "threads=1 to run the sweep in this process")
        raise InvalidParameter(f"invalid parameter controller = {spec.controller!r}: must be {allowed} "
                               f"({type(exc).__name__}: {exc})", "controller",
                               repr(spec.controller), allowed) from exc


def run_shipped_chunk(shipped: bytes, start: int, stop: int) -> dict[str, "np.ndarray"]:
    """Trials ``start .. stop - 1`` of the sweep :func:`ship` gave as ``shipped``: the job of
    a worker (module-level, so that any executor can run it)."""
    return run_python_chunk(cloudpickle.loads(shipped), start, stop)


def ships(executor: Any) -> bool:
    """Whether the jobs of ``executor`` leave this process (every executor but a thread pool)."""
    return not isinstance(executor, cf.ThreadPoolExecutor)


def local(n: int) -> Any:
    """``n`` worker processes on this machine: loky's reusable executor (started on first use,
    resized to ``n``; its workers exit after :data:`IDLE_TIMEOUT` s idle)."""
    return loky.get_reusable_executor(max_workers=n, timeout=IDLE_TIMEOUT)


def stop(executor: Any) -> None:
    """End the worker processes of ``executor`` (from :func:`local`) now, their running chunks
    with them: after an interrupt or a failure nothing of the sweep keeps running."""
    executor.shutdown(wait=True, kill_workers=True)
