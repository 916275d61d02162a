"""Does a plant measure as Table 1? The paper's identification run on it, against Table 1 as printed.

Issue 22: a preset "keeps Table 1" when Table 1's printed values are in it (:func:`ppr.presets.keeps_table1`)
and when the paper's own identification experiments on it give back ``J``, ``D`` (Sec. 2, Eqs. 1-3),
``T_s`` (Eq. 5) and ``K_s`` (Eq. 24), each within :data:`TOLERANCE` (5 %) of Table 1's printed value,
in both directions. :func:`table1_identification` runs the experiments of
:func:`ppr.experiments.identification_study` unchanged (:func:`ppr.experiments.identification.identify_plant`:
the six logs of :mod:`ppr.identify.protocol` and :func:`ppr.identify.table1`; not the PPR design,
which refuses presliding ranges below a sensor count) and compares what they identify with :meth:`ppr.Plant.paper`'s
values, the code's one record of Table 1 (:func:`ppr.experiments.identification.plant_values`).

A check costs the six simulated experiments, about 0.6-1.2 s per plant on one core (measured on
every preset; the six run in parallel). Nothing is cached.

>>> from ppr import Plant
>>> from ppr.fidelity import table1_identification
>>> check = table1_identification(Plant.paper())  # doctest: +SKIP
>>> check.holds, [m.symbol + " " + m.direction for m in check.misses]  # doctest: +SKIP
(False, ['T_s forward', 'T_s backward', 'K_s forward', 'K_s backward'])
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..errors import InvalidParameter
from ..experiments.identification import UNITS, IdentificationStudy, identify_plant, plant_values
from ..identify import Identification
from ..formatting import markdown_table
from ..friction_registry import MODELS
from ..plant import Plant

__all__ = ["TOLERANCE", "QUANTITIES", "QuantityCheck", "Table1Identification", "table1_identification",
           "table1_printed"]

#: Issue 22's bound: each identified quantity within 5 % of Table 1's printed value.
TOLERANCE = 0.05
#: The quantities checked: symbol, the field-name stem of :class:`ppr.identify.Identification`,
#: and where the paper identifies it.
QUANTITIES = (("J", "inertia", "Sec. 2, Eqs. 1-3"), ("D", "damping", "Sec. 2, Eqs. 1-3"),
              ("T_s", "static", "Eq. 5"), ("K_s", "stiffness", "Eq. 24"))
_DIRECTIONS = ("forward", "backward")


@dataclass(frozen=True)
class QuantityCheck:
    """One quantity in one direction: Table 1's printed value against the identified one.

    Attributes
    ----------
    symbol : str
        The paper's symbol, ``"J"``, ``"D"``, ``"T_s"`` or ``"K_s"``.
    field : str
        The :class:`ppr.identify.Identification` field, e.g. ``"static_backward"``.
    direction : str
        ``"forward"`` or ``"backward"`` (``J``: the fit of that direction's steps).
    unit : str
        ``N m s^2``, ``N m/(rad/s)``, ``N m`` or ``N m/rad``.
    printed : float
        Table 1's value as printed (:meth:`ppr.Plant.paper`), in ``unit``.
    identified : float
        What the paper's identification gives on the plant, in ``unit``.
    """

    symbol: str
    field: str
    direction: str
    unit: str
    printed: float
    identified: float

    @property
    def error(self) -> float:
        """Relative error ``identified / printed - 1`` (0.05 is +5 %)."""
        return (self.identified - self.printed) / self.printed

    @property
    def holds(self) -> bool:
        """``|error| <= TOLERANCE``."""
        return abs(self.error) <= TOLERANCE

    def describe(self) -> str:
        """``"K_s backward 114 N m/rad (+44.4 %)"``."""
        return f"{self.symbol} {self.direction} {self.identified:.4g} {self.unit} ({100 * self.error:+.1f} %)"


@dataclass(frozen=True)
class Table1Identification:
    """The paper's identification on one plant against Table 1 as printed.

    Attributes
    ----------
    quantities : tuple of QuantityCheck
        ``J``, ``D``, ``T_s``, ``K_s``, each forward then backward.
    """

    quantities: tuple[QuantityCheck, ...]

    @property
    def holds(self) -> bool:
        """True when every quantity in both directions is within the tolerance: the plant
        measures as Table 1."""
        return all(q.holds for q in self.quantities)

    @property
    def misses(self) -> tuple[QuantityCheck, ...]:
        """The quantities outside the tolerance, in the order of :data:`QUANTITIES`."""
        return tuple(q for q in self.quantities if not q.holds)

    def summary(self) -> str:
        """One line: ``"measures as Table 1"`` or what misses and by how much."""
        if self.holds:
            worst = max(self.quantities, key=lambda q: abs(q.error))
            return (f"measures as Table 1 (J, D, T_s, K_s within {100 * TOLERANCE:g} %; "
                    f"largest error {worst.symbol} {worst.direction} {100 * worst.error:+.1f} %)")
        return "misses " + ", ".join(q.describe() for q in self.misses)

    def table(self) -> str:
        """Markdown: one row per quantity and direction."""
        return markdown_table(
            ["quantity", "direction", "unit", "Table 1", "identified", "error [%]",
             f"within {100 * TOLERANCE:g} %"],
            [(q.symbol, q.direction, q.unit, f"{q.printed:.4g}", f"{q.identified:.4g}",
              f"{100 * q.error:+.1f}", "yes" if q.holds else "**no**") for q in self.quantities])

    def to_json(self) -> dict[str, Any]:
        """JSON-safe: ``holds``, ``tolerance`` and each quantity with its error and verdict."""
        return {"holds": self.holds, "tolerance": TOLERANCE,
                "quantities": [{"symbol": q.symbol, "field": q.field, "direction": q.direction,
                                "unit": q.unit, "table1": q.printed, "identified": q.identified,
                                "error": q.error, "holds": q.holds} for q in self.quantities]}

    @classmethod
    def of(cls, identified: Identification) -> "Table1Identification":
        """The check read off an identification already made (:func:`ppr.identify.table1`)."""
        _require("identified", identified, Identification, "a ppr.identify.Identification")
        printed = table1_printed()
        return cls(tuple(
            QuantityCheck(symbol, f"{stem}_{side}", side, UNITS[stem], printed[f"{stem}_{side}"],
                          float(getattr(identified, f"{stem}_{side}")))
            for symbol, stem, _ in QUANTITIES for side in _DIRECTIONS))

    @classmethod
    def of_study(cls, study: IdentificationStudy) -> "Table1Identification":
        """The check read off an identification study (:func:`ppr.experiments.identification_study`)."""
        _require("study", study, IdentificationStudy, "a ppr.experiments.IdentificationStudy")
        return cls.of(study.identified)


def _require(name: str, value: object, kind: type, allowed: str) -> None:
    """Refuse ``value`` unless it is a ``kind``, naming ``name``, its type and ``allowed``."""
    if not isinstance(value, kind):
        raise InvalidParameter(f"invalid parameter {name} = {type(value).__name__}: must be {allowed}",
                               name, type(value).__name__, allowed)


def table1_printed() -> dict[str, float]:
    """Table 1's printed ``J``, ``D``, ``T_s`` and ``K_s`` per direction, from
    :meth:`ppr.Plant.paper` (field name -> value in the units of :data:`QUANTITIES`)."""
    values = plant_values(Plant.paper())
    return {f"{stem}_{side}": values[f"{stem}_{side}"] for _, stem, _ in QUANTITIES for side in _DIRECTIONS}


def _identifiable() -> tuple[type, ...]:
    """The friction classes with presliding (``K_s``) and stiction (``T_s``) fields."""
    return tuple(m.kind for m in MODELS.values()
                 if m.kind is not None and {"stiffness_forward", "static_forward"} <= set(m.kind.__dataclass_fields__))


def table1_identification(plant: Plant) -> Table1Identification:
    """Run the paper's identification on ``plant`` and compare it with Table 1 as printed.

    Parameters
    ----------
    plant : Plant
        The simulated table. Its friction must have presliding and stiction (LuGre,
        elasto-plastic, stiction spring, GMS): Eq. 24 reads ``K_s`` off the presliding.

    Returns
    -------
    Table1Identification
        ``holds`` when ``J``, ``D``, ``T_s`` and ``K_s`` are each within 5 % of Table 1 in
        both directions; ``misses`` names the others.

    Raises
    ------
    InvalidParameter
        ``plant`` is not a :class:`ppr.Plant`, or its friction has no presliding
        (none, Coulomb); or a log the identification cannot explain (named by the log).
    """
    _require("plant", plant, Plant, "a ppr.Plant")
    kinds = _identifiable()
    if not isinstance(plant.friction, kinds):
        allowed = ", ".join(k.__name__ for k in kinds)
        raise InvalidParameter(
            f"invalid parameter plant.friction = {type(plant.friction).__name__}: must be a friction "
            f"model with presliding and stiction ({allowed}), since Eq. 24 reads K_s off the presliding "
            "and Eq. 5 T_s off the breakaway", "plant.friction", type(plant.friction).__name__, allowed)
    return Table1Identification.of(identify_plant(plant)[0])
