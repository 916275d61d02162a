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
    table2 = ppr.PPR.paper()
    same = ppr.VariablePPR(pulse_start=0.1, pulse_growth=0.0, ramp_on_sign_change=table2.ramp_on_sign_change)
    for step in PAPER_STEPS + [0.03]:
        a = ppr.simulate(PLANT, same, reference=step, duration=2.0)
        b = ppr.simulate(PLANT, table2, reference=step, duration=2.0)
        for name in ("position", "control", "region"):
            assert np.array_equal(getattr(a, name), getattr(b, name)), (step, name)


def test_the_growing_level_removes_the_overshoot_after_pulses_without_losing_speed():
    """Where Table 2 overshoots more than 2 um, the growing level overshoots less than half;
    its slowest settling over the 18 steps is no slower than Table 2's, both unwinding the ramp
    on a sign change of the error (Eq. 19, the rule of the search and VariablePPR's default).
    Table 2 restarting the ramp (``PPR.paper()``) is faster than either."""
    steps = PAPER_STEPS + UNTESTED_STEPS
    fixed = metrics(dataclasses.replace(ppr.PPR.paper(), ramp_on_sign_change="unwind"), steps)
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
    assert slowest(metrics(ppr.PPR.paper(), steps)) < slowest(grown)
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


# --- ImpulsiveControl ----------------------------------------------------------------------

IMPULSIVE = dataclasses.asdict(ppr.ImpulsiveControl())


@pytest.mark.parametrize("field, bad, text, allowed", [
    ("switch_error", 0.0, "0.0", "> 0 mm"),
    ("tolerance", 0.05, "0.05", "<= switch_error = 0.04 mm"),
    ("pulse_height", -0.06, "-0.06", "> 0 V"),
    ("model_gain", 0.0, "0.0", "> 0 mm/sample^2"),
    ("model_offset", float("inf"), "inf", "finite (mm)"),
    ("stop_time", -0.02, "-0.02", ">= 0 s"),
    ("kd", float("nan"), "NaN", ">= 0 V s/mm"),
])
def test_impulsive_bad_input_names_the_field(field, bad, text, allowed):
    check_invalid(lambda: ppr.ImpulsiveControl(**{**IMPULSIVE, field: bad}),
                  f"controller.{field}", text, allowed)


@pytest.mark.parametrize("call, name", [
    (lambda: ppr.pulse_compensators.identify_pulse_model(PLANT, -0.06), "height"),
    (lambda: ppr.pulse_compensators.identify_pulse_model(PLANT, 0.06, widths=(2, 2)), "widths"),
    (lambda: ppr.pulse_compensators.identify_pulse_model(PLANT, 0.06, widths=(0, 1)), "widths"),
    (lambda: ppr.pulse_compensators.identify_pulse_model(PLANT, 0.06, settle=0.0), "settle"),
    # pulses below breakaway do not move the axis: no model to fit
    (lambda: ppr.pulse_compensators.identify_pulse_model(PLANT, 0.01), "height"),
])
def test_pulse_model_identification_bad_input(call, name):
    with pytest.raises(ppr.InvalidParameter) as info:
        call()
    assert info.value.name == name


def test_the_default_model_is_the_one_identified_on_table_1():
    c = ppr.ImpulsiveControl()
    m = ppr.pulse_compensators.identify_pulse_model(PLANT, c.pulse_height)
    assert (m.gain, m.offset) == (c.model_gain, c.model_offset)
    assert ppr.ImpulsiveControl.from_model(m, kp=c.kp, kd=c.kd, switch_error=c.switch_error,
                                           tolerance=c.tolerance, stop_time=c.stop_time) == c
    # a longer pulse travels further, and the fit is within one sensor count
    assert list(m.displacements) == sorted(m.displacements) and m.residual <= 1e-3
    # fitted without the 3-sample pulse, the model predicts its measured travel to a count
    held_out = ppr.pulse_compensators.identify_pulse_model(PLANT, c.pulse_height, widths=(1, 2, 4, 5))
    assert abs(held_out.displacement(3) - m.displacements[m.widths.index(3)]) <= 1e-3


def test_impulsive_steps_like_simulate_bit_for_bit():
    for reference in (0.1, -0.05, 0.02):
        assert_same_as_simulate(PLANT, ppr.ImpulsiveControl(), reference)


def test_pulses_remove_the_stall_of_their_pd_law():
    """Its PD law alone stalls short of 1 um on every paper step (the P-control stall band);
    with the pulses every step settles to 1 um within 2 s, by pulses, not overshooting more
    than the tuning's 1.5 um bound."""
    c = ppr.ImpulsiveControl()
    pd = metrics(ppr.PID(kp=c.kp, kd=c.kd), PAPER_STEPS)
    pulsed = metrics(c, PAPER_STEPS)
    for step, alone, m in zip(PAPER_STEPS, pd, pulsed):
        assert math.isnan(alone.settling_time) and abs(alone.final_error) > 1e-3, step
        assert m.settling_time < 2.0 and abs(m.final_error) <= 1e-3, (step, m)
        assert m.pulse_count >= 1 and m.overshoot_abs <= 1.5e-3, (step, m)


def test_impulsive_sweeps_over_its_dotted_paths():
    heights = [0.06, 0.08]
    sweep = ppr.MonteCarlo(plant=PLANT, controller=ppr.ImpulsiveControl(), reference=0.05,
                           vary={"controller.pulse_height": ppr.Grid(heights)}, duration=1.0)
    rows = sweep.run(progress=False).data
    assert list(rows["controller.pulse_height"]) == heights
    for row, h in zip(rows, heights):
        want = ppr.simulate(PLANT, ppr.ImpulsiveControl(pulse_height=h), reference=0.05,
                            duration=1.0).step_metrics()
        assert (row["settling_time"], row["pulse_count"]) == (want.settling_time,
                                                              want.pulse_count)
    toml = parse_config({"base": {"controller": "impulsive", "reference": 0.05, "duration": 1.0},
                         "vary": {"controller.pulse_height": {"grid": heights}}})
    assert toml.spec.controller == ppr.ImpulsiveControl()
    assert toml.spec.run(progress=False).data.tobytes() == rows.tobytes()


@pytest.mark.parametrize("controller", [ppr.VariablePPR(), ppr.ImpulsiveControl()],
                         ids=["VariablePPR", "ImpulsiveControl"])
def test_sweeps_are_bit_identical_for_any_thread_count_and_chunking(controller):
    sweep = ppr.MonteCarlo(plant=PLANT, controller=controller,
                           vary={"reference": ppr.SignedUniform(0.005, 0.5),
                                 "controller.kp": ppr.Uniform(0.8, 1.2)},
                           duration=0.5, seed=13)
    one = sweep.run(trials=10, threads=1, progress=False).data
    two = sweep.run(trials=10, threads=2, chunk_size=3, progress=False).data
    assert one.tobytes() == two.tobytes()


def test_the_stepper_reports_region_and_ramp():
    c = ppr.VariablePPR().stepper()
    c.step(0.1, 0.0)
    assert (c.region, c.ramp) == (1, 0.0)
    i = ppr.ImpulsiveControl().stepper()
    i.step(0.1, 0.0)
    assert (i.region, i.ramp) == (0, None)
