"""Peer (b): the W1 closed loop through ``scipy.integrate.solve_ivp`` (LSODA).

The plant ODE (``model`` docstring) is integrated over each sample interval ``[k T, (k+1) T]``
under the held voltage, restarted at every sample from the state at its end, with the
analytic Jacobian, ``rtol = 1e-8`` and per-state absolute tolerances ``ATOL``. No projection
of the bristle state: the exact solution stays in its invariant interval by itself. The
right-hand side is plain Python on floats (faster than numpy for four scalars).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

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
    ppr_sample,
    quantise,
    step_metrics,
)

RTOL = 1e-8
#: Absolute tolerances of ``[i (A), theta (rad), omega (rad/s), z (rad)]``: far below the
#: states' scales (about 1 A, 0.3 rad, 1 rad/s, 8e-3 rad), so ``rtol`` governs; 1e-12 rad of
#: ``theta`` is 6e-10 um at the table.
ATOL = (1e-10, 1e-12, 1e-10, 1e-13)


class Plant:
    """The ODE of one parameter vector, as ``solve_ivp`` callbacks."""

    def __init__(self, p: np.ndarray) -> None:
        self.p = [float(v) for v in p]

    def rate(self, _t: float, x: np.ndarray, u: float) -> list[float]:
        """``dx/dt``."""
        p = self.p
        i, omega, z = float(x[0]), float(x[2]), float(x[3])
        tc, ts = (p[P_TCF], p[P_TSF]) if omega >= 0.0 else (p[P_TCB], p[P_TSB])
        sigma0 = p[P_KSF] if z >= 0.0 else p[P_KSB]
        s = omega / p[P_VS]
        g = tc + (ts - tc) * math.exp(-s * s)
        zr = omega - sigma0 * abs(omega) * z / g
        torque = sigma0 * z + p[P_S1] * zr + p[P_S2] * omega
        damping = p[P_DF] if omega > 0.0 else p[P_DB]
        return [
            (p[P_KA] * u - p[P_R] * i - p[P_KB] * omega) / p[P_L],
            omega,
            (p[P_KT] * i - damping * omega - torque) / p[P_J],
            zr,
        ]

    def jacobian(self, _t: float, x: np.ndarray, _u: float) -> np.ndarray:
        """``d(dx/dt)/dx``."""
        p = self.p
        omega, z = float(x[2]), float(x[3])
        tc, ts = (p[P_TCF], p[P_TSF]) if omega >= 0.0 else (p[P_TCB], p[P_TSB])
        sigma0 = p[P_KSF] if z >= 0.0 else p[P_KSB]
        s = omega / p[P_VS]
        drop = (ts - tc) * math.exp(-s * s)
        g = tc + drop
        dg = -2.0 * s / p[P_VS] * drop
        sign_v = math.copysign(1.0, omega) if omega != 0.0 else 0.0
        zr_w = 1.0 - sigma0 * z * (sign_v * g - abs(omega) * dg) / (g * g)
        zr_z = -sigma0 * abs(omega) / g
        damping = p[P_DF] if omega > 0.0 else p[P_DB]
        j = p[P_J]
        return np.array([
            [-p[P_R] / p[P_L], 0.0, -p[P_KB] / p[P_L], 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [p[P_KT] / j, 0.0, (-damping - p[P_S1] * zr_w - p[P_S2]) / j,
             -(sigma0 + p[P_S1] * zr_z) / j],
            [0.0, 0.0, zr_w, zr_z],
        ])


def closed_loop(p: np.ndarray, intervals: int, period: float, replay: np.ndarray | None = None,
                rtol: float = RTOL, atol_scale: float = 1.0, method: str = "LSODA",
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """One run from rest: ``(position, measured, control, region)`` at the ``N + 1`` samples.

    ``replay``: voltages per sample to apply instead of PPR's (open loop; the regions are
    still PPR's reading of the measurement). ``rtol`` and ``atol_scale * ATOL`` are the
    tolerances of ``method`` (any ``solve_ivp`` method; the implicit ones get the analytic
    Jacobian).
    """
    atol = [a * atol_scale for a in ATOL]
    plant = Plant(p)
    options = {"jac": plant.jacobian} if method in ("LSODA", "Radau", "BDF") else {}
    n = intervals + 1
    position = np.empty(n)
    measured = np.empty(n)
    control = np.empty(n)
    region = np.empty(n, dtype=np.int8)
    x = np.zeros(4)
    rate = 1.0 / period
    previous = 0.0
    ramp = 0.0
    for k in range(n):
        y = float(p[P_GR]) * float(x[1])
        ym = float(quantise(y, float(p[P_RES])))
        speed = 0.0 if k == 0 else (ym - previous) * rate
        previous = ym
        u, g, ramp = ppr_sample(p, ym, speed, ramp)
        if replay is not None:
            u = float(replay[k])
        position[k], measured[k], control[k], region[k] = y, ym, u, g
        if k < intervals:
            sol = solve_ivp(plant.rate, (k * period, (k + 1) * period), x, method=method,
                            rtol=rtol, atol=atol, args=(float(u),), **options)
            if not sol.success:
                raise RuntimeError(f"{method} failed at sample {k}: {sol.message}")
            x = sol.y[:, -1]
    return position, measured, control, region


def w1_metrics(p: np.ndarray, intervals: int, period: float, tolerance: float) -> np.ndarray:
    """Closed-loop run and its metrics row (``model.METRICS``)."""
    position, _, _, region = closed_loop(p, intervals, period)
    out = np.empty(13)
    step_metrics(period, float(p[P_REF]), position, region, tolerance, out)
    return out
