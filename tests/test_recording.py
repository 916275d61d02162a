"""The recorded fidelity scores: packaged, read by the report with their provenance, checked
for staleness, and recomputed by ``--rescore`` / ``python -m ppr.fidelity.rescore``."""

from __future__ import annotations

import dataclasses
import datetime
import json
import re
from importlib import resources

import numpy as np
import pytest

from ppr import presets
from ppr.fidelity import recording
from ppr.fidelity.claims import CLAIMS, ClaimValue
from ppr.fidelity.robust import stochastic
from ppr.fidelity.rescore import main as rescore_main
from ppr.report.fidelity_section import fidelity_section


@pytest.fixture(scope="module")
def record() -> dict:
    return recording.load()


def test_the_recording_is_package_data_and_scores_every_preset(record):
    path = resources.files("ppr").joinpath("data", "fidelity_scores.json")
    assert json.loads(path.read_text()) == record
    assert set(record["presets"]) == set(presets.names())
    assert record["points"] == recording.POINTS and record["substeps_s"] == list(recording.SUBSTEPS)
    assert record["tables"] == recording.TABLES
    scored = datetime.datetime.fromisoformat(record["scored_utc"])
    assert scored.utcoffset() == datetime.timedelta(0)
    assert record["ppr_version"]
    for name, entry in record["presets"].items():
        claims = entry["claims"]
        assert [c["id"] for c in claims] == [c.id for c in CLAIMS], name
        for c in claims:
            assert 0.0 <= c["pass_rate"] <= 1.0 and c["detail"], (name, c)
            # holds: at the nominal point and on >= 50 % of the draws; the stretch: >= 90 %
            assert c["holds"] == (c["nominal_holds"] and c["pass_rate"] >= record["hold_share"]), (name, c)
            assert c["holds_stretch"] == (c["nominal_holds"] and c["pass_rate"] >= record["stretch_share"]), \
                (name, c)
        assert (record["hold_share"], record["stretch_share"]) == (0.5, 0.9)
        assert entry["claims_holding"] == sum(c["holds"] for c in claims)
        assert entry["claims_holding_stretch"] == sum(c["holds_stretch"] for c in claims)
        assert entry["mean_pass_rate"] == pytest.approx(np.mean([c["pass_rate"] for c in claims]))
        assert entry["points"] == record["points"] and entry["tables"] == record["tables"]
        assert entry["stochastic"] == stochastic(presets.get(name)), name
        for c, spec in zip(claims, CLAIMS):  # per-table rates over the draws, population over points
            draws = record["points"] * len(record["substeps_s"])
            assert c["unit_of_rate"] == spec.unit_of_rate, (name, c["id"])
            assert c["rate_over"] == draws * (record["tables"] if spec.pooled is None else 1), (name, c["id"])


def test_the_packaged_recording_describes_this_code(record):
    """Fails when a preset's parameters or a claim's definition change without re-recording
    (``python -m ppr.fidelity.rescore --out python/ppr/data/fidelity_scores.json``)."""
    assert recording.stale(record) == []


def test_stale_catches_a_changed_neighbourhood(record, monkeypatch):
    """Issue 22: the neighbourhood's draws follow the order of the scaled parameters; a
    parameter moved or added there changes every score though no preset's value changed."""
    from ppr.fidelity import parameter_neighbourhood

    assert recording.stale(record) == []
    real = parameter_neighbourhood.friction_paths
    monkeypatch.setattr(recording, "friction_paths", lambda plant: real(plant)[::-1])
    reasons = recording.stale(record)
    assert reasons and all("neighbourhood of preset" in r for r in reasons)
    assert len(reasons) == len(presets.names())


def test_staleness_names_what_changed(record):
    changed = json.loads(json.dumps(record))
    changed["presets"]["lugre"]["fingerprint"] = "0" * 16
    del changed["presets"]["gms"]
    changed["presets"]["retired"] = changed["presets"]["paper"]
    changed["claims_fingerprint"] = "x"
    reasons = recording.stale(changed)
    assert reasons == ["the claims' fingerprint changed since",
                       "preset 'gms' was not scored",
                       "the parameters of preset 'lugre' changed since",
                       "'retired' is no longer a preset"]


def test_the_plant_fingerprint_follows_every_parameter():
    paper = presets.get("paper")
    assert recording.plant_fingerprint(paper) == recording.plant_fingerprint(presets.paper())
    stiffer = dataclasses.replace(paper, friction=dataclasses.replace(
        paper.friction, stiffness_forward=paper.friction.stiffness_forward * 1.001))
    heavier = dataclasses.replace(paper, inertia=paper.inertia * 1.001)
    prints = {recording.plant_fingerprint(p) for p in (paper, stiffer, heavier, presets.get("lugre"))}
    assert len(prints) == 4


