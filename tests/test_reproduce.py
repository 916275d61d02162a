"""`ppr reproduce --quick`: the report, its HTML and JSON, the claims and the figures."""

from __future__ import annotations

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
def report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("reproduce") / "report"
    umask = os.umask(0o022)  # the modes below are this umask's
    try:
        assert main(["reproduce", "--quick", "--out", str(out)]) == 0
    finally:
        os.umask(umask)
    return out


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


def test_fidelity_claims_of_the_chosen_preset_are_in_results_json(report):
    results = json.loads((report / "results.json").read_text())
    fidelity = results["fidelity"]
    families = results["experiments"]["fidelity"]["families"]
    assert fidelity["preset"] in families
    claims = fidelity["claims"]
    assert [c["id"] for c in claims] == [f"C{k}" for k in range(1, 8)]
    for c in claims:
        assert 0.0 <= c["pass_rate"] <= 1.0, c
        assert c["holds"] == (c["pass_rate"] >= 0.9), c
        assert c["number"] is not None and c["detail"], c
    # the preset is the family with the most claims holding
    most = max(f["claims_holding"] for f in families.values())
    assert families[fidelity["preset"]]["claims_holding"] == most
    md = (report / "report.md").read_text()
    assert "## Fidelity: friction models calibrated to the claims" in md
    for c in claims:
        if not c["holds"]:  # every miss is explained in the report
            assert f"**{c['id']} not reproduced**" in md, c["id"]
