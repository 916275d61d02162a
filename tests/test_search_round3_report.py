"""ppr.report.search_round3: the round-3 searches worded from their packaged records."""

from __future__ import annotations

import copy

import pytest

from ppr.report import search_round3


@pytest.fixture(scope="module")
def records():
    out = {s: search_round3.record(s) for s in search_round3.RECORDS}
    assert all(r is not None for r in out.values()), "a round-3 record is not packaged"
    return out


def test_every_record_is_worded_with_its_budget_and_conflicts(records):
    text = search_round3.text()
    for space, r in records.items():
        assert f"**{space}**" in text
        assert f"{r['evaluations']} simulated tables (budget {r['budget']})" in text
        never = r["conflicts_per_simulation"]["pairs_never_met_together"]
        assert ", ".join("+".join(p) for p in never) in text
        for entry in r.get("robust", []):
            assert f"candidate #{entry['index']} over the" in text
            assert entry["identification"]["summary"] in text


def test_the_verdict_is_the_best_measuring_candidate(records):
    scored = [(s, e) for s, r in records.items() for e in r.get("robust", [])
              if e["identification"]["holds"]]
    text = search_round3.text()
    if not scored:
        assert "No robustly scored candidate measures as Table 1" in text
    else:
        best = max(e["claims_holding"] for _, e in scored)
        assert f"{best} of 7 claims" in text
        assert ("is met." if best >= 6 else "is not met.") in text


def test_no_record_no_text(monkeypatch):
    monkeypatch.setattr(search_round3, "record", lambda space: None)
    assert search_round3.text() == ""


def test_a_measuring_candidate_with_six_claims_meets_the_target(monkeypatch, records):
    space, r = next(iter(records.items()))
    r = copy.deepcopy(r)
    entry = copy.deepcopy(r["robust"][0])
    entry["claims_holding"] = 6
    entry["identification"] = {"holds": True, "summary": "measures as Table 1"}
    r["robust"] = [entry]
    monkeypatch.setattr(search_round3, "record", lambda s: r if s == space else None)
    assert "is met." in search_round3.text()
