"""``print(result)`` is a summary of a few lines, not every array (issue 20: 61 kB for one
replay)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import ppr
from ppr.report import Reproduction
from ppr.report.claims_table import Claim
from ppr.report.section import Section

PAPER = ppr.Plant.paper()


def test_a_simulation_result_prints_in_a_few_lines():
    run = ppr.simulate(PAPER, ppr.PPR.paper(), reference=0.1, duration=2.0)
    text = str(run)
    assert text == repr(run) and len(text.splitlines()) <= 4 and len(text) < 500, text
    m = run.step_metrics()
    assert text.startswith("SimulationResult: 2 s at 250 Hz, 501 samples")
    assert "controller PPR(kp=1.0" in text
    assert f"final error {m.final_error * 1e3:.3g} um" in text
    assert f"settling to +-1 um {m.settling_time:.3f} s" in text
    assert "peak command 0.2 V" in text


def test_a_long_open_loop_replay_stays_short():
    voltages = np.linspace(0.0, 1.0, 5000)
    run = ppr.simulate(PAPER, ppr.OpenLoop(voltages), reference=0.1, duration=20.0)
    text = repr(run)
    assert len(text) < 500 and "settling to +-1 um never" in text, text
    assert "5001 samples" in text


def test_a_reproduction_prints_in_two_lines():
    claim = Claim(name="C1", unit="s", paper="0.5", simulated=0.3, holds=True, criterion="<=")
    sections = tuple(Section(key=f"s{i}", title="t", body="x" * 10_000, claims=(claim,)) for i in range(12))
    text = repr(Reproduction(folder=Path("out"), sections=sections, seconds=6.25))
    assert text == "Reproduction: out, 12 sections in 6.2 s\n  12 of 12 claims of the paper hold"
