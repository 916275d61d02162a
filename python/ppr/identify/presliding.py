"""Eq. (24): ``K_s`` from presliding under a slow position ramp (Fig. 12), with the sensor's
quantisation in the measurement model (interval-censored regression)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..plant import Plant
from ._common import _invalid, _positive
from .constants import MotorConstants, _motor
from .log import (_arrays, _direction_of, _motion_threshold, _noise_std, _resolution, _trailing_slope,
                  _window_samples)
from .quality import FitQuality, _fit_quality


@dataclass(frozen=True)
class PreslidingFit:
    """``K_s`` of one direction from the presliding displacement under a slow ramp (Eq. 24).

    Attributes
    ----------
    direction : int
        +1 forward, -1 backward.
    stiffness : float
        ``K_s = K_A K_T G_r / (R * compliance)``, N m/rad.
    compliance : float
        Fitted slope ``d y_pd / d u_r``, mm/V.
    voltage_range : float
        Largest (smoothed) command magnitude inside the fitted part, V.
    displacement_range : float
        The fitted presliding displacement at :attr:`voltage_range`,
        ``compliance * voltage_range + offset``, mm.
    noise_std : float
        Measurement noise estimated by the fit, mm (0 without quantisation model).
    resolution : float
        Sensor quantum used by the fit, mm (0: none).
    window : tuple of float
        First and last sample time of the fitted part, s.
    quality : FitQuality
        Of the position against ``compliance * u + offset``, mm.
    """

    direction: int
    stiffness: float
    compliance: float
    voltage_range: float
    displacement_range: float
    noise_std: float
    resolution: float
    window: tuple[float, float]
    quality: FitQuality


def _moving_average_loo(x: np.ndarray, n: int) -> np.ndarray:
    """Centred moving average over ``n`` samples, without the sample itself."""
    c = np.concatenate([[0.0], np.cumsum(x)])
    k = np.arange(len(x))
    h = n // 2
    lo = np.maximum(0, k - h)
    hi = np.minimum(len(x), k + h + 1)
    count = hi - lo - 1
    total = c[hi] - c[lo] - x
    return np.where(count > 0, total / np.maximum(count, 1), x)


def _hinge_break(t: np.ndarray, x: np.ndarray) -> tuple[int, float, float]:
    """Best continuous two-piece line through ``x(t)``: break index, slopes before / after."""
    n = len(t)
    stride = max(1, n // 2000)  # the input is smooth: 2000 points locate the break
    ts, xs = t[::stride], x[::stride]
    best: tuple[float, int, float, float] | None = None
    for m in np.unique(np.linspace(0.05 * len(ts), 0.98 * len(ts), 80).astype(int)):
        if m < 2 or m > len(ts) - 2:
            continue
        a = np.column_stack([np.ones(len(ts)), ts - ts[0], np.maximum(ts - ts[m], 0.0)])
        co, *_ = np.linalg.lstsq(a, xs, rcond=None)
        r = a @ co - xs
        sse = float(r @ r)
        if best is None or sse < best[0]:
            best = (sse, int(m) * stride, float(co[1]), float(co[1] + co[2]))
    if best is None:
        return n - 1, 1.0, 1.0
    return best[1], best[2], best[3]


_SQRT2 = math.sqrt(2.0)
_ERFC_C = (-1.26551223, 1.00002368, 0.37409196, 0.09678418, -0.18628806, 0.27886807,
           -1.13520398, 1.48851587, -0.82215223, 0.17087277)


def _log_erfc_pos(z: np.ndarray) -> np.ndarray:
    """``log erfc(z)`` for ``z >= 0`` (Chebyshev fit, relative error < 1.2e-7)."""
    t = 1.0 / (1.0 + 0.5 * z)
    poly = np.zeros_like(z)
    for c in reversed(_ERFC_C):
        poly = poly * t + c
    return np.log(t) - z * z + poly


def _log_tail(x: np.ndarray) -> np.ndarray:
    """``log Q(x) = log P(N > x)`` for any ``x``."""
    out = np.empty_like(x)
    pos = x >= 0
    out[pos] = _log_erfc_pos(x[pos] / _SQRT2) - math.log(2.0)
    neg = ~pos
    out[neg] = np.log1p(-0.5 * np.exp(_log_erfc_pos(-x[neg] / _SQRT2)))
    return out


def _log_interval(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``log(Phi(b) - Phi(a))`` for ``a < b``, stable in both tails."""
    out = np.empty_like(a)
    upper = a > 0  # both in the upper tail: Q(a) - Q(b)
    la, lb = _log_tail(a[upper]), _log_tail(b[upper])
    out[upper] = la + np.log1p(-np.exp(np.minimum(lb - la, -1e-300)))
    lower = b < 0  # both in the lower tail: Phi(b) - Phi(a) = Q(-b) - Q(-a)
    la, lb = _log_tail(-b[lower]), _log_tail(-a[lower])
    out[lower] = la + np.log1p(-np.exp(np.minimum(lb - la, -1e-300)))
    mid = ~(upper | lower)
    out[mid] = np.log1p(-(np.exp(_log_tail(-a[mid])) + np.exp(_log_tail(b[mid]))))
    return out


