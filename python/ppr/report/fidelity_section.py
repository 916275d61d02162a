"""Report section: every friction family, calibrated to the seven claims, scored robustly."""

from __future__ import annotations

from typing import Any

from ..formatting import markdown_table
from ..fidelity import HOLD_RATE, robust_claims
from ..fidelity.claims import CLAIMS
from .. import presets
from ..fidelity.families import calibrated_plant
from ..fidelity.preset import SUBSTEPS, choose, ranks
from ..plant import Plant
from .section import Section

#: Neighbourhood points (full, quick); each is evaluated with both sub-steps.
POINTS = {False: 64, True: 3}

def _cell(s: Any) -> str:
    mark = "**" if s.holds else ""
    return f"{mark}{100 * s.pass_rate:.0f} %{mark} ({s.nominal.number:.3g})"


def _preset_note(best: str) -> str:
    if best == presets.PAPER:
        return "That is the paper preset `ppr.Plant.paper()`, Table 1 with LuGre."
    return (f"It is `ppr.presets.calibrated({best!r})`; the paper preset `ppr.Plant.paper()` stays "
            "Table 1 with LuGre (`paper` in the table).")


def fidelity_section(quick: bool, families: dict[str, Plant] | None = None,
                     points: int | None = None) -> Section:
    """Score every calibrated family (or ``families``) on the claims C1-C7 over ``points``
    neighbours (default 64, quick 3)."""
    runs = presets.records()
    if families is None:
        families = {f: calibrated_plant(f) for f in presets.names()}
    points = POINTS[quick] if points is None else points
    scores = {f: robust_claims(p, points=points, substeps=SUBSTEPS) for f, p in families.items()}
    best = choose(ranks(scores))
    names = list(scores)
    rows = [(c.id, c.statement, *(_cell(scores[f].score(c.id)) for f in names)) for c in CLAIMS]
    rows.append(("", "claims holding (pass rate >= 90 %)", *(f"{scores[f].holding} of 7" for f in names)))
    table = markdown_table(["claim", "statement", *names], rows)
    chosen = scores[best]
    misses = [s for s in chosen.scores if not s.holds]
    miss_text = "\n".join(
        f"- **{s.claim.id} not reproduced** (pass rate {100 * s.pass_rate:.0f} %): {s.claim.failure}. "
        f"Closest at the calibrated parameters: {s.nominal.detail}." for s in misses) or "- none"
    settings = {f: runs[f].get("settings", {}) for f in names if f in runs}
    body = (
        "Each friction family was calibrated to the seven claims C1-C7 (`ppr calibrate FAMILY`, "
        "differential evolution on the claims' margins at a 10 us sub-step, recorded in "
        "`ppr/data/calibrated.json`) and is scored here robustly: every friction parameter "
        f"scaled by an independent factor in 1 +- 5 %, {points} such neighbours, each simulated with "
        f"sub-steps of {', '.join(f'{h * 1e6:g} us' for h in SUBSTEPS)}; a claim holds when it holds "
        f"in at least {100 * HOLD_RATE:.0f} % of the {points * len(SUBSTEPS)} evaluations. Cells: pass "
        "rate (the claim's number at the calibrated parameters, 10 us; C1 s, C2 um, C3-C5 steps of "
        "6, C6 um forward, C7 smallest pulse um); bold where the claim holds.\n\n"
        + table + "\n\n"
        "Whose verdict: each column is that preset's robust verdict over its neighbourhood. The "
        "claims table at the top gives the same claims (same definitions, protocols and "
        "thresholds, `ppr.fidelity.claims`) decided once on the nominal plant of this run; for "
        "the same preset the number in brackets is that nominal value.\n\n"
        f"The model with the most claims holding is **{best}** ({chosen.holding} of 7). "
        + _preset_note(best) + " What it still misses, and why:\n\n" + miss_text + "\n"
    )
    data = {
        "preset": best,
        "claims": [s.to_json() for s in chosen.scores],
        "families": {f: {**scores[f].to_json(), "parameters": runs.get(f, {}).get("parameters")}
                     for f in names},
        "calibration_settings": settings,
    }
    return Section("fidelity", "Fidelity: friction models calibrated to the claims", body, data=data)
