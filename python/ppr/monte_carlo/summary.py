"""Pass/fail statistics of a sweep against settling and overshoot criteria."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Iterable, Mapping

import numpy as np

__all__ = ["Summary", "summarize", "summarize_batches", "PERCENTILES", "SUMMARY_COLUMNS"]

#: The columns a summary reads.
SUMMARY_COLUMNS = ("trial", "status", "settling_time", "overshoot_abs")
#: Up to this many ok trials, :func:`summarize_batches` keeps their two values for the
#: percentiles (16 bytes a trial); past it, it selects them in passes (:func:`_select`).
EXACT_IN_MEMORY = 1_000_000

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
    return summarize_batches(lambda: [data], settled_within, overshoot_below)


def _settling(batch: Mapping[str, np.ndarray]) -> np.ndarray:
    t = np.asarray(batch["settling_time"])
    return np.where(np.isnan(t), np.inf, t)


def summarize_batches(batches: Callable[[], Iterable[Mapping[str, np.ndarray]]],
                      settled_within: float = 0.5, overshoot_below: float = 1.5e-3,
                      exact_in_memory: int | None = None) -> Summary:
    """The :class:`Summary` of sweep rows that come in batches, the same numbers as
    :func:`summarize` of all of them at once, in any batch order.

    ``batches()`` yields mappings of :data:`SUMMARY_COLUMNS` to arrays; it is called once,
    and again (at most 4 more times) for the percentiles when more than ``exact_in_memory``
    (default :data:`EXACT_IN_MEMORY`) trials are ok: memory is then a few batches and
    2 x 8 histograms of 65536 counts, whatever the number of rows.
    """
    limit = EXACT_IN_MEMORY if exact_in_memory is None else exact_in_memory
    n = n_ok = n_passed = never = 0
    counts = {code: 0 for code in _STATUS_NAMES}
    worst_t = np.empty(0, np.uint64)
    worst_s = np.empty(0)
    worst_o = np.empty(0)
    kept: list[tuple[np.ndarray, np.ndarray]] | None = []
    nan_overshoot = False
    for batch in batches():
        status = np.asarray(batch["status"])
        ok = status == 0
        settling = _settling(batch)
        overshoot = np.asarray(batch["overshoot_abs"])
        passed = ok & (settling <= settled_within) & (overshoot <= overshoot_below)
        n += len(status)
        n_ok += int(ok.sum())
        n_passed += int(passed.sum())
        never += int((ok & np.isinf(settling)).sum())
        for code in counts:
            counts[code] += int((status == code).sum())
        s_ok, o_ok = settling[ok], overshoot[ok]
        nan_overshoot = nan_overshoot or bool(np.isnan(o_ok).any())
        # the 5 worst so far: longest settling, then largest overshoot, then lowest trial
        t = np.concatenate([worst_t, np.asarray(batch["trial"])[ok]])
        s_all, o_all = np.concatenate([worst_s, s_ok]), np.concatenate([worst_o, o_ok])
        order = np.lexsort((t, -o_all, -s_all))[:5]
        worst_t, worst_s, worst_o = t[order], s_all[order], o_all[order]
        if kept is not None:
            kept.append((s_ok, o_ok))
            if n_ok > limit:
                kept = None
    if kept is not None:
        settling_all = np.concatenate([k[0] for k in kept]) if kept else np.empty(0)
        overshoot_all = np.concatenate([k[1] for k in kept]) if kept else np.empty(0)
        settling_p, overshoot_p = _percentiles(settling_all), _percentiles(overshoot_all)
    else:
        settling_p = _selected(batches, "settling_time", n_ok, False)
        overshoot_p = _selected(batches, "overshoot_abs", n_ok, nan_overshoot)
    status_counts = [(name, counts[code]) for code, name in _STATUS_NAMES.items()]
    other = n - sum(c for _, c in status_counts)
    if other:
        status_counts.append(("other", other))
    return Summary(
        trials=n, ok=n_ok, passed=n_passed,
        yield_fraction=n_passed / n_ok if n_ok else math.nan,
        pass_fraction=n_passed / n if n else math.nan,
        never_settled=never,
        settling_percentiles=settling_p, overshoot_percentiles=overshoot_p,
        status_counts=tuple(status_counts), worst=tuple(int(t) for t in worst_t),
        settled_within=float(settled_within), overshoot_below=float(overshoot_below),
    )


def _ranks(n: int) -> list[int]:
    """The (0-based) rank of each of :data:`PERCENTILES` among ``n`` sorted values, as numpy's
    ``inverted_cdf`` takes it: ``ceil(n q - 1)`` in floating point, within ``[0, n - 1]``."""
    return [min(max(math.ceil(n * (q / 100.0) - 1), 0), n - 1) for q in PERCENTILES]


def _keys(values: np.ndarray) -> np.ndarray:
    """float64 values as uint64 keys in the same order (negative values' bits inverted,
    the others' sign bit set; -0.0 taken as 0.0, which numpy's percentile does not tell apart)."""
    bits = (np.ascontiguousarray(values, dtype=np.float64) + 0.0).view(np.uint64)
    return np.where(bits >> np.uint64(63), ~bits, bits | np.uint64(1 << 63))


def _unkey(key: int) -> float:
    bits = key & ~(1 << 63) if key >> 63 else ~key & (2**64 - 1)
    return float(np.array([bits], dtype=np.uint64).view(np.float64)[0])


def _selected(batches: Callable[[], Iterable[Mapping[str, np.ndarray]]], column: str, n_ok: int,
              nan: bool) -> tuple[tuple[int, float], ...]:
    """:data:`PERCENTILES` of the ok trials' ``column`` (settling time with NaN as +inf), as
    :func:`_percentiles` gives them, by a radix selection of 16 bits a pass over the batches."""
    if nan:  # numpy's percentile of values with a NaN is NaN
        return tuple((q, math.nan) for q in PERCENTILES)
    ranks = _ranks(n_ok)
    prefixes = [0] * len(ranks)
    for shift in (48, 32, 16, 0):
        hists = [np.zeros(65536, np.int64) for _ in ranks]
        for batch in batches():
            ok = np.asarray(batch["status"]) == 0
            values = _settling(batch)[ok] if column == "settling_time" else np.asarray(batch[column])[ok]
            keys = _keys(values)
            digits = ((keys >> np.uint64(shift)) & np.uint64(0xFFFF)).astype(np.intp)
            for j, prefix in enumerate(prefixes):
                mine = digits if shift == 48 else digits[(keys >> np.uint64(shift + 16)) == np.uint64(prefix >> (shift + 16))]
                hists[j] += np.bincount(mine, minlength=65536)
        for j, hist in enumerate(hists):
            below = np.cumsum(hist)
            digit = int(np.searchsorted(below, ranks[j], side="right"))
            ranks[j] -= int(below[digit - 1]) if digit else 0
            prefixes[j] |= digit << shift
    return tuple((q, _unkey(p)) for q, p in zip(PERCENTILES, prefixes))
