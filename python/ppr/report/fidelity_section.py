"""Report section: every preset's robust scores on the seven claims, recorded or rescored."""

from __future__ import annotations

import dataclasses
from typing import Any

from .. import presets
from .._core import __version__
from ..fidelity import recording
from ..fidelity.claims import CLAIMS, by_id
from ..fidelity.recording import COMPARED_PRESET
from ..fidelity.robust import HOLD_SHARE, STRETCH_SHARE
from ..formatting import markdown_table
from ..plant import Plant
from . import keeps_table1, search_round3
from .section import Section

#: Neighbourhood points and tables per point of ``--rescore`` (full, quick).
POINTS = {False: recording.POINTS, True: 3}
TABLES = {False: recording.TABLES, True: 2}
#: The command that re-records the packaged scores.
RECORD_COMMAND = "python -m ppr.fidelity.rescore --out python/ppr/data/fidelity_scores.json"


def claim_cell(entry: dict[str, Any] | None, claim_id: str, number: bool = True) -> str:
    """One claim's cell of a recorded score ``entry`` (:data:`CELL_LEGEND`): its pass rate,
    marked, and with ``number`` the nominal number in brackets."""
    c = None if entry is None else next((x for x in entry["claims"] if x["id"] == claim_id), None)
    if c is None:  # a stale recording, made before the claim (or the preset) existed
        return "not scored"
    mark = "**" if c["holds"] else ""
    nominal = " n" if c["nominal_holds"] else ""
    stretch = " ++" if c.get("holds_stretch") else ""
    value = "n/a" if c["number"] is None else f"{c['number']:.3g}"
    return f"{mark}{100 * c['pass_rate']:.0f} %{mark}{nominal}{stretch}" + (f" ({value})" if number else "")


def _holding_rows(scored: dict[str, Any], names: Any, pad: tuple[str, ...]) -> list[tuple[str, ...]]:
    """The two count rows of a claims-by-preset table: claims holding, and at the stretch."""
    def count(n: str, key: str) -> str:
        return f"{scored[n][key]} of {len(CLAIMS)}" if n in scored else "not scored"

    return [("", f"claims holding (nominal and >= {100 * HOLD_SHARE:.0f} %)", *pad,
             *(count(n, "claims_holding") for n in names)),
            ("", f"claims holding at the stretch (nominal and >= {100 * STRETCH_SHARE:.0f} %)", *pad,
             *(count(n, "claims_holding_stretch") for n in names))]


#: How to read a cell of the claims-by-preset tables.
CELL_LEGEND = (f"cells: pass rate, `n` where the claim holds at the preset's nominal point, bold where "
               f"it holds (nominal and >= {100 * HOLD_SHARE:.0f} %), `++` where it holds at the stretch "
               f"(nominal and >= {100 * STRETCH_SHARE:.0f} %)")


def _side_by_side(scored: dict[str, Any], names: tuple[str, str]) -> str:
    """One row per claim: what its pass rate counts, and each preset's pass rate (nominal
    number)."""
    rows = [(c.id, c.statement, c.unit_of_rate, *(claim_cell(scored.get(n), c.id) for n in names))
            for c in CLAIMS]
    rows += _holding_rows(scored, names, ("",))
    return markdown_table(["claim", "statement", "pass rate over", *(f"`{n}`" for n in names)], rows)


