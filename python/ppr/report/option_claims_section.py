"""Report section: the claims C1-C7 held under each physics option tried, on each base preset,
read from the recording (:mod:`ppr.fidelity.option_claims`; it does not rescore)."""

from __future__ import annotations

from typing import Any

from .._core import __version__
from ..fidelity import option_claims
from ..fidelity.claims import CLAIMS
from ..formatting import markdown_table
from .fidelity_section import CELL_LEGEND, claim_cell
from .section import Section

#: The command that re-records the option scores.
RECORD_COMMAND = "python -m ppr.fidelity.option_claims --rescore"


def _held(row: dict[str, Any]) -> set[str]:
    return {c["id"] for c in row["claims"] if c["holds"]}


def table(record: dict[str, Any]) -> str:
    """Markdown table of ``record``: a row per option, per base the cells of C1-C7
    (:func:`ppr.report.fidelity_section.claim_cell`, without the number) and the claims held."""
    bases = record["bases"]
    rows = []
    for name, _ in record["options"]:
        cells: list[str] = [f"`{name}`"]
        for b in bases:
            row = record["scores"][name][b]
            if "skipped" in row:
                cells += ["-"] * len(CLAIMS) + ["skipped"]
            else:
                cells += [claim_cell(row, c.id, number=False) for c in CLAIMS]
                cells.append(f"{row['claims_holding']} of {len(CLAIMS)}")
        rows.append(tuple(cells))
    header = ["option", *(f"`{b}` {h}" for b in bases for h in [*(c.id for c in CLAIMS), "held"])]
    return markdown_table(header, rows)


def changes(record: dict[str, Any]) -> dict[str, dict[str, dict[str, list[str]]]]:
    """Per base, per option: the claims it adds over ``none`` and those it removes."""
    out: dict[str, dict[str, dict[str, list[str]]]] = {}
    for b in record["bases"]:
        none = _held(record["scores"]["none"][b])
        out[b] = {}
        for name, _ in record["options"][1:]:
            row = record["scores"][name][b]
            if "skipped" not in row:
                held = _held(row)
                out[b][name] = {"adds": sorted(held - none), "removes": sorted(none - held)}
    return out


def _changes_text(found: dict[str, dict[str, dict[str, list[str]]]]) -> str:
    lines = []
    for b, by_option in found.items():
        for key, verb in (("adds", "add a claim over `none`"), ("removes", "remove one")):
            hits = [f"`{n}` ({', '.join(c[key])})" for n, c in by_option.items() if c[key]]
            lines.append(f"- on `{b}`, options that {verb}: " + (", ".join(hits) if hits else "none"))
    return "\n".join(lines)


def option_claims_section() -> Section:
    """The recorded option scores, with their provenance and staleness."""
    record = option_claims.load()
    stale = option_claims.stale(record)
    skipped = [f"`{n}` on `{b}`: {r['skipped']}" for n, by_base in record["scores"].items()
               for b, r in by_base.items() if "skipped" in r]
    catalogue = "\n".join(f"- `{n}`: {d}" for n, d in record["options"])
    not_tried = "\n".join(f"- {n}: {why}" for n, why in record["not_tried"].items())
    provenance = (f"Recorded (`ppr/data/option_scores.json`) by ppr {record['ppr_version']} on "
                  f"{record['scored_utc']}, {record['seconds']:.0f} s on {record['threads']} threads; "
                  f"`{RECORD_COMMAND}` re-records it.")
    for part in record.get("partial_rescorings", []):
        rows = ", ".join(f"`{n}`" for n in part["options"])
        provenance += (f" {'Rows' if len(part['options']) > 1 else 'Row'} {rows} "
                       f"{'were' if len(part['options']) > 1 else 'was'} scored on "
                       f"{part['scored_utc']} ({part['seconds']:.0f} s on {part['threads']} threads, "
                       "`--rescore --only`), the other rows' fingerprints checked against the code.")
    if stale:
        provenance += (" **The recording is stale**: " + "; ".join(stale) + f". It describes the code as it "
                       f"was when scored, not ppr {__version__}.")
    found = changes(record)
    body = (
        "Each physics option of issue 22, off by default in the core, switched on alone at one setting "
        "on the base presets `paper` (Table 1 + LuGre) and `gms_keeps_table1`, and scored as the presets "
        f"are scored: {record['points']} neighbours (every friction parameter, the option's own included, "
        f"scaled in 1 +- {100 * record['spread']:g} %) x {record['tables']} tables, one "
        f"{1e6 * record['substeps_s'][0]:g} us sub-step; a claim holds when it holds at the nominal point "
        f"and on >= {100 * record['hold_share']:.0f} % of the neighbourhood. The first row, `none`, is the "
        "base itself (the fidelity section's scores of the preset), so each row reads against it. "
        f"{provenance} The settings, and why, are in `ppr.fidelity.option_claims`'s documentation:\n\n"
        f"{catalogue}\n\nSkipped (not applicable): " + ("; ".join(skipped) or "none") + ".\n\n"
        f"{CELL_LEGEND}:\n\n" + table(record) + "\n\n" + _changes_text(found) + "\n\n"
        + ("Not tried:\n\n" + not_tried + "\n" if not_tried else "Every option of issue 22's list was tried.\n")
    )
    return Section("option_claims", "Fidelity: the claims under each physics option", body,
                   data={"recorded": record, "stale": stale, "changes": found})