def test_the_plant_fingerprint_follows_an_option_when_on_and_leaves_it_out_when_off():
    # off (amplitude or resolution 0) a run is bit-identical to the plant without the option
    paper = presets.get("paper")
    off = dataclasses.replace(paper, ripple_period=0.1, ripple_phase=2.0, command_resolution=0.0)
    assert recording.plant_fingerprint(off) == recording.plant_fingerprint(paper)
    on = [dataclasses.replace(paper, ripple_amplitude=0.01),
          dataclasses.replace(paper, ripple_amplitude=0.01, ripple_period=0.1),
          dataclasses.replace(paper, ripple_amplitude=0.01, ripple_phase=2.0),
          dataclasses.replace(paper, command_resolution=1e-3)]
    prints = {recording.plant_fingerprint(p) for p in [paper, *on]}
    assert len(prints) == 5


def test_staleness_names_which_part_of_the_claims_changed(record):
    changed = json.loads(json.dumps(record))
    changed["claims_fingerprint"] = "x"
    changed["claims_fingerprints"] = {**record["claims_fingerprints"], "code": "0" * 16, "decisions": "1" * 16}
    assert recording.stale(changed) == [
        "the code that computes the evidence or decides the claims changed since",
        "the claims' decisions on the fixed synthetic evidence changed since"]


def test_stale_catches_a_change_in_a_claims_computation(record, monkeypatch):
    """Issue 22: not only a threshold or a statement; a threshold constant read inside a
    decision, a decision function replaced, or an edit of the code that computes the
    evidence makes the recording stale, and stale() says which."""
    from ppr.fidelity import claims, decision_code

    assert recording.stale(record) == []
    # a module constant read inside C1's decision (the code's text is unchanged)
    monkeypatch.setattr(claims, "C1_ALL_WITHIN", 1.2)
    assert recording.stale(record) == ["the claims' decisions on the fixed synthetic evidence changed since"]
    monkeypatch.undo()
    assert recording.stale(record) == []

    # C1's decide replaced by one that decides the same on the probes but reads 0.55 s as 0.5 s
    c1 = CLAIMS[0]

    def lenient(ev):
        value = c1.decide(ev)
        times = sorted(r.settling_time for r in ev.ppr)
        return value if not 0.5 < times[3] <= 0.55 else dataclasses.replace(value, holds=True, margin=0.0)

    assert [lenient(ev) for ev in decision_code.PROBES] == [c1.decide(ev) for ev in decision_code.PROBES]
    monkeypatch.setattr(recording, "CLAIMS", (dataclasses.replace(c1, decide=lenient), *CLAIMS[1:]))
    assert recording.stale(record) == ["the code that computes the evidence or decides the claims changed since"]
    monkeypatch.undo()

    # an edit of the code that computes the evidence (ppr.fidelity.evidence's source)
    real = decision_code._source_tree

    def edited(obj):
        tree = real(obj)
        return tree + ["an edit"] if obj is decision_code.evidence else tree

    monkeypatch.setattr(decision_code, "_source_tree", edited)
    assert recording.stale(record) == ["the code that computes the evidence or decides the claims changed since"]


def test_the_code_digest_ignores_docstrings_and_follows_the_called_experiments():
    from ppr.fidelity import decision_code

    names = {f"{f.__module__}.{f.__qualname__}" for f in decision_code.called_functions()}
    # the presliding run and its peak, the pulses' positioning: computed outside ppr.fidelity
    assert {"ppr.identify.protocol.presliding_run", "ppr.experiments.identification.first_peak",
            "ppr.experiments.identification.presliding_peak", "ppr.experiments.pulses.at_position"} <= names
    assert not any(n.startswith(("ppr.simulation", "ppr.monte_carlo")) for n in names)

    tree = decision_code.text_tree
    documented = 'def f(x):\n    """One docstring."""\n    return x + 0.5  # a comment\n'
    redocumented = 'def f(x):\n    """Another docstring,\n    and the comment gone."""\n\n    return (x\n            + 0.5)\n'
    bare = "def f(x):\n    return x + 0.5\n"
    edited = "def f(x):\n    return x + 0.6\n"
    assert tree(documented) == tree(redocumented) == tree(bare) != tree(edited)


def test_the_claims_fingerprint_follows_a_threshold_and_a_statement(monkeypatch):
    before = recording.claims_fingerprint()
    c1 = CLAIMS[0]

    def within_0_6_s(ev):  # C1 with 0.6 s instead of 0.5 s
        worst = max(r.settling_time for r in ev.ppr)
        return ClaimValue(worst, worst <= 0.6, max(worst - 0.6, 0.0), "")

    monkeypatch.setattr(recording, "CLAIMS", (dataclasses.replace(c1, decide=within_0_6_s), *CLAIMS[1:]))
    threshold = recording.claims_fingerprint()
    monkeypatch.setattr(recording, "CLAIMS", (dataclasses.replace(c1, statement="other"), *CLAIMS[1:]))
    statement = recording.claims_fingerprint()

    def median_within_3_s(tables):  # C4's population decision with 3.0 s instead of 2.5 s
        m = float(np.median([r.settling_time for ev in tables for r in ev.pid]))
        return ClaimValue(m, 1.0 <= m <= 3.0, 0.0, "")

    c4 = dataclasses.replace(CLAIMS[3], pooled=median_within_3_s)
    monkeypatch.setattr(recording, "CLAIMS", (*CLAIMS[:3], c4, *CLAIMS[4:]))
    pooled = recording.claims_fingerprint()
    monkeypatch.setattr(recording, "CLAIMS", CLAIMS)
    assert recording.claims_fingerprint() == before
    assert len({before, threshold, statement, pooled}) == 4


