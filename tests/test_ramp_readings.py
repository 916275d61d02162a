"""The readings of PPR's ramp on a sign change of the error on the presets
(ppr.fidelity.ramp_readings, the report's ramp-readings section)."""

from __future__ import annotations

import math

import ppr
from ppr.experiments.slips import slip_study
from ppr.experiments.steps import step_comparison
from ppr.fidelity import ramp_readings
from ppr.report.ramp_readings_section import ramp_readings_section


def test_the_quick_section_measures_every_reading_on_paper():
    s = ramp_readings_section(quick=True)
    assert s.data["presets"] == ["paper"]
    figures = s.data["readings"]["paper"]
    assert set(figures) == {"unwind", "restart", "flip"}
    for rule in ramp_readings.RULES:
        assert f"| `paper` | {rule} |" in s.body
    # Sec. 4: the second ramp drives the table back "within 0.2 s" when it restarts
    assert figures["restart"]["slips"] > 0
    assert figures["restart"]["slip_worst_correction_s"] <= 0.2
    # the flipped ramp hunts: some of the six steps never settle
    assert any(t is None for t in figures["flip"]["ppr_settling_s"])
    # the reading does not touch the PID
    assert figures["unwind"]["pid_settling_s"] == figures["restart"]["pid_settling_s"]


def test_the_table_2_reading_is_the_slips_section_of_the_report():
    plant = ppr.Plant.paper()
    rule = ppr.PPR.paper().ramp_on_sign_change
    study = slip_study(plant, step_comparison(plant).ppr)
    worst = max(s.correction_time for s in study.slips)
    measured = ramp_readings.measure("paper", rule)
    assert measured["slips"] == len(study.slips)
    assert math.isclose(measured["slip_worst_correction_s"], worst)
