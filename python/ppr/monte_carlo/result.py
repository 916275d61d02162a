"""The result of a sweep: one row per trial."""

from __future__ import annotations

import csv
import io
import os
import re
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InvalidParameter
from ..files import atomic_write
from ..simulation import SimulationResult
from .columns import DIAGNOSTICS, INT_COLUMNS, METRICS, STATUS, arrow_table, column_unit, pyarrow, varied_columns
from .replay import ReplayMismatch, replay_trial

if TYPE_CHECKING:  # pragma: no cover
    import pandas

    from .dataset_result import SweepDataset
    from .spec import SweepSpec
    from .summary import Summary

__all__ = ["SweepResult", "METRICS", "DIAGNOSTICS", "STATUS", "ReplayMismatch", "column_header", "column_unit",
           "csv_text"]



class SweepResult:
    """The rows of a sweep (see :meth:`ppr.MonteCarlo.run`).

    Attributes
    ----------
    data : numpy structured array
        One row per trial: ``trial`` (uint64), ``status`` (uint8; :data:`STATUS`), the grid
        and varied values (keyed by path, in the field's unit), the metrics of
        :data:`METRICS` (NaN / 0 for trials whose status is not 0) and the counts of
        :data:`DIAGNOSTICS` (uint32).
    spec : MonteCarlo or None
        The sweep (None for a result loaded without one).
    trajectories : tuple of SimulationResult or None
        Full trajectories of the first trials when the run asked for them
        (``keep_trajectories``); empty by default.
    """

    def __init__(self, data: np.ndarray, spec: "SweepSpec | None" = None) -> None:
        self.data = data
        self.spec = spec
        self.trajectories: tuple[SimulationResult | None, ...] = ()

    def __len__(self) -> int:
        return len(self.data)

    def __repr__(self) -> str:
        ok = int((self.data["status"] == 0).sum())
        return f"<SweepResult: {len(self)} trials, {ok} ok, columns {list(self.data.dtype.names)}>"

    @property
    def columns(self) -> list[str]:
        """The varied paths among the columns (grid first, then drawn)."""
        return varied_columns(self.data.dtype.names)

    # -- views -----------------------------------------------------------------------------

    def to_pandas(self) -> "pandas.DataFrame":
        """The rows as a DataFrame indexed by trial, columns named as in :attr:`data`, their
        units in ``frame.attrs["units"]``; needs pandas."""
        try:
            import pandas as pd
        except ImportError as exc:  # pragma: no cover - depends on the environment
            raise ImportError("to_pandas() needs pandas: pip install 'ppr[pandas]'") from exc
        frame = pd.DataFrame({n: self.data[n] for n in self.data.dtype.names if n != "trial"})
        frame.index = pd.Index(self.data["trial"], name="trial")
        frame.attrs["units"] = {n: column_unit(n) for n in frame.columns}
        return frame

    def summary(self, settled_within: float = 0.5, overshoot_below: float = 1.5e-3) -> "Summary":
        """Yield and percentiles against the pass criteria (settling time s, overshoot mm)."""
        from .summary import summarize

        return summarize(self.data, settled_within, overshoot_below)

    def plot(self, settled_within: float | None = None) -> Any:
        """Histograms of settling time and overshoot, settling time against each varied path.

        Returns a matplotlib Figure; needs matplotlib.
        """
        from .plotting import plot

        return plot(self, settled_within)

    # -- files -----------------------------------------------------------------------------

    def save(self, path: str | os.PathLike) -> None:
        """Write the rows to ``path`` by extension: ``.npz``, ``.csv`` or ``.parquet``.

        Atomic: written to a temporary file in the same folder and renamed, so ``path`` is
        either the whole result or untouched; the file gets the user's umask. ``.parquet``
        needs pyarrow (ImportError otherwise). CSV values are written with Python's round-trip
        ``repr``; the CSV header gives each column's unit (``settling_time [s]``,
        ``plant.inertia [N m s^2]``), parquet each field's in its metadata (``unit``).

        Raises
        ------
        ppr.files.WriteError
            ``path`` cannot be written (an ``OSError`` naming it).
        """
        path = os.fspath(path)
        ext = os.path.splitext(path)[1].lower()
        if ext == ".npz":
            atomic_write(path, lambda f: np.savez(f, data=self.data))
        elif ext == ".csv":
            atomic_write(path, self._csv().encode())
        elif ext == ".parquet":
            pa = pyarrow()
            table = arrow_table(self.data, self.data.dtype.names)
            atomic_write(path, lambda f: pa.parquet.write_table(table, f))
        else:
            raise InvalidParameter(f"invalid parameter path = {path!r}: must end in .npz, .csv or .parquet",
                                   "path", repr(path), ".npz, .csv or .parquet")

    def _csv(self) -> str:
        return csv_text(self.data)

    @classmethod
    def load(cls, path: str | os.PathLike, spec: "SweepSpec | None" = None) -> "SweepResult":
        """Read a file written by :meth:`save` (``spec`` reattaches the sweep for replay)."""
        path = os.fspath(path)
        ext = os.path.splitext(path)[1].lower()
        if ext == ".npz":
            with np.load(path, allow_pickle=False) as f:
                return cls(f["data"], spec)
        if ext == ".parquet":
            pyarrow()
            import pyarrow.parquet as pq

            table = pq.read_table(path)
            names = table.column_names
            cols = {n: table.column(n).to_numpy() for n in names}
        elif ext == ".csv":
            with open(path, newline="") as f:
                rows = list(csv.reader(f))
            names, body = [_UNIT.sub("", n) for n in rows[0]], rows[1:]
            cols = {}
            for j, n in enumerate(names):
                text = [r[j] for r in body]
                if n == "trial":
                    cols[n] = np.array([int(v) for v in text], dtype=np.uint64)
                elif n == "status":
                    cols[n] = np.array([int(v) for v in text], dtype=np.uint8)
                elif n in INT_COLUMNS:
                    cols[n] = np.array([int(v) for v in text], dtype=np.uint32)
                else:
                    cols[n] = np.array([float(v) for v in text], dtype=np.float64)
        else:
            raise InvalidParameter(f"invalid parameter path = {path!r}: must end in .npz, .csv or .parquet",
                                   "path", repr(path), ".npz, .csv or .parquet")
        data = np.empty(len(cols[names[0]]) if names else 0,
                        dtype=[(n, cols[n].dtype) for n in names])
        for n in names:
            data[n] = cols[n]
        return cls(data, spec)

    @staticmethod
    def open(path: str | os.PathLike, spec: "SweepSpec | None" = None) -> "SweepDataset":
        """A sweep streamed to the Parquet dataset ``path`` (:meth:`ppr.MonteCarlo.run` with
        ``out=``), read lazily: a :class:`~ppr.monte_carlo.dataset_result.SweepDataset`, with
        ``summary()`` (read a part at a time, the same numbers as :meth:`summary` on the same
        rows), ``replay(i)`` (needs ``spec``, checked against the recorded sweep) and
        ``to_pandas(columns=..., filter=...)``. Needs pyarrow.

        Raises
        ------
        InvalidParameter
            ``path`` is not a streamed sweep, or ``spec`` differs from the recorded one.
        """
        from .dataset_result import SweepDataset

        return SweepDataset(path, spec)

    # -- one trial in full -----------------------------------------------------------------

    def replay(self, i: int) -> SimulationResult:
        """Trial ``i`` again, with every trajectory (a :class:`ppr.SimulationResult`).

        The core gives the trial's values (``_core.sweep_trial_values``); they are set on copies
        of the base plant and controller along their paths and the trial is simulated with
        :func:`ppr.simulate`. Its ``step_metrics(spec.tolerance)`` equals row ``i``; if it
        does not (see the notes), a :class:`ReplayMismatch` warning says so.

        Notes
        -----
        Trial ``i``'s sensor noise has its own seed, ``_core.sweep_trial_seed(seed, i)`` (the
        first ``u64`` of the trial's stream), so the replay is exact with sensor noise too.

        Raises
        ------
        InvalidParameter
            The trial's status is not 0 (its parameters are invalid or were not drawn), or
            no spec is attached.
        """
        i = int(i)
        rows = np.flatnonzero(self.data["trial"] == i)
        row = None
        if len(rows):
            found = self.data[rows[0]]
            row = {n: found[n] for n in found.dtype.names}
        return replay_trial(self.spec, i, row)


#: The unit suffix of a CSV column name: "settling_time [s]" is the column settling_time.
_UNIT = re.compile(r" \[[^\]]*\]$")


def column_header(name: str) -> str:
    """A column's CSV header: its name and unit, e.g. ``settling_time [s]``,
    ``plant.inertia [N m s^2]``."""
    unit = column_unit(name)
    return f"{name} [{unit}]" if unit else name


def csv_text(data: np.ndarray) -> str:
    """Rows of a structured array as CSV text: a header of :func:`column_header` names (units
    in brackets), values in Python's round-trip ``repr`` (``nan`` where a metric has none)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    names = list(data.dtype.names)
    writer.writerow([column_header(n) for n in names])
    writer.writerows(zip(*(data[n].tolist() for n in names)))
    return buffer.getvalue()