def _tables_text(record: dict[str, Any], names: tuple[str, ...]) -> str:
    """Which presets have a random friction (their tables differ) and which do not."""
    scored = record["presets"]
    random = [n for n in names if scored.get(n, {}).get("stochastic")]
    same = [n for n in names if n in scored and not scored[n].get("stochastic")]

    def names_of(group: list[str]) -> str:
        return ", ".join(f"`{n}`" for n in group) + (" has" if len(group) == 1 else " have")

    parts = []
    if random:
        parts.append(names_of(random) + " a random friction: "
                     + ("its" if len(random) == 1 else "their") + " tables differ")
    if same:
        parts.append(names_of(same) + " a deterministic friction (no friction variation, no "
                     "asperity spread): " + ("its" if len(same) == 1 else "their")
                     + " tables are identical, simulated once per neighbour")
    text = "; ".join(parts)
    return text + "."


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
                     points: int | None = None, tables: int | None = None,
                     plant: Plant | None = None) -> Section:
    """Every preset's robust scores on the claims C1-C7, and whether each keeps Table 1
    (:mod:`ppr.report.keeps_table1`, computed in this run).

    Parameters
    ----------
    quick : bool
        With ``rescore``: 3 neighbours x 2 tables per preset instead of 16 x 8.
    rescore : bool
        Compute the scores in this run (:func:`ppr.fidelity.recording.score`) instead of
        reading the recorded ones (:func:`ppr.fidelity.recording.load`), which the section
        checks for staleness (:func:`ppr.fidelity.recording.stale`).
    points, tables : int, optional
        Neighbours per preset and tables per neighbour when rescoring (default 16 and 8,
        quick 3 and 2); giving either implies ``rescore``.
    plant : Plant, optional
        The run's plant: the section then claims (claims table) whether it keeps Table 1.
    """
    computed = rescore or points is not None or tables is not None
    if computed:
        record = recording.score(POINTS[quick] if points is None else points, None,
                                 TABLES[quick] if tables is None else tables)
        stale: list[str] = []
    else:
        record = recording.load()
        stale = recording.stale(record)
    scored = record["presets"]
    names = list(scored)
    points = record["points"]
    tables = record.get("tables", 1)
    substeps = record["substeps_s"]
    compared = (presets.PAPER, COMPARED_PRESET)
    best = recording.most_claims(record)
    rows = [(c.id, c.statement, *(claim_cell(scored[n], c.id) for n in names)) for c in CLAIMS]
    rows += _holding_rows(scored, names, ())
    table = markdown_table(["claim", "statement", *names], rows)
    misses = [c for c in scored[best]["claims"] if not c["holds"]]
    miss_text = "\n".join(
        f"- **{c['id']} not reproduced** (pass rate {100 * c['pass_rate']:.0f} %, "
        f"{'holds' if c['nominal_holds'] else 'fails'} at the nominal point): {by_id(c['id']).failure}. "
        f"Closest at the calibrated parameters: {c['detail']}." for c in misses) or "- none"
    runs = presets.records()
    measured = keeps_table1.measure_presets()
    per_point = points * len(substeps)
    body = (
        "Each friction family was calibrated to the seven claims C1-C7 (`ppr calibrate FAMILY`, "
        "differential evolution on the claims' margins at a 10 us sub-step, recorded in "
        "`ppr/data/calibrated.json`; `paper` is `ppr.Plant.paper()`, Table 1 with LuGre, not "
        "calibrated) and is scored robustly on a stochastic table: every friction parameter "
        f"scaled by an independent factor in 1 +- {100 * record['spread']:g} %, {points} such "
        f"neighbours, each with {tables} tables (a table: its own seeds for the friction's random "
        "parts, the GMS asperities and the friction field over position, `FrictionVariation`), "
        f"simulated with the sub-step{'s' if len(substeps) > 1 else ''} "
        f"{', '.join(f'{h * 1e6:g} us' for h in substeps)}. A per-table claim (C1, C2, C3, C5, "
        f"C6) is decided on each of the {per_point * tables} draws; a population claim (C4, C7) "
        f"on each of the {per_point} neighbours over its {tables} tables (C4: the median over the "
        "tables of each table's median PID settling time, against twice the median of PPR's "
        "worst; C7: the pulses of every table and position pooled, per direction). The paper's table "
        "is one draw from a random table, so a claim **holds** for a preset when it holds at the "
        f"preset's nominal point and its pass rate is at least {100 * record['hold_share']:.0f} %; "
        f"it holds **at the stretch** when, besides, the pass rate is at least "
        f"{100 * record['stretch_share']:.0f} %. C1 reads the paper's own words (issue 22): "
        f"{by_id('C1').paper}. "
        + _tables_text(record, tuple(names)) + " "
        + _provenance(record, computed, stale) + "\n\n"
        f"Today's LuGre preset (`{presets.PAPER}`) and `{COMPARED_PRESET}` side by side "
        f"({CELL_LEGEND}; in brackets the claim's number on the preset's own table at its "
        "nominal parameters, 10 us, as the claims table at the top decides it; C1 and C4 s, C2 "
        "um, C3 and C5 steps of 6, C6 um forward, C7 um, the 5th percentile of the pulses in the "
        "smaller direction):\n\n"
        + _side_by_side(scored, compared) + "\n\n"
        + _search_text() + "\n\n"
        + (round3 + "\n\n" if (round3 := search_round3.text()) else "")
        + keeps_table1.text(measured) + "\n\n"
        f"Every preset ({CELL_LEGEND}):\n\n" + table + "\n\n"
        "Whose verdict: each column is that preset's robust verdict over its draws. The "
        "claims table at the top gives the same claims (same definitions, protocols and "
        "thresholds, `ppr.fidelity.claims`; C4 and C7 decided on one table) decided once on the "
        "nominal plant of this run; for the same preset the number in brackets is that nominal "
        "value.\n\n"
        f"The model with the most claims holding is **{best}** ({scored[best]['claims_holding']} of {len(CLAIMS)}, "
        f"{scored[best]['claims_holding_stretch']} at the stretch). "
        "What it still misses, and why:\n\n" + miss_text + "\n"
    )
    data = {
        "scores": "computed in this run" if computed else "recorded",
        "stale": stale,
        "most_claims": best,
        "compared": list(compared),
        **{k: v for k, v in record.items() if k != "presets"},
        "presets": {n: {**scored[n], "parameters": runs.get(n, {}).get("parameters")} for n in names},
        "calibration_settings": {n: runs[n].get("settings", {}) for n in names if n in runs},
        "keeps_table1": {n: {"values_in": m.values_in, "measures_as_table1": m.keeps, "seconds": m.seconds,
                             "identification": None if m.check is None else m.check.to_json(),
                             "refused": m.refused} for n, m in measured.items()},
    }
    claims = ()
    if plant is not None:
        of_run = next((measured[n] for n in measured if plant == presets.get(n)), None)
        claims = (keeps_table1.claim(keeps_table1.measure(plant) if of_run is None else of_run),)
    return Section("fidelity", "Fidelity: friction models calibrated to the claims", body, data=data,
                   claims=claims)


