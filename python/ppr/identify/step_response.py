"""Sec. 2: ``J``, ``D`` and ``T_c`` from open-loop voltage steps (Eqs. 1-4), by an
output-error fit of the linear model of Fig. 2(b)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, Sequence

import numpy as np

from ..plant import Plant
from ._common import _invalid, _positive
from .constants import MotorConstants, _motor
from .log import _arrays, _motion_threshold, _noise_std, _resolution, _trailing_slope, _window_samples
from .quality import FitQuality, _fit_quality

Method = Literal["armature", "first_order"]


@dataclass(frozen=True)
class StepResponseFit:
    """``J``, ``D`` and ``T_c`` of one direction from open-loop voltage steps (Eqs. 1-4).

    Attributes
    ----------
    direction : int
        +1 forward (``omega > 0``), -1 backward.
    inertia : float
        ``J``, N m s^2.
    damping : float
        ``D`` of this direction, N m/(rad/s).
    coulomb : float
        ``T_c`` magnitude by Eq. (4), N m: the mean of :attr:`coulomb_steps`.
    coulomb_steps : tuple of float
        Eq. (4) at each step that reached steady state, N m (magnitudes).
    steady_voltages, steady_speeds : tuple of float
        ``u_ss`` (V) and ``omega_ss`` (rad/s, signed) of those steps.
    coulomb_fit : float
        The constant friction torque of the dynamic fit (the "dc component"), N m; agrees
        with :attr:`coulomb` when the model holds.
    gain, pole : float
        ``K`` ((rad/s)/V) and ``p`` (1/s) of Eq. (2) that Eq. (3) maps to ``J`` and ``D``:
        ``K = K_A K_T / (K_B K_T + R D)``, ``p = (K_B K_T + R D) / (R J)``.
    method : {"armature", "first_order"}
        The model fitted (see the module notes).
    window : tuple of float
        First and last sample time of the fit, s.
    quality : FitQuality
        On the table speed of first differences (Eq. 6), measured against the model's, mm/s.
    position_rms : float
        RMS residual of the fitted position, mm.
    """

    direction: int
    inertia: float
    damping: float
    coulomb: float
    coulomb_steps: tuple[float, ...]
    steady_voltages: tuple[float, ...]
    steady_speeds: tuple[float, ...]
    coulomb_fit: float
    gain: float
    pole: float
    method: str
    window: tuple[float, float]
    quality: FitQuality
    position_rms: float


# --------------------------------------------------------------------------------------
# the linear model of Fig. 2(b) and its discretisation


def _expm(a: np.ndarray) -> np.ndarray:
    """Matrix exponential by scaling and squaring of a Taylor series (small matrices)."""
    norm = float(np.max(np.sum(np.abs(a), axis=1)))
    s = max(0, int(math.ceil(math.log2(norm))) + 1) if norm > 0.5 else 0
    a = a / 2.0**s
    e = np.eye(len(a))
    term = np.eye(len(a))
    for k in range(1, 20):
        term = term @ a / k
        e = e + term
    for _ in range(s):
        e = e @ e
    return e


def _powers(ad: np.ndarray, n: int) -> np.ndarray:
    """``ad**k`` for ``k = 0 .. n-1``, by doubling."""
    p = np.empty((n,) + ad.shape)
    p[0] = np.eye(len(ad))
    m, cur = 1, ad.copy()
    while m < n:
        k = min(m, n - m)
        p[m:m + k] = p[:k] @ cur
        cur = cur @ cur
        m *= 2
    return p


def _continuous(inertia: float, damping: float, mc: MotorConstants, inductance: float) -> tuple[np.ndarray, np.ndarray]:
    """State matrices of ``x = (theta, omega[, i])`` with inputs ``(u, T_load)``."""
    ka, kb, kt, r = mc.amplifier_gain, mc.back_emf_constant, mc.torque_constant, mc.resistance
    j, d = inertia, damping
    if inductance > 0:
        a = np.array([[0.0, 1.0, 0.0], [0.0, -d / j, kt / j], [0.0, -kb / inductance, -r / inductance]])
        b = np.array([[0.0, 0.0], [0.0, -1.0 / j], [ka / inductance, 0.0]])
    else:
        a = np.array([[0.0, 1.0], [0.0, -(d + kb * kt / r) / j]])
        b = np.array([[0.0, 0.0], [ka * kt / (r * j), -1.0 / j]])
    return a, b


def _responses(inertia: float, damping: float, mc: MotorConstants, inductance: float, dt: float,
               n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position (mm) at samples 0..n-1: initial-state responses ``(n, nx)``, impulse
    responses to ``u`` and to a load torque ``(n,)`` each (zero-order hold)."""
    a, b = _continuous(inertia, damping, mc, inductance)
    nx = len(a)
    m = np.zeros((nx + 2, nx + 2))
    m[:nx, :nx] = a
    m[:nx, nx:] = b
    e = _expm(m * dt)
    ad, bd = e[:nx, :nx], e[:nx, nx:]
    p = _powers(ad, n)
    cp = mc.screw_ratio * p[:, 0, :]
    h = cp @ bd
    return cp, h[:, 0], h[:, 1]


