"""A streamed sweep read lazily from its Parquet dataset: :class:`SweepDataset`
(:meth:`ppr.SweepResult.open`)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterator, Sequence

import numpy as np

from ..errors import InvalidParameter
from ..simulation import SimulationResult
from . import dataset as _ds
from .columns import column_unit, pyarrow, varied_columns
from .replay import replay_trial
from .summary import SUMMARY_COLUMNS, summarize_batches

if TYPE_CHECKING:  # pragma: no cover
    import pandas

    from .spec import SweepSpec
    from .summary import Summary

__all__ = ["SweepDataset"]


class SweepDataset:
    """The rows of a sweep streamed to a Parquet dataset (:meth:`ppr.MonteCarlo.run` with
    ``out=``), read lazily: opening reads each part file's footer (to keep only the whole
    parts, those of the recorded spec), the rows are read when asked, and :meth:`summary`
    reads a few columns a part at a time.

    Parameters
    ----------
    path : str or path-like
        The dataset folder (``study.parquet``).
    spec : MonteCarlo, optional
        The sweep that made it, for :meth:`replay`; checked against the recorded one.

    Attributes
    ----------
    path : str
        The folder.
    spec : MonteCarlo or None
        The sweep, when given.
    record : dict
        The spec as the dataset records it (:func:`~ppr.monte_carlo.dataset.spec_record`).
    trajectories : tuple of SimulationResult or None
        As :attr:`ppr.SweepResult.trajectories`.

    Raises
    ------
    InvalidParameter
        ``path`` is not a streamed sweep, or ``spec`` is not the recorded sweep (naming
        every field that differs; the ppr version may differ).
    """

    def __init__(self, path: str | os.PathLike, spec: "SweepSpec | None" = None) -> None:
        self.path = os.fspath(path)
        self.record: dict[str, Any] = _ds.read_manifest(path)["spec"]
        if spec is not None:
            now = _ds.spec_record(spec, self.record["trials"], self.record["chunk_size"])
            diff = _ds.differences(self.record, now, ignore=("ppr_version",))
            if diff:
                first = diff[0].split(":", 1)[0]
                raise InvalidParameter(f"invalid parameter spec: not the sweep recorded in {self.path} "
                                       f"({'; '.join(diff)})", "spec", first, "the recorded sweep")
        self.spec = spec
        self.trajectories: tuple[SimulationResult | None, ...] = ()
        bounds = _ds.chunk_bounds(self.trials, int(self.record["chunk_size"]))
        want = _ds.digest(self.record)
        folder = Path(os.path.abspath(self.path))
        whole = [_ds.part_complete(folder / _ds.part_name(k), b - a, want) for k, (a, b) in enumerate(bounds)]
        self._missing = [k for k, ok in enumerate(whole) if not ok]
        parts = [str(folder / _ds.part_name(k)) for k, ok in enumerate(whole) if ok]
        pa = pyarrow()
        # the whole parts only: not a part cut short, nor a file of the user's in the folder
        self._dataset = pa.dataset.dataset(parts, format="parquet", schema=None if parts else pa.schema([]))

    # -- what is there ---------------------------------------------------------------------

    @property
    def trials(self) -> int:
        """The trials of the sweep (those of the finished parts: ``len(self)``)."""
        return int(self.record["trials"])

    @property
    def missing(self) -> list[int]:
        """The chunks whose part file was not there whole when the dataset was opened (empty
        once the sweep has finished); the rows read are those of the whole parts."""
        return list(self._missing)

    def __len__(self) -> int:
        return int(self._dataset.count_rows())

    def __repr__(self) -> str:
        return f"<SweepDataset {self.path!r}: {len(self)} of {self.trials} trials, columns {self._dataset.schema.names}>"

    @property
    def columns(self) -> list[str]:
        """The varied paths among the columns (grid first, then drawn)."""
        return varied_columns(self._dataset.schema.names)

    @property
    def units(self) -> dict[str, str]:
        """Each column's unit, as the files' field metadata state it."""
        return {f.name: (f.metadata or {}).get(b"unit", column_unit(f.name).encode()).decode()
                for f in self._dataset.schema}

    # -- reading ---------------------------------------------------------------------------

    def _batches(self, columns: Sequence[str]) -> Iterator[dict[str, np.ndarray]]:
        """``columns`` of each part file in turn, one file read at a time (the dataset
        scanner's read-ahead would hold more, growing with the number of files)."""
        pq = pyarrow().parquet
        for file in sorted(self._dataset.files):
            table = pq.read_table(file, columns=list(columns), use_threads=False)
            yield {n: table.column(n).to_numpy() for n in columns}

    def summary(self, settled_within: float = 0.5, overshoot_below: float = 1.5e-3) -> "Summary":
        """Yield and percentiles against the pass criteria (settling time s, overshoot mm), as
        :meth:`ppr.SweepResult.summary` gives them on the same rows, read a part at a time."""
        return summarize_batches(lambda: self._batches(SUMMARY_COLUMNS), settled_within, overshoot_below)

    def table(self, columns: Sequence[str] | None = None, filter: Any = None) -> Any:
        """The rows as a ``pyarrow.Table`` in trial order: ``columns`` (default all; ``trial``
        always), the rows where ``filter`` (a ``pyarrow.compute`` expression, e.g.
        ``pyarrow.compute.field("status") == 0``) holds."""
        names = None if columns is None else ["trial", *[c for c in columns if c != "trial"]]
        return self._dataset.to_table(columns=names, filter=filter).sort_by("trial")

    def to_pandas(self, columns: Sequence[str] | None = None, filter: Any = None) -> "pandas.DataFrame":
        """The rows as a DataFrame indexed by trial (see :meth:`table` for ``columns`` and
        ``filter``), units in ``frame.attrs["units"]``; needs pandas."""
        frame = self.table(columns, filter).to_pandas().set_index("trial")
        units = self.units
        frame.attrs["units"] = {n: units.get(n, column_unit(n)) for n in frame.columns}
        return frame

    @property
    def data(self) -> np.ndarray:
        """Every row as a numpy structured array in trial order, as :attr:`ppr.SweepResult.data`
        (all in memory: for a dataset that fits)."""
        table = self.table()
        cols = {n: table.column(n).to_numpy(zero_copy_only=False) for n in table.column_names}
        data = np.empty(table.num_rows, dtype=[(n, cols[n].dtype) for n in table.column_names])
        for n in table.column_names:
            data[n] = cols[n]
        return data

    # -- one trial in full -----------------------------------------------------------------

    def _row(self, i: int) -> dict[str, Any] | None:
        field = pyarrow().dataset.field
        rows = self._dataset.to_table(filter=field("trial") == i).to_pylist()
        return rows[0] if rows else None

    def replay(self, i: int) -> SimulationResult:
        """Trial ``i`` again with every trajectory, checked against its row: see
        :meth:`ppr.SweepResult.replay` (needs the ``spec``)."""
        return replay_trial(self.spec, int(i), self._row(int(i)))

    def replay_if_ok(self, i: int) -> SimulationResult | None:
        """:meth:`replay` of trial ``i``, or None when its status is not 0."""
        row = self._row(int(i))
        return None if row is not None and row["status"] != 0 else replay_trial(self.spec, int(i), row)
