"""Pass/fail statistics of a sweep against settling and overshoot criteria."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Summary", "summarize", "PERCENTILES"]

PERCENTILES = (5, 50, 95, 99)
_STATUS_NAMES = {0: "ok", 1: "invalid", 2: "truncation", 3: "diverged"}


@dataclass(frozen=True)
class Summary:
    """Statistics of a sweep.

    A trial *passes* when its status is 0, it settled (``settling_time`` not NaN) within
    ``settled_within`` s and its ``overshoot_abs`` is at most ``overshoot_below`` mm.

    Attributes
    ----------
    trials, ok, passed : int
        All trials, those with status 0, those that pass.
    yield_fraction : float
        ``passed / ok``: the fraction of ok trials meeting both criteria (NaN if none is ok).
    pass_fraction : float
        ``passed / trials``: trials with a bad status count as failures.
    never_settled : int
        Ok trials whose settling time is NaN.
    settling_percentiles, overshoot_percentiles : tuple of (percentile, value)
        Percentiles 5, 50, 95, 99 over the ok trials of the settling time (s; a trial that
        never settled counts as +inf) and of ``overshoot_abs`` (mm); numpy's
        ``inverted_cdf`` method (each is a value of some trial); NaN when no trial is ok.
    status_counts : tuple of (name, count)
        Trials by status: ok, invalid (parameters drawn for the trial were rejected),
        truncation (a ``Truncated`` draw gave up), diverged (the run ran away:
        ``ppr.SimulationDiverged``; its metrics are NaN).
    worst : tuple of int
        Up to 5 ok trials with the longest settling time (never-settled first), largest
        overshoot breaking ties.
    settled_within, overshoot_below : float
        The criteria, s and mm.
    """

    trials: int
    ok: int
    passed: int
    yield_fraction: float
    pass_fraction: float
    never_settled: int
    settling_percentiles: tuple[tuple[int, float], ...]
    overshoot_percentiles: tuple[tuple[int, float], ...]
    status_counts: tuple[tuple[str, int], ...]
    worst: tuple[int, ...]
    settled_within: float
    overshoot_below: float

    def __str__(self) -> str:
        def fmt(v: float, scale: float = 1.0, digits: int = 4) -> str:
            if math.isnan(v):
                return "-"
            return "never" if math.isinf(v) else f"{v * scale:.{digits}g}"

        rows = [
            ("trials", f"{self.trials}"),
            *((f"  status {name}", f"{n}") for name, n in self.status_counts),
            (f"pass: settled to band within {self.settled_within:g} s and overshoot <= "
             f"{self.overshoot_below * 1e3:g} um", f"{self.passed}"),
            ("yield (passed / ok trials)", fmt(self.yield_fraction * 100, digits=4) + " %"),
            ("never settled (ok trials)", f"{self.never_settled}"),
        ]
        rows += [(f"settling time p{q} [s]", fmt(v)) for q, v in self.settling_percentiles]
        rows += [(f"overshoot p{q} [um]", fmt(v, 1e3)) for q, v in self.overshoot_percentiles]
        rows.append(("worst trials (settling time)", ", ".join(map(str, self.worst)) or "-"))
        width = max(len(k) for k, _ in rows)
        lines = [f"{k:<{width}}  {v}" for k, v in rows]
        if self.passed < self.trials:
            lines.append(f"{self.trials - self.passed} of {self.trials} trials fail the criteria")
        else:
            lines.append("all trials pass the criteria")
        return "\n".join(lines)


def _percentiles(values: np.ndarray) -> tuple[tuple[int, float], ...]:
    if len(values) == 0:
        return tuple((q, math.nan) for q in PERCENTILES)
    p = np.percentile(values, PERCENTILES, method="inverted_cdf")
    return tuple((q, float(v)) for q, v in zip(PERCENTILES, p))


def summarize(data: np.ndarray, settled_within: float = 0.5, overshoot_below: float = 1.5e-3) -> Summary:
    """The :class:`Summary` of sweep rows ``data`` (a structured array)."""
    status = data["status"]
    ok = status == 0
    settling = np.where(np.isnan(data["settling_time"]), np.inf, data["settling_time"])
    overshoot = data["overshoot_abs"]
    passed = ok & (settling <= settled_within) & (overshoot <= overshoot_below)
    n_ok, n_passed, n = int(ok.sum()), int(passed.sum()), len(data)
    idx = np.flatnonzero(ok)
    order = np.lexsort((-overshoot[idx], -settling[idx]))  # last key is primary
    worst = tuple(int(t) for t in data["trial"][idx[order[:5]]])
    counts = [(name, int((status == code).sum())) for code, name in _STATUS_NAMES.items()]
    other = n - sum(c for _, c in counts)
    if other:
        counts.append(("other", other))
    return Summary(
        trials=n, ok=n_ok, passed=n_passed,
        yield_fraction=n_passed / n_ok if n_ok else math.nan,
        pass_fraction=n_passed / n if n else math.nan,
        never_settled=int((ok & np.isinf(settling)).sum()),
        settling_percentiles=_percentiles(settling[ok]),
        overshoot_percentiles=_percentiles(overshoot[ok]),
        status_counts=tuple(counts), worst=worst,
        settled_within=float(settled_within), overshoot_below=float(overshoot_below),
    )
