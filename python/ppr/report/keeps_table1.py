"""Part of the fidelity section: does each preset keep Table 1, in issue 22's two senses?

(a) Table 1's printed values are in the preset (:func:`values_in`), and (b) the paper's own
identification on it gives them back within 5 % (:func:`ppr.fidelity.table1_identification`).
Computed in every run (about 0.3-1 s per preset), never recorded: nothing can go stale.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

from .. import presets
from ..errors import InvalidParameter
from ..fidelity.table1_identification import TOLERANCE, Table1Identification, table1_identification
from ..formatting import markdown_table
from ..plant import Plant
from .claims_table import Claim


@dataclass(frozen=True)
class Measured:
    """One plant's two verdicts and what the identification cost.

    Attributes
    ----------
    values_in : bool
        Table 1's printed values are in the plant (:func:`values_in`).
    check : Table1Identification or None
        The identification against Table 1 (None: the plant cannot be identified, ``refused``).
    seconds : float
        Wall time of the check, s.
    refused : str
        Why the plant could not be identified ("" when it was).
    """

    values_in: bool
    check: Table1Identification | None
    seconds: float
    refused: str = ""

    @property
    def keeps(self) -> bool:
        """Both senses hold."""
        return self.values_in and self.check is not None and self.check.holds

    def verdict(self) -> str:
        """What the identification gives, in words."""
        return self.refused if self.check is None else self.check.summary()


def values_in(plant: Plant) -> bool:
    """True when every value of ``plant`` outside the friction is :meth:`ppr.Plant.paper`'s and
    its friction keeps Table 1's levels and ``K_s`` (:func:`ppr.presets.keeps_table1`)."""
    paper = Plant.paper()
    friction = plant.friction
    if dataclasses.replace(plant, friction=paper.friction) != paper:
        return False
    if not hasattr(friction, "stiffness_forward"):  # no friction, or no K_s (Coulomb)
        return False
    return presets.keeps_table1(friction)


def measure(plant: Plant) -> Measured:
    """Both verdicts on ``plant``, the identification timed."""
    start = time.perf_counter()
    try:
        check: Table1Identification | None = table1_identification(plant)
        refused = ""
    except InvalidParameter as exc:
        check, refused = None, f"not identified: {exc}"
    return Measured(values_in(plant), check, time.perf_counter() - start, refused)


def measure_presets() -> dict[str, Measured]:
    """:func:`measure` on every preset of :func:`ppr.presets.names`."""
    return {name: measure(presets.get(name)) for name in presets.names()}


def text(measured: dict[str, Measured]) -> str:
    """The paragraph and table of the fidelity section."""
    rows = [(f"`{n}`", "yes" if m.values_in else "no", "**yes**" if m.keeps else "no",
             m.verdict(), f"{m.seconds:.2f}") for n, m in measured.items()]
    total = sum(m.seconds for m in measured.values())
    return (
        "**Does each preset keep Table 1?** Issue 22 asks two things of a preset that keeps "
        "Table 1: Table 1's printed values are in it (`ppr.presets.keeps_table1`, and the motor, "
        "amplifier and screw of `ppr.Plant.paper()`), and the paper's own identification "
        "experiments on it (the six logs of Sec. 2, Eq. 5 and Fig. 12, `ppr.identify.table1`) give "
        f"back J, D, T_s (Eq. 5) and K_s (Eq. 24) each within {100 * TOLERANCE:g} % of Table 1's "
        "printed values, in both directions (`ppr.fidelity.table1_identification`). Measured in "
        f"this run ({total:.1f} s for the {len(measured)} presets, nothing recorded):\n\n"
        + markdown_table(["preset", "Table 1's values in it", "measures as Table 1",
                          "the identification", "seconds"], rows))


def claim(measured: Measured) -> Claim:
    """The claims-table row of the run plant: it keeps Table 1 in both senses."""
    check = measured.check
    worst = (float("nan") if check is None
             else 100 * max(abs(q.error) for q in check.quantities))
    return Claim(
        "the table keeps Table 1: its printed values, and the paper's identification gives them "
        "back (issue 22)", "%", f"J, D, T_s, K_s within {100 * TOLERANCE:g} %", worst, measured.keeps,
        "Table 1's printed values in the plant, and J, D (Eqs. 1-3), T_s (Eq. 5), K_s (Eq. 24) "
        f"identified within {100 * TOLERANCE:g} % of them in both directions; simulated: the "
        "largest |error|",
        ("Table 1's values are in the plant" if measured.values_in else "Table 1's values are not all in the plant")
        + "; the identification " + measured.verdict())
