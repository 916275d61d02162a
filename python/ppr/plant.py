"""The plant of Fig. 2(b): voltage amplifier, DC motor and ball screw, and the position sensor."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Union

from ._core import validate_plant as _validate_plant, validate_sensor as _validate_sensor
from .numeric_fields import checked
from .parameter_description import described
from .friction import FrictionModel, LuGre
from .parameter_toml import read_file, write_file

if TYPE_CHECKING:  # pragma: no cover
    import os

__all__ = ["Plant", "Sensor"]


@described("sensor")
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
    time_constant : float
        ``tau_s``, s, >= 0: the sensor's first-order lag (bandwidth ``1 / (2 pi tau_s)`` Hz),
        ``tau_s dy_s/dt = G_r theta - y_s``; the noise and the quantisation act on ``y_s``, the
        recorded ``position`` stays the table's. 0 (default) is none, bit-identical to a sensor
        without it. It runs on ``stepper="adaptive"`` (the default ``"auto"``) with LuGre,
        elasto-plastic, GMS or no friction; the other steppers and models refuse it naming this
        field.
    """

    resolution: float = 1e-3
    noise_std: float = 0.0
    time_constant: float = 0.0

    def __post_init__(self) -> None:
        checked(self, _validate_sensor)

    @classmethod
    def paper(cls) -> "Sensor":
        """The 1 um inductive displacement sensor (IDS) of Sec. 2, without noise."""
        return cls(resolution=1e-3, noise_std=0.0)


@described("plant")
@dataclass(frozen=True)
class Plant:
    """DC motor, amplifier and ball screw with all inertia on the motor shaft (Table 1).

    ``L di/dt = K_A u - R i - K_B omega`` (``inductance = 0``: algebraic current
    ``i = (K_A u - K_B omega) / R``); ``J domega/dt = K_T i + T_r(theta) - D(omega) omega - T_f``
    (``T_r`` the torque ripple, 0 by default);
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
        ``|u| <= voltage_limit`` V on the command; None for no limit. The cure for a run
        that raises :class:`ppr.SimulationDiverged` with large gains: a physical limit (the
        amplifier's, e.g. 10 V) keeps the plant's state bounded.
    command_resolution : float
        D/A resolution of the command, V, >= 0: the voltage held over each sample is the
        controller's output rounded to the nearest multiple of it (half away from zero), before
        ``voltage_limit``; the same for every controller (built-in, Python, :class:`ppr.Axis`).
        0 (default) is exact.
    ripple_amplitude : float
        ``A``, N m, finite: the motor's torque ripple (cogging)
        ``T_r(theta) = A sin(2 pi theta / p + phi)`` added to the motor torque ``K_T i``.
        0 (default) is none, bit-identical to a plant without it. Every stepper runs it but
        ``stepper="exact"`` (piecewise-affine modes only), which refuses it naming this field.
    ripple_period : float
        ``p``, rad of motor angle, > 0: the ripple's period, the motor's slot period
        ``2 pi / slots`` (default ``2 pi / 24``, a 24-slot motor).
    ripple_phase : float
        ``phi``, rad, finite: the ripple's phase at ``theta = 0``.
    amplifier_time_constant : float
        ``tau_a``, s, >= 0: the voltage amplifier's first-order lag (bandwidth
        ``1 / (2 pi tau_a)`` Hz): ``tau_a du_a/dt = u - u_a``, and the motor sees ``K_A u_a`` in
        place of ``K_A u`` (``u_a`` = 0 V at the start). 0 (default) is an ideal amplifier,
        bit-identical to a plant without it. It runs on ``stepper="adaptive"`` (the default
        ``"auto"``) with LuGre, elasto-plastic, GMS or no friction; the other steppers and models
        refuse it naming this field.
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
    command_resolution: float = 0.0
    ripple_amplitude: float = 0.0
    ripple_period: float = math.tau / 24.0
    ripple_phase: float = 0.0
    amplifier_time_constant: float = 0.0

    def __post_init__(self) -> None:
        checked(self, _validate_plant)

    @classmethod
    def paper(cls) -> "Plant":
        """Table 1 of the paper as printed, with the LuGre friction preset and the 1 um sensor.

        Motor, amplifier and screw: ``J`` = 2.02e-3 N m s^2, ``D`` = 50.46e-3 / 13.85e-3
        N m/(rad/s) forward / backward, ``G_r`` = 4 / (2 pi) mm/rad, ``K_A`` = 19.88,
        ``K_B`` = 0.278 V/(rad/s), ``K_T`` = 0.278 N m/A, ``L`` = 1.1 mH, ``R`` = 0.53 ohm;
        friction (:meth:`ppr.LuGre.paper`): ``K_s`` = 72 / 79 N m/rad, ``T_c`` = 0.20 / 0.41
        N m, ``T_s`` = 0.44 / 0.67 N m, with the LuGre dynamics the paper does not print
        (Stribeck velocity 5e-3 rad/s, critically damped bristles, see :class:`ppr.LuGre`).
        The same plant as the Rust core's ``Plant::paper()``.

        Why LuGre: it keeps every value of Table 1, has presliding (Eq. 22) and the
        static-to-Coulomb drop, and under it the paper's headline holds (PPR settles to 1 um
        within 0.5 s, overshoot at most 1.5 um, on the six paper steps). What it does not
        reproduce is listed, with the numbers, by ``ppr reproduce``: the best PID's 10-60 %
        overshoot on most steps and its long-lasting 2-3 um errors; the pulse-to-pulse scatter
        of Figs. 9-11 (the model is deterministic); the presliding of Fig. 12 (LuGre's
        bristles creep under the slow loading, so the friction peaks below ``T_s`` after more
        presliding, and Eqs. 5 and 24 read ``T_s`` and ``K_s`` low from it). Friction
        calibrated to the paper's claims is in :mod:`ppr.presets`, under its own names.
        """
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

    def save(self, path: Union[str, "os.PathLike[str]"]) -> None:
        """Write the plant to the TOML file ``path``, every value with its unit (whole or not
        at all; :mod:`ppr.parameter_files`). :meth:`load` gives back the same bits."""
        write_file("plant", self, path)

    @classmethod
    def load(cls, path: Union[str, "os.PathLike[str]"]) -> "Plant":
        """The plant in the TOML file ``path`` (written by :meth:`save`, ``ppr identify`` or by
        hand; :mod:`ppr.parameter_files`).

        Raises
        ------
        InvalidParameter
            An unknown or missing key, a wrong type or unit, or a value out of range, naming
            the key (e.g. ``plant.friction.static_forward``) and the file.
        """
        return read_file("plant", path, (cls,))[0]

    @classmethod
    def table1(cls) -> "Plant":
        """Alias of :meth:`paper`: Table 1 exactly, :meth:`ppr.LuGre.paper`, the 1 um sensor."""
        return cls.paper()
