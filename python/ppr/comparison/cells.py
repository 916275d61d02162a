"""The statistics of one cell of a comparison: one controller on one friction model."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from statistics import NormalDist
from typing import Any

import numpy as np

__all__ = ["Cell", "summarize_cell", "wilson_interval"]

#: The normal quantile of the 95 % interval of the settled share.
_Z95 = NormalDist().inv_cdf(0.975)


def wilson_interval(successes: int, trials: int, z: float = _Z95) -> tuple[float, float]:
    """The Wilson score interval of a binomial share (95 % by default): ``(low, high)``."""
    if trials == 0:
        return (math.nan, math.nan)
    p = successes / trials
    denominator = 1.0 + z * z / trials
    centre = (p + z * z / (2 * trials)) / denominator
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / denominator
    return (max(0.0, centre - half), min(1.0, centre + half))


def _never(value: float) -> float:
    """A settling percentile: NaN ("never") where it falls on a trial that never settled."""
    return value if math.isfinite(value) else math.nan


@dataclass(frozen=True)
class Cell:
    """One controller on one friction model, over all its trials.

    A trial *settles* when its run is ok (status 0) and the true position is within the band
    (``tolerance``) from a time ``<= settled_within`` to the end of the run. Percentiles use
    numpy's ``inverted_cdf`` method (each is a value of some trial).

    Attributes
    ----------
    controller, friction : str
        The names of the controller and of the friction model.
    trials : int
        Trials of the cell.
    failed_runs : int
        Trials whose run did not finish (status not 0: diverged, or rejected parameters);
        they count as not settled and have no other metric.
    settled : int
        Trials that settle within ``settled_within``.
    share : float
        ``settled / trials``, as a fraction.
    share_low, share_high : float
        Its 95 % Wilson interval.
    settling_median, settling_p95 : float
        Median and 95th percentile of the settling time over all trials, s; a trial that never
        settles (or did not run) counts as later than any, so a percentile that falls on one
        is NaN, "never".
    overshoot_median, overshoot_p95 : float
        Of the overshoot beyond the target, mm, over the ok trials (NaN if none is ok).
    final_error_median, final_error_p95 : float
        Of ``|r - y|`` at the end of the run, mm, over the ok trials.
    longest_stuck_p95, longest_stuck_max : float
        Of the longest stuck period of each ok trial (:attr:`ppr.StepMetrics.longest_stuck`), s.
    """

    controller: str
    friction: str
    trials: int
    failed_runs: int
    settled: int
    share: float
    share_low: float
    share_high: float
    settling_median: float
    settling_p95: float
    overshoot_median: float
    overshoot_p95: float
    final_error_median: float
    final_error_p95: float
    longest_stuck_p95: float
    longest_stuck_max: float

    def to_json(self) -> dict[str, Any]:
        """The fields, keyed with their units (``settling_median_s``, ``overshoot_p95_mm``)."""
        units = {"settling_median": "s", "settling_p95": "s", "overshoot_median": "mm",
                 "overshoot_p95": "mm", "final_error_median": "mm", "final_error_p95": "mm",
                 "longest_stuck_p95": "s", "longest_stuck_max": "s"}
        return {(f"{k}_{units[k]}" if k in units else k): v for k, v in asdict(self).items()}


def _quantiles(values: np.ndarray) -> tuple[float, float]:
    """Median and 95th percentile (``inverted_cdf``), NaN for no values."""
    if len(values) == 0:
        return (math.nan, math.nan)
    q = np.percentile(values, (50, 95), method="inverted_cdf")
    return (float(q[0]), float(q[1]))


def summarize_cell(controller: str, friction: str, data: np.ndarray, settled_within: float) -> Cell:
    """The :class:`Cell` of the sweep rows ``data`` (a structured array of
    :class:`ppr.SweepResult`) against the time ``settled_within``, s."""
    ok = data["status"] == 0
    trials = len(data)
    times = data["settling_time"]
    settling = np.where(ok & ~np.isnan(times), times, np.inf)  # never (or not run): latest
    settled = int((settling <= settled_within).sum())
    median, p95 = _quantiles(settling)
    rows = data[ok]
    overshoot = _quantiles(rows["overshoot_abs"])
    final = _quantiles(np.abs(rows["final_error"]))
    stuck = _quantiles(rows["longest_stuck"])
    low, high = wilson_interval(settled, trials)
    return Cell(
        controller=controller, friction=friction, trials=trials,
        failed_runs=trials - int(ok.sum()), settled=settled,
        share=settled / trials if trials else math.nan, share_low=low, share_high=high,
        settling_median=_never(median), settling_p95=_never(p95),
        overshoot_median=overshoot[0], overshoot_p95=overshoot[1],
        final_error_median=final[0], final_error_p95=final[1],
        longest_stuck_p95=stuck[1],
        longest_stuck_max=float(rows["longest_stuck"].max()) if len(rows) else math.nan,
    )
