"""Report section: every preset's robust scores on the seven claims, recorded or rescored."""

from __future__ import annotations

from typing import Any

from .. import presets
from .._core import __version__
from ..fidelity import recording
from ..fidelity.claims import CLAIMS, by_id
from ..formatting import markdown_table
from .section import Section

#: Neighbourhood points of ``--rescore`` (full, quick); each is evaluated with both sub-steps.
POINTS = {False: recording.POINTS, True: 3}
#: The command that re-records the packaged scores.
RECORD_COMMAND = "python -m ppr.fidelity.rescore --out python/ppr/data/fidelity_scores.json"

def _cell(entry: dict[str, Any], claim_id: str) -> str:
    c = next((x for x in entry["claims"] if x["id"] == claim_id), None)
    if c is None:  # a stale recording, made before the claim existed
        return "not scored"
    mark = "**" if c["holds"] else ""
    number = "n/a" if c["number"] is None else f"{c['number']:.3g}"
    return f"{mark}{100 * c['pass_rate']:.0f} %{mark} ({number})"


def _provenance(record: dict[str, Any], computed: bool, stale: list[str]) -> str:
    """Where the scores come from, and whether they still describe this ppr."""
    if computed:
        return (f"These scores were computed in this run (`--rescore`, ppr {record['ppr_version']}, "
                f"{record['scored_utc']}).")
    text = (f"These are the **recorded scores** (`ppr/data/fidelity_scores.json`), scored by ppr "
            f"{record['ppr_version']} on {record['scored_utc']}; `ppr reproduce --rescore` recomputes "
            f"them (minutes), `{RECORD_COMMAND}` re-records them.")
    if stale:
        text += (" **The recording is stale**: " + "; ".join(stale) + ". The scores below describe "
                 f"the code as it was when scored, not ppr {__version__}; rerun with `--rescore`.")
    return text


def fidelity_section(quick: bool = False, *, rescore: bool = False,
                     points: int | None = None) -> Section:
    """Every preset's robust scores on the claims C1-C7.

    Parameters
    ----------
    quick : bool
        With ``rescore``: 3 neighbours per preset instead of 64.
    rescore : bool
        Compute the scores in this run (:func:`ppr.fidelity.recording.score`) instead of
        reading the recorded ones (:func:`ppr.fidelity.recording.load`), which the section
        checks for staleness (:func:`ppr.fidelity.recording.stale`).
    points : int, optional
        Neighbours per preset when rescoring (default 64, quick 3).
    """
    computed = rescore or points is not None
    if computed:
        record = recording.score(POINTS[quick] if points is None else points)
        stale: list[str] = []
    else:
        record = recording.load()
        stale = recording.stale(record)
    scored = record["presets"]
    names = list(scored)
    points = record["points"]
    substeps = record["substeps_s"]
    best = recording.most_claims(record)
    rows = [(c.id, c.statement, *(_cell(scored[n], c.id) for n in names)) for c in CLAIMS]
    rows.append(("", "claims holding (pass rate >= 90 %)", *(f"{scored[n]['claims_holding']} of {len(CLAIMS)}" for n in names)))
    table = markdown_table(["claim", "statement", *names], rows)
    misses = [c for c in scored[best]["claims"] if not c["holds"]]
    miss_text = "\n".join(
        f"- **{c['id']} not reproduced** (pass rate {100 * c['pass_rate']:.0f} %): {by_id(c['id']).failure}. "
        f"Closest at the calibrated parameters: {c['detail']}." for c in misses) or "- none"
    runs = presets.records()
    body = (
        "Each friction family was calibrated to the seven claims C1-C7 (`ppr calibrate FAMILY`, "
        "differential evolution on the claims' margins at a 10 us sub-step, recorded in "
        "`ppr/data/calibrated.json`; `paper` is `ppr.Plant.paper()`, Table 1 with LuGre, not "
        "calibrated) and is scored robustly: every friction parameter scaled by an independent "
        f"factor in 1 +- {100 * record['spread']:g} %, {points} such neighbours, each simulated with "
        f"sub-steps of {', '.join(f'{h * 1e6:g} us' for h in substeps)}; a claim holds when it holds "
        f"in at least {100 * record['hold_rate']:.0f} % of the {points * len(substeps)} evaluations. "
        + _provenance(record, computed, stale) + " Cells: pass rate (the claim's number at the "
        "calibrated parameters, 10 us; C1 s, C2 um, C3-C5 steps of 6, C6 um forward, C7 smallest "
        "pulse um); bold where the claim holds.\n\n"
        + table + "\n\n"
        "Whose verdict: each column is that preset's robust verdict over its neighbourhood. The "
        "claims table at the top gives the same claims (same definitions, protocols and "
        "thresholds, `ppr.fidelity.claims`) decided once on the nominal plant of this run; for "
        "the same preset the number in brackets is that nominal value.\n\n"
        f"The model with the most claims holding is **{best}** ({scored[best]['claims_holding']} of {len(CLAIMS)}). "
        "What it still misses, and why:\n\n" + miss_text + "\n"
    )
    data = {
        "scores": "computed in this run" if computed else "recorded",
        "stale": stale,
        "most_claims": best,
        **{k: v for k, v in record.items() if k != "presets"},
        "presets": {n: {**scored[n], "parameters": runs.get(n, {}).get("parameters")} for n in names},
        "calibration_settings": {n: runs[n].get("settings", {}) for n in names if n in runs},
    }
    return Section("fidelity", "Fidelity: friction models calibrated to the claims", body, data=data)
