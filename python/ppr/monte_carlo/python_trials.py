"""The trials of a sweep whose controller is written in Python.

Each trial runs through :func:`ppr.simulate` with the values and sensor seed the core gives
it (``_core.sweep_trial_values``, ``sweep_trial_seed``) and a fresh copy of the controller: a
row depends only on the spec and its trial, never on workers or chunks, and has the layout
and status of the Rust sweep's. The chunks run in this process or in worker processes
(:mod:`~ppr.monte_carlo.workers`).
"""

from __future__ import annotations

import copy
import math
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InvalidParameter, SimulationDiverged
from ..simulation import simulate
from . import paths as _paths
from .columns import DIAGNOSTICS, INT_COLUMNS, METRICS
from .replay import metrics_row

if TYPE_CHECKING:  # pragma: no cover
    from .spec import SweepSpec

__all__ = ["run_python_chunk", "raised_by_trial", "TRIAL_NOTE"]

#: The note a failing trial adds to the exception it raises (followed by the trial index).
TRIAL_NOTE = "raised in sweep trial "
_CONTROLLER_NOTE = "raised by the controller at sample "


def _from_controller(exc: BaseException) -> bool:
    """Whether ``exc`` comes from the user's controller (its code or its output), not from
    the trial's parameters or plant."""
    if isinstance(exc, InvalidParameter) and exc.name in ("controller", "controller.region"):
        return True
    return any(str(n).startswith(_CONTROLLER_NOTE) for n in getattr(exc, "__notes__", ()))


def raised_by_trial(exc: BaseException) -> bool:
    """Whether ``exc`` is a trial's failure (see :data:`TRIAL_NOTE`), to pass unchanged."""
    return any(str(n).startswith(TRIAL_NOTE) for n in getattr(exc, "__notes__", ()))


def _row(spec: "SweepSpec", trial: int) -> tuple[int, list[float], dict[str, float] | None]:
    """``(status, values, metrics or None)`` of one trial, statuses as the Rust sweep's."""
    values = spec.trial_values(trial)
    numbers = [float(v) for _, v in values]
    if any(math.isnan(v) for v in numbers[len(spec.grid):]):
        return 2, numbers, None
    try:
        plant, controller, reference = _paths.apply(spec.plant, spec.controller, spec.reference, values)
    except InvalidParameter:
        return 1, numbers, None
    try:
        result = simulate(plant, copy.deepcopy(controller), reference=reference,
                          duration=spec.duration, sample_rate=spec.sample_rate,
                          substep=spec.substep, seed=spec.trial_seed(trial), stepper=spec.stepper,
                          step_tolerance=spec.step_tolerance,
                          computation_delay=spec.computation_delay)
    except (InvalidParameter, SimulationDiverged) as exc:
        if _from_controller(exc):
            raise
        return (3 if isinstance(exc, SimulationDiverged) else 1), numbers, None
    return 0, numbers, metrics_row(result, spec)


def run_python_chunk(spec: "SweepSpec", start: int, stop: int) -> dict[str, np.ndarray]:
    """Trials ``start .. stop - 1`` of ``spec`` (a Python controller), columns as
    :func:`ppr.monte_carlo.run_chunk` returns them. Module-level, for process pools.

    Raises
    ------
    Exception
        What the controller raised in a trial (or the ``InvalidParameter`` of its
        non-finite output), unchanged, with a note naming the trial.
    """
    n = stop - start
    out: dict[str, np.ndarray] = {"trial": np.arange(start, stop, dtype=np.uint64),
                                  "status": np.zeros(n, dtype=np.uint8)}
    for path in spec.columns:
        out[path] = np.empty(n)
    for name in METRICS:
        out[name] = np.zeros(n, dtype=np.uint32) if name in INT_COLUMNS else np.full(n, np.nan)
    for name in DIAGNOSTICS:
        out[name] = np.zeros(n, dtype=np.uint32)
    for j, trial in enumerate(range(start, stop)):
        try:
            status, numbers, metrics = _row(spec, trial)
        except BaseException as exc:
            exc.add_note(f"{TRIAL_NOTE}{trial} (nothing of the sweep was returned)")
            raise
        out["status"][j] = status
        for path, v in zip(spec.columns, numbers):
            out[path][j] = v
        for name, v in (metrics or {}).items():
            out[name][j] = v
    return out
