"""The on-disk form of a streamed sweep: a folder of Parquet files, one per chunk.

::

    study.parquet/
        _ppr_sweep.json         the spec that made it (written by the client, first)
        part-000000.parquet     chunk 0: trials 0 .. chunk_size - 1
        part-000001.parquet     chunk 1 ...

Each part file holds its chunk's rows (column ``trial`` the trial index), each field's unit
in its metadata (``unit``, as :meth:`ppr.SweepResult.save` writes it) and the spec record
in the schema's metadata (``ppr_sweep``, JSON, and its digest ``ppr_sweep_digest``). A
part's name and bytes depend only on the spec and the chunk index, so a chunk run twice
(a scheduler's rerun, a resumed sweep) gives the same file. Parts are written atomically
(:func:`ppr.files.atomic_write`: a hidden temporary file and a rename): a part that exists
is whole. Readers that skip names starting with ``_`` or ``.`` (pyarrow datasets, pandas,
Dask, polars and DuckDB on ``part-*.parquet``) see the rows only.
"""

from __future__ import annotations

import hashlib
import inspect
import json
import os
import re
from pathlib import Path
from typing import TYPE_CHECKING, Any, Mapping

import numpy as np

from ..controllers import is_builtin
from ..errors import InvalidParameter
from ..files import WriteError, _version, atomic_write
from .columns import DIAGNOSTICS, METRICS, arrow_table, pyarrow

if TYPE_CHECKING:  # pragma: no cover
    from .spec import SweepSpec

__all__ = ["DatasetExists", "MANIFEST", "FORMAT", "part_name", "column_names", "spec_record", "digest", "differences",
           "schema_metadata", "read_manifest", "prepare", "write_part", "part_complete", "chunk_bounds"]

#: The manifest of a streamed sweep's folder.
MANIFEST = "_ppr_sweep.json"
#: The ``format`` the manifest states.
FORMAT = "ppr streamed sweep 1"
_PART = re.compile(r"^part-(\d{6,})\.parquet$")
_STALE_TEMP = re.compile(r"^\.part-\d{6,}\.parquet\.[0-9a-f]{8}\.tmp$")
_ADDRESS = re.compile(r" at 0x[0-9a-fA-F]+")


class DatasetExists(WriteError):
    """The output folder of a sweep started without ``resume`` exists and is not empty
    (nothing was changed)."""


def part_name(k: int) -> str:
    """The file of chunk ``k``: ``part-000123.parquet``."""
    return f"part-{k:06d}.parquet"


def chunk_bounds(trials: int, chunk: int) -> list[tuple[int, int]]:
    """``(start, stop)`` of every chunk of ``trials`` trials, ``chunk`` a chunk."""
    return [(a, min(a + chunk, trials)) for a in range(0, trials, chunk)]


def column_names(spec: "SweepSpec") -> list[str]:
    """The columns of the sweep's rows, in order: trial, status, the varied paths, metrics,
    diagnostics."""
    return ["trial", "status", *spec.columns, *METRICS, *DIAGNOSTICS]


def _controller_text(controller: Any) -> str:
    """A built-in controller's repr; for one written in Python, its repr without memory
    addresses and the digest of its source (when Python can find it)."""
    if is_builtin(controller):
        return repr(controller)
    code = controller if inspect.isfunction(controller) or inspect.isclass(controller) else type(controller)
    try:
        source = hashlib.sha256(inspect.getsource(code).encode()).hexdigest()[:16]
    except (OSError, TypeError):
        source = "unavailable"
    return f"python {_ADDRESS.sub('', repr(controller))} (source sha256 {source})"


def spec_record(spec: "SweepSpec", trials: int, chunk_size: int) -> dict[str, Any]:
    """The spec as the dataset records it: each field's value as JSON (plant and controller by
    ``repr``, ``vary`` by path, floats exact), the trials, the chunk size and ppr's version;
    ``computation_delay`` only when set, so a dataset written before that option existed
    (all of whose trials ran without it) resumes under the default."""
    record = {
        "plant": repr(spec.plant),
        "controller": _controller_text(spec.controller),
        "vary": {path: repr(dist) for path, dist in spec.vary.items()},
        "reference": spec.reference, "duration": spec.duration, "sample_rate": spec.sample_rate,
        "substep": spec.substep, "seed": spec.seed, "tolerance": spec.tolerance,
        "stuck_band": list(spec.stuck_band), "stepper": spec.stepper,
        "step_tolerance": spec.step_tolerance, "trials": int(trials), "chunk_size": int(chunk_size),
        "ppr_version": _version(),
    }
    if spec.computation_delay:
        record["computation_delay"] = True
    return record


def _canonical(value: Any) -> str:
    return json.dumps(value, sort_keys=True, separators=(",", ":"))


def digest(record: Mapping[str, Any]) -> str:
    """The sha256 of the record's canonical JSON."""
    return hashlib.sha256(_canonical(record).encode()).hexdigest()


def differences(recorded: Mapping[str, Any], now: Mapping[str, Any], ignore: tuple[str, ...] = ()) -> list[str]:
    """The fields where two records differ, as ``"seed: 1 in the dataset, 2 here"``."""
    out = []
    for key in sorted(set(recorded) | set(now)):
        if key in ignore:
            continue
        a, b = recorded.get(key, "(none)"), now.get(key, "(none)")
        if _canonical(a) != _canonical(b):
            out.append(f"{key}: {_canonical(a)} in the dataset, {_canonical(b)} here")
    return out


