"""Friction models of the load torque ``T_f`` (Fig. 1 and Fig. 2(b) of the paper).

Every level is direction-dependent: ``*_forward`` applies for positive speed (or bristle
deflection), ``*_backward`` for negative. Levels are magnitudes in N m, stiffness in N m/rad,
speeds in rad/s at the motor shaft.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, Union

from . import _core

__all__ = ["LuGre", "ElastoPlastic", "Coulomb", "FrictionModel"]

_PAPER_INERTIA = 2.02e-3
_PAPER_STIFFNESS = (72.0, 79.0)


def _critical_bristle_damping() -> float:
    return 2.0 * math.sqrt(0.5 * sum(_PAPER_STIFFNESS) * _PAPER_INERTIA)


@dataclass(frozen=True)
class LuGre:
    """LuGre friction (Canudas de Wit, Olsson, Astrom, Lischinsky 1995).

    ``sigma0 = stiffness_forward`` if ``z >= 0`` else ``stiffness_backward``;
    ``g(v) = Tc + (Ts - Tc) exp(-(v / stribeck_velocity)**2)`` with ``Tc``, ``Ts`` from the
    side of ``sign(v)``; ``dz/dt = v - sigma0 |v| z / g(v)``;
    ``T_f = sigma0 z + sigma1 dz/dt + sigma2 v`` with ``v = omega`` (rad/s).

    Parameters
    ----------
    stiffness_forward, stiffness_backward : float
        ``sigma0`` = ``K_s`` (Table 1), N m/rad, in (0, 1e5].
    coulomb_forward, coulomb_backward : float
        ``T_c`` magnitudes, N m, > 0.
    static_forward, static_backward : float
        ``T_s`` magnitudes, N m, >= the Coulomb level on the same side.
    stribeck_velocity : float
        ``v_s``, rad/s, > 0.
    bristle_damping : float
        ``sigma1``, N m s/rad, >= 0.
    viscous : float
        ``sigma2``, N m s/rad, >= 0.

    Notes
    -----
    :meth:`paper` takes stiffness 72 / 79 N m/rad (Table 1's ``K_s``), Coulomb 0.20 / 0.41 and
    static 0.44 / 0.67 N m (Table 1). The paper gives no Stribeck velocity: 5e-3 rad/s
    (3.2 um/s at the table) puts the Stribeck drop below the slowest sliding of Fig. 12's
    2 um/s ramp. ``bristle_damping = 2 sqrt(mean K_s * J) = 0.781`` N m s/rad makes the
    presliding oscillation of the inertia on the contact spring critically damped.
    ``viscous = 0`` because the plant's ``D`` already is the viscous term.
    """

    stiffness_forward: float
    stiffness_backward: float
    coulomb_forward: float
    coulomb_backward: float
    static_forward: float
    static_backward: float
    stribeck_velocity: float
    bristle_damping: float
    viscous: float = 0.0

    _kind: ClassVar[str] = "lugre"

    def __post_init__(self) -> None:
        _core.validate_friction(self)

    @classmethod
    def paper(cls) -> "LuGre":
        """The preset described in the class notes."""
        return cls(
            stiffness_forward=_PAPER_STIFFNESS[0],
            stiffness_backward=_PAPER_STIFFNESS[1],
            coulomb_forward=0.20,
            coulomb_backward=0.41,
            static_forward=0.44,
            static_backward=0.67,
            stribeck_velocity=5e-3,
            bristle_damping=_critical_bristle_damping(),
            viscous=0.0,
        )


@dataclass(frozen=True)
class ElastoPlastic:
    """Elasto-plastic friction (Dupont, Hayward, Armstrong, Altpeter 2002): true stiction.

    Below the breakaway deflection ``z_ba = breakaway_ratio * z_ss(v)`` the contact is a linear
    spring (``dz/dt = v``: no drift under a constant force below breakaway); between ``z_ba``
    and ``z_ss(v) = g(v) / sigma0`` it yields smoothly (Dupont's sine transition); beyond, it
    slides. ``dz/dt = v (1 - alpha(z, v) z / z_ss(v))``, ``T_f = sigma0 z + sigma1 dz/dt +
    sigma2 v``; ``alpha = 0`` while unloading (``z`` and ``v`` of opposite signs).

    Parameters are those of :class:`LuGre` (same units and ranges) plus
    ``breakaway_ratio`` = ``z_ba / z_ss`` in (0, 1). :meth:`paper` uses the LuGre preset's
    values and 0.98: the paper's contact is a linear spring up to breakaway (Eq. 22,
    Fig. 12), and a 2 % yield zone keeps Dupont's smooth transition. Under a slow torque
    ramp the axis then breaks away within 2 % of ``T_s`` after the presliding of Eq. (24),
    3.89 / 5.40 um.
    """

    stiffness_forward: float
    stiffness_backward: float
    coulomb_forward: float
    coulomb_backward: float
    static_forward: float
    static_backward: float
    stribeck_velocity: float
    bristle_damping: float
    viscous: float = 0.0
    breakaway_ratio: float = 0.98

    _kind: ClassVar[str] = "elastoplastic"

    def __post_init__(self) -> None:
        _core.validate_friction(self)

    @classmethod
    def paper(cls) -> "ElastoPlastic":
        """Table 1's stiffness and levels with the LuGre preset's dynamics, elastic to 98 %."""
        lugre = LuGre.paper()
        return cls(
            stiffness_forward=lugre.stiffness_forward,
            stiffness_backward=lugre.stiffness_backward,
            coulomb_forward=lugre.coulomb_forward,
            coulomb_backward=lugre.coulomb_backward,
            static_forward=lugre.static_forward,
            static_backward=lugre.static_backward,
            stribeck_velocity=lugre.stribeck_velocity,
            bristle_damping=lugre.bristle_damping,
            viscous=lugre.viscous,
            breakaway_ratio=0.98,
        )


@dataclass(frozen=True)
class Coulomb:
    """Static + Coulomb friction, the discontinuous model of Fig. 1.

    At rest the axis sticks while the applied motor torque ``|K_T i| <= T_s`` (side of the
    torque); in slip the friction is ``T_c sign(omega)``. A zero crossing of the speed sticks
    the axis; slip resumes only when the torque exceeds ``T_s >= T_c``, so the switch has
    hysteresis and never chatters.

    Parameters
    ----------
    coulomb_forward, coulomb_backward : float
        ``T_c`` magnitudes, N m, >= 0.
    static_forward, static_backward : float
        ``T_s`` magnitudes, N m, >= the Coulomb level on the same side.
    """

    coulomb_forward: float
    coulomb_backward: float
    static_forward: float
    static_backward: float

    _kind: ClassVar[str] = "coulomb"

    def __post_init__(self) -> None:
        _core.validate_friction(self)

    @classmethod
    def paper(cls) -> "Coulomb":
        """Table 1: ``T_c`` = 0.20 / 0.41 N m, ``T_s`` = 0.44 / 0.67 N m."""
        return cls(
            coulomb_forward=0.20,
            coulomb_backward=0.41,
            static_forward=0.44,
            static_backward=0.67,
        )


FrictionModel = Union[LuGre, ElastoPlastic, Coulomb]