def _interval_regression(x: np.ndarray, y: np.ndarray, q: float) -> tuple[float, float, float]:
    """Maximum likelihood of ``y = q round((c x + b + noise) / q)``, ``noise ~ N(0, sigma^2)``.

    Returns ``(c, b, sigma)``. In the parameters ``p = (c, b, 1) / sigma`` the
    log-likelihood is concave (Pratt 1981); Newton's method with the analytic Hessian and
    backtracking. ``sigma >= q / 20`` keeps a noise-free staircase well posed.
    """
    a = np.column_stack([x, np.ones_like(x)])
    co, *_ = np.linalg.lstsq(a, y, rcond=None)
    s0 = max(float(np.std(y - a @ co)), 0.3 * q)
    lo, hi = y - 0.5 * q, y + 0.5 * q
    delta_max = 20.0 / q
    inv_sqrt_2pi = 1.0 / math.sqrt(2.0 * math.pi)

    def loglik(p: np.ndarray) -> float:
        m = p[0] * x + p[1]
        return float(np.sum(_log_interval(p[2] * lo - m, p[2] * hi - m)))

    def derivatives(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        m = p[0] * x + p[1]
        za, zb = p[2] * lo - m, p[2] * hi - m
        logp = _log_interval(za, zb)
        fa = np.exp(-0.5 * za * za - logp) * inv_sqrt_2pi
        fb = np.exp(-0.5 * zb * zb - logp) * inv_sqrt_2pi
        # log P(z_a, z_b): d/dz_b = fb, d/dz_a = -fa; second derivatives
        hbb = -zb * fb - fb * fb
        haa = za * fa - fa * fa
        hab = fa * fb
        ga = np.stack([-x, -np.ones_like(x), lo])  # d z_a / d p
        gb = np.stack([-x, -np.ones_like(x), hi])
        grad = gb @ fb - ga @ fa
        hess = (gb * hbb) @ gb.T + (ga * haa) @ ga.T + (ga * hab) @ gb.T + (gb * hab) @ ga.T
        return grad, hess

    p = np.array([co[0] / s0, co[1] / s0, 1.0 / s0])
    ll = loglik(p)
    for _ in range(100):
        g, h = derivatives(p)
        free = [0, 1, 2] if p[2] < delta_max or g[2] < 0 else [0, 1]
        hs = h[np.ix_(free, free)]
        try:
            step_f = -np.linalg.solve(hs, g[free])
        except np.linalg.LinAlgError:
            step_f = g[free] * 1e-6
        if g[free] @ step_f <= 0:  # not an ascent direction: fall back to the gradient
            step_f = g[free] / max(float(np.max(np.abs(np.diag(hs)))), 1e-300)
        step = np.zeros(3)
        step[free] = step_f
        alpha, accepted, lc, cand = 1.0, False, ll, p
        while alpha > 1e-10:
            cand = p + alpha * step
            cand[2] = min(max(cand[2], 1e-12), delta_max)
            lc = loglik(cand)
            if np.isfinite(lc) and lc >= ll - 1e-12:
                accepted = True
                break
            alpha *= 0.5
        if not accepted:
            break
        gain = lc - ll
        moved = float(np.max(np.abs(cand - p) / np.maximum(np.abs(p), 1e-300)))
        p, ll = cand, lc
        if gain < 1e-10 * max(1.0, abs(ll)) and moved < 1e-9:
            break
    return float(p[0] / p[2]), float(p[1] / p[2]), float(1.0 / p[2])


def presliding(
    time: Sequence[float] | np.ndarray,
    voltage: Sequence[float] | np.ndarray,
    position: Sequence[float] | np.ndarray,
    motor: MotorConstants | Plant,
    *,
    coulomb: float | None = None,
    resolution: float | None = None,
    velocity_threshold: float = 0.05,
    window: float = 0.1,
) -> PreslidingFit:
    """``K_s`` of one direction from presliding under a slow position ramp (Fig. 12, Eq. 24).

    The experiment: from rest, a position reference ramping slowly in one direction (the
    paper: 2 um/s) under P control (``K_p = 3`` V/mm). While the contact sticks, the motor
    torque ``K_A K_T u / R`` deflects the contact spring: ``y_pd = K_A K_T G_r u / (R K_s)``
    (Eq. 24); ``K_s`` follows from the slope ``d y_pd / d u``.

    Method:

    1. The command is smoothed by a centred moving average over ``window`` that leaves out the
       sample itself (the measurement noise of sample ``k`` enters ``u(k)`` through the
       feedback; without it the smoothed command is independent of that noise).
    2. The presliding part is the first stick phase: from the start until the smoothed
       ``|u|`` stops rising, i.e. until a slip (``|u|`` falls by more than 10 % or the speed
       exceeds the threshold) or a creep at constant command, found as the break of a
       continuous two-piece line through ``|u|(t)``; half a window before it. If ``coulomb``
       (``T_c``, N m) is given, only ``|u| < T_c R / (K_A K_T)``: with a quantised or noisy
       sensor, each count change of the closed loop jolts the contact, and a jolted contact
       loaded beyond its Coulomb level creeps (Stribeck effect), so the linear spring of
       Eq. (22) is certain only below ``T_c``.
    3. The slope: with a quantised position (``resolution`` > 0, by default detected from the
       data), maximum likelihood of ``y = Q(c u + b + noise)`` with the quantiser ``Q`` and
       Gaussian noise of unknown spread (interval-censored regression): noise-free counts
       then pin the line at the count transitions, noisy counts average; without
       quantisation, least squares.

    Parameters
    ----------
    time, voltage, position : array_like
        s, V (the P controller's output), mm.
    motor : MotorConstants or Plant
        Data-sheet constants.
    coulomb : float, optional
        ``T_c`` magnitude of this direction, N m (e.g. from :func:`step_response`).
    resolution : float, optional
        Sensor quantum, mm; default: detected (0 if the position is not quantised).
    velocity_threshold, window : float
        Slip detection: speed (mm/s) over ``window`` (s); ``window`` also smooths ``u``.

    Returns
    -------
    PreslidingFit

    Raises
    ------
    InvalidParameter
        Bad arrays, a zero voltage, a table moving at the start, a reversal, too few samples
        in the presliding part, no measurable presliding displacement.
    """
    mc = _motor(motor)
    velocity_threshold = _positive("velocity_threshold", velocity_threshold)
    window = _positive("window", window)
    if coulomb is not None:
        coulomb = _positive("coulomb", coulomb)
    t, u, y, dt = _arrays(time, voltage, position, min_samples=20)
    n_w = _window_samples(window, dt)
    if len(t) < 3 * n_w:
        raise _invalid("time", f"{len(t)} samples", f"at least {3 * n_w} samples (three windows of "
                       f"{window} s)", "log too short")
    q = _resolution(y) if resolution is None else _positive("resolution", resolution, allow_zero=True)
    s = _direction_of(u, "voltage", "the P controller's output")
    au, ay = s * u, s * (y - y[0])
    sigma = _noise_std(y[: max(2 * n_w, 10)])
    thr = _motion_threshold(velocity_threshold, n_w, dt, q, sigma)
    speed = np.nan_to_num(s * _trailing_slope(t, y, n_w), nan=0.0)
    if speed[n_w - 1] > thr:
        raise _invalid("position", f"a speed of {speed[n_w - 1]:.3g} mm/s at t = {t[n_w - 1]:.4g} s",
                       f"at rest at the start (below {thr:.3g} mm/s)")
    smooth = _moving_average_loo(au, n_w)
    spread = float(np.std(au - smooth)) / math.sqrt(n_w)
    # the command's jump at a single count change of the sensor (K_p q under P control): a
    # drop of the command by a few of these is the loop following the counts, not a slip
    count_jump = 0.0
    if q > 0:
        dy, du = np.abs(np.diff(ay)), np.abs(np.diff(au))
        one = np.abs(dy - q) < 1e-3 * q
        if one.any():
            count_jump = float(np.median(du[one]))
    top = np.maximum.accumulate(smooth)
    floor = max(8.0 * spread, 3.0 * count_jump)
    drop = np.flatnonzero((smooth < top - np.maximum(0.1 * top, floor)) | (speed > thr)
                          | (speed < -thr))
    drop = drop[drop >= n_w]
    k_peak = int(drop[0]) if drop.size else len(t)
    if np.any(speed[:k_peak] < -thr):
        k = int(np.argmax(speed[:k_peak] < -thr))
        raise _invalid("position", f"motion against the command at t = {t[k]:.4g} s",
                       "presliding in the direction of the command (no reversal)")
    k_top = int(np.argmax(smooth[:k_peak])) if k_peak > 0 else 0
    k_end = k_top
    if k_top >= 20:
        m, before, after = _hinge_break(t[: k_top + 1], smooth[: k_top + 1])
        if after < 0.5 * before:
            k_end = m
    k_end = k_end - n_w // 2
    if coulomb is not None:
        u_c = coulomb / mc.torque_per_volt
        above = np.flatnonzero(smooth[: max(k_end, 0)] >= u_c)
        if above.size:
            k_end = int(above[0])
    if k_end < 20:
        raise _invalid("time", f"{max(k_end, 0)} samples of presliding (up to t = {t[max(k_end, 0)]:.4g} s)",
                       "at least 20 samples before the first slip", "log too short or ramp too fast")
    x, yy = smooth[:k_end], ay[:k_end]
    if float(np.ptp(yy)) <= 0.0 or float(np.ptp(x)) <= 0.0:
        raise _invalid("position", f"a presliding displacement of {np.ptp(yy):.3g} mm",
                       "a measurable presliding displacement (at least one sensor count)", "no motion")
    if q > 0:
        c, b, noise = _interval_regression(x, yy, q)
    else:
        coeffs = np.polyfit(x, yy, 1)
        c, b, noise = float(coeffs[0]), float(coeffs[1]), 0.0
    if not c > 0:
        raise _invalid("position", f"a presliding slope of {c:.3g} mm/V",
                       "a displacement growing with the command (positive slope)")
    return PreslidingFit(
        direction=s,
        stiffness=mc.torque_per_volt * mc.screw_ratio / c,
        compliance=c,
        voltage_range=float(np.max(x)),
        displacement_range=float(c * np.max(x) + b),
        noise_std=noise,
        resolution=q,
        window=(float(t[0]), float(t[k_end - 1])),
        quality=_fit_quality("position against compliance * u + offset, mm", yy, c * x + b),
    )