def schema_metadata(record: Mapping[str, Any]) -> dict[str, str]:
    """The schema metadata of every part: the record and its digest."""
    return {"ppr_sweep": _canonical(record), "ppr_sweep_digest": digest(record)}


def _manifest_text(record: Mapping[str, Any]) -> bytes:
    chunks = len(chunk_bounds(record["trials"], record["chunk_size"]))
    manifest = {
        "format": FORMAT, "digest": digest(record), "spec": record, "chunks": chunks,
        "parts": "part-NNNNNN.parquet holds chunk NNNNNN: trials NNNNNN * chunk_size up to "
                 "(NNNNNN + 1) * chunk_size - 1 (column trial)",
    }
    return (json.dumps(manifest, indent=1, sort_keys=True) + "\n").encode()


def read_manifest(path: str | os.PathLike) -> dict[str, Any]:
    """The manifest of the dataset ``path``.

    Raises
    ------
    InvalidParameter
        ``path`` holds no readable manifest (it is not a streamed sweep), naming ``path``.
    """
    file = Path(path) / MANIFEST
    try:
        manifest = json.loads(file.read_text(encoding="utf-8"))
        if manifest.get("format") != FORMAT or not isinstance(manifest.get("spec"), dict):
            raise ValueError(f"format {manifest.get('format')!r}")
    except (OSError, ValueError, AttributeError) as exc:
        raise InvalidParameter(
            f"invalid parameter path = {os.fspath(path)!r}: not a streamed sweep ({MANIFEST} missing "
            f"or unreadable: {exc})", "path", repr(os.fspath(path)),
            f"a folder written by MonteCarlo.run(out=...), holding {MANIFEST}") from exc
    return manifest


def _refuse(path: str, now: Mapping[str, Any], recorded: Mapping[str, Any]) -> None:
    diff = differences(recorded, now)
    if diff:
        first = diff[0].split(":", 1)[0]
        raise InvalidParameter(
            f"cannot resume the sweep in {path}: it was made by a different sweep ({'; '.join(diff)}); "
            "nothing was changed: run this sweep to a new path, or the recorded one to resume",
            first, _canonical(now.get(first)), f"the recorded {_canonical(recorded.get(first))}")


def prepare(path: str | os.PathLike, record: Mapping[str, Any], resume: bool) -> list[bool]:
    """Make the dataset folder ready for the sweep ``record`` and say which chunks are done.

    A new path (or an empty folder) gets the folder and the manifest. An existing non-empty
    folder is refused unless ``resume``; with ``resume`` its manifest must record the same
    spec (else :class:`InvalidParameter` naming every field that differs), the temporary
    files of parts a killed run left are removed, and the chunks whose parts exist whole
    are reported done. Nothing else is ever removed. The manifest is written (atomically)
    before any chunk runs, which also tests that the folder can be written.

    Returns
    -------
    list of bool
        For each chunk, whether its part file exists whole.

    Raises
    ------
    WriteError
        The folder cannot be made or written (a one-line message naming the path), or
        (:class:`DatasetExists`) it exists, is not empty and ``resume`` is False.
    InvalidParameter
        ``resume`` on a folder recording another spec, or on one that is not a streamed sweep.
    """
    shown = os.fspath(path)
    folder = Path(os.path.abspath(path))
    bounds = chunk_bounds(record["trials"], record["chunk_size"])
    if folder.exists() or folder.is_symlink():
        if not folder.is_dir():
            raise WriteError(shown, "exists and is not a folder (a streamed sweep is a folder of "
                             "part files); nothing was changed: choose a new path")
        entries = os.listdir(folder)
        if entries and not resume:
            raise DatasetExists(shown, f"the folder exists and is not empty ({len(entries)} entries); "
                             "nothing was changed: resume=True (ppr sweep --resume) continues the "
                             "sweep recorded there, or choose a new path")
        if entries:
            _refuse(shown, record, read_manifest(folder)["spec"])
            for name in entries:
                if _STALE_TEMP.match(name):
                    try:
                        os.unlink(folder / name)
                    except OSError:
                        pass
    else:
        try:
            folder.mkdir(parents=True)
        except OSError as exc:
            raise WriteError(shown, exc.strerror or str(exc)) from exc
    atomic_write(folder / MANIFEST, _manifest_text(record))
    want = digest(record)
    return [part_complete(folder / part_name(k), b - a, want) for k, (a, b) in enumerate(bounds)]


def part_complete(file: Path, rows: int, want: str) -> bool:
    """Whether the part ``file`` exists, reads, holds ``rows`` rows and records the spec of
    digest ``want``."""
    if not file.is_file():
        return False
    pq = pyarrow().parquet
    try:
        meta = pq.read_metadata(file)
        recorded = (meta.metadata or {}).get(b"ppr_sweep_digest", b"").decode()
    except Exception:  # noqa: BLE001 - any unreadable file is an unfinished part
        return False
    return meta.num_rows == rows and recorded == want


def write_part(folder: str | os.PathLike, k: int, columns: Mapping[str, np.ndarray], names: list[str],
               metadata: Mapping[str, str]) -> None:
    """Write chunk ``k``'s ``columns`` (those in ``names``, in order) to its part file, with
    the units and ``metadata``; atomic (a temporary file and a rename).

    Raises
    ------
    WriteError
        The part cannot be written (full disk, folder gone or read-only), naming the file.
    """
    missing = [n for n in names if n not in columns]
    if missing:
        raise RuntimeError(f"the chunk has no column(s) {missing}")
    table = arrow_table(columns, names, metadata)
    pq = pyarrow().parquet
    atomic_write(Path(folder) / part_name(k), lambda f: pq.write_table(table, f))

