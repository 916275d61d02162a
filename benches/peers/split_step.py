"""Peer (d): the W1 closed loop as a numba ``@njit`` split-step loop, ``prange`` over W2 trials.

The yardstick of issue 12: what a user who knows the plant writes in numba the simple way.
Each sub-step ``h`` under the held voltage ``u`` (state ``i, theta, omega, z``):

1. velocity predictor ``w_m = omega + h/2 a``, ``a`` the previous sub-step's mean
   acceleration (0 at the start of a run);
2. armature current: the exact exponential solution of ``L di/dt = K_A u - R i - K_B w_m``
   for frozen ``w_m``, and its exact mean over the sub-step for the torque;
3. LuGre bristle state: the exact exponential relaxation of ``dz/dt = v - sigma0 |v| z / g(v)``
   for frozen ``v = w_m`` (one Stribeck exponential per sub-step), split at the zero
   crossing of ``z`` where ``sigma0`` changes side; the mean friction over the sub-step is the
   trapezoid of ``sigma0(z) z`` (over each piece of a split sub-step) plus
   ``sigma1 (z_new - z) / h`` plus ``sigma2 w_m``;
4. mechanics: ``omega += h/J (K_T i_mean - D(w_m) w_m - T_f_mean)``, ``theta`` by the
   trapezoid rule.

Second order; explicit in the mechanics, so stable only while ``h sqrt(K_s/J)`` is well
below 2 (0.002 for the paper contact at 10 us). The exact relaxation keeps ``z`` inside its
invariant interval by itself (no clamp). The sensor, the PPR state machine and the metrics
are the same functions as the ROS2 peer's (``model``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from . import model
from .model import (
    P_DB,
    P_DF,
    P_GR,
    P_J,
    P_KA,
    P_KB,
    P_KSB,
    P_KSF,
    P_KT,
    P_L,
    P_R,
    P_REF,
    P_RES,
    P_S1,
    P_S2,
    P_TCB,
    P_TCF,
    P_TSB,
    P_TSF,
    P_VS,
    step_metrics,
)

metrics_nb = njit(step_metrics)
_quantise = njit(model.quantise)
_ppr_sample = njit(model.ppr_sample)


@njit(inline="always")
def _bristle(z, v, g, ksf, ksb, h):
    """``(z_new, mean of sigma0(z) z)`` after ``h`` of ``dz/dt = v - sigma0(z) |v| z / g`` at
    frozen ``v``: exact exponential relaxation, split where ``z`` crosses zero; the mean by
    the trapezoid rule on each piece."""
    forward = z >= 0.0
    s0 = ksf if forward else ksb
    if v == 0.0:
        return z, s0 * z
    rate = s0 * abs(v) / g
    target = math.copysign(g / s0, v)
    z1 = target + (z - target) * math.exp(-rate * h)
    if (z1 >= 0.0) == forward:
        return z1, 0.5 * s0 * (z + z1)
    # z reaches 0 at t0 (target + (z - target) e^(-rate t0) = 0), then relaxes from 0 on the
    # other side's stiffness for h - t0
    t0 = min(math.log1p(-z / target) / rate, h)
    s1 = ksb if forward else ksf
    rate1 = s1 * abs(v) / g
    z1 = -math.copysign(g / s1, v) * math.expm1(-rate1 * (h - t0))
    return z1, 0.5 * (t0 * s0 * z + (h - t0) * s1 * z1) / h


@njit
def _advance(p, state, u, h, substeps):
    """``substeps`` split sub-steps of ``h`` from ``state = [i, theta, omega, z, a]`` (in
    place) under held ``u``."""
    i, theta, omega, z, acc = state[0], state[1], state[2], state[3], state[4]
    ka, kb, kt, r = p[P_KA], p[P_KB], p[P_KT], p[P_R]
    ksf, ksb, s1, s2 = p[P_KSF], p[P_KSB], p[P_S1], p[P_S2]
    tcf, tcb, tsf, tsb = p[P_TCF], p[P_TCB], p[P_TSF], p[P_TSB]
    df, db = p[P_DF], p[P_DB]
    inv_vs, inv_r, inv_h = 1.0 / p[P_VS], 1.0 / r, 1.0 / h
    inv_j, half_h = 1.0 / p[P_J], 0.5 * h
    decay = math.exp(-h * r / p[P_L])  # current: i - i_inf decays by this per sub-step
    mean = -math.expm1(-h * r / p[P_L]) * p[P_L] / (r * h)  # its mean over the sub-step
    drive = ka * u
    for _ in range(substeps):
        wm = omega + half_h * acc
        target = (drive - kb * wm) * inv_r
        i_mean = target + (i - target) * mean
        i = target + (i - target) * decay
        if wm >= 0.0:
            tc, ts = tcf, tsf
        else:
            tc, ts = tcb, tsb
        x = wm * inv_vs
        g = tc + (ts - tc) * math.exp(-x * x)
        z_new, spring = _bristle(z, wm, g, ksf, ksb, h)
        friction = spring + s1 * (z_new - z) * inv_h + s2 * wm
        z = z_new
        damping = df if wm > 0.0 else db
        acc = (kt * i_mean - damping * wm - friction) * inv_j
        omega_new = omega + h * acc
        theta += half_h * (omega + omega_new)
        omega = omega_new
    state[0], state[1], state[2], state[3], state[4] = i, theta, omega, z, acc


@njit
def closed_loop(p, intervals, substeps, h, period, replay):
    """One run from rest: ``(position, measured, control, region)`` at the ``N + 1`` samples.

    With a non-empty ``replay`` the voltage of sample ``k`` is ``replay[k]`` (open loop, the
    PPR controller still runs for its regions); otherwise PPR's output.
    """
    n = intervals + 1
    position = np.empty(n)
    measured = np.empty(n)
    control = np.empty(n)
    region = np.empty(n, dtype=np.int8)
    state = np.zeros(5)
    rate = 1.0 / period
    previous = 0.0
    ramp = 0.0
    for k in range(n):
        y = p[P_GR] * state[1]
        ym = _quantise(y, p[P_RES])
        speed = 0.0 if k == 0 else (ym - previous) * rate
        previous = ym
        u, g, ramp = _ppr_sample(p, ym, speed, ramp)
        if replay.shape[0] > 0:
            u = replay[k]
        position[k] = y
        measured[k] = ym
        control[k] = u
        region[k] = g
        if k < intervals:
            _advance(p, state, u, h, substeps)
    return position, measured, control, region


@njit
def w1_metrics(p, intervals, substeps, h, period, tolerance):
    """Closed-loop run and its metrics row (``model.METRICS``)."""
    position, _, _, region = closed_loop(p, intervals, substeps, h, period, np.empty(0))
    out = np.empty(13)
    metrics_nb(period, p[P_REF], position, region, tolerance, out)
    return out


@njit(parallel=True)
def monte_carlo(params, intervals, substeps, h, period, tolerance):
    """W2: one closed-loop run per row of ``params``, ``prange`` over trials; metrics rows."""
    trials = params.shape[0]
    out = np.empty((trials, 13))
    for t in prange(trials):
        out[t, :] = w1_metrics(params[t], intervals, substeps, h, period, tolerance)
    return out
