"""Running a sweep straight into a Parquet dataset, chunk by chunk, resumable
(:func:`run_streamed`; the folder's form: :mod:`~ppr.monte_carlo.dataset`)."""

from __future__ import annotations

import concurrent.futures as cf
import os
from typing import TYPE_CHECKING, Any, Mapping

from ..errors import InvalidParameter
from ..progress import make_progress
from . import dataset as _ds
from . import python_trials as _py
from . import workers as _workers
from .dataset_result import SweepDataset
from .run import _chunk_result, plan, run_chunk

if TYPE_CHECKING:  # pragma: no cover
    from .spec import SweepSpec

__all__ = ["run_streamed", "stream_chunk", "PENDING", "LINES_EVERY"]

#: Most chunk jobs handed to an executor at once (more are handed out as they finish).
PENDING = 4096
#: Seconds between progress lines when stderr is not a terminal.
LINES_EVERY = 5.0


def stream_chunk(kind: str, payload: Any, folder: str, k: int, start: int, stop: int,
                 threads: int | None, names: list[str], metadata: Mapping[str, str]) -> int:
    """Run chunk ``k`` (trials ``start .. stop - 1``) and write its part file to ``folder``:
    the job of a worker (module-level, fed picklable arguments, so any executor runs it).

    ``kind`` says what ``payload`` is: ``"core"`` the spec (the Rust sweep), ``"python"`` the
    spec (a Python controller, run here), ``"shipped"`` its pickled bytes
    (:func:`~ppr.monte_carlo.workers.ship`). Returns the rows written.
    """
    _ds.write_part(folder, k, _columns(kind, payload, start, stop, threads), names, metadata)
    return stop - start


def _columns(kind: str, payload: Any, start: int, stop: int, threads: int | None) -> dict[str, Any]:
    """The rows of trials ``start .. stop - 1`` (see :func:`stream_chunk` for ``kind``)."""
    if kind == "core":
        return run_chunk(payload, start, stop, threads)
    if kind == "python":
        return _py.run_python_chunk(payload, start, stop)
    return _workers.run_shipped_chunk(payload, start, stop)


def _here(kind: str, payload: Any, folder: str, todo: list[int], bounds: list[tuple[int, int]],
          threads: int | None, names: list[str], metadata: Mapping[str, str], finished: Any) -> None:
    """Run the chunks ``todo`` in this process, one after the other. The first part is
    written before the next chunk starts (a full disk fails there); each later one by a
    writer thread while the next chunk runs (the core releases the GIL), so at most two
    chunks' rows are held."""
    with cf.ThreadPoolExecutor(1, thread_name_prefix="ppr-part-writer") as writer:
        pending: cf.Future | None = None
        for n, k in enumerate(todo):
            a, b = bounds[k]
            columns = _columns(kind, payload, a, b, threads)
            if pending is not None:
                finished(pending.result())  # the previous part's write error, if any, here
                pending = None
            if n == 0:
                _ds.write_part(folder, k, columns, names, metadata)
                finished(b - a)
            else:
                pending = writer.submit(_write, folder, k, columns, names, metadata, b - a)
            del columns
        if pending is not None:
            finished(pending.result())


def _write(folder: str, k: int, columns: Mapping[str, Any], names: list[str], metadata: Mapping[str, str],
           rows: int) -> int:
    _ds.write_part(folder, k, columns, names, metadata)
    return rows


def _out_path(out: Any) -> str:
    try:
        path = os.fspath(out)
    except TypeError:
        path = None
    if not isinstance(path, str) or not path.lower().rstrip("/\\").endswith(".parquet"):
        raise InvalidParameter(f"invalid parameter out = {out!r}: must be a path ending in .parquet "
                               "(a folder of Parquet files; SweepResult.save writes .npz and .csv)",
                               "out", repr(out), "a path ending in .parquet")
    return path


