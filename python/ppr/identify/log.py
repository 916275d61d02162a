"""A logged experiment, the checks of its arrays and the signal helpers the fits share:
sensor quantum and noise, trailing speed, motion threshold, direction."""

from __future__ import annotations

import csv
import io
import math
import os
from dataclasses import dataclass
from typing import Literal, Sequence, Union

import numpy as np

from ..files import atomic_write
from ._common import _invalid

PathLike = Union[str, "os.PathLike[str]"]

#: The columns of a log file, with their units: what :meth:`Log.to_csv` writes and
#: :meth:`Log.from_csv` reads.
CSV_COLUMNS = ("time [s]", "voltage [V]", "position [mm]")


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

    def to_csv(self, path: PathLike) -> None:
        """Write the log to the CSV file ``path`` (whole or not at all): the header
        ``time [s],voltage [V],position [mm]``, then one row per sample, each number written
        so that :meth:`from_csv` reads back the same bits."""
        columns = [np.asarray(a, dtype=float) for a in (self.time, self.voltage, self.position)]
        n = len(columns[0])
        for name, a in zip(("voltage", "position"), columns[1:]):
            if a.ndim != 1 or len(a) != n:
                raise _invalid(name, f"an array of shape {a.shape}", f"1-d, of the length of time ({n})")
        buffer = io.StringIO()
        buffer.write(",".join(CSV_COLUMNS) + "\n")
        for t, u, y in zip(*(a.tolist() for a in columns)):
            buffer.write(f"{t!r},{u!r},{y!r}\n")
        atomic_write(path, buffer.getvalue().encode())

    @classmethod
    def from_csv(cls, path: PathLike) -> "Log":
        """A log from the CSV file ``path``: the header ``time [s],voltage [V],position [mm]``
        (these three columns, in this order, these units), then one row of numbers per sample.

        Raises
        ------
        InvalidParameter
            The file cannot be read, a column is missing, named or ordered otherwise or in
            another unit (e.g. ``position [um]``: the error names the column and the unit
            ppr reads), or a row is not three numbers (naming the line).
        """
        where = os.fspath(path)
        try:
            with open(path, newline="", encoding="utf-8") as f:
                rows = list(csv.reader(f))
        except (OSError, UnicodeDecodeError) as exc:
            raise _invalid("path", repr(where), f"a readable CSV log ({getattr(exc, 'strerror', None) or exc})") from None
        if not rows:
            raise _invalid("path", repr(where), f"a CSV log with the header {','.join(CSV_COLUMNS)}", "empty file")
        header = [c.strip() for c in rows[0]]
        for k, expected in enumerate(CSV_COLUMNS):
            name = expected.split(" ")[0]
            got = header[k] if k < len(header) else "missing"
            if got != expected:
                raise _invalid(name, f"column {k + 1} {got!r}", repr(expected),
                               f"in {where}: the header must be {','.join(CSV_COLUMNS)}, values in these units")
        if len(header) > len(CSV_COLUMNS):
            raise _invalid("columns", f"a column 4 {header[3]!r}", "absent",
                           f"in {where}: the header must be {','.join(CSV_COLUMNS)}")
        values = np.empty((len(rows) - 1, 3))
        for line, row in enumerate(rows[1:], start=2):
            try:
                if len(row) != 3:
                    raise ValueError
                values[line - 2] = [float(v) for v in row]
            except ValueError:
                raise _invalid("row", f"{','.join(row)!r} at line {line} of {where}",
                               "three numbers: time, voltage, position") from None
        return cls(time=values[:, 0], voltage=values[:, 1], position=values[:, 2])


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


#: A log whose position moves faster than this many times the motor's no-load speed at the
#: log's largest voltage is not in mm (on the paper's logs the ratio is at most 0.9).
UNIT_SPEED_RATIO = 3.0


def _check_position_units(time: object, voltage: object, position: object, motor: object) -> None:
    """Refuse a position log whose speed is impossible for the logged voltage: positions in um
    (or another unit) where mm are expected. The bound is the motor's no-load speed at the
    table, ``G_r K_A max|u| / K_B`` (no friction, no damping, no load), over 20 ms windows.
    Nothing is checked where the arrays are not plain numbers (the fits say what is wrong)."""
    try:
        t, u, y = (np.asarray(a, dtype=float) for a in (time, voltage, position))
    except (TypeError, ValueError):
        return
    if t.ndim != 1 or u.shape != t.shape or y.shape != t.shape or len(t) < 4:
        return
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(u)) and np.all(np.isfinite(y))):
        return
    dt = float(np.median(np.diff(t)))
    back_emf = getattr(motor, "back_emf_constant", 0.0)
    if not dt > 0 or not back_emf > 0:
        return
    bound = motor.screw_ratio * motor.amplifier_gain * float(np.max(np.abs(u))) / back_emf  # type: ignore[attr-defined]
    n = min(max(int(round(0.02 / dt)), 1), len(t) - 1)
    speed = float(np.max(np.abs(y[n:] - y[:-n]) / (t[n:] - t[:-n])))
    if speed <= UNIT_SPEED_RATIO * bound:
        return
    ratio = speed / bound if bound > 0 else math.inf
    likely = ("um (divide by 1000)" if 300 <= ratio <= 3000 else
              "nm (divide by 1e6)" if 3e5 <= ratio <= 3e6 else "not mm")
    raise _invalid("position", f"a speed of {speed:.4g} mm/s",
                   f"at most the motor's no-load {bound:.4g} mm/s at the log's largest voltage",
                   f"{ratio:.3g} times faster: the positions look like {likely}; ppr reads mm")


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
    # a difference of two readings carries their rounding (0.035 - 0.034 is not 0.001 in
    # binary): the quantum to 9 significant digits, as a sensor's data sheet gives it
    return float(f"{q:.9g}")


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
