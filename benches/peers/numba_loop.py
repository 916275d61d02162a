"""Peer (c): the W1 closed loop as a numba ``@njit`` fixed-step loop, ``prange`` over W2 trials.

What a performance-minded user writes in numba: the same L-stable ROS2 Rosenbrock scheme as
ppr (``W = I - gamma h J``, ``W k1 = f(x)``, ``W k2 = f(x + h k1) - 2 k1``,
``x' = x + h (3 k1 + k2) / 2``, ``gamma = 1 + 1/sqrt(2)``, bristle state clamped onto
``[-T_sb/K_sb, T_sf/K_sf]`` after each stage), 10 us sub-steps, one hand-written 4x4 LU
with partial pivoting per sub-step (two solves), scratch arrays allocated once per run.
``lapack=True`` swaps the hand-written solve for two ``np.linalg.solve`` calls per sub-step
(LAPACK ``gesv`` through numba), to show what that costs.

ppr's sub-step refinement (splitting a step whose error estimate is large) is not written
here: it never fires on the paper contact at 10 us (ppr reports ``refinements = 0``).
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

GAMMA = 1.0 + 1.0 / math.sqrt(2.0)

metrics_nb = njit(step_metrics)


@njit(inline="always")
def _rate_and_jacobian(p, x, u, f, jac, want_jacobian):
    """``f = dx/dt`` at ``x`` under ``u``; with ``want_jacobian`` also ``jac = df/dx``."""
    i, omega, z = x[0], x[2], x[3]
    # LuGre
    if omega >= 0.0:
        tc, ts = p[P_TCF], p[P_TSF]
    else:
        tc, ts = p[P_TCB], p[P_TSB]
    sigma0 = p[P_KSF] if z >= 0.0 else p[P_KSB]
    inv_vs = 1.0 / p[P_VS]
    s = omega * inv_vs
    drop = (ts - tc) * math.exp(-s * s)
    g = tc + drop
    dg = -2.0 * s * inv_vs * drop
    abs_v = abs(omega)
    sign_v = 1.0 if omega > 0.0 else (-1.0 if omega < 0.0 else 0.0)
    zr = omega - sigma0 * abs_v * z / g
    torque = sigma0 * z + p[P_S1] * zr + p[P_S2] * omega
    damping = p[P_DF] if omega > 0.0 else p[P_DB]
    inv_l = 1.0 / p[P_L]
    inv_j = 1.0 / p[P_J]
    f[0] = (p[P_KA] * u - p[P_R] * i - p[P_KB] * omega) * inv_l
    f[1] = omega
    f[2] = (p[P_KT] * i - damping * omega - torque) * inv_j
    f[3] = zr
    if want_jacobian:
        zr_w = 1.0 - sigma0 * z * (sign_v * g - abs_v * dg) / (g * g)
        zr_z = -sigma0 * abs_v / g
        jac[:, :] = 0.0
        jac[0, 0] = -p[P_R] * inv_l
        jac[0, 2] = -p[P_KB] * inv_l
        jac[1, 2] = 1.0
        jac[2, 0] = p[P_KT] * inv_j
        jac[2, 2] = (-damping - (p[P_S1] * zr_w + p[P_S2])) * inv_j
        jac[2, 3] = -(sigma0 + p[P_S1] * zr_z) * inv_j
        jac[3, 2] = zr_w
        jac[3, 3] = zr_z


@njit(inline="always")
def _lu_factor(a, piv):
    """In-place LU of the 4x4 ``a`` with partial pivoting (row ``k`` swapped with ``piv[k]``)."""
    n = 4
    for k in range(n):
        m = k
        big = abs(a[k, k])
        for r in range(k + 1, n):
            if abs(a[r, k]) > big:
                big = abs(a[r, k])
                m = r
        piv[k] = m
        if m != k:
            for c in range(n):
                a[k, c], a[m, c] = a[m, c], a[k, c]
        inv = 1.0 / a[k, k]
        for r in range(k + 1, n):
            a[r, k] *= inv
            for c in range(k + 1, n):
                a[r, c] -= a[r, k] * a[k, c]


@njit(inline="always")
def _lu_solve(a, piv, b):
    """Solves ``A x = b`` in place with the factors of :func:`_lu_factor`."""
    n = 4
    for k in range(n):
        m = piv[k]
        if m != k:
            b[k], b[m] = b[m], b[k]
    for r in range(1, n):
        for c in range(r):
            b[r] -= a[r, c] * b[c]
    for r in range(n - 1, -1, -1):
        for c in range(r + 1, n):
            b[r] -= a[r, c] * b[c]
        b[r] /= a[r, r]


@njit
def _advance(p, x, u, h, substeps, lapack, w, piv, f, k1, x1):
    """``substeps`` ROS2 sub-steps of ``h`` from ``x`` (in place) under held ``u``."""
    low = -p[P_TSB] / p[P_KSB]
    high = p[P_TSF] / p[P_KSF]
    gh = GAMMA * h
    for _ in range(substeps):
        _rate_and_jacobian(p, x, u, f, w, True)
        for r in range(4):
            for c in range(4):
                w[r, c] = (1.0 if r == c else 0.0) - gh * w[r, c]
        if lapack:
            k1[:] = np.linalg.solve(w, f)
        else:
            _lu_factor(w, piv)
            k1[:] = f
            _lu_solve(w, piv, k1)
        for j in range(4):
            x1[j] = x[j] + h * k1[j]
        x1[3] = min(max(x1[3], low), high)
        _rate_and_jacobian(p, x1, u, f, w, False)  # w keeps W (or its LU factors)
        for j in range(4):
            f[j] -= 2.0 * k1[j]
        if lapack:
            f[:] = np.linalg.solve(w, f)
        else:
            _lu_solve(w, piv, f)
        for j in range(4):
            x[j] += h * (1.5 * k1[j] + 0.5 * f[j])
        x[3] = min(max(x[3], low), high)


_quantise = njit(model.quantise)
_ppr_sample = njit(model.ppr_sample)


@njit
def closed_loop(p, intervals, substeps, h, period, replay, lapack):
    """One run from rest: ``(position, measured, control, region)`` at the ``N + 1`` samples.

    With a non-empty ``replay`` the voltage of sample ``k`` is ``replay[k]`` (open loop, the
    PPR controller still runs for its regions); otherwise PPR's output.
    """
    n = intervals + 1
    position = np.empty(n)
    measured = np.empty(n)
    control = np.empty(n)
    region = np.empty(n, dtype=np.int8)
    x = np.zeros(4)
    w = np.empty((4, 4))
    piv = np.empty(4, dtype=np.int64)
    f = np.empty(4)
    k1 = np.empty(4)
    x1 = np.empty(4)
    rate = 1.0 / period
    previous = 0.0
    ramp = 0.0
    for k in range(n):
        y = p[P_GR] * x[1]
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
            _advance(p, x, u, h, substeps, lapack, w, piv, f, k1, x1)
    return position, measured, control, region


@njit
def w1_metrics(p, intervals, substeps, h, period, tolerance, lapack):
    """Closed-loop run and its metrics row (``model.METRICS``)."""
    position, _, _, region = closed_loop(p, intervals, substeps, h, period, np.empty(0), lapack)
    out = np.empty(13)
    metrics_nb(period, p[P_REF], position, region, tolerance, out)
    return out


@njit(parallel=True)
def monte_carlo(params, intervals, substeps, h, period, tolerance):
    """W2: one closed-loop run per row of ``params``, ``prange`` over trials; metrics rows."""
    trials = params.shape[0]
    out = np.empty((trials, 13))
    for t in prange(trials):
        out[t, :] = w1_metrics(params[t], intervals, substeps, h, period, tolerance, False)
    return out