def run_streamed(spec: "SweepSpec", trials: int | None, out: Any, *, resume: bool = False,
                 threads: int | None = None, executor: Any = None, chunk_size: int | None = None,
                 progress: Any = None, keep_trajectories: int = 0) -> SweepDataset:
    """Run trials ``0 .. trials - 1`` of ``spec`` into the Parquet dataset ``out``, one part
    file a chunk, and return it opened (:class:`~ppr.monte_carlo.dataset_result.SweepDataset`).

    Rows are never accumulated: memory is a few chunks whatever ``trials`` is. Without an
    ``executor`` the chunks run here one after the other, each part written by a thread
    while the next chunk runs (the first before it starts); with one (a Python controller's worker processes, ``dask``'s
    ``Client.get_executor()``, ...) each job runs its chunk and writes its part itself, so
    ``out`` must be a path the workers reach. The manifest is written here, first.

    ``resume=True`` continues a sweep stopped in any way (an error, Ctrl-C, SIGKILL): the
    recorded spec must equal this one (else :class:`InvalidParameter` naming each field that
    differs), parts that exist whole are kept, the others run; the dataset is then the same,
    row for row and bit for bit, as an undisturbed run's. A ``chunk_size`` left None takes
    the recorded one. Without ``resume``, a non-empty ``out`` is refused (nothing is
    deleted). The other parameters are those of :func:`ppr.monte_carlo.run.run`; the
    progress, with ``progress=None`` and stderr not a terminal, is a line every
    :data:`LINES_EVERY` s.

    Raises
    ------
    ppr.files.WriteError
        ``out`` cannot be made or written (before any trial runs), or a part cannot be
        written (a full disk: at the first chunk); the parts finished are kept.
    InvalidParameter
        ``out`` not ending in ``.parquet``; ``resume`` with another spec; bad counts.
    SweepChunkFailed
        A chunk's job failed on the executor; the parts finished are kept.
    """
    path = _out_path(out)
    if resume and chunk_size is None and os.path.isfile(os.path.join(path, _ds.MANIFEST)):
        chunk_size = _ds.read_manifest(path)["spec"].get("chunk_size")
    p = plan(spec, trials, threads, executor, chunk_size, keep_trajectories)
    done = 0
    completed = False
    try:
        record = _ds.spec_record(spec, p.trials, p.chunk)
        complete = _ds.prepare(path, record, resume)
        folder = os.path.abspath(path)
        names = _ds.column_names(spec)
        metadata = _ds.schema_metadata(record)
        bounds = p.bounds
        todo = [k for k, whole in enumerate(complete) if not whole]
        remaining = sum(bounds[k][1] - bounds[k][0] for k in todo)
        bar = make_progress(progress, remaining, lines_every=LINES_EVERY, label="sweep: ") if todo else None
        if p.shipped is not None:
            kind, payload = "shipped", p.shipped
        else:
            kind, payload = ("python" if p.python else "core"), spec

        def finished(rows: int) -> None:
            nonlocal done
            done += rows
            if bar is not None:
                bar(done, remaining)

        try:
            if p.executor is None:
                _here(kind, payload, folder, todo, bounds, p.job_threads, names, metadata, finished)
            else:
                _on_executor(p.executor, todo, bounds, finished, (kind, payload, folder),
                             (p.job_threads, names, metadata), path)
        except KeyboardInterrupt:
            if bar is not None and hasattr(bar, "close"):
                bar.close()
            raise
        completed = True
    finally:
        if p.local is not None and not completed:  # interrupted or failed: no chunk runs on
            _workers.stop(p.local)
    result = SweepDataset(path, spec)
    if p.keep:
        result.trajectories = tuple(result.replay_if_ok(i) for i in range(min(p.keep, p.trials)))
    return result


def _on_executor(executor: Any, todo: list[int], bounds: list[tuple[int, int]], finished: Any,
                 head: tuple, tail: tuple, path: str) -> None:
    """Run the chunks ``todo`` as :func:`stream_chunk` jobs on ``executor``, at most
    :data:`PENDING` at once; on a failure the others are cancelled."""
    kind, payload, folder = head
    threads, names, metadata = tail
    outcome = (f"the other chunks were cancelled; the finished ones are kept in {path} "
               "(resume=True, ppr sweep --resume, runs the rest)")
    queue = iter(todo)
    jobs: dict[cf.Future, int] = {}

    def submit() -> None:
        for k in queue:
            a, b = bounds[k]
            jobs[executor.submit(stream_chunk, kind, payload, folder, k, a, b, threads, names, metadata)] = k
            if len(jobs) >= PENDING:
                return

    try:
        submit()
        while jobs:
            ready, _ = cf.wait(list(jobs), return_when=cf.FIRST_COMPLETED)
            for future in ready:
                k = jobs.pop(future)
                finished(_chunk_result(future, k, bounds, outcome))
            submit()
    except BaseException:
        for future in jobs:
            future.cancel()
        raise
