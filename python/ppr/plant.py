"""The plant of Fig. 2(b): voltage amplifier, DC motor and ball screw, and the position sensor."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import ClassVar

from . import _core
from .friction import FrictionModel, LuGre

__all__ = ["Plant", "Sensor"]


@dataclass(frozen=True)
class Sensor:
    """The position sensor.

    Parameters
    ----------
    resolution : float
        Quantisation step, mm (the paper's inductive sensor: 1e-3 mm); 0 means exact.
    noise_std : float
        Standard deviation of Gaussian noise added before quantisation, mm; seeded by the
        ``seed`` of :func:`ppr.simulate`.
    """

    resolution: float = 1e-3
    noise_std: float = 0.0

    _kind: ClassVar[str] = "sensor"

    def __post_init__(self) -> None:
        _core.validate_sensor(self)

    @classmethod
    def paper(cls) -> "Sensor":
        """The 1 um inductive displacement sensor (IDS) of Sec. 2, without noise."""
        return cls(resolution=1e-3, noise_std=0.0)


@dataclass(frozen=True)
class Plant:
    """DC motor, amplifier and ball screw with all inertia on the motor shaft (Table 1).

    ``L di/dt = K_A u - R i - K_B omega`` (``inductance = 0``: algebraic current
    ``i = (K_A u - K_B omega) / R``); ``J domega/dt = K_T i - D(omega) omega - T_f``;
    table position ``y = G_r theta`` in mm. ``D`` is ``damping_forward`` when ``omega > 0``.

    Parameters
    ----------
    inertia : float
        ``J``, N m s^2, > 0.
    damping_forward, damping_backward : float
        ``D``, N m/(rad/s), >= 0.
    screw_ratio : float
        ``G_r``, mm/rad, > 0 (lead 4 mm: ``4 / (2 pi)``).
    amplifier_gain : float
        ``K_A``, dimensionless, > 0.
    back_emf_constant : float
        ``K_B``, V/(rad/s), >= 0.
    torque_constant : float
        ``K_T``, N m/A, > 0.
    inductance : float
        ``L``, H, >= 0.
    resistance : float
        ``R``, ohm, > 0.
    friction : LuGre, ElastoPlastic, Coulomb, StictionSpring, GMS or None
        The friction load ``T_f``; None switches friction off.
    sensor : Sensor
        The position sensor.
    voltage_limit : float or None
        ``|u| <= voltage_limit`` V on the command; None for no limit.
    """

    inertia: float
    damping_forward: float
    damping_backward: float
    screw_ratio: float
    amplifier_gain: float
    back_emf_constant: float
    torque_constant: float
    inductance: float
    resistance: float
    friction: FrictionModel | None = None
    sensor: Sensor = field(default_factory=Sensor)
    voltage_limit: float | None = None

    _kind: ClassVar[str] = "plant"

    def __post_init__(self) -> None:
        _core.validate_plant(self)

    @classmethod
    def paper(cls) -> "Plant":
        """The paper preset: Table 1's motor, amplifier and screw, the 1 um sensor, and the
        friction model and parameters under which the most of the paper's claims C1-C7 hold
        (:data:`ppr.fidelity.families.PRESET`, chosen by the robust scoring of
        ``ppr reproduce``); :meth:`table1` when none is recorded."""
        from .fidelity.families import preset_friction

        friction = preset_friction()
        plant = cls.table1()
        return plant if friction is None else dataclasses.replace(plant, friction=friction)

    @classmethod
    def table1(cls) -> "Plant":
        """Table 1 exactly, the :meth:`ppr.LuGre.paper` friction and the 1 um sensor."""
        return cls(
            inertia=2.02e-3,
            damping_forward=50.46e-3,
            damping_backward=13.85e-3,
            screw_ratio=4.0 / (2.0 * math.pi),
            amplifier_gain=19.88,
            back_emf_constant=0.278,
            torque_constant=0.278,
            inductance=1.1e-3,
            resistance=0.53,
            friction=LuGre.paper(),
            sensor=Sensor.paper(),
            voltage_limit=None,
        )
