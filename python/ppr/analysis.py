"""The paper's closed-form results (Secs. 2-3) for a plant."""

from __future__ import annotations

from dataclasses import dataclass

from ._core import (
    breakaway_voltage as _breakaway_voltage,
    p_loop as _p_loop,
    presliding_range as _presliding_range,
    steady_state_error_band as _steady_state_error_band,
    stick_time_constant as _stick_time_constant,
)
from .plant import Plant

__all__ = [
    "LoopModes",
    "p_loop",
    "steady_state_error_band",
    "presliding_range",
    "stick_time_constant",
    "breakaway_voltage",
]


@dataclass(frozen=True)
class LoopModes:
    """Natural frequency (Hz) and damping ratios of the P loop, forward and backward."""

    natural_frequency: float
    damping_forward: float
    damping_backward: float


def p_loop(plant: Plant, kp: float) -> LoopModes:
    """``omega_n`` (Hz) and ``zeta`` of the P loop, Eqs. (8)-(9), inductance and friction neglected.

    ``omega_n^2 = K_p K_A K_T G_r / (R J)``, ``2 zeta omega_n = (K_B K_T + R D) / (R J)``.
    Paper preset, ``kp = 1`` V/mm: 9.12 Hz, zeta 0.847 forward and 0.689 backward.
    """
    return LoopModes(*_p_loop(plant, kp))


def steady_state_error_band(plant: Plant, kp: float) -> tuple[float, float]:
    """``(e_n, e_p)`` in mm: where P control with gain ``kp`` (V/mm) can stall, Eq. (11).

    ``e_n = -T_sb R / (K_p K_A K_T)``, ``e_p = T_sf R / (K_p K_A K_T)``; the paper preset
    gives (-64.3, +42.2) um (Eq. 12).
    """
    return _steady_state_error_band(plant, kp)


def presliding_range(plant: Plant) -> tuple[float, float]:
    """Presliding displacement at breakaway, forward and backward, mm: Eq. (24) at ``u_m``.

    ``y_pd = K_A K_T G_r u_m / (R K_s) = G_r T_s / K_s``; the paper preset gives 3.89 / 5.40 um.
    Needs a model with contact stiffness (LuGre, ElastoPlastic).
    """
    return _presliding_range(plant)


def stick_time_constant(plant: Plant, ki: float) -> float:
    """``tau_e`` (s) of integral control in the stuck state, Eq. (27), mean ``K_s``.

    ``tau_e = R K_s / (K_i K_A K_T G_r)`` (the paper's ``pi / 2`` is ``1 / G_r``); 1.14 s for
    the paper preset with ``ki = 10`` V/(mm s).
    """
    return _stick_time_constant(plant, ki)


def breakaway_voltage(plant: Plant) -> tuple[float, float]:
    """``u_m = T_s R / (K_A K_T)``, V, forward and backward magnitudes (Eq. 5)."""
    return _breakaway_voltage(plant)
