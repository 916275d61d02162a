"""The fidelity section's account of the round-3 searches (issue 22), read from their records.

Three searches of :func:`ppr.fidelity.search` ran with ``benches/search_table1.py``: over
:func:`ppr.fidelity.search_space.round3_space` (round 2's GMS space with the lag law and the
position field), over its one-element part
(:func:`~ppr.fidelity.search_space.round3_single_space`, the contacts whose presliding is
linear) and over the deterministic one-element contacts
(:func:`~ppr.fidelity.search_space.round3_linear_space`, on the robust draws). Their records,
``ppr/data/search_round3*.json``, hold the budget, the wall time, the executor, the
conflicts (claims never met together, in how many simulations), the best candidates and the
robust scores of the best few with their identification against Table 1. This module only
reads and words them; nothing is simulated here.
"""

from __future__ import annotations

import json
from importlib import resources
from typing import Any

from ..fidelity.claims import CLAIMS

#: The records, by the space searched.
RECORDS = {"round3": "search_round3.json", "round3_single": "search_round3_single.json",
           "round3_linear": "search_round3_linear.json"}
#: What each space is, in words.
SPACES = {"round3": "round 2's GMS space (2-8 elements there, 1-8 here) with the lag law "
                    "(Lampaert's C / |s(v)| or a constant rate) and the position field (a random "
                    "texture and the screw's 4 mm periodic part)",
          "round3_single": "the same on one element (linear presliding: the contacts whose "
                           "identification can give back Table 1's K_s)",
          "round3_linear": "one deterministic element (no asperity spread, no position field: "
                           "the identification then gives back Table 1), each candidate scored on "
                           "its first neighbourhood draws"}


def record(space: str) -> dict[str, Any] | None:
    """The packaged record of the round-3 search over ``space`` (a key of :data:`RECORDS`), or
    None when it is not packaged."""
    path = resources.files("ppr").joinpath("data", RECORDS[space])
    if not path.is_file():
        return None
    data: dict[str, Any] = json.loads(path.read_text())
    return data


def _rates(entry: dict[str, Any]) -> str:
    return ", ".join(f"{'**' if c['holds'] else ''}{c['id']} {100 * c['pass_rate']:.0f} %"
                     f"{'**' if c['holds'] else ''}" for c in entry["claims"])


def _one(space: str, r: dict[str, Any]) -> str:
    conflicts = r["conflicts_per_simulation"]
    never = conflicts["pairs_never_met_together"]
    met = ", ".join(f"{k} {v}" for k, v in conflicts["met"].items())
    best = r["best"][0]
    lines = [
        f"- **{space}** ({SPACES[space]}): {r['evaluations']} simulated tables (budget {r['budget']}) "
        f"of {r['candidates']} candidates in {r['rounds']} rounds, {r['seconds'] / 60:.0f} min on a "
        f"{r['executor']} ({r['evaluations_per_second']:.2g} tables/s; load average at the end "
        f"{r['machine']['load_average_at_end'][0]:.1f})"
        + "".join(f"; {x['note']} ({x['evaluations']} evaluations)" for x in r.get("sessions", [])[:-1])
        + f"; a claim held by a candidate on {100 * r['settings']['share']:.0f} % of its evaluations"
        + (f" ({r['settings']['draws']} neighbourhood draws each)" if r["settings"].get("draws") else "")
        + f". Simulations meeting each claim: {met}; "
        f"the most claims met at once {conflicts['most_met_at_once']}; never met together in one "
        "simulation: " + (", ".join("+".join(p) for p in never) or "none") + ". "
        f"The best candidate by the search's criterion (#{best['index']}) holds {best['count']} "
        f"at its tables ({', '.join(best['held']) or 'none'}).",
    ]
    for entry in r.get("robust", []):
        ident = entry.get("identification", {})
        lines.append(
            f"  - candidate #{entry['index']} over the +-{100 * entry['spread']:g} % neighbourhood "
            f"({entry['points']} points x {entry['tables']} tables): {entry['claims_holding']} of "
            f"{len(CLAIMS)} held (nominal and >= {100 * entry['hold_share']:.0f} %): {_rates(entry)}; "
            f"identification: {ident.get('summary', 'not run')}.")
    return "\n".join(lines)


def text() -> str:
    """The round-3 searches in words: one bullet per packaged record, and the verdict on the
    issue's target (6 of 7 under a preset that measures as Table 1); empty when none is
    packaged."""
    records = {s: r for s in RECORDS if (r := record(s)) is not None}
    if not records:
        return ""
    scored = [(s, e) for s, r in records.items() for e in r.get("robust", [])]
    measuring = [(s, e) for s, e in scored if e.get("identification", {}).get("holds")]
    best = max(measuring, key=lambda se: se[1]["claims_holding"], default=None)
    verdict = ("No robustly scored candidate measures as Table 1" if best is None else
               f"The best that measures as Table 1 is {best[0]} #{best[1]['index']}, "
               f"{best[1]['claims_holding']} of {len(CLAIMS)} claims")
    target = best is not None and best[1]["claims_holding"] >= 6
    return ("The round-3 searches (issue 22; `benches/search_table1.py --space round3 | round3_single | "
            "round3_linear`, "
            "records `ppr/data/search_round3*.json`, every evaluation in `benches/search_round3*_history.json.gz`):\n\n"
            + "\n".join(_one(s, r) for s, r in records.items()) + "\n\n"
            + verdict + "; "
            + ("the target (6 of 7 under a preset that measures as Table 1) is met."
               if target else "the target (6 of 7 under a preset that measures as Table 1) is not met."))
