"""Why the reference simulator's GMS "D1" and ppr's GMS "with the same settings" differed
(issue 22), computed on ppr.

The reference simulator (``../shared/refsim/``, read-only) runs a one-body GMS it calls D1:
four elements of the equal-force law at Table 1's levels and ``K_s`` (break-away at 3.9 /
5.4 um), a Gaussian Stribeck curve with ``v_s`` 0.1 rad/s, and two rules that differ from
ppr's defaults (the side-by-side diagnosis, ``../shared/probes/gms_refsim_vs_ppr.md``):

1. **The friction lag.** A slipping element relaxes towards ``alpha_i s(v)`` at a constant
   300 1/s there; ppr's Lampaert law relaxes at ``C / |s(v)|``. ppr's ``lag_law =
   "constant_rate"`` (``relaxation_rate`` 300 1/s) is the reference's rule; under Lampaert's
   law D1 is ``C`` of about 300 ``|s(v)|``, 60-130 N m/s, not the 300 N m/s once tried.
2. **PPR's ramp on a sign change of the error.** The reference restarts it (``"restart"``,
   now Table 2's rule in ppr); ppr used to unwind it by ``S_r`` a sample (``"unwind"``).

:func:`measure` runs D1 under each lag rule with both ramp readings: the Fig. 12 loading of
C6 (the presliding at the friction peak and the peak over ``T_s``: a fast lag lets the
contact run away below ``T_s``) and the paper's six PPR steps (C1's worst settling, C2's
worst overshoot). Deterministic, about a second a variant.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from ..formatting import fmt, markdown_table
from ..plant import Plant
from ..presets import gms_keeps_table1
from .claims import by_id, evaluate
from .evidence import gather
from .ramp_readings import reading
from .search_space import EQUAL_FORCE_STUDY

__all__ = ["VARIANTS", "RAMPS", "d1", "measure", "table"]

#: D1's lag under ppr's two laws: (label, the GMS fields).
VARIANTS: tuple[tuple[str, dict[str, Any]], ...] = (
    ("Lampaert C = 300 N m/s (the D1 once tried)", {"lag_law": "lampaert", "attraction": 300.0}),
    ("Lampaert C = 100 N m/s (D1 mapped)", {"lag_law": "lampaert", "attraction": 100.0}),
    ("constant rate 300 1/s (the reference's rule)", {"lag_law": "constant_rate", "relaxation_rate": 300.0}),
)
#: The ramp readings compared (:attr:`ppr.PPR.ramp_on_sign_change`).
RAMPS = ("unwind", "restart")


def d1(**lag: Any) -> Plant:
    """Table 1 with the reference's D1 contact (:data:`~ppr.fidelity.search_space.EQUAL_FORCE_STUDY`,
    Table 1's levels and ``K_s`` at break-away) and the lag fields ``lag``."""
    return dataclasses.replace(Plant.paper(), friction=gms_keeps_table1(**(EQUAL_FORCE_STUDY | lag)))


def measure() -> list[dict[str, Any]]:
    """One row per (lag variant, ramp reading): C6's presliding (um) and peak / ``T_s`` each
    way, C1's worst settling (s, None: never) and its count within 0.5 s, C2's worst overshoot
    (um), and whether C1, C2 and C6 hold there."""
    rows = []
    for label, lag in VARIANTS:
        plant = d1(**lag)
        loading = gather(plant, ("loading",))
        c6 = evaluate(loading, [by_id("C6")])["C6"]
        fwd, bwd = loading.loading
        for rule in RAMPS:
            ev = gather(plant, ("ppr_steps",), ppr=reading(rule))
            v = evaluate(ev, [by_id("C1"), by_id("C2")])
            times = [r.settling_time for r in ev.ppr]
            rows.append({"lag": label, "ramp": rule,
                         "presliding_um": (fwd.displacement * 1e3, bwd.displacement * 1e3),
                         "peak_over_static": (fwd.peak_torque / fwd.static_level, bwd.peak_torque / bwd.static_level),
                         "worst_settling_s": v["C1"].number if math.isfinite(v["C1"].number) else None,
                         "within_half_second": sum(t <= 0.5 for t in times),
                         "worst_overshoot_um": v["C2"].number,
                         "holds": {"C1": v["C1"].holds, "C2": v["C2"].holds, "C6": c6.holds}})
    return rows


def table(rows: list[dict[str, Any]]) -> str:
    """:func:`measure`'s rows as a markdown table."""
    def mark(ok: bool) -> str:
        return "yes" if ok else "no"

    body = [(r["lag"], r["ramp"],
             f"{r['presliding_um'][0]:.2f} / {r['presliding_um'][1]:.2f}",
             f"{r['peak_over_static'][0]:.2f} / {r['peak_over_static'][1]:.2f}",
             "never" if r["worst_settling_s"] is None else fmt(r["worst_settling_s"], 3),
             f"{r['within_half_second']} of 6", f"{r['worst_overshoot_um']:.2f}",
             " ".join(f"{k} {mark(h)}" for k, h in r["holds"].items())) for r in rows]
    return markdown_table(("D1's lag in ppr", "PPR ramp", "C6 presliding at the peak, um (fwd / bwd)",
                           "peak / T_s", "C1 worst settling, s", "within 0.5 s", "C2 worst overshoot, um",
                           "claims"), body)
