"""A logged experiment, the checks of its arrays and the signal helpers the fits share:
sensor quantum and noise, trailing speed, motion threshold, direction."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, Sequence

import numpy as np

from ._common import _invalid


@dataclass(frozen=True, eq=False)
class Log:
    """One logged experiment: ``time`` (s), ``voltage`` (V) and ``position`` (mm), per sample.

    Validation happens in the function that uses the log (:func:`table1` and the others).
    """

    time: np.ndarray
    voltage: np.ndarray
    position: np.ndarray

    @classmethod
    def from_result(cls, result: object, *, signal: Literal["measured", "position"] = "measured") -> "Log":
        """A log from a :class:`ppr.SimulationResult`: its ``time``, ``control`` and, by
        default, the sensor's ``measured`` position (``signal="position"``: the true one)."""
        return cls(
            time=np.asarray(getattr(result, "time")),
            voltage=np.asarray(getattr(result, "control")),
            position=np.asarray(getattr(result, signal)),
        )


def _log(name: str, log: Log | Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    if isinstance(log, Log):
        return log.time, log.voltage, log.position
    try:
        t, u, y = log  # type: ignore[misc]
    except (TypeError, ValueError):
        raise _invalid(name, type(log).__name__, "a ppr.identify.Log or a (time, voltage, position) triple") from None
    return t, u, y


# --------------------------------------------------------------------------------------
# validation helpers


def _arrays(
    time: Sequence[float] | np.ndarray,
    voltage: Sequence[float] | np.ndarray,
    position: Sequence[float] | np.ndarray,
    min_samples: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Validated float arrays and the sample interval (s)."""
    out = []
    for name, values in (("time", time), ("voltage", voltage), ("position", position)):
        try:
            a = np.asarray(values, dtype=float)
        except (TypeError, ValueError):
            raise _invalid(name, type(values).__name__, "a 1-d array of numbers") from None
        if a.ndim != 1:
            raise _invalid(name, f"an array of shape {a.shape}", "a 1-d array")
        out.append(a)
    t, u, y = out
    for name, a in (("voltage", u), ("position", y)):
        if len(a) != len(t):
            raise _invalid(name, f"an array of length {len(a)}", f"of the length of time ({len(t)})")
    if len(t) < min_samples:
        raise _invalid("time", f"{len(t)} samples", f"at least {min_samples} samples", "log too short")
    for name, a in (("time", t), ("voltage", u), ("position", y)):
        bad = np.flatnonzero(~np.isfinite(a))
        if bad.size:
            raise _invalid(name, f"{a[bad[0]]} at sample {bad[0]}", "finite at every sample (no NaN or inf)")
    dt_all = np.diff(t)
    if np.any(dt_all <= 0):
        k = int(np.flatnonzero(dt_all <= 0)[0])
        raise _invalid("time", f"{t[k + 1]!r} s at sample {k + 1} after {t[k]!r} s",
                       "strictly increasing")
    dt = float(np.median(dt_all))
    worst = float(np.max(np.abs(dt_all - dt)))
    if worst > 0.01 * dt:
        raise _invalid("time", f"sample intervals from {dt_all.min():.6g} to {dt_all.max():.6g} s",
                       "uniformly sampled (intervals within 1 % of their median)")
    return t, u, y, dt


def _resolution(y: np.ndarray) -> float:
    """The quantum of a quantised position signal, mm; 0 if the signal is not quantised."""
    d = np.abs(np.diff(y))
    scale = max(float(np.max(np.abs(y))), 1e-300)
    nz = d[d > 1e-9 * scale]
    if nz.size == 0:
        return 0.0
    q = float(np.min(nz))
    if q <= 1e-12 * scale:
        return 0.0
    k = (y - y[0]) / q
    if np.mean(np.abs(k - np.round(k)) < 1e-3) < 0.999:
        return 0.0
    return q


def _noise_std(y: np.ndarray) -> float:
    """Robust standard deviation of white measurement noise from second differences, mm."""
    if len(y) < 5:
        return 0.0
    d2 = np.diff(y, 2)
    mad = float(np.median(np.abs(d2 - np.median(d2))))
    return 1.4826 * mad / math.sqrt(6.0)


def _trailing_slope(t: np.ndarray, y: np.ndarray, n: int) -> np.ndarray:
    """Least-squares slope over samples ``k-n+1 .. k`` (NaN for ``k < n-1``)."""
    N = len(y)
    s = np.full(N, np.nan)
    if N < n or n < 2:
        return s
    tt = t - t[0]
    yy = y - y[0]

    def c(a: np.ndarray) -> np.ndarray:
        return np.concatenate([[0.0], np.cumsum(a)])

    st, sy, stt, sty = c(tt), c(yy), c(tt * tt), c(tt * yy)
    k = np.arange(n - 1, N)
    a, b = k + 1, k + 1 - n
    sum_t, sum_y = st[a] - st[b], sy[a] - sy[b]
    sum_tt, sum_ty = stt[a] - stt[b], sty[a] - sty[b]
    s[k] = (n * sum_ty - sum_t * sum_y) / (n * sum_tt - sum_t * sum_t)
    return s


def _window_samples(window: float, dt: float) -> int:
    return max(int(round(window / dt)), 3)


def _motion_threshold(threshold: float, n: int, dt: float, q: float, sigma: float) -> float:
    """The speed (mm/s) above which a window of ``n`` samples shows motion: at least the
    requested threshold, 3 counts over the window and 8 standard deviations of the noise."""
    w = n * dt
    slope_std = sigma * math.sqrt(12.0 / (n * (n * n - 1.0))) / dt if n > 2 else 0.0
    return max(threshold, 3.0 * q / w, 8.0 * slope_std)


def _direction_of(values: np.ndarray, name: str, what: str) -> int:
    total = float(np.sum(values))
    if total == 0.0 or not np.any(values):
        raise _invalid(name, "zero throughout", f"non-zero ({what})")
    return 1 if total > 0 else -1
