"""`ppr.pulse_compensators`: PPR with a growing pulse level and impulsive control, on Table 1.

Each controller: bad input names the field; the `.stepper()` loop against `ppr.Axis`
reproduces `ppr.simulate` bit for bit; a closed-loop behaviour on Table 1 (computed against
Table 2's PPR, not typed in); a sweep over one of its dotted paths, in `ppr.MonteCarlo` and
in the TOML configuration.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import ppr
from ppr.monte_carlo.config import parse_config
from test_axis import assert_same_as_simulate
from test_validation import check_invalid

PLANT = ppr.Plant.paper()
PAPER_STEPS = [0.05, -0.05, 0.1, -0.1, 0.2, -0.2]
UNTESTED_STEPS = [0.005, -0.005, 0.01, -0.01, 0.02, -0.02, 0.03, -0.03, 0.3, -0.3, 0.5, -0.5]


def metrics(controller, steps):
    return [ppr.simulate(PLANT, controller, reference=s, duration=2.0).step_metrics()
            for s in steps]


def slowest(ms) -> float:
    return max(m.settling_time if math.isfinite(m.settling_time) else math.inf for m in ms)


# --- VariablePPR ---------------------------------------------------------------------------

@pytest.mark.parametrize("field, bad, text, allowed", [
    ("pulse_start", 0.2, "0.2", "<= pulse_level = 0.1 V"),
    ("pulse_start", -0.01, "-0.01", ">= 0 V"),
    ("pulse_growth", -0.02, "-0.02", ">= 0 V/sample"),
    ("pulse_growth", float("nan"), "NaN", ">= 0 V/sample"),
    ("target_tolerance", 4e-3, "0.004", "<= pulse_error_limit"),
])
def test_variable_ppr_bad_input_names_the_field(field, bad, text, allowed):
    check_invalid(lambda: ppr.VariablePPR(**{field: bad}), f"controller.{field}", text, allowed)


def test_variable_ppr_steps_like_simulate_bit_for_bit():
    for reference in (0.1, -0.03, 0.5):
        assert_same_as_simulate(PLANT, ppr.VariablePPR(), reference)


def test_a_constant_level_is_table_2_bit_for_bit():
    """With pulse_start = pulse_level the generic state machine is Table 2's PPR."""
    same = ppr.VariablePPR(pulse_start=0.1, pulse_growth=0.0)
    for step in PAPER_STEPS + [0.03]:
        a = ppr.simulate(PLANT, same, reference=step, duration=2.0)
        b = ppr.simulate(PLANT, ppr.PPR.paper(), reference=step, duration=2.0)
        for name in ("position", "control", "region"):
            assert np.array_equal(getattr(a, name), getattr(b, name)), (step, name)


def test_the_growing_level_removes_the_overshoot_after_pulses_without_losing_speed():
    """Where Table 2 overshoots more than 2 um, the growing level overshoots less than half;
    its slowest settling over the 18 steps is no slower than Table 2's."""
    steps = PAPER_STEPS + UNTESTED_STEPS
    fixed = metrics(ppr.PPR.paper(), steps)
    grown = metrics(ppr.VariablePPR(), steps)
    bad = [i for i, m in enumerate(fixed) if m.overshoot_abs > 2e-3]
    assert len(bad) >= 3, [steps[i] for i in bad]  # the several-um overshoots exist
    for i in bad:
        if fixed[i].pulse_count and grown[i].overshoot_abs >= fixed[i].overshoot_abs / 2:
            # the one allowed exception: an overshoot of the first, large move, before any
            # near-target pulse (the same with either level)
            assert abs(steps[i]) >= 0.3 and \
                abs(grown[i].overshoot_abs - fixed[i].overshoot_abs) < 0.1e-3, steps[i]
    assert sum(grown[i].overshoot_abs < fixed[i].overshoot_abs / 2 for i in bad) >= len(bad) - 1
    assert slowest(grown) <= slowest(fixed)
    assert slowest(grown[:6]) <= slowest(fixed[:6])
    assert all(m.final_error == pytest.approx(0.0, abs=1e-3) for m in grown)


def test_variable_ppr_sweeps_over_its_dotted_paths():
    sweep = ppr.MonteCarlo(plant=PLANT, controller=ppr.VariablePPR(), reference=0.03,
                           vary={"controller.pulse_start": ppr.Grid([0.04, 0.1])},
                           duration=1.0)
    rows = sweep.run(progress=False).data
    assert list(rows["controller.pulse_start"]) == [0.04, 0.1]
    for row in rows:
        c = dataclasses.replace(ppr.VariablePPR(), pulse_start=float(row["controller.pulse_start"]))
        want = ppr.simulate(PLANT, c, reference=0.03, duration=1.0).step_metrics()
        assert row["overshoot_abs"] == want.overshoot_abs
    # the 0.1 V start is Table 2, whose +30 um overshoot the growing level removes
    assert rows["overshoot_abs"][0] < rows["overshoot_abs"][1] / 2
    toml = parse_config({"base": {"controller": "variable_ppr", "reference": 0.03,
                                  "duration": 1.0, "gains": {"pulse_growth": 0.02}},
                         "vary": {"controller.pulse_start": {"grid": [0.04, 0.1]}}})
    assert toml.spec.controller == ppr.VariablePPR()
    again = toml.spec.run(progress=False).data
    assert again["overshoot_abs"].tobytes() == rows["overshoot_abs"].tobytes()
