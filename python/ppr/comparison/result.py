"""The result of :func:`ppr.compare`: the table of cells and every trial."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, Mapping

import numpy as np

from ..errors import InvalidParameter
from ..formatting import fmt, markdown_table
from ..monte_carlo import SweepResult
from ..monte_carlo.columns import varied_columns
from ..monte_carlo.result import csv_text
from ..plant import Plant
from .cells import Cell, summarize_cell

if TYPE_CHECKING:  # pragma: no cover
    import pandas

    from ..monte_carlo import MonteCarlo
    from ..simulation import SimulationResult

__all__ = ["Comparison", "Settings", "TABLE_HEADER"]

#: The columns of :meth:`Comparison.table`, with their units.
TABLE_HEADER = ("controller", "friction", "trials", "failed runs", "settled [%] (95 % CI)",
                "settling p50 [s]", "settling p95 [s]", "overshoot p50 [um]", "overshoot p95 [um]",
                "final error p95 [um]", "longest stuck p95 [s]", "longest stuck max [s]")


@dataclass(frozen=True)
class Settings:
    """What a comparison ran (see :func:`ppr.compare`).

    Attributes
    ----------
    steps : tuple of float
        Step magnitudes, mm, each run in both directions.
    trials_per_step : int
        Trials per signed step and cell.
    variation : float
        Relative half-width of the friction draws.
    duration, settled_within : float
        Length of each run and the settling deadline, s.
    tolerance : float
        Settling band, mm.
    seed : int
        Seed of every cell's sweep.
    plant : Plant or None
        The plant given to :func:`ppr.compare` (its own friction model the one model);
        None: Table 1's plant with each friction entry's friction (a model's ``paper()`` preset,
        or a named preset of the registry with its own plant).
    """

    steps: tuple[float, ...]
    trials_per_step: int
    variation: float
    duration: float
    settled_within: float
    tolerance: float
    seed: int
    plant: Plant | None = None

    @property
    def trials_per_cell(self) -> int:
        """Trials of each controller on each friction model."""
        return self.trials_per_step * 2 * len(self.steps)


def _columns(dtypes: list[np.dtype]) -> list[tuple[str, Any]]:
    """The columns of every cell's rows, ``(name, dtype)``: the first cell's in order, a
    column of a later cell inserted after the column it follows there."""
    out: list[tuple[str, Any]] = []
    for dtype in dtypes:
        names = dtype.names
        for k, n in enumerate(names):
            if all(n != m for m, _ in out):
                at = 0 if k == 0 else next(j for j, (m, _) in enumerate(out) if m == names[k - 1]) + 1
                out.insert(at, (n, dtype[n]))
    return out


def _share(c: Cell) -> str:
    return f"{fmt(c.share, 1, 100, '-')} ({fmt(c.share_low, 1, 100, '-')}-{fmt(c.share_high, 1, 100, '-')})"


def _no_value(c: Cell) -> str:
    """What a metric of the ok trials reads when the cell has none."""
    return "no run finished" if c.failed_runs == c.trials else "-"


@dataclass(frozen=True, eq=False)
class Comparison:
    """Controllers against friction models (:func:`ppr.compare`).

    Attributes
    ----------
    settings : Settings
        What ran.
    cells : tuple of Cell
        One per controller and friction model, controllers in the order run (built-in first),
        models within each.
    controllers, friction : tuple of str
        The names, in order.
    specs : mapping of (controller, friction) to MonteCarlo
        The sweep of each cell (replay a trial with :meth:`replay`).
    trials : numpy structured array
        Every trial: ``controller`` and ``friction`` (names), then the columns of
        :attr:`ppr.SweepResult.data` (``trial``, ``status``, ``reference`` in mm, the varied
        ``plant.friction.*`` values, the metrics: ``settling_time`` s, NaN when it never
        settles; ``overshoot_abs`` mm, ``final_error`` mm, ``longest_stuck`` s, ...). A
        column only some cells have (the table seeds of a stochastic entry,
        ``plant.friction.seed``) is NaN in the others' rows.
    seconds : float
        Run time of the trials, s.

    Compared by identity (``eq=False``: it holds arrays); compare :attr:`cells` or
    :attr:`trials` instead. ``repr()`` is a summary of three lines.
    """

    settings: Settings
    cells: tuple[Cell, ...]
    controllers: tuple[str, ...]
    friction: tuple[str, ...]
    specs: Mapping[tuple[str, str], "MonteCarlo"]
    trials: np.ndarray
    seconds: float

    @classmethod
    def from_sweeps(cls, settings: Settings, sweeps: Mapping[tuple[str, str], SweepResult],
                    seconds: float) -> "Comparison":
        """Gather the sweeps of the cells (keyed by (controller, friction), in order)."""
        keys = list(sweeps)
        columns = _columns([r.data.dtype for r in sweeps.values()])
        width = max(len(n) for key in keys for n in key)
        dtype = [("controller", f"U{width}"), ("friction", f"U{width}"), *columns]
        parts = []
        for (controller, model), result in sweeps.items():
            part = np.empty(len(result.data), dtype=dtype)
            part["controller"], part["friction"] = controller, model
            for n, _ in columns:
                part[n] = result.data[n] if n in result.data.dtype.names else np.nan
            parts.append(part)
        cells = tuple(summarize_cell(c, m, sweeps[(c, m)].data, settings.settled_within) for c, m in keys)
        return cls(settings=settings, cells=cells,
                   controllers=tuple(dict.fromkeys(c for c, _ in keys)),
                   friction=tuple(dict.fromkeys(m for _, m in keys)),
                   specs=MappingProxyType({k: r.spec for k, r in sweeps.items()}),
                   trials=np.concatenate(parts), seconds=seconds)

    def cell(self, controller: str, friction: str) -> Cell:
        """The cell of ``controller`` on ``friction``."""
        for c in self.cells:
            if (c.controller, c.friction) == (controller, friction):
                return c
        cells = ", ".join(f"({c.controller!r}, {c.friction!r})" for c in self.cells)
        raise InvalidParameter(f"invalid parameter cell = ({controller!r}, {friction!r}): not a cell of this "
                               f"comparison ({cells})", "cell", repr((controller, friction)), cells)

    def rows(self, controller: str, friction: str) -> np.ndarray:
        """The trials of one cell (rows of :attr:`trials`)."""
        t = self.trials
        return t[(t["controller"] == controller) & (t["friction"] == friction)]

    def replay(self, controller: str, friction: str, trial: int) -> "SimulationResult":
        """Trial ``trial`` of a cell again, with every trajectory (:meth:`ppr.SweepResult.replay`)."""
        rows = self.rows(controller, friction)
        spec = self.specs[(controller, friction)]
        varied = varied_columns(rows.dtype.names)
        columns = [n for n in rows.dtype.names
                   if n not in ("controller", "friction") and (n not in varied or n in spec.columns)]
        return SweepResult(rows[columns], spec).replay(trial)

    def __repr__(self) -> str:
        """A few lines: what ran and how long, not the trials (``print(comparison.table())``
        shows the cells)."""
        return (f"Comparison: {self.counts}, in {self.seconds:.1f} s\n"
                f"  controllers {', '.join(self.controllers)}\n"
                f"  friction {', '.join(self.friction)}")

    @property
    def counts(self) -> str:
        """The trial counts in words, e.g. ``3 controllers x 4 friction models x 126 trials``."""
        s = self.settings
        return (f"{len(self.controllers)} controllers x {len(self.friction)} friction models x "
                f"{s.trials_per_cell} trials ({len(s.steps)} step sizes x 2 directions x "
                f"{s.trials_per_step}) = {len(self.trials)} trials")

    def table(self) -> str:
        """The cells as a markdown table (:data:`TABLE_HEADER`): times s, lengths um; "never"
        where a settling percentile falls on trials that never settle."""
        rows = []
        for c in self.cells:
            none = _no_value(c)
            rows.append((c.controller, c.friction, c.trials, c.failed_runs, _share(c),
                         fmt(c.settling_median), fmt(c.settling_p95),
                         fmt(c.overshoot_median, 2, 1e3, none), fmt(c.overshoot_p95, 2, 1e3, none),
                         fmt(c.final_error_p95, 2, 1e3, none), fmt(c.longest_stuck_p95, 3, 1.0, none),
                         fmt(c.longest_stuck_max, 3, 1.0, none)))
        return markdown_table(TABLE_HEADER, rows)

    def to_pandas(self) -> "pandas.DataFrame":
        """The cells as a DataFrame (one row each; the fields of :class:`Cell`, times s,
        lengths mm, units in ``frame.attrs["units"]``); needs pandas."""
        try:
            import pandas as pd
        except ImportError as exc:  # pragma: no cover - depends on the environment
            raise ImportError("to_pandas() needs pandas: pip install 'ppr[pandas]'") from exc
        frame = pd.DataFrame([asdict(c) for c in self.cells])
        frame.attrs["units"] = {k.rsplit("_", 1)[0]: k.rsplit("_", 1)[1]
                                for k in self.cells[0].to_json() if k.endswith(("_s", "_mm"))}
        return frame

    def trials_to_pandas(self) -> "pandas.DataFrame":
        """Every trial as a DataFrame (the columns of :attr:`trials`); needs pandas."""
        try:
            import pandas as pd
        except ImportError as exc:  # pragma: no cover - depends on the environment
            raise ImportError("trials_to_pandas() needs pandas: pip install 'ppr[pandas]'") from exc
        return pd.DataFrame({n: self.trials[n] for n in self.trials.dtype.names})

    def csv(self) -> str:
        """Every trial as CSV text, one row each, units in the header as in the sweep CSV
        (``settling_time [s]``, ``reference [mm]``); values in Python's round-trip ``repr``,
        ``nan`` where a metric has no value (a settling time: never settled)."""
        return csv_text(self.trials)

    def to_json(self) -> dict[str, Any]:
        """The summary: settings, counts, cells (keys with units), run time; for JSON (a NaN,
        "never" or no value, is written as null by :func:`ppr.documents.json_safe`)."""
        s = self.settings
        return {"settings": {"steps_mm": list(s.steps), "trials_per_step": s.trials_per_step,
                             "trials_per_cell": s.trials_per_cell, "variation": s.variation,
                             "duration_s": s.duration, "settled_within_s": s.settled_within,
                             "tolerance_mm": s.tolerance, "seed": s.seed,
                             "plant": ("Table 1 with each friction entry's friction (a model's paper() preset or a "
                                       "named preset's plant)") if s.plant is None else repr(s.plant)},
                "controllers": list(self.controllers), "friction": list(self.friction),
                "trials": len(self.trials), "seconds": self.seconds,
                "cells": [c.to_json() for c in self.cells]}
