"""The report says only what is true (issue 11, part 3): notes name the model that was run,
claims are judged against the paper's numbers, "never" is never shown as a time, and the
claims table and the fidelity section use one definition per claim."""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest

from ppr import presets
from ppr.experiments.robustness import robustness
from ppr.experiments.steps import step_comparison
from ppr.fidelity import robust_claims
from ppr.fidelity.claims import PULSE_PROTOCOL, STEPS_PROTOCOL, by_id
from ppr.fidelity.evidence import PID_DURATION, Evidence, StepRow, gather
from ppr.report import ident_sections, loop_sections, pulse_sections

#: How the notes may write each friction model.
MODEL_WORDS = {
    "LuGre": ("LuGre",), "StictionSpring": ("StictionSpring", "stiction spring"),
    "GMS": ("GMS",), "ElastoPlastic": ("ElastoPlastic", "elasto-plastic"),
    "DwellStiction": ("DwellStiction",), "Coulomb": ("Coulomb friction model",),
}


def _claims(plant, folder):
    pair = ident_sections.studies(plant)
    comparison = step_comparison(plant)
    sections = [
        loop_sections.analysis_section(plant),
        ident_sections.identification_section(pair, folder),
        ident_sections.presliding_section(pair, folder),
        ident_sections.design_section(pair),
        pulse_sections.pulses_section(plant, folder, quick=True),
        loop_sections.steps_section(plant, folder, comparison),
        loop_sections.pid_search_section(plant, folder, quick=True),
        loop_sections.robustness_section(plant, folder),
        loop_sections.slips_section(plant, comparison),
    ]
    return [c for s in sections for c in s.claims]


@pytest.mark.parametrize("name", ["paper", "stiction_spring"])
def test_every_claim_note_names_the_model_that_was_run_and_no_other(name, tmp_path):
    plant = presets.get(name)
    run = type(plant.friction).__name__
    notes = [c.note for c in _claims(plant, tmp_path) if c.note]
    assert notes
    for note in notes:
        assert any(w in note for w in MODEL_WORDS[run]), note
        for model, words in MODEL_WORDS.items():
            if model != run:
                assert not any(w in note for w in words), (model, note)


def test_ks_is_judged_against_the_papers_72_and_79(tmp_path):
    """A plant twice as stiff as Table 1, identified exactly (its own K_s): the claim fails;
    identified at the paper's 72 / 79 (within 10 %): it holds."""
    paper = presets.get("paper")
    stiff = dataclasses.replace(paper, friction=dataclasses.replace(
        paper.friction, stiffness_forward=144.0, stiffness_backward=158.0))
    study, ep = ident_sections.studies(stiff)

    def ks_claim(forward, backward):
        s = dataclasses.replace(study, identified=dataclasses.replace(
            study.identified, stiffness_forward=forward, stiffness_backward=backward))
        section = ident_sections.presliding_section((s, ep), tmp_path)
        return next(c for c in section.claims if c.name.startswith("K_s"))

    own = ks_claim(144.0, 158.0)
    assert own.paper == "72 / 79" and not own.holds
    assert ks_claim(72.0 * 1.08, 79.0 * 0.93).holds
    assert not ks_claim(72.0 * 1.12, 79.0).holds


def test_a_loaded_step_that_never_settles_makes_the_worst_settling_never(monkeypatch, tmp_path):
    """Loaded runs of 0.1 s: no step settles; the load claim says 'never', never a time."""
    plant = presets.get("paper")
    monkeypatch.setattr(loop_sections, "robustness", lambda p: robustness(p, duration=0.1))
    section = loop_sections.robustness_section(plant, tmp_path)
    (claim,) = section.claims
    assert "worst settling never" in claim.simulated
    assert not claim.holds
    assert "6 never settle within the 0.1 s run" in claim.note
    assert not re.search(r"settling [0-9.]+ s", claim.simulated)


def test_c4_and_c1_never_show_a_time_beyond_the_run():
    never, fast = math.nan, 0.3
    ppr = tuple(StepRow(s, fast, 0.0, 0.0, 0.0) for s in (0.05, 0.1, 0.2, -0.05, -0.1, -0.2))
    pid = tuple(StepRow(s, never if k < 4 else 1.2, 20.0, 1e-3, 0.0) for k, s in enumerate(
        (0.05, 0.1, 0.2, -0.05, -0.1, -0.2)))
    ev = Evidence(substep=10e-6, ppr=ppr, pid=pid)
    c4 = by_id("C4").decide(ev)
    assert "worst never" in c4.detail and "median never" in c4.detail
    times = [float(x) for x in re.findall(r"(\d+\.\d+)", c4.detail)]
    assert max(times) <= PID_DURATION, c4.detail
    c1 = by_id("C1").decide(Evidence(substep=10e-6, ppr=pid, pid=pid))
    assert math.isnan(c1.number) and not c1.holds and c1.margin > 0
    assert "never" in c1.detail


def test_the_pulse_claim_is_c7_with_its_protocol_and_agrees_with_the_fidelity_score(tmp_path):
    plant = presets.get("paper")
    section = pulse_sections.pulses_section(plant, tmp_path, quick=True)
    (claim,) = section.claims
    c7 = by_id("C7")
    assert claim.name.startswith("C7") and PULSE_PROTOCOL in claim.criterion
    assert "conditioning pulse" in section.body and PULSE_PROTOCOL in section.body
    fidelity = robust_claims(plant, points=1, substeps=(10e-6,), claims=(c7,)).score("C7").nominal
    assert claim.simulated == fidelity.number and claim.holds == fidelity.holds


def test_the_step_claims_are_c1_to_c5_on_the_fidelity_protocol(tmp_path):
    plant = presets.get("paper")
    comparison = step_comparison(plant)
    ours = loop_sections.step_evidence(comparison)
    theirs = gather(plant, ("ppr_steps", "pid_steps"))
    for a, b in zip(ours.ppr + ours.pid, theirs.ppr + theirs.pid):
        assert a.step == b.step
        np.testing.assert_allclose([a.settling_time, a.overshoot, a.overshoot_abs, a.longest_stuck],
                                   [b.settling_time, b.overshoot, b.overshoot_abs, b.longest_stuck])
    section = loop_sections.steps_section(plant, tmp_path, comparison)
    ids = [c.name.split(":")[0] for c in section.claims if c.name.startswith("C")]
    assert ids == ["C1", "C2", "C3", "C4", "C5"]
    assert all(STEPS_PROTOCOL in c.criterion for c in section.claims if c.name.startswith("C"))
