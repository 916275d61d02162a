"""PPR parameters from identified quantities, by the paper's rules (Secs. 3.2-3.6, Table 2).

>>> import ppr
>>> d = ppr.design.controller(ppr.Plant.table1(), breakaway_rounding=0.01)
>>> d.controller == ppr.PPR.paper()
True

The rules, with the paper's numbers:

* ``V_s`` (Sec. 3.2): from a sticking experiment, given by the user (paper: 0.05 mm/s).
* ``K_p`` (Sec. 3.3, Eqs. 8-9): given by the user (paper: 1 V/mm).
* ``u_PL = 2 u_m`` (Sec. 3.4: "we choose u_PL = 0.1 V, 2 times of u_m", ``u_m`` "about
  0.05 V").
* ``E_I`` (Sec. 3.5.1): below the presliding range, "the error range of region II should not
  exceed that of presliding displacement" (ranges about 4 / 5 um, ``E_I = 3`` um): the largest
  whole number of sensor counts strictly below the smaller of the two presliding ranges.
* ``E_II`` (Secs. 3.5.1, 3.6): half the sensor resolution (1 um sensor: 0.5 um).
* ``S_r = u_m / (F_s T_r)`` V/sample (Eq. 28; 50 mV, 250 Hz, 0.2 s give 1 mV/sample).

Which ``u_m``: the paper uses one value for both directions. :func:`controller` takes the mean
of the forward and backward breakaway voltages. Table 1's ``T_s`` give 42.2 and 64.3 mV, mean
53.2 mV: the paper's "about 0.05 V". With the mean, ``u_PL = 2 mean(u_m) = u_mf + u_mb``
always exceeds the larger ``u_m`` (by the smaller one), so a pulse breaks stiction in both
directions, while the larger ``u_m`` (129 mV pulses) would make pulses 30 % stronger than the
paper's and raise the risk of sliding over the target (Sec. 3.7). ``breakaway_rounding``
rounds ``u_m`` as the paper does ("about 0.05 V").
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from . import analysis
from .controllers import PPR
from .errors import InvalidParameter
from .identify import Identification
from .plant import Plant

__all__ = ["Design", "controller", "TABLE_2"]

#: Table 2 of the paper: V_s (mm/s), K_p (V/mm), E_I, E_II (mm), u_PL (V), S_r (V/sample).
TABLE_2: dict[str, float] = {
    "stick_velocity": 0.05,
    "kp": 1.0,
    "pulse_error_limit": 3e-3,
    "target_tolerance": 0.5e-3,
    "pulse_level": 0.1,
    "ramp_slope": 1e-3,
}


@dataclass(frozen=True)
class Design:
    """A PPR design and the numbers behind it.

    Attributes
    ----------
    controller : PPR
        The designed controller.
    breakaway_voltages : tuple of float
        ``u_m`` forward and backward, V (Eq. 5).
    breakaway_voltage : float
        The ``u_m`` the rules use: the mean of the two, rounded if asked, V.
    presliding_ranges : tuple of float
        Presliding displacement at breakaway forward and backward, mm (Eq. 24 at ``u_m``).
    sensor_resolution : float
        mm.
    pulse_error_counts : int
        ``E_I`` in sensor counts.
    sample_rate : float
        ``F_s``, Hz.
    ramp_time : float
        ``T_r``, s (Eq. 28).
    """

    controller: PPR
    breakaway_voltages: tuple[float, float]
    breakaway_voltage: float
    presliding_ranges: tuple[float, float]
    sensor_resolution: float
    pulse_error_counts: int
    sample_rate: float
    ramp_time: float

    def rules(self) -> list[str]:
        """Each parameter with the rule and the numbers that gave it (the lines of
        :meth:`parameter_rules`, in its order)."""
        return list(self.parameter_rules().values())

    def parameter_rules(self) -> dict[str, str]:
        """Each parameter's rule and the numbers that gave it, by the parameter's name: a
        field of :class:`ppr.PPR`, or ``breakaway_voltage`` for ``u_m``."""
        c = self.controller
        uf, ub = self.breakaway_voltages
        pf, pb = self.presliding_ranges
        q = self.sensor_resolution
        return {
            "stick_velocity": f"V_s  = {c.stick_velocity:g} mm/s (given, Sec. 3.2)",
            "kp": f"K_p  = {c.kp:g} V/mm (given, Sec. 3.3)",
            "breakaway_voltage": f"u_m  = {self.breakaway_voltage * 1e3:.2f} mV (mean of {uf * 1e3:.2f} "
            f"forward and {ub * 1e3:.2f} backward, Eq. 5)",
            "pulse_level": f"u_PL = 2 u_m = {c.pulse_level * 1e3:.2f} mV (Sec. 3.4)",
            "pulse_error_limit": f"E_I  = {self.pulse_error_counts} x {q * 1e3:g} um = "
            f"{c.pulse_error_limit * 1e3:g} um (whole counts below min({pf * 1e3:.2f}, {pb * 1e3:.2f}) um, "
            "Sec. 3.5.1)",
            "target_tolerance": f"E_II = {q * 1e3:g} um / 2 = {c.target_tolerance * 1e3:g} um (Sec. 3.6)",
            "ramp_slope": f"S_r  = u_m / (F_s T_r) = {self.breakaway_voltage * 1e3:.2f} mV / "
            f"({self.sample_rate:g} Hz x {self.ramp_time:g} s) = {c.ramp_slope * 1e3:.3f} mV/sample (Eq. 28)",
        }

    def table(self) -> str:
        """The design beside the paper's Table 2."""
        c = self.controller
        rows = [
            ("V_s", "mm/s", c.stick_velocity, TABLE_2["stick_velocity"], 1.0),
            ("K_p", "V/mm", c.kp, TABLE_2["kp"], 1.0),
            ("E_I", "um", c.pulse_error_limit, TABLE_2["pulse_error_limit"], 1e3),
            ("E_II", "um", c.target_tolerance, TABLE_2["target_tolerance"], 1e3),
            ("u_PL", "V", c.pulse_level, TABLE_2["pulse_level"], 1.0),
            ("S_r", "mV/sample", c.ramp_slope, TABLE_2["ramp_slope"], 1e3),
        ]
        lines = ["param  design     Table 2    unit"]
        lines += [f"{n:<5}  {v * k:<9.4g}  {p * k:<9.4g}  {unit}" for n, unit, v, p, k in rows]
        return "\n".join(lines)


