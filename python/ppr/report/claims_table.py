"""The claims table: each quantitative claim of the paper, its simulated value, and whether it holds."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Iterable

from ..fidelity.claims import ClaimSpec, ClaimValue
from ..formatting import fmt, markdown_table, with_unit


@dataclass(frozen=True)
class Claim:
    """One claim of the paper.

    Attributes
    ----------
    name : str
        What is claimed, with its place in the paper.
    unit : str
        Unit of ``paper`` and ``simulated``.
    paper : str
        The paper's value as it states it (a number, a range or a bound, as text).
    simulated : float or str
        The value the simulation gives (a number, or a short text such as "3 of 6").
    holds : bool
        Whether the simulated value meets the paper's claim under ``criterion``.
    criterion : str
        How ``holds`` is decided.
    note : str
        Why it does (not) hold, when that is not obvious.
    """

    name: str
    unit: str
    paper: str
    simulated: float | str
    holds: bool
    criterion: str
    note: str = ""

    def value_text(self) -> str:
        """The simulated value with its unit, for a sentence (a text value with words in it
        carries its own units)."""
        return with_unit(self.simulated, self.unit)

    def to_json(self) -> dict[str, Any]:
        """The entry of ``results.json``'s ``claims`` list."""
        value = self.simulated
        if isinstance(value, float) and not math.isfinite(value):
            value = None
        return {"name": self.name, "unit": self.unit, "paper": self.paper, "simulated": value,
                "holds": bool(self.holds), "criterion": self.criterion, "note": self.note}


def from_spec(spec: ClaimSpec, value: ClaimValue, model: str) -> Claim:
    """The claims-table row of the fidelity claim ``spec`` decided on the run plant (its
    nominal parameters): the one definition both the table and the fidelity section use.

    Parameters
    ----------
    spec : ClaimSpec
        One of ``ppr.fidelity.claims.CLAIMS``.
    value : ClaimValue
        ``spec`` decided on the evidence of the run plant.
    model : str
        The friction model (class name) of the run plant, named in the note.
    """
    simulated: float | str = value.number if spec.unit in ("s", "um") else f"{value.number:.0f} {spec.unit}"
    return Claim(f"{spec.id}: {spec.statement}", "" if isinstance(simulated, str) else spec.unit,
                 spec.paper, simulated, bool(value.holds), f"{spec.number_name}; protocol: {spec.protocol}",
                 f"{model} (this run, nominal parameters): {value.detail}")


def within(value: float, target: float, relative: float) -> bool:
    """``|value - target| <= relative |target|``."""
    return math.isfinite(value) and abs(value - target) <= relative * abs(target)


def claims_table(claims: Iterable[Claim]) -> str:
    """The claims as a markdown table."""
    rows = []
    for c in claims:
        sim = c.simulated if isinstance(c.simulated, str) else fmt(c.simulated, 3 if abs(c.simulated) < 100 else 1)
        rows.append((c.name, c.unit, c.paper, sim, "yes" if c.holds else "**no**", c.criterion, c.note))
    return markdown_table(["claim", "unit", "paper", "simulated", "holds", "criterion", "note"], rows)
