"""The columns of a sweep's rows: their names, units and status codes, and the Arrow table of
them with each field's unit in its metadata (what ``.parquet`` files hold)."""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from . import paths as _paths

__all__ = ["METRICS", "DIAGNOSTICS", "STATUS", "INT_COLUMNS", "column_unit", "varied_columns", "arrow_table",
           "pyarrow"]

#: The metric columns, in order, with units (those of :class:`ppr.StepMetrics`).
METRICS: dict[str, str] = {
    "settling_time": "s",
    "overshoot": "%",
    "overshoot_abs": "mm",
    "final_error": "mm",
    "rise_time": "s",
    "peak": "mm",
    "peak_time": "s",
    "longest_stuck": "s",
    "pulse_count": "-",
    "ramp_count": "-",
    "region_0": "samples",
    "region_1": "samples",
    "region_2": "samples",
    "region_3": "samples",
}

#: Counts of how a trial's run went (not step metrics), with units: ``capped_samples``, the
#: samples where ``stepper="exact"`` hit its cap of 64 mode switches per sample and finished
#: the sample in the mode reached, without locating further switches (only a degenerate
#: contact, ``T_c = T_s``, asks for that; :attr:`ppr.SimulationResult.capped_samples`);
#: always 0 with the fixed step, and 0 for trials whose status is not 0.
DIAGNOSTICS: dict[str, str] = {"capped_samples": "samples"}

#: Trial status codes.
STATUS: dict[int, str] = {0: "ok", 1: "invalid parameters", 2: "truncation gave up", 3: "diverged"}

#: The integer (uint32) columns besides ``trial`` (uint64) and ``status`` (uint8).
INT_COLUMNS = ("pulse_count", "ramp_count", "region_0", "region_1", "region_2", "region_3",
               "capped_samples")


def column_unit(name: str) -> str:
    """The unit of a column: a metric's (:data:`METRICS`, :data:`DIAGNOSTICS`), a varied
    path's field's, or "" (``trial``, ``status``, a path of unknown unit)."""
    if name in ("trial", "status"):
        return ""
    return METRICS.get(name) or DIAGNOSTICS.get(name) or _paths.unit(name)


def varied_columns(names: "list[str] | tuple[str, ...]") -> list[str]:
    """The varied paths among the column names ``names``, in their order: all but ``trial``,
    ``status``, the metrics and the diagnostics."""
    return [n for n in names if n not in ("trial", "status") and n not in METRICS and n not in DIAGNOSTICS]


def pyarrow() -> Any:
    """The ``pyarrow`` module (with ``pyarrow.parquet`` and ``pyarrow.dataset`` loaded), or an
    ImportError saying how to install it."""
    try:
        import pyarrow
        import pyarrow.dataset  # noqa: F401
        import pyarrow.parquet  # noqa: F401
    except ImportError as exc:
        raise ImportError("saving or loading .parquet needs pyarrow: pip install 'ppr[parquet]'") from exc
    return pyarrow


def arrow_table(columns: Mapping[str, np.ndarray], names: "list[str] | tuple[str, ...]",
                metadata: Mapping[str, str] | None = None) -> Any:
    """The columns ``names`` of ``columns`` as a ``pyarrow.Table``, each field's unit in its
    metadata (``unit``, :func:`column_unit`), ``metadata`` in the schema's."""
    pa = pyarrow()
    arrays = [pa.array(np.asarray(columns[n])) for n in names]
    schema = pa.schema([pa.field(n, a.type, metadata={"unit": column_unit(n)}) for n, a in zip(names, arrays)],
                       metadata=dict(metadata) if metadata else None)
    return pa.Table.from_arrays(arrays, schema=schema)
