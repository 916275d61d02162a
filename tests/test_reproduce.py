"""`ppr reproduce --quick`: the report, its HTML and JSON, the claims and the figures."""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import os
import re
import stat
from pathlib import Path

import pytest

import ppr
from ppr.cli import main

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    """The report folder and what went to stderr (not a terminal)."""
    out = tmp_path_factory.mktemp("reproduce") / "report"
    err = io.StringIO()
    umask = os.umask(0o022)  # the modes below are this umask's
    try:
        with contextlib.redirect_stderr(err):
            assert main(["reproduce", "--quick", "--out", str(out)]) == 0
    finally:
        os.umask(umask)
    return out, err.getvalue()


@pytest.fixture(scope="module")
def report(run: tuple[Path, str]) -> Path:
    return run[0]


def test_the_report_gets_the_umask(report):
    assert stat.S_IMODE(report.stat().st_mode) == 0o755
    for name in ("report.md", "report.html", "results.json"):
        assert stat.S_IMODE((report / name).stat().st_mode) == 0o644, name


def test_the_three_documents_exist(report):
    for name in ("report.md", "report.html", "results.json"):
        assert (report / name).stat().st_size > 1000, name
    # nothing half-written or staged is left beside it
    assert sorted(p.name for p in report.parent.iterdir()) == ["report"]


def test_every_claim_has_both_values_and_a_verdict(report):
    results = json.loads((report / "results.json").read_text())
    claims = results["claims"]
    assert len(claims) >= 15
    for c in claims:
        assert set(c) >= {"name", "unit", "paper", "simulated", "holds"}, c
        assert c["paper"] not in (None, ""), c
        assert c["simulated"] not in (None, ""), c
        assert isinstance(c["holds"], bool), c
    assert results["quick"] is True
    assert results["ppr_version"] == ppr.__version__


def test_claims_table_in_markdown_matches_json(report):
    md = (report / "report.md").read_text()
    results = json.loads((report / "results.json").read_text())
    held = sum(c["holds"] for c in results["claims"])
    assert f"## Claims of the paper ({held} of {len(results['claims'])} hold)" in md
    for c in results["claims"]:
        assert c["name"].replace("|", "\\|") in md


def test_figures_are_valid_pngs_and_linked(report):
    md = (report / "report.md").read_text()
    linked = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md)
    assert len(linked) >= 6
    for name in linked:
        data = (report / name).read_bytes()
        assert data[:8] == PNG, name
        assert len(data) > 10_000, name  # a drawn figure, not an empty canvas
    results = json.loads((report / "results.json").read_text())
    listed = [f for e in results["experiments"].values() for f in e["figures"]]
    assert sorted(listed) == sorted(linked)


def test_html_is_self_contained(report):
    page = (report / "report.html").read_text()
    images = re.findall(r'<img [^>]*src="([^"]+)"', page)
    assert len(images) >= 6
    assert all(src.startswith("data:image/png;base64,") for src in images)
    assert "<table>" in page and "</html>" in page
    assert "http://" not in page.replace("https://doi.org", "")


def test_paper_figure_numbers_appear_in_the_figure_titles(report):
    md = (report / "report.md").read_text()
    for fig in ("Fig. 6", "Fig. 8", "Fig. 14", "Fig. 15", "Fig. 16"):
        assert f"*{fig} (simulated)" in md, fig


def test_the_fidelity_section_reports_the_recorded_scores(report):
    from ppr.fidelity import recording

    record = recording.load()
    results = json.loads((report / "results.json").read_text())
    fidelity = results["fidelity"]
    assert fidelity["scores"] == "recorded" and fidelity["stale"] == []
    assert (fidelity["ppr_version"], fidelity["scored_utc"]) == (record["ppr_version"], record["scored_utc"])
    scored = results["experiments"]["fidelity"]["presets"]
    assert set(scored) == set(record["presets"])
    best = fidelity["most_claims"]
    assert scored[best]["claims_holding"] == max(f["claims_holding"] for f in scored.values())
    md = (report / "report.md").read_text()
    assert "## Fidelity: friction models calibrated to the claims" in md
    assert f"scored by ppr {record['ppr_version']} on {record['scored_utc']}" in md
    for c in scored[best]["claims"]:
        if not c["holds"]:  # every miss is explained in the report
            assert f"**{c['id']} not reproduced**" in md, c["id"]