def test_the_report_reads_the_recording_and_says_from_which_version_and_date(record):
    section = fidelity_section()
    assert section.data["scores"] == "recorded" and section.data["stale"] == []
    assert "**recorded scores**" in section.body
    assert f"scored by ppr {record['ppr_version']} on {record['scored_utc']}" in section.body
    assert "--rescore" in section.body and "stale" not in section.body
    assert f"{record['points']} such neighbours, each with {record['tables']} tables" in section.body
    assert section.data["most_claims"] == recording.most_claims(record)


def test_the_report_sets_the_compared_preset_beside_paper_claim_by_claim(record):
    from ppr.fidelity import COMPARED_PRESET

    section = fidelity_section()
    assert section.data["compared"] == ["paper", COMPARED_PRESET] and COMPARED_PRESET in record["presets"]
    header = f"| claim | statement | pass rate over | `paper` | `{COMPARED_PRESET}` |"
    assert header in section.body
    lines = section.body.split(header, 1)[1].splitlines()[2:]
    for spec, line in zip(CLAIMS, lines):
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip("|"))]
        assert cells[:3] == [spec.id, spec.statement.replace("|", "\\|"), spec.unit_of_rate], line
        for cell, name in zip(cells[3:], ("paper", COMPARED_PRESET)):
            c = next(x for x in record["presets"][name]["claims"] if x["id"] == spec.id)
            assert cell.strip("*").startswith(f"{100 * c['pass_rate']:.0f} %"), (name, cell)
            assert cell.startswith("**") == c["holds"], (name, cell)
            number = "n/a" if c["number"] is None else f"{c['number']:.3g}"
            assert cell.endswith(f"({number})"), (name, cell)


def test_a_stale_recording_is_flagged_in_the_report(record, monkeypatch):
    changed = json.loads(json.dumps(record))
    changed["presets"]["paper"]["fingerprint"] = "0" * 16
    monkeypatch.setattr(recording, "load", lambda: changed)
    section = fidelity_section()
    assert "**The recording is stale**: the parameters of preset 'paper' changed since" in section.body
    assert section.data["stale"] == ["the parameters of preset 'paper' changed since"]


def test_rescore_computes_the_scores_in_this_run(record, monkeypatch):
    monkeypatch.setattr(presets, "names", lambda: ("paper",))
    section = fidelity_section(rescore=True, points=1)
    assert section.data["scores"] == "computed in this run"
    assert "computed in this run (`--rescore`" in section.body and "recorded scores" not in section.body
    assert section.data["points"] == 1 and list(section.data["presets"]) == ["paper"]
    fresh = section.data["presets"]["paper"]["claims"]
    # the nominal evaluation (first sub-step, calibrated parameters) is the recorded one
    recorded = record["presets"]["paper"]["claims"]
    assert [(c["number"], c["detail"]) for c in fresh] == [(c["number"], c["detail"]) for c in recorded]
    # 1 point x 1 sub-step x 8 tables, all alike: `paper` has no random friction
    assert section.data["tables"] == recording.TABLES and not section.data["presets"]["paper"]["stochastic"]
    assert all(c["pass_rate"] in (0.0, 1.0) for c in fresh)


def test_the_rescore_command_writes_a_recording_and_keeps_the_other_presets(tmp_path, capsys):
    out = tmp_path / "scores.json"
    assert rescore_main(["--points", "1", "--only", "paper", "--out", str(out)]) == 0
    first = json.loads(out.read_text())
    assert list(first["presets"]) == ["paper"] and first["points"] == 1
    assert recording.stale(first) == [f"preset {n!r} was not scored" for n in presets.names()[1:]]
    kept = {**first["presets"]["paper"], "kept": True}
    first["presets"]["lugre"] = kept
    out.write_text(json.dumps(first))
    assert rescore_main(["--points", "1", "--only", "paper", "--out", str(out)]) == 0
    second = json.loads(out.read_text())
    assert second["presets"]["lugre"] == kept
    assert second["presets"]["paper"] == first["presets"]["paper"]
    assert "wrote" in capsys.readouterr().out
    with pytest.raises(SystemExit):  # other points than the kept scores
        rescore_main(["--points", "2", "--only", "paper", "--out", str(out)])
    with pytest.raises(SystemExit):  # other tables than the kept scores
        rescore_main(["--points", "1", "--tables", "2", "--only", "paper", "--out", str(out)])
