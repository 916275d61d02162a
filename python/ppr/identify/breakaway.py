"""Eq. (5): ``u_m`` and ``T_s`` from the breakaway command of a slow voltage ramp."""

from __future__ import annotations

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
class BreakawayFit:
    """``u_m`` and ``T_s`` of one direction from a slow voltage ramp from rest (Eq. 5).

    Attributes
    ----------
    direction : int
        +1 forward, -1 backward.
    breakaway_voltage : float
        ``u_m``, magnitude of the command when the table starts moving, V.
    static_friction : float
        ``T_s = u_m K_A K_T / R``, magnitude, N m.
    time : float
        When the motion was detected, s.
    ramp_rate : float
        Slope of the voltage ramp before breakaway, V/s (magnitude).
    voltage_uncertainty : float
        ``ramp_rate * window``: how far the detection can lag the breakaway, V.
    threshold : float
        The table speed that counted as motion, mm/s.
    quality : FitQuality
        Straight-line fit of the voltage ramp up to breakaway, V.
    """

    direction: int
    breakaway_voltage: float
    static_friction: float
    time: float
    ramp_rate: float
    voltage_uncertainty: float
    threshold: float
    quality: FitQuality


def breakaway(
    time: Sequence[float] | np.ndarray,
    voltage: Sequence[float] | np.ndarray,
    position: Sequence[float] | np.ndarray,
    motor: MotorConstants | Plant,
    *,
    velocity_threshold: float = 0.05,
    window: float = 0.1,
) -> BreakawayFit:
    """``u_m`` and ``T_s = u_m K_A K_T / R`` (Eq. 5) from a slow voltage ramp from rest.

    Method: the table speed is the least-squares slope of the position over the trailing
    ``window``; the table "starts to move" at the first sample at which it exceeds the
    threshold (the paper's ``V_s`` of Sec. 3.2 by default, raised above the sensor's counts
    and noise), and ``u_m`` is the command applied just before. Presliding creep (a few um
    over the whole ramp) stays far below the threshold; the detection lags the breakaway by
    a fraction of ``window``, so ``u_m`` is high by at most ``ramp_rate * window``
    (:attr:`BreakawayFit.voltage_uncertainty`). Ramp slowly: a friction model or contact whose
    breakaway depends on the loading rate (Stribeck effect at the presliding speed) breaks
    away early under fast ramps.

    Parameters
    ----------
    time, voltage, position : array_like
        s, V, mm. The voltage rises in magnitude (one sign) from rest until the table moves.
    motor : MotorConstants or Plant
        Data-sheet constants.
    velocity_threshold : float
        Table speed that counts as motion, mm/s.
    window : float
        Speed-estimation window, s.

    Returns
    -------
    BreakawayFit

    Raises
    ------
    InvalidParameter
        Bad arrays (see :func:`step_response`), a zero voltage, a table moving at the start,
        no breakaway (no motion), motion against the command, a voltage that does not rise
        monotonically until breakaway, or breakaway within the first window (too short).
    """
    mc = _motor(motor)
    velocity_threshold = _positive("velocity_threshold", velocity_threshold)
    window = _positive("window", window)
    t, u, y, dt = _arrays(time, voltage, position, min_samples=20)
    n_w = _window_samples(window, dt)
    if len(t) < 3 * n_w:
        raise _invalid("time", f"{len(t)} samples", f"at least {3 * n_w} samples (three windows of "
                       f"{window} s)", "log too short")
    s = _direction_of(u, "voltage", "a voltage ramp")
    q, sigma = _resolution(y), _noise_std(y[: max(n_w * 2, 10)])
    thr = _motion_threshold(velocity_threshold, n_w, dt, q, sigma)
    speed = s * _trailing_slope(t, y, n_w)
    sp = np.nan_to_num(speed, nan=0.0)
    if sp[n_w - 1] > thr:
        raise _invalid("position", f"a speed of {sp[n_w - 1]:.3g} mm/s at t = {t[n_w - 1]:.4g} s",
                       f"at rest at the start (below {thr:.3g} mm/s): a ramp from rest")
    fast = sp > thr
    backwards = sp < -thr
    if not fast.any():
        if backwards.any():
            k = int(np.argmax(backwards))
            raise _invalid("position", f"motion against the command at t = {t[k]:.4g} s",
                           "motion in the direction of the voltage (no reversal)")
        raise _invalid("position", f"a largest speed of {np.max(sp):.3g} mm/s up to |u| = "
                       f"{np.max(s * u):.4g} V", f"a breakaway (speed above {thr:.3g} mm/s)",
                       "no motion: ramp the voltage higher")
    k_d = int(np.argmax(fast))
    if backwards[:k_d].any():
        k = int(np.argmax(backwards[:k_d]))
        raise _invalid("position", f"motion against the command at t = {t[k]:.4g} s",
                       "motion in the direction of the voltage (no reversal)")
    if k_d < 2 * n_w:
        raise _invalid("time", f"a breakaway at t = {t[k_d]:.4g} s",
                       f"a ramp lasting at least two windows ({2 * window} s) before breakaway",
                       "log too short or ramp too fast")
    su = s * u[:k_d]
    drops = np.diff(su) < -1e-9 * max(float(np.max(np.abs(su))), 1e-12)
    if drops.any():
        k = int(np.argmax(drops)) + 1
        raise _invalid("voltage", f"a fall to {u[k]:.4g} V at t = {t[k]:.4g} s",
                       "a ramp rising in magnitude until breakaway")
    u_m = float(s * u[k_d - 1])
    coeffs = np.polyfit(t[:k_d], su, 1)
    rate = abs(float(coeffs[0]))
    return BreakawayFit(
        direction=s,
        breakaway_voltage=u_m,
        static_friction=u_m * mc.torque_per_volt,
        time=float(t[k_d]),
        ramp_rate=rate,
        voltage_uncertainty=rate * n_w * dt,
        threshold=thr,
        quality=_fit_quality("voltage ramp before breakaway, V", su, np.polyval(coeffs, t[:k_d])),
    )