def test_plain_progress_lines_per_section_when_not_a_terminal(run):
    """One line when a section starts, one with its seconds when it ends; no bar."""
    report, err = run
    timed = json.loads((report / "results.json").read_text())["section_seconds"]
    count = len(timed)
    lines = err.splitlines()
    assert len(lines) == 2 * count and "\r" not in err
    for k, title in enumerate(timed):
        assert lines[2 * k] == f"[{k + 1}/{count}] {title} ...", lines[2 * k]
        done = re.fullmatch(rf"\[{k + 1}/{count}\] (.+): done in (\d+\.\d) s", lines[2 * k + 1])
        assert done and done[1] == title, lines[2 * k + 1]
        assert float(done[2]) == pytest.approx(timed[title], abs=0.06)


def test_the_fidelity_section_sets_the_compared_preset_beside_paper_with_the_claims_tables_numbers(report):
    """One definition per claim: the claims table's values (this run, the `paper` plant) are
    the nominal numbers the fidelity section gives for `paper`."""
    from ppr.fidelity import COMPARED_PRESET, recording

    md = (report / "report.md").read_text()
    assert f"| claim | statement | pass rate over | `paper` | `{COMPARED_PRESET}` |" in md
    recorded = {c["id"]: c for c in recording.load()["presets"]["paper"]["claims"]}
    results = json.loads((report / "results.json").read_text())
    seen = []
    for claim in results["claims"]:
        cid = claim["name"].split(":")[0]
        if cid not in recorded:
            continue
        seen.append(cid)
        r = recorded[cid]
        assert claim["holds"] == r["nominal_holds"], cid
        if isinstance(claim["simulated"], str):
            assert claim["simulated"] == f"{r['number']:.0f} {r['unit']}", cid
        else:
            assert claim["simulated"] == r["number"], cid
    assert sorted(seen) == [f"C{k}" for k in range(1, 8)]


def test_the_fidelity_section_reports_the_table1_search_from_its_record(report):
    """The Table 1 preset's evidence: the search's budget, wall time and conflicts, the chosen
    candidate and the Plant.paper() decision, all as recorded (issue 15)."""
    from ppr import presets

    md = (report / "report.md").read_text()
    r = presets.search_record()
    assert f"{r['evaluations']} simulated tables (budget {r['budget']})" in md
    assert f"in {r['seconds'] / 60:.0f} min on a {r['executor']}" in md
    chosen = r["preset"]
    assert f"candidate #{chosen['candidate']}, {chosen['claims_holding']} of 7 claims" in md
    met = r["conflicts_per_simulation"]["met"]
    assert "Simulations meeting each claim: " + ", ".join(f"{k} {v}" for k, v in met.items()) in md
    headline = chosen["pass_rates"]["C1"] >= 0.9 and chosen["pass_rates"]["C2"] >= 0.9
    assert ("could take its friction" if headline else "keeps `LuGre.paper()`") in md
    # the preset reported is the one the recorded fidelity scores hold
    from ppr.fidelity import recording

    assert presets.get(presets.GMS_KEEPS_TABLE1).friction == presets.gms_keeps_table1(**chosen["parameters"])
    # the record's count is the recording's scoring of it with the ramp the search ran, unwinding
    # on a sign change of the error (PPR.paper() restarts it since issue 22)
    from ppr.fidelity.robust import robust_claims

    unwound = dataclasses.replace(ppr.PPR.paper(), ramp_on_sign_change="unwind")
    again = robust_claims(presets.get(presets.GMS_KEEPS_TABLE1), points=recording.POINTS,
                          tables=recording.TABLES, spread=recording.SPREAD,
                          substeps=recording.SUBSTEPS, seed=recording.SEED, ppr=unwound)
    assert again.holding == chosen["claims_holding"]
    assert recording.load()["presets"][presets.GMS_KEEPS_TABLE1]["claims_holding"] >= again.holding


def _section(md: str, title: str) -> str:
    """The markdown of the section whose heading starts with ``title``, to the next heading."""
    start = md.index(f"\n## {title}")
    end = md.find("\n## ", start + 1)
    return md[start:end if end >= 0 else len(md)]