def _invalid(name: str, value: str, allowed: str) -> InvalidParameter:
    return InvalidParameter(f"invalid parameter {name} = {value}: must be {allowed}", name, value, allowed)


def _number(name: str, value: object, *, positive: bool = True) -> float:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool)
    ok = ok and math.isfinite(float(value))  # type: ignore[arg-type]
    if ok and positive:
        ok = float(value) > 0  # type: ignore[arg-type]
    if not ok:
        raise _invalid(name, repr(value), "a finite number > 0" if positive else "a finite number")
    return float(value)  # type: ignore[arg-type]


def _pair(name: str, value: object) -> tuple[float, float]:
    try:
        a, b = value  # type: ignore[misc]
    except (TypeError, ValueError):
        raise _invalid(name, repr(value), "a pair (forward, backward) of numbers > 0") from None
    try:
        return (_number(name, a), _number(name, b))
    except InvalidParameter:
        raise _invalid(name, repr(value), "a pair (forward, backward) of finite numbers > 0") from None


def controller(
    source: Identification | Plant | None = None,
    *,
    breakaway_voltages: tuple[float, float] | None = None,
    presliding_ranges: tuple[float, float] | None = None,
    sensor_resolution: float | None = None,
    sample_rate: float = 250.0,
    ramp_time: float = 0.2,
    stick_velocity: float = 0.05,
    kp: float = 1.0,
    breakaway_rounding: float | None = None,
    ramp_reset: Literal["pulse", "motion", "never"] = "pulse",
    ramp_on_sign_change: Literal["unwind", "restart", "flip"] = "restart",
) -> Design:
    """Design a PPR controller by the rules of Secs. 3.2-3.6 (module notes).

    Parameters
    ----------
    source : Identification or Plant, optional
        Where ``u_m``, the presliding ranges and the sensor resolution come from: an
        :class:`ppr.identify.Identification` (its ``T_s``, ``K_s`` and the quantum seen in
        its presliding logs) or a :class:`ppr.Plant` (its friction's ``T_s`` and ``K_s``, its
        sensor's resolution). Explicit arguments below override it.
    breakaway_voltages : (float, float), optional
        ``u_m`` forward and backward, V.
    presliding_ranges : (float, float), optional
        Presliding displacement at breakaway forward and backward, mm (Eq. 24 at ``u_m``,
        ``G_r T_s / K_s``).
    sensor_resolution : float, optional
        Position sensor quantum, mm, > 0.
    sample_rate : float
        ``F_s``, Hz.
    ramp_time : float
        ``T_r``: time the ramp may take to reach ``u_m``, s (Eq. 28).
    stick_velocity : float
        ``V_s``, mm/s (Sec. 3.2).
    kp : float
        ``K_p``, V/mm.
    breakaway_rounding : float, optional
        Round ``u_m`` to the nearest multiple of this, V (the paper's "about 0.05 V" is
        0.01); None: no rounding.
    ramp_reset : {"pulse", "motion", "never"}
        Passed to :class:`ppr.PPR`.
    ramp_on_sign_change : {"unwind", "restart", "flip"}
        Passed to :class:`ppr.PPR`.

    Returns
    -------
    Design

    Raises
    ------
    InvalidParameter
        A missing or non-positive input (named), or presliding ranges not larger than one
        sensor count (no whole count fits below them, so region II would be empty).
    """
    uf_ub: tuple[float, float] | None = None
    ranges: tuple[float, float] | None = None
    q: float | None = None
    if isinstance(source, Identification):
        uf_ub = source.breakaway_voltage
        ranges = source.presliding_range
        q = source.sensor_resolution or None
    elif isinstance(source, Plant):
        if source.friction is not None and hasattr(source.friction, "static_forward"):
            uf_ub = analysis.breakaway_voltage(source)
        if source.friction is not None and hasattr(source.friction, "stiffness_forward"):
            ranges = analysis.presliding_range(source)
        q = source.sensor.resolution or None
    elif source is not None:
        raise _invalid("source", type(source).__name__, "a ppr.identify.Identification, a ppr.Plant or None")
    if breakaway_voltages is not None:
        uf_ub = _pair("breakaway_voltages", breakaway_voltages)
    if presliding_ranges is not None:
        ranges = _pair("presliding_ranges", presliding_ranges)
    if sensor_resolution is not None:
        q = _number("sensor_resolution", sensor_resolution)
    if uf_ub is None:
        raise _invalid("breakaway_voltages", "None", "given, or a source with static friction")
    if ranges is None:
        raise _invalid("presliding_ranges", "None", "given, or a source with contact stiffness")
    if q is None:
        raise _invalid("sensor_resolution", "None (or 0)", "a sensor quantum > 0 mm, given or from the source")
    uf_ub = _pair("breakaway_voltages", uf_ub)
    ranges = _pair("presliding_ranges", ranges)
    sample_rate = _number("sample_rate", sample_rate)
    ramp_time = _number("ramp_time", ramp_time)
    stick_velocity = _number("stick_velocity", stick_velocity)
    kp = _number("kp", kp)

    u_m = 0.5 * (uf_ub[0] + uf_ub[1])
    if breakaway_rounding is not None:
        step = _number("breakaway_rounding", breakaway_rounding)
        rounded = round(u_m / step) * step
        if rounded <= 0:
            raise _invalid("breakaway_rounding", repr(breakaway_rounding),
                           f"small enough to leave u_m = {u_m:.4g} V above zero")
        u_m = rounded
    smaller = min(ranges)
    counts = math.floor(smaller / q * (1.0 - 1e-12))
    if counts * q >= smaller:
        counts -= 1
    if counts < 1:
        raise _invalid("presliding_ranges", f"({ranges[0]:.4g}, {ranges[1]:.4g}) mm",
                       f"larger than one sensor count ({q:.4g} mm): E_I is a whole number of counts below them")
    ppr = PPR(
        kp=kp,
        stick_velocity=stick_velocity,
        pulse_error_limit=counts * q,
        target_tolerance=0.5 * q,
        pulse_level=2.0 * u_m,
        ramp_slope=u_m / (sample_rate * ramp_time),
        ramp_reset=ramp_reset,
        ramp_on_sign_change=ramp_on_sign_change,
    )
    return Design(
        controller=ppr,
        breakaway_voltages=uf_ub,
        breakaway_voltage=u_m,
        presliding_ranges=ranges,
        sensor_resolution=q,
        pulse_error_counts=counts,
        sample_rate=sample_rate,
        ramp_time=ramp_time,
    )
