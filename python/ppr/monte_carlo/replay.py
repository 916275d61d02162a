"""One trial of a sweep again, in full: :func:`replay_trial`, checked against its row."""

from __future__ import annotations

import copy
import warnings
from typing import TYPE_CHECKING, Any

from ..errors import InvalidParameter
from ..simulation import SimulationResult, simulate
from . import paths as _paths
from .columns import DIAGNOSTICS, METRICS, STATUS

if TYPE_CHECKING:  # pragma: no cover
    from .spec import SweepSpec

__all__ = ["ReplayMismatch", "replay_trial", "metrics_row"]


class ReplayMismatch(UserWarning):
    """:meth:`SweepResult.replay` did not reproduce the trial's row exactly."""


def replay_trial(spec: "SweepSpec | None", i: int, row: Any) -> SimulationResult:
    """Trial ``i`` of ``spec`` simulated with every trajectory; ``row`` (its row, a mapping of
    column to value, or None) is checked against the run's metrics (:class:`ReplayMismatch`
    warning where they differ). See :meth:`ppr.SweepResult.replay`."""
    if spec is None:
        raise InvalidParameter("replay needs the sweep: SweepResult.load(path, spec=...) or "
                               "SweepResult.open(path, spec=...)",
                               "spec", "None", "a MonteCarlo")
    if row is not None and row["status"] != 0:
        raise InvalidParameter(f"trial {i} has status {row['status']} ({STATUS.get(int(row['status']))}): "
                               "nothing to replay", "trial", str(i), "a trial with status 0")
    seed = spec.trial_seed(i)
    plant, controller, reference = _paths.apply(spec.plant, spec.controller, spec.reference,
                                                spec.trial_values(i))
    if spec.python_controller:  # a fresh copy, as the trial had
        controller = copy.deepcopy(controller)
    result = simulate(plant, controller, reference=reference, duration=spec.duration,
                      sample_rate=spec.sample_rate, substep=spec.substep, seed=seed,
                      stepper=spec.stepper, step_tolerance=spec.step_tolerance,
                      computation_delay=spec.computation_delay)
    if row is not None:
        got = metrics_row(result, spec)
        same = all(_same(got[k], row[k]) for k in (*METRICS, *DIAGNOSTICS) if k in row)
        if not same:
            warnings.warn(f"replay({i}) does not reproduce row {i} exactly", ReplayMismatch, stacklevel=3)
    return result


def metrics_row(result: Any, spec: Any) -> dict[str, float]:
    """A sweep row's metrics and diagnostics of ``result`` (a run of ``spec``'s trial)."""
    m = result.step_metrics(spec.tolerance, spec.stuck_band)
    out = {k: getattr(m, k) for k in METRICS if not k.startswith("region_")}
    for j in range(4):
        out[f"region_{j}"] = m.region_samples[j]
    out.update({k: getattr(result, k) for k in DIAGNOSTICS})
    return out


def _same(a: Any, b: Any) -> bool:
    a, b = float(a), float(b)
    return a == b or (a != a and b != b)