def _search_text() -> str:
    """The search behind the Table 1 preset (issue 15), from its record: budget, wall time,
    executor, the claims met and never met together, and the preset's robust verdict."""
    r = presets.search_record(presets.GMS_KEEPS_TABLE1)
    met = r["conflicts_per_simulation"]["met"]
    never = r["conflicts_per_simulation"]["pairs_never_met_together"]
    chosen = r["preset"]
    settings = r["settings"]
    objective = (f"each candidate on {settings['draws']} draws of the robust scoring (neighbours "
                 f"within +-{100 * settings['spread']:g} %), a claim held on at least "
                 f"{100 * settings['share']:.1f} % of them" if settings.get("draws")
                 else "each candidate on its nominal tables, a claim held on all of them")
    rates = ", ".join(f"{k} {100 * v:.0f} %" for k, v in chosen["pass_rates"].items())
    headline = all(chosen["pass_rates"][k] >= STRETCH_SHARE for k in ("C1", "C2"))
    return (
        f"`{presets.GMS_KEEPS_TABLE1}` keeps every Table 1 value (levels, and `K_s` as "
        + ("the presliding range at break-away, Eq. 24" if chosen["parameters"].get("stiffness_kept", "breakaway") == "breakaway"
           else "the initial stiffness of the contact")
        + ") and takes only what the paper did not measure from the "
        f"search `ppr.fidelity.search` (`benches/search_table1.py`): {r['evaluations']} "
        f"simulated tables (budget {r['budget']}) of {r['candidates']} GMS candidates in "
        f"{r['seconds'] / 60:.0f} min on a {r['executor']}; objective: claims held first, then "
        f"margins, {objective}. Simulations meeting each claim: "
        + ", ".join(f"{k} {v}" for k, v in met.items()) + "; never met together in one "
        "simulation: " + (", ".join("+".join(p) for p in never) or "none") + ". The preset is "
        f"candidate #{chosen['candidate']}, {chosen['claims_holding']} of {len(CLAIMS)} claims "
        f"by the search's own criterion at search time, before issue 22 re-read C1 and the hold "
        f"rule and made Table 2's ramp restart on a sign change of the error (it unwound then) "
        f"(its search-time scoring: {rates}; today's scores are in the tables). It "
        + ("holds" if headline else "does not hold")
        + " the paper's headline (C1 and C2 at >= 90 %), so `ppr.Plant.paper()` "
        + ("could take its friction" if headline else "keeps `LuGre.paper()`") + ".")


def with_robust_verdicts(sections: list[Section], fidelity: Section, preset: str | None) -> list[Section]:
    """``sections`` with each claim C1-C7 of the claims table (decided once, at the run plant's
    nominal parameters) also giving its robust verdict: the pass rate over the neighbourhood
    of ``preset`` (the run plant's preset name, from the scores of ``fidelity``), so that a
    claim which holds at its nominal point but on few of its neighbours says both. Unchanged
    when the run plant is no scored preset."""
    scored = fidelity.data.get("presets", {}).get(preset) if preset is not None else None
    if not scored:
        return sections
    spread = 100 * fidelity.data["spread"]
    hold_share, stretch_share = 100 * fidelity.data["hold_share"], 100 * fidelity.data["stretch_share"]
    by_claim = {c["id"]: c for c in scored["claims"]}
    source = "recorded scores" if fidelity.data["scores"] == "recorded" else "scores computed in this run"
    out = []
    for section in sections:
        claims = []
        for claim in section.claims:
            entry = by_claim.get(claim.name.split(":", 1)[0])
            if entry is not None and claim.name.startswith(f"{entry['id']}: "):
                rate = 100 * entry["pass_rate"]
                verdict = (f"so it holds for the preset (nominal and >= {hold_share:.0f} %)" if entry["holds"]
                           else f"so it does not hold for the preset (that needs the nominal point and "
                                f">= {hold_share:.0f} %)")
                verdict += (f", and at the stretch (>= {stretch_share:.0f} %)" if entry["holds_stretch"]
                            else f", not at the stretch (>= {stretch_share:.0f} %)")
                nominal = "holds" if claim.holds else "does not hold"
                claim = dataclasses.replace(claim, note=(
                    f"{claim.note}; it {nominal} at the nominal parameters and on {rate:.0f} % of the "
                    f"{entry['rate_over']} {entry['unit_of_rate']} of preset `{preset}`'s +-{spread:g} % "
                    f"neighbourhood ({source}, fidelity section), {verdict}"))
            claims.append(claim)
        out.append(dataclasses.replace(section, claims=tuple(claims)))
    return out
