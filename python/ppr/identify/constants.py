"""The data-sheet constants of Table 1 that identification takes as known."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..plant import Plant
from ._common import _invalid


@dataclass(frozen=True)
class MotorConstants:
    """The data-sheet constants of Table 1 that identification takes as known.

    Parameters
    ----------
    amplifier_gain : float
        ``K_A``, dimensionless, > 0.
    back_emf_constant : float
        ``K_B``, V/(rad/s), >= 0.
    torque_constant : float
        ``K_T``, N m/A, > 0.
    resistance : float
        ``R``, ohm, > 0.
    inductance : float
        ``L``, H, >= 0 (used by ``method="armature"`` of :func:`step_response`).
    screw_ratio : float
        ``G_r``, mm/rad, > 0.
    """

    amplifier_gain: float
    back_emf_constant: float
    torque_constant: float
    resistance: float
    inductance: float
    screw_ratio: float

    def __post_init__(self) -> None:
        for name, strict in (
            ("amplifier_gain", True), ("back_emf_constant", False), ("torque_constant", True),
            ("resistance", True), ("inductance", False), ("screw_ratio", True),
        ):
            value = getattr(self, name)
            ok = isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(value, bool)
            ok = ok and math.isfinite(float(value)) and (float(value) > 0 if strict else float(value) >= 0)
            if not ok:
                allowed = "a finite number > 0" if strict else "a finite number >= 0"
                raise _invalid(f"motor.{name}", repr(value), allowed)
            object.__setattr__(self, name, float(value))

    @classmethod
    def paper(cls) -> "MotorConstants":
        """Table 1: ``K_A`` 19.88, ``K_B`` 0.278 V/(rad/s), ``K_T`` 0.278 N m/A, ``R`` 0.53 ohm,
        ``L`` 1.1 mH, ``G_r = 4 / (2 pi)`` mm/rad."""
        return cls.from_plant(Plant.table1())

    @classmethod
    def from_plant(cls, plant: Plant) -> "MotorConstants":
        """The data-sheet constants of ``plant`` (its J, D and friction are not used)."""
        return cls(
            amplifier_gain=plant.amplifier_gain,
            back_emf_constant=plant.back_emf_constant,
            torque_constant=plant.torque_constant,
            resistance=plant.resistance,
            inductance=plant.inductance,
            screw_ratio=plant.screw_ratio,
        )

    @property
    def torque_per_volt(self) -> float:
        """``K_A K_T / R``: stalled motor torque per volt of command, N m/V."""
        return self.amplifier_gain * self.torque_constant / self.resistance

    @property
    def electrical_damping(self) -> float:
        """``K_B K_T / R``: back-EMF damping, N m/(rad/s)."""
        return self.back_emf_constant * self.torque_constant / self.resistance


def _motor(motor: MotorConstants | Plant) -> MotorConstants:
    if isinstance(motor, MotorConstants):
        return motor
    if isinstance(motor, Plant):
        return MotorConstants.from_plant(motor)
    raise _invalid("motor", type(motor).__name__, "a ppr.identify.MotorConstants or a ppr.Plant")
