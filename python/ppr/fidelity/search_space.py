"""The search space of :func:`ppr.fidelity.search`: its dimensions (:class:`Real`,
:class:`Integer`, :class:`Choice`, each mapped from the unit interval), the recorded search's
space (:func:`table1_space`) and its starting points (:data:`GMS_A`, :data:`EQUAL_FORCE_STUDY`)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ..errors import InvalidParameter
from ..presets import KEPT, search_record

__all__ = ["Real", "Integer", "Choice", "Dimension", "table1_space", "GMS_A", "EQUAL_FORCE_STUDY", "round3_space",
           "round3_starts", "round3_single_space", "round3_single_starts", "round3_linear_space",
           "round3_linear_starts"]

_KEPT = KEPT


@dataclass(frozen=True)
class Real:
    """A continuous parameter in ``[low, high]`` (``log``: uniform in its logarithm). With
    ``zero`` > 0 that fraction of the unit interval maps to exactly 0 (an "off" value, e.g.
    no asperities) and the rest to ``[low, high]``."""

    name: str
    low: float
    high: float
    log: bool = False
    zero: float = 0.0

    def value(self, u: float) -> float:
        if u < self.zero:
            return 0.0
        s = (u - self.zero) / (1.0 - self.zero)
        if self.log:
            return float(math.exp(math.log(self.low) + s * (math.log(self.high) - math.log(self.low))))
        return float(self.low + s * (self.high - self.low))

    def unit(self, value: Any) -> float:
        v = float(value)
        if self.zero > 0 and v == 0.0:
            return self.zero / 2
        if not (self.low <= v <= self.high):
            raise InvalidParameter(f"invalid parameter {self.name} = {v!r}: must be in "
                                   f"[{self.low:g}, {self.high:g}]" + (" or 0" if self.zero else ""),
                                   self.name, repr(v), f"[{self.low:g}, {self.high:g}]")
        s = ((math.log(v) - math.log(self.low)) / (math.log(self.high) - math.log(self.low)) if self.log
             else (v - self.low) / (self.high - self.low))
        return self.zero + min(s, 1.0 - 1e-12) * (1.0 - self.zero)

    def check(self) -> None:
        ok = (math.isfinite(self.low) and math.isfinite(self.high) and self.low < self.high
              and (not self.log or self.low > 0) and 0.0 <= self.zero < 1.0)
        if not ok:
            raise InvalidParameter(f"invalid parameter {self.name} = ({self.low!r}, {self.high!r}): must be "
                                   "finite with low < high (low > 0 on a log scale), zero in [0, 1)",
                                   self.name, f"({self.low!r}, {self.high!r})", "finite low < high")


@dataclass(frozen=True)
class Integer:
    """An integer parameter in ``[low, high]`` (each value an equal share of the unit interval)."""

    name: str
    low: int
    high: int

    def value(self, u: float) -> int:
        return int(min(self.low + math.floor(u * (self.high - self.low + 1)), self.high))

    def unit(self, value: Any) -> float:
        if value != int(value) or not (self.low <= int(value) <= self.high):
            raise InvalidParameter(f"invalid parameter {self.name} = {value!r}: must be an integer in "
                                   f"[{self.low}, {self.high}]", self.name, repr(value),
                                   f"integers {self.low}..{self.high}")
        return (int(value) - self.low + 0.5) / (self.high - self.low + 1)

    def check(self) -> None:
        if not (isinstance(self.low, int) and isinstance(self.high, int) and self.low <= self.high):
            raise InvalidParameter(f"invalid parameter {self.name} = ({self.low!r}, {self.high!r}): must be "
                                   "integers with low <= high", self.name, f"({self.low!r}, {self.high!r})",
                                   "integers low <= high")


@dataclass(frozen=True)
class Choice:
    """A categorical parameter, one of ``options``."""

    name: str
    options: tuple[Any, ...]

    def value(self, u: float) -> Any:
        return self.options[min(int(u * len(self.options)), len(self.options) - 1)]

    def unit(self, value: Any) -> float:
        if value not in self.options:
            raise InvalidParameter(f"invalid parameter {self.name} = {value!r}: must be one of "
                                   f"{list(self.options)}", self.name, repr(value),
                                   ", ".join(map(str, self.options)))
        return (self.options.index(value) + 0.5) / len(self.options)

    def check(self) -> None:
        if len(self.options) < 1 or len(set(self.options)) != len(self.options):
            raise InvalidParameter(f"invalid parameter {self.name} = {self.options!r}: must be distinct "
                                   "options, at least one", self.name, repr(self.options), "distinct options")


Dimension = Real | Integer | Choice


def table1_space() -> tuple[Dimension, ...]:
    """The space of the recorded search (``ppr/data/search_table1.json``): both element laws
    and both meanings of "K_s kept", 2-8 elements, ``v_s`` 3e-3-0.5 rad/s, shape 0.5-4,
    ``C`` 5-3000 N m/s, ``sigma1`` 0.01-3 N m s/rad, ``p`` 0-3, and no asperities (a quarter
    of the axis) or ``a`` 0.02-0.6."""
    return (Choice("element_law", ("equal_stiffness", "equal_force")),
            Choice("stiffness_kept", _KEPT),
            Integer("elements", 2, 8),
            Real("stribeck_velocity", 3e-3, 0.5, log=True),
            Real("stribeck_shape", 0.5, 4.0),
            Real("attraction", 5.0, 3000.0, log=True),
            Real("bristle_damping", 0.01, 3.0, log=True),
            Real("spread", 0.0, 3.0),
            Real("asperity_spread", 0.02, 0.6, zero=0.25))


#: The issue's best random configuration ("GMS-A"; Table 1's presliding range at break-away).
GMS_A = {"element_law": "equal_stiffness", "stiffness_kept": "breakaway", "elements": 4,
         "spread": 1.0, "stribeck_velocity": 0.2, "stribeck_shape": 2.0, "attraction": 300.0,
         "bristle_damping": 0.156, "asperity_spread": 0.0}
#: The independent study's equal-force GMS (its slip-relaxation rate 300 1/s read as
#: ``C / T_s`` at the forward static level: ``C`` = 300 * 0.44 N m/s).
EQUAL_FORCE_STUDY = {"element_law": "equal_force", "stiffness_kept": "breakaway", "elements": 4,
                     "spread": 1.0, "stribeck_velocity": 0.1, "stribeck_shape": 2.0, "attraction": 132.0,
                     "bristle_damping": 0.156, "asperity_spread": 0.0}


def round3_space() -> tuple[Dimension, ...]:
    """The space of the round-3 search (``ppr/data/search_round3.json``): :func:`table1_space`
    with 1-8 elements (one element: a stiction spring with GMS's slip law, whose presliding
    is linear), the friction lag law (``lampaert``: rate ``C / |s(v)|``; ``constant_rate``:
    ``relaxation_rate`` 30-3000 1/s, the reference simulator's rule), and the position field:
    a random texture of relative amplitude 0.02-0.35 (or none, a quarter of the axis) with a
    correlation length of 0.02-1 mm, and the screw's 4 mm periodic part 0.01-0.25 (or none, 30 %
    of the axis)."""
    one_to_eight = Integer("elements", 1, 8)
    return (*(one_to_eight if d.name == "elements" else d for d in table1_space()),
            Choice("lag_law", ("lampaert", "constant_rate")),
            Real("relaxation_rate", 30.0, 3000.0, log=True),
            Real("texture", 0.02, 0.35, zero=0.25),
            Real("correlation_length", 0.02, 1.0, log=True),
            Real("periodic_amplitude", 0.01, 0.25, zero=0.3))


_OFF = {"lag_law": "lampaert", "relaxation_rate": 300.0, "texture": 0.0, "correlation_length": 0.1,
        "periodic_amplitude": 0.0}


def round3_starts() -> list[dict[str, Any]]:
    """The round-3 search's starting points: the reference simulator's D1 mapped onto ppr
    (the equal-force study, ``../shared/probes/gms_refsim_vs_ppr.md``) with its constant
    300 1/s lag and with Lampaert's law at ``C`` 80 / 100 / 130 N m/s, each also with a
    texture of 0.2 (l = 0.1 mm: what the pulse spread of C7 asks, ``benches/gms_options.py``);
    the round-2 preset (``gms_keeps_table1``, read from its record), alone and with that
    texture; and the round-2 preset with a linear
    presliding curve (``spread`` 0, the identification's best), with that texture."""
    d1 = EQUAL_FORCE_STUDY | _OFF
    textured = {"texture": 0.2, "correlation_length": 0.1}
    starts = [d1 | {"lag_law": "constant_rate"}]
    starts += [d1 | {"attraction": c} for c in (80.0, 100.0, 130.0)]
    starts += [s | textured for s in list(starts)]
    best = dict(search_record()["preset"]["parameters"]) | _OFF
    starts += [best, best | textured, best | {"spread": 0.0} | textured]
    return starts


def round3_single_space() -> tuple[Dimension, ...]:
    """:func:`round3_space` on one element (the law, the stiffness kept and the spread then
    mean nothing and are fixed): a contact whose presliding is linear, the only GMS whose
    identification gives back Table 1's ``K_s`` (``ppr.fidelity.table1_identification``)."""
    fixed = {"element_law": Choice("element_law", ("equal_stiffness",)),
             "stiffness_kept": Choice("stiffness_kept", ("breakaway",)),
             "elements": Integer("elements", 1, 1)}
    return tuple(fixed.get(d.name, d) for d in round3_space() if d.name != "spread")


def round3_single_starts() -> list[dict[str, Any]]:
    """The starts of :func:`round3_starts` on one element (``spread`` dropped)."""
    out: list[dict[str, Any]] = []
    for s in round3_starts():
        one = {k: v for k, v in s.items() if k != "spread"} | {"element_law": "equal_stiffness", "elements": 1}
        if one not in out:
            out.append(one)
    return out


#: The free names a linear, deterministic one-element contact leaves free.
_LINEAR_DROPPED = ("asperity_spread", "texture", "correlation_length", "periodic_amplitude")


def round3_linear_space() -> tuple[Dimension, ...]:
    """:func:`round3_single_space` without the asperity spread and the position field: one
    deterministic element, whose identification gives back every Table 1 value at the
    identification's position (a field moves the local level there, an asperity spread the
    element's level on each table)."""
    return tuple(d for d in round3_single_space() if d.name not in _LINEAR_DROPPED)


def round3_linear_starts() -> list[dict[str, Any]]:
    """The starts of :func:`round3_single_starts` without an asperity spread or a position
    field, on :func:`round3_linear_space`."""
    out: list[dict[str, Any]] = []
    for s in round3_single_starts():
        if s["asperity_spread"] == 0.0 and s["texture"] == 0.0 and s["periodic_amplitude"] == 0.0:
            one = {k: v for k, v in s.items() if k not in _LINEAR_DROPPED}
            if one not in out:
                out.append(one)
    return out