def _convolve(h: np.ndarray, u: np.ndarray) -> np.ndarray:
    """``out[k] = sum_{m<k} h[k-1-m] u[m]`` (FFT)."""
    n = len(u)
    nfft = 1 << int(math.ceil(math.log2(max(2 * n, 2))))
    c = np.fft.irfft(np.fft.rfft(h, nfft) * np.fft.rfft(u, nfft), nfft)[:n]
    out = np.zeros(n)
    out[1:] = c[: n - 1]
    return out


class _StepModel:
    """Output-error fit of position to the linear model, variable projection over (J, D)."""

    def __init__(self, u: np.ndarray, y: np.ndarray, dt: float, mc: MotorConstants, inductance: float):
        self.u, self.y, self.dt, self.mc, self.inductance = u, y, dt, mc, inductance
        self.d_scale = mc.electrical_damping if mc.electrical_damping > 0 else 1.0

    def unpack(self, theta: np.ndarray) -> tuple[float, float]:
        return math.exp(min(max(float(theta[0]), -60.0), 60.0)), float(theta[1]) * self.d_scale

    def project(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Residual, linear parameters (load torque N m, initial state) and model position."""
        j, d = self.unpack(theta)
        n = len(self.y)
        cp, hu, hl = _responses(j, d, self.mc, self.inductance, self.dt, n)
        yu = _convolve(hu, self.u)
        yl = np.concatenate([[0.0], np.cumsum(hl[:-1])])  # response to a constant load of 1 N m
        phi = np.column_stack([yl, cp])
        scale = np.linalg.norm(phi, axis=0)
        scale[scale == 0] = 1.0
        beta, *_ = np.linalg.lstsq(phi / scale, self.y - yu, rcond=None)
        beta = beta / scale
        model = yu + phi @ beta
        return self.y - model, beta, model

    def cost(self, theta: np.ndarray) -> float:
        r, _, _ = self.project(theta)
        return float(r @ r)

    def fit(self, theta0: np.ndarray, iterations: int = 60) -> np.ndarray:
        """Levenberg-Marquardt on the projected residual (forward-difference Jacobian)."""
        theta = np.array(theta0, dtype=float)
        res, _, _ = self.project(theta)
        cost = float(res @ res)
        lam = 1e-3
        for _ in range(iterations):
            jac = np.empty((len(res), 2))
            for i in range(2):
                h = 1e-6 * max(1.0, abs(theta[i]))
                step = np.zeros(2)
                step[i] = h
                r2, _, _ = self.project(theta + step)
                jac[:, i] = (r2 - res) / h
            g = jac.T @ res
            hess = jac.T @ jac
            improved, small = False, False
            while lam < 1e12:
                try:
                    delta = -np.linalg.solve(hess + lam * np.diag(np.diag(hess) + 1e-300), g)
                except np.linalg.LinAlgError:
                    lam *= 10.0
                    continue
                cand = theta + delta
                rn, _, _ = self.project(cand)
                cn = float(rn @ rn)
                if np.isfinite(cn) and cn < cost:
                    small = cost - cn <= 1e-12 * cost or float(np.max(np.abs(delta))) < 1e-10
                    theta, res, cost = cand, rn, cn
                    lam = max(lam / 10.0, 1e-12)
                    improved = True
                    break
                lam *= 10.0
            if not improved or small:
                break
        return theta


def _segments(u: np.ndarray) -> list[tuple[int, int]]:
    """Runs of constant voltage ``[a, b)``."""
    tol = 1e-9 * max(float(np.max(np.abs(u))), 1e-12)
    cuts = np.flatnonzero(np.abs(np.diff(u)) > tol) + 1
    edges = np.concatenate([[0], cuts, [len(u)]])
    return [(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:]) if b > a]


def _line_slope(t: np.ndarray, y: np.ndarray) -> float:
    tc = t - t.mean()
    return float(tc @ (y - y.mean()) / (tc @ tc))


# --------------------------------------------------------------------------------------
# Sec. 2: J, D and T_c from voltage steps


def step_response(
    time: Sequence[float] | np.ndarray,
    voltage: Sequence[float] | np.ndarray,
    position: Sequence[float] | np.ndarray,
    motor: MotorConstants | Plant,
    *,
    method: Method = "armature",
    start: float | None = None,
    stop: float | None = None,
    velocity_threshold: float = 0.05,
    window: float = 0.1,
) -> StepResponseFit:
    """``J``, ``D`` and ``T_c`` of one direction from open-loop voltage steps (Eqs. 1-4).

    The log is a sequence of voltage steps of one sign that keeps the table sliding in one
    direction (Sec. 2: "a sequence of steps ... without encountering reversion"), each step
    long enough to reach steady state, at least two distinct levels while moving.

    Method: the fit starts where the table is first seen moving (or at ``start``). Friction is
    then a constant torque ``T_c`` (Fig. 1). The model (``method="armature"``:
    ``L di/dt = K_A u - R i - K_B omega``, ``J domega/dt = K_T i - D omega - T_c sign``;
    ``"first_order"``: the same with ``L = 0``, the paper's Eq. 1) is discretised exactly for
    the zero-order-held voltage, and its position is fitted to the logged position by least
    squares: ``J`` and ``D`` by Levenberg-Marquardt, the constant torque and the initial state
    (position, speed, current) by linear least squares inside each evaluation (variable
    projection). ``T_c`` then follows Eq. (4) from the steady state of each step that lasted
    longer than six times the slowest time constant of the fitted model:
    ``T_c = (u_ss K_A - omega_ss K_B) K_T / R - D omega_ss``, with ``omega_ss`` the slope of
    the position over the rest of the step, divided by ``G_r``.

    Parameters
    ----------
    time, voltage, position : array_like
        Samples of the log: s (uniform sampling), V (held until the next sample), mm.
    motor : MotorConstants or Plant
        ``K_A``, ``K_B``, ``K_T``, ``R``, ``L``, ``G_r`` from the data sheets.
    method : {"armature", "first_order"}
        Keep the data-sheet inductance (default) or neglect it as Eq. (1) does.
    start, stop : float, optional
        Restrict the fit to ``start <= t <= stop``, s. The fit never starts before the first
        sample at which the table is seen moving (a full ``window`` of motion); by default it
        runs from there to the end.
    velocity_threshold : float
        Table speed that counts as motion, mm/s (raised automatically above the sensor's
        counts and noise over ``window``).
    window : float
        Duration over which speed is estimated for motion detection, s.

    Returns
    -------
    StepResponseFit

    Raises
    ------
    InvalidParameter
        Too short, NaN, mismatched lengths, non-monotonic or non-uniform time; no motion;
        a reversal or a stop inside the fitted part; a single voltage level; no step long
        enough for the steady state of Eq. (4).
    """
    if method not in ("armature", "first_order"):
        raise _invalid("method", repr(method), "'armature' or 'first_order'")
    mc = _motor(motor)
    velocity_threshold = _positive("velocity_threshold", velocity_threshold)
    window = _positive("window", window)
    t, u, y, dt = _arrays(time, voltage, position, min_samples=20)
    n_w = _window_samples(window, dt)
    q, sigma = _resolution(y), _noise_std(y)
    displacement = float(y[-1] - y[0])
    tol = max(3.0 * q, 8.0 * sigma, 1e-12)
    if abs(displacement) <= tol:
        raise _invalid("position", f"a net displacement of {displacement:.3g} mm",
                       f"a motion larger than {tol:.3g} mm", "no motion: the table does not move")
    s = 1 if displacement > 0 else -1
    thr = _motion_threshold(velocity_threshold, n_w, dt, q, sigma)
    speed = s * _trailing_slope(t, y, n_w)
    moving = np.nan_to_num(speed, nan=0.0) > thr
    if not moving.any():
        raise _invalid("position", f"a largest speed of {np.nanmax(speed):.3g} mm/s",
                       f"motion faster than {thr:.3g} mm/s over {window} s", "no motion")
    k0 = int(np.argmax(moving))
    if start is not None:
        k0 = max(k0, int(np.searchsorted(t, _finite("start", start), side="left")))
    k1 = len(t) if stop is None else int(np.searchsorted(t, _finite("stop", stop), side="right"))
    if k1 - k0 < 20:
        raise _invalid("time", f"{k1 - k0} samples in motion (t = {t[min(k0, len(t) - 1)]:.4g} .. "
                       f"{t[k1 - 1]:.4g} s)", "at least 20 samples of motion", "log too short")
    # no reversal: the position never falls back from its furthest point by more than the noise
    ys = s * y[k0:k1]
    back = np.maximum.accumulate(ys) - ys
    if np.any(back > tol):
        k = k0 + int(np.argmax(back > tol))
        raise _invalid("position", f"a reversal of {back.max() * 1e3:.3g} um at t = {t[k]:.4g} s",
                       "motion in one direction (no reversal inside a step)")
    # no stop: every full speed window inside the fitted part shows motion
    inner = np.arange(k0 + n_w - 1, k1)
    if inner.size and np.any(~moving[inner]):
        k = int(inner[np.argmax(~moving[inner])])
        raise _invalid("voltage", f"{u[k]:.4g} V, under which the table stops at t = {t[k]:.4g} s",
                       "steps that keep the table sliding (no stop inside a step)")
    tw, uw, yw = t[k0:k1], u[k0:k1], y[k0:k1]
    segs = _segments(uw)
    if len(segs) < 2:
        raise _invalid("voltage", f"a single level {uw[0]:.4g} V while moving",
                       "at least two distinct voltage levels while the table slides")
    inductance = mc.inductance if method == "armature" else 0.0
    model = _StepModel(uw, yw, dt, mc, inductance)

    # initial guess: D from steady states (last 40 % of each step), J from a grid of time constants
    us, ws = [], []
    for a, b in segs:
        a2 = a + int(0.6 * (b - a))
        if b - a2 >= 5:
            us.append(uw[a])
            ws.append(_line_slope(tw[a2:b], yw[a2:b]) / mc.screw_ratio)
    d0 = 0.1 * model.d_scale
    if len(set(us)) >= 2:
        slope = np.polyfit(us, ws, 1)[0]
        if slope != 0:
            d_guess = mc.torque_per_volt / slope - mc.electrical_damping
            if d_guess > 0:
                d0 = d_guess
    longest = max((b - a) for a, b in segs) * dt
    best = None
    for tau in np.geomspace(2 * dt, max(0.5 * longest, 4 * dt), 15):
        theta = np.array([math.log(tau * (mc.electrical_damping + d0)), d0 / model.d_scale])
        c = model.cost(theta)
        if best is None or c < best[0]:
            best = (c, theta)
    assert best is not None
    theta = model.fit(best[1])
    res, beta, fitted = model.project(theta)
    inertia, damping = model.unpack(theta)
    coulomb_fit = float(s * beta[0])  # beta[0]: the load torque, positive against forward motion

    # slowest time constant of the fitted model
    a_mat, _ = _continuous(inertia, damping, mc, inductance)
    eig = np.linalg.eigvals(a_mat[1:, 1:])
    tau_slow = 1.0 / float(np.min(np.abs(eig.real))) if np.all(np.abs(eig.real) > 0) else float("inf")

    steady_u, steady_w, tc_steps = [], [], []
    settle = int(math.ceil(6.0 * tau_slow / dt)) if math.isfinite(tau_slow) else len(t)
    min_tail = max(10, int(math.ceil(tau_slow / dt)) if math.isfinite(tau_slow) else 10)
    for a, b in segs:
        a_abs = k0 + a
        # the step began at the voltage change, which may lie before the fitted window
        first = a_abs
        while first > 0 and u[first - 1] == u[a_abs]:
            first -= 1
        ts = max(first + settle, k0)
        if k0 + b - ts >= min_tail:
            w_ss = _line_slope(t[ts:k0 + b], y[ts:k0 + b]) / mc.screw_ratio
            u_ss = float(u[a_abs])
            tc = (u_ss * mc.amplifier_gain - w_ss * mc.back_emf_constant) * mc.torque_constant / mc.resistance \
                - damping * w_ss
            steady_u.append(u_ss)
            steady_w.append(w_ss)
            tc_steps.append(s * tc)
    if not tc_steps:
        raise _invalid("voltage", f"steps of at most {longest:.4g} s",
                       f"at least one step longer than {(settle + min_tail) * dt:.4g} s (six time constants "
                       "and one more) to reach the steady state of Eq. (4)")
    speed_meas = np.diff(yw) / dt
    speed_model = np.diff(fitted) / dt
    quality = _fit_quality("table speed (first difference), mm/s", speed_meas, speed_model)
    denom = mc.back_emf_constant * mc.torque_constant + mc.resistance * damping
    return StepResponseFit(
        direction=s,
        inertia=inertia,
        damping=damping,
        coulomb=float(np.mean(tc_steps)),
        coulomb_steps=tuple(float(v) for v in tc_steps),
        steady_voltages=tuple(steady_u),
        steady_speeds=tuple(float(w) for w in steady_w),
        coulomb_fit=coulomb_fit,
        gain=mc.amplifier_gain * mc.torque_constant / denom if denom != 0 else float("inf"),
        pole=denom / (mc.resistance * inertia),
        method=method,
        window=(float(tw[0]), float(tw[-1])),
        quality=quality,
        position_rms=float(math.sqrt(float(res @ res) / len(res))),
    )


def _finite(name: str, value: float) -> float:
    ok = isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(value, bool)
    if not ok or not math.isfinite(float(value)):
        raise _invalid(name, repr(value), "a finite time in s")
    return float(value)