def test_the_backward_presliding_is_one_number_in_the_section_and_the_claims_table(report):
    """One experiment gives one number (issue 20: 10.50 um in the section and Fig. 12,
    17.33 um in C6's note): the table of the presliding section, C6's note and results.json
    read the same runs."""
    md = (report / "report.md").read_text()
    results = json.loads((report / "results.json").read_text())
    forward, backward = results["experiments"]["presliding"]["ranges_mm"]["this run (LuGre)"]
    row = re.search(r"\| this run \(LuGre\) \| ([\d.]+) \| ([\d.]+) \|", _section(md, "Presliding"))
    assert row and (float(row[1]), float(row[2])) == (round(forward * 1e3, 2), round(backward * 1e3, 2))
    c6 = next(c for c in results["claims"] if c["name"].startswith("C6: "))
    note = re.search(r"presliding ([\d.]+) / ([\d.]+) um", c6["note"])
    assert note and (note[1], note[2]) == (row[1], row[2]), (c6["note"], row[0])
    assert c6["simulated"] == pytest.approx(forward * 1e3)


def test_the_design_section_shows_the_range_its_rule_uses(report):
    """E_I comes from G_r T_s / K_s with the identified T_s and K_s (``ppr.design``), which the
    section shows, not the ranges read at the friction peak."""
    md = _section((report / "report.md").read_text(), "Design")
    results = json.loads((report / "results.json").read_text())["experiments"]["design"]
    shown = re.findall(r"G_r T_s / K_s = ([\d.]+) / ([\d.]+) um, so E_I = (\d+) x 1 um = (\d+) um", md)
    assert len(shown) == 2, md
    for (fwd, bwd, counts, limit), label in zip(shown, ("this run (LuGre)", "elasto-plastic")):
        design = results[label]
        ranges = design["presliding_ranges_at_breakaway_mm"]
        assert (fwd, bwd) == (f"{ranges[0] * 1e3:.2f}", f"{ranges[1] * 1e3:.2f}")
        assert float(limit) == pytest.approx(design["pulse_error_limit"] * 1e3)
        # the rule: the largest whole count strictly below the smaller range
        assert int(counts) < min(ranges) * 1e3 <= int(counts) + 1
    assert "largest whole number of sensor counts below the smaller presliding range," not in md


def test_a_claim_says_both_its_nominal_and_its_robust_verdict(report):
    """C2 holds at the nominal parameters but on 25 % of its neighbourhood: its note says both."""
    from ppr.fidelity import recording

    recorded = {c["id"]: c for c in recording.load()["presets"]["paper"]["claims"]}
    claims = json.loads((report / "results.json").read_text())["claims"]
    for claim in claims:
        cid = claim["name"].split(":")[0]
        if cid not in recorded:
            continue
        r = recorded[cid]
        nominal = "holds" if claim["holds"] else "does not hold"
        assert (f"it {nominal} at the nominal parameters and on {100 * r['pass_rate']:.0f} % of the "
                f"{r['rate_over']} {r['unit_of_rate']} of preset `paper`") in claim["note"], claim["note"]
        assert ("so it holds for the preset (nominal and >= 50 %)" if r["holds"]
                else "so it does not hold for the preset") in claim["note"], claim["note"]
        assert (", and at the stretch (>= 90 %)" if r["holds_stretch"]
                else ", not at the stretch (>= 90 %)") in claim["note"], claim["note"]
    c2 = next(c for c in claims if c["name"].startswith("C2: "))
    assert c2["holds"] and not recorded["C2"]["holds"]  # the case of the issue, as recorded


def test_the_fidelity_section_says_which_presets_measure_as_table1(report):
    """Issue 22's "keeps Table 1", computed in the run: each preset's identification against
    Table 1 is the one ppr.fidelity.table1_identification gives, named in the markdown with
    its misses, and the run plant's verdict is in the claims table."""
    from ppr import presets
    from ppr.fidelity import table1_identification
    from ppr.report.keeps_table1 import values_in

    results = json.loads((report / "results.json").read_text())
    kept = results["experiments"]["fidelity"]["keeps_table1"]
    assert list(kept) == list(presets.names())
    md = _section((report / "report.md").read_text(), "Fidelity")
    for name in presets.names():
        check = table1_identification(presets.get(name))
        assert kept[name]["identification"] == json.loads(json.dumps(check.to_json())), name
        assert kept[name]["values_in"] == values_in(presets.get(name))
        assert kept[name]["measures_as_table1"] == (kept[name]["values_in"] and check.holds)
        assert f"| `{name}` | " in md and check.summary() in md, name
    row = next(c for c in results["claims"] if c["name"].startswith("the table keeps Table 1"))
    assert row["holds"] == kept[presets.PAPER]["measures_as_table1"]
