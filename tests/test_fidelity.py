"""`ppr.fidelity`: the claims' decisions, the targets, calibration (recovers known parameters)
and the robust pass rates."""

from __future__ import annotations

import dataclasses
import math
import re
import sys

import numpy as np
import pytest

import ppr
from ppr.fidelity import (CLAIM_TARGETS, CLAIMS, Breakaway, ClaimMargin, Presliding,
                          PulseDisplacement, StepMetric, Target, calibrate, evaluate_targets,
                          neighbourhood, robust_claims, with_values)
import ppr.fidelity.families  # noqa: F401
from ppr.fidelity.claims import by_id, evaluate
from ppr.fidelity.evidence import Evidence, Loading, StepRow, first_peak, pulse_train

STEPS = (0.05, 0.1, 0.2, -0.05, -0.1, -0.2)


def spring_plant(**friction) -> ppr.Plant:
    return dataclasses.replace(ppr.Plant.paper(),
                               friction=dataclasses.replace(ppr.StictionSpring.paper(), **friction))


def rows(settling, overshoot, stuck=None, overshoot_abs=None):
    stuck = stuck or [0.0] * 6
    overshoot_abs = overshoot_abs or [o * abs(s) / 100 for o, s in zip(overshoot, STEPS)]
    return tuple(StepRow(s, t, o, a, k) for s, t, o, a, k in zip(STEPS, settling, overshoot, overshoot_abs, stuck))


def evidence(**kw) -> Evidence:
    base = dict(substep=1e-5,
                ppr=rows([0.3] * 6, [0.5] * 6, overshoot_abs=[1e-3] * 6),
                pid=rows([1.5, 1.6, 1.8, 1.2, 2.0, 1.7], [12, 20, 30, 0, 15, 40], [0.4, 0.35, 0, 0, 0, 0]),
                loading=(Loading(1, 4e-3, 0.43, 0.44), Loading(-1, 5e-3, 0.66, 0.67)),
                pulses={1: np.array([2e-3, 3.5e-3]), -1: np.array([1.5e-3, 4e-3])})
    base.update(kw)
    return Evidence(**base)


def test_every_claim_holds_on_evidence_made_to_meet_it_with_zero_margin():
    for cid, v in evaluate(evidence()).items():
        assert v.holds and v.margin == 0.0, (cid, v)


@pytest.mark.parametrize("claim, change", [
    # C1: 3 of 6 within 0.5 s (all within 1.0 s); one step beyond 1.0 s; one that never settles
    ("C1", dict(ppr=rows([0.3] * 3 + [0.51, 0.6, 0.9], [0.5] * 6, overshoot_abs=[1e-3] * 6))),
    ("C1", dict(ppr=rows([0.3] * 5 + [1.01], [0.5] * 6, overshoot_abs=[1e-3] * 6))),
    ("C1", dict(ppr=rows([0.3] * 5 + [math.nan], [0.5] * 6, overshoot_abs=[1e-3] * 6))),
    ("C2", dict(ppr=rows([0.3] * 6, [0.5] * 6, overshoot_abs=[1e-3] * 5 + [1.6e-3]))),
    ("C3", dict(pid=rows([1.5] * 6, [12, 20, 30, 0, 9, 70], [0.4, 0.4, 0, 0, 0, 0]))),   # 3 of 6 in band
    ("C3", dict(pid=rows([1.5] * 6, [12, 20, 30, 15, 4, 40], [0.4, 0.4, 0, 0, 0, 0]))),  # -0.1 mm below 5 %
    # C4: the median PID settling time below 1.0 s, above 2.5 s, "never" (3 of 6 never settle)
    ("C4", dict(pid=rows([0.5, 0.6, 0.5, 0.4, 0.9, 1.7], [12, 20, 30, 0, 15, 40], [0.4, 0.4, 0, 0, 0, 0]))),
    ("C4", dict(pid=rows([2.6, 2.7, 1.8, 1.2, 2.8, 2.9], [12, 20, 30, 0, 15, 40], [0.4, 0.4, 0, 0, 0, 0]))),
    ("C4", dict(pid=rows([1.5, math.nan, 1.8, math.nan, 2.0, math.nan], [12, 20, 30, 0, 15, 40],
                         [0.4, 0.4, 0, 0, 0, 0]))),
    ("C5", dict(pid=rows([1.5, 1.6, 1.8, 1.2, 2.0, 1.7], [12, 20, 30, 0, 15, 40], [0.4, 0.29, 0, 0, 0, 0]))),
    ("C6", dict(loading=(Loading(1, 4.6e-3, 0.43, 0.44), Loading(-1, 5e-3, 0.66, 0.67)))),
    ("C6", dict(loading=(Loading(1, 4e-3, 0.43, 0.44), Loading(-1, 4.4e-3, 0.66, 0.67)))),
    ("C6", dict(loading=(Loading(1, 4e-3, 0.39, 0.44), Loading(-1, 5e-3, 0.66, 0.67)))),
    ("C7", dict(pulses={1: np.array([2e-3, 2.5e-3]), -1: np.array([1.5e-3, 4e-3])})),  # spread < 1 um
    ("C7", dict(pulses={1: np.array([2e-3, 6.5e-3]), -1: np.array([1.5e-3, 4e-3])})),  # above 6 um
    ("C7", dict(pulses={1: np.array([2e-3, 3.5e-3]), -1: np.array([0.5e-3, 4e-3])})),  # below 1 um
])
def test_each_threshold_fails_its_claim_alone_with_a_positive_margin(claim, change):
    values = evaluate(evidence(**change))
    assert not values[claim].holds and values[claim].margin > 0, values[claim]
    others = {k: v.holds for k, v in values.items() if k != claim}
    # C4 compares with PPR's worst, so a PPR change may move it too; nothing else changes
    assert all(v for k, v in others.items() if not (claim == "C1" and k == "C4")), others


def test_c1_is_most_steps_within_half_a_second_and_every_one_within_one():
    """C1 in the paper's words (Sec. 4, "most of the tasks accomplished within 0.5 s"): 4 of 6
    within 0.5 s and all within 1.0 s holds; the margin moves with the 4th-best step before
    the count changes."""
    c1 = by_id("C1")
    assert "most of the tasks accomplished within 0.5 s" in c1.paper and "Sec. 4" in c1.paper

    def decide(times):
        return c1.decide(evidence(ppr=rows(times, [0.5] * 6, overshoot_abs=[1e-3] * 6)))

    two_late = decide([0.3, 0.3, 0.4, 0.5, 0.7, 1.0])
    assert two_late.holds and two_late.margin == 0.0 and two_late.number == 1.0
    assert "4 of 6 within 0.5 s" in two_late.detail
    # three late: fails, and the further the 4th-best step, the larger the margin (3 of 6 both)
    near, far = decide([0.3, 0.3, 0.4, 0.55, 0.7, 0.9]), decide([0.3, 0.3, 0.4, 0.8, 0.8, 0.9])
    assert not near.holds and not far.holds and 0 < near.margin < far.margin
    assert near.margin == pytest.approx(0.05 / 0.5)
    # all within 0.5 s but one step at 1.2 s: the worst step's distance from 1.0 s
    slow = decide([0.3] * 5 + [1.2])
    assert not slow.holds and slow.margin == pytest.approx(0.2) and slow.number == 1.2


def test_claim_margins_shrink_towards_holding():
    far = evaluate(evidence(loading=(Loading(1, 9e-3, 0.43, 0.44), Loading(-1, 5e-3, 0.66, 0.67))))["C6"]
    near = evaluate(evidence(loading=(Loading(1, 4.7e-3, 0.43, 0.44), Loading(-1, 5e-3, 0.66, 0.67))))["C6"]
    assert far.margin > near.margin > 0


def test_first_peak_stops_at_the_first_breakaway():
    t = np.r_[np.linspace(0, 0.44, 50), np.full(20, 0.2), np.linspace(0.2, 0.5, 40)]
    assert first_peak(t, 0.44) == 49
    creeping = np.r_[np.linspace(0, 0.2, 50), np.full(20, 0.21)]  # never armed: whole run
    assert first_peak(creeping, 0.44) == 50


def test_the_stiction_spring_presliding_is_its_elastic_range():
    # breakaway at T_s exactly, displacement T_s / K_s * G_r (to the sample rate's step)
    plant = spring_plant()
    got = evaluate_targets(plant, [Target(Breakaway(1), value=0.44, tolerance=0.005),
                                   Target(Presliding(1), value=0.44 / 72 * plant.screw_ratio * 1e3, tolerance=0.05),
                                   Target(Breakaway(-1), value=0.67, tolerance=0.007)], substep=50e-6)
    assert all(r.met for r in got), got


def test_identical_pulses_of_a_uniform_model_are_identical():
    x = pulse_train(ppr.Plant.table1(), 1, substep=50e-6)
    assert x.shape == (2,) and x[0] > 0
    assert x[0] == pytest.approx(x[1], abs=1e-9)


def test_targets_validate_their_arguments():
    with pytest.raises(ppr.InvalidParameter, match="direction"):
        Presliding(0)
    with pytest.raises(ppr.InvalidParameter, match="controller"):
        StepMetric("pi", 0.1)
    with pytest.raises(ppr.InvalidParameter, match="step"):
        StepMetric("pid", 0.3)
    with pytest.raises(ppr.InvalidParameter, match="metric"):
        StepMetric("pid", 0.1, "peak")
    with pytest.raises(ppr.InvalidParameter, match="claim = 'C8': must be one of C1, C2") as info:
        ClaimMargin("C8")
    assert (info.value.name, info.value.value) == ("claim", "'C8'")
    assert info.value.allowed.split(", ") == [c.id for c in CLAIMS]
    with pytest.raises(ppr.InvalidParameter, match="tolerance"):
        Target(Presliding(1), value=4.0, tolerance=0.0)
    with pytest.raises(ppr.InvalidParameter, match="high"):
        Target(Presliding(1), low=5.0, high=4.0)
    with pytest.raises(ppr.InvalidParameter):
        Target(Presliding(1), value=4.0, low=3.0, high=5.0)
    with pytest.raises(ppr.InvalidParameter, match="weight"):
        Target(PulseDisplacement(1), value=2.0, weight=-1.0)


def test_target_residuals():
    t = Target(Presliding(1), low=3.5, high=4.5, tolerance=0.5)
    assert t.residual(4.0) == 0.0 and t.met(4.0)
    assert t.residual(5.5) == pytest.approx(2.0) and not t.met(5.5)
    assert t.residual(2.5) == pytest.approx(-2.0)
    v = Target(Presliding(1), value=4.0, tolerance=0.5)
    assert v.residual(4.25) == pytest.approx(0.5) and v.met(4.25) and not v.met(4.6)
    assert [t.quantity.claim for t in CLAIM_TARGETS] == [c.id for c in CLAIMS]


def test_calibrate_rejects_bad_parameters_before_simulating(monkeypatch):
    import ppr.fidelity.calibration as cal

    monkeypatch.setattr(cal, "gather", lambda *a, **k: pytest.fail("simulated"))
    plant = spring_plant()
    with pytest.raises(ppr.InvalidParameter, match="plant.friction.statc_forward"):
        calibrate(plant, {"plant.friction.statc_forward": (0.3, 0.6)})
    with pytest.raises(ppr.InvalidParameter, match="low < high"):
        calibrate(plant, {"plant.friction.static_forward": (0.6, 0.3)})
    with pytest.raises(ppr.InvalidParameter, match="controller.kp"):
        calibrate(plant, {"controller.kp": (0.5, 2.0)})
    with pytest.raises(ppr.InvalidParameter, match="parameters"):
        calibrate(plant, {})
    with pytest.raises(ppr.InvalidParameter, match="targets"):
        calibrate(plant, {"plant.friction.static_forward": (0.3, 0.6)}, targets=[])


def test_calibrate_without_scipy_says_how_to_install_it(monkeypatch):
    import ppr.fidelity.calibration as cal

    monkeypatch.setattr(cal, "gather", lambda *a, **k: pytest.fail("simulated"))
    for name in [m for m in sys.modules if m == "scipy" or m.startswith("scipy.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "scipy", None)  # import scipy... raises ImportError
    with pytest.raises(ImportError, match=re.escape("pip install 'ppr[calibrate]'")):
        ppr.calibrate(spring_plant(), {"plant.friction.static_forward": (0.3, 0.6)})


def test_fit_table_states_every_unit():
    from ppr.fidelity.calibration import CalibrationResult, TargetResidual

    fit = CalibrationResult(
        parameters={"plant.friction.static_forward": 0.5, "plant.friction.stiffness_forward": 60.0},
        plant=spring_plant(), cost=1.0, evaluations=1, generations=1, seconds=0.0, message="",
        residuals=(TargetResidual("breakaway forward", "0.1 +- 0.001 V", "V", 0.1005, 0.5, True),
                   TargetResidual("settling", "0..0.5 s", "s", math.nan, math.nan, False)))
    table = fit.table()
    assert "| plant.friction.static_forward | 0.5 | N m |" in table
    assert "| plant.friction.stiffness_forward | 60 | N m/rad |" in table
    assert "| breakaway forward | 0.1 +- 0.001 V | 0.1005 V | 0.5 | yes |" in table
    assert "| settling | 0..0.5 s | n/a | n/a | **no** |" in table
    assert "residual [tolerances]" in table and "nan" not in table


def test_calibration_recovers_known_parameters():
    """Targets computed on a plant with known T_s and K_s (forward) are fitted from a box four
    times wider than the truth; the fit meets every target within its 1 % tolerance and
    recovers both parameters within 1 %."""
    base = spring_plant()
    truth = {"plant.friction.static_forward": 0.5, "plant.friction.stiffness_forward": 60.0}
    quantities = [Breakaway(1), Presliding(1)]
    measured = evaluate_targets(with_values(base, truth), [Target(q, value=0.0) for q in quantities],
                                substep=50e-6)
    targets = [Target(q, value=m.value, tolerance=0.01 * abs(m.value)) for q, m in zip(quantities, measured)]
    result = calibrate(base, {"plant.friction.static_forward": (0.3, 0.8),
                              "plant.friction.stiffness_forward": (30.0, 120.0)},
                       targets, substep=50e-6, maxiter=15, popsize=8, seed=1)
    assert all(r.met for r in result.residuals), result.table()
    for path, value in truth.items():
        assert result.parameters[path] == pytest.approx(value, rel=0.01), result.parameters
    assert result.plant.friction.static_forward == result.parameters["plant.friction.static_forward"]
    assert result.evaluations >= 8 * 2 and result.generations >= 1


def test_calibration_does_not_depend_on_the_thread_count():
    base = spring_plant()
    targets = [Target(Breakaway(1), value=0.5, tolerance=0.005)]
    kw = dict(substep=100e-6, maxiter=2, popsize=4, seed=3)
    one = calibrate(base, {"plant.friction.static_forward": (0.3, 0.8)}, targets, threads=1, **kw)
    two = calibrate(base, {"plant.friction.static_forward": (0.3, 0.8)}, targets, threads=2, **kw)
    assert one.parameters == two.parameters and one.cost == two.cost


def test_neighbourhood_is_reproducible_and_within_the_spread():
    plant = spring_plant()
    a = neighbourhood(plant, 5, 0.05, seed=7)
    b = neighbourhood(plant, 5, 0.05, seed=7)
    assert [v for v, _ in a] == [v for v, _ in b]
    nominal = plant.friction
    for values, p in a:
        assert p is not None
        for path, v in values.items():
            base = getattr(nominal, path.rsplit(".", 1)[1])
            assert abs(v / base - 1) <= 0.05 + 1e-12
    assert len(a[0][0]) == 7  # every field of the stiction spring
    with pytest.raises(ppr.InvalidParameter, match="spread"):
        neighbourhood(plant, 5, 1.5)


def test_robust_claims_are_pass_rates_independent_of_threads():
    plant = spring_plant()
    kw = dict(points=3, tables=2, substeps=(50e-6, 25e-6), claims=[by_id("C6")])
    one = robust_claims(plant, threads=1, **kw)
    two = robust_claims(plant, threads=2, **kw)
    s1, s2 = one.score("C6"), two.score("C6")
    assert np.array_equal(s1.numbers, s2.numbers) and s1.pass_rate == s2.pass_rate
    # one per draw: 3 points x 2 sub-steps x 2 tables, identical tables (no random friction)
    assert len(s1.numbers) == 12 and not one.stochastic
    assert np.array_equal(s1.numbers[0::2], s1.numbers[1::2])
    # the stiction spring's presliding is the elastic range: inside C6's bands everywhere
    assert s1.pass_rate == 1.0 and s1.holds and s1.holds_stretch and one.holding == one.holding_stretch == 1
    assert one.to_json()["claims"][0]["pass_rate"] == 1.0


def test_ppr_calibrate_records_its_run(tmp_path, capsys):
    from ppr.cli import main

    out = tmp_path / "cal.json"
    args = ["calibrate", "stiction_spring", "--maxiter", "1", "--popsize", "1", "--substep", "100e-6",
            "--threads", "2", "--out", str(out)]
    assert main(args) == 0
    printed = capsys.readouterr().out
    assert "C7 margin" in printed and "wrote stiction_spring" in printed
    import json

    run = json.loads(out.read_text())["stiction_spring"]
    assert set(run["parameters"]) == set(ppr.fidelity.families.bounds("stiction_spring"))
    assert run["settings"]["maxiter"] == 1 and run["settings"]["substep_s"] == 100e-6
    assert [r["name"] for r in run["residuals"]] == [f"C{k} margin" for k in range(1, 8)]
    # continuing from the recorded run puts it into the first population: never worse
    assert main(args[:-2] + ["--out", str(out), "--start", str(out)]) == 0
    again = json.loads(out.read_text())["stiction_spring"]
    assert again["cost"] <= run["cost"]
    assert "recorded" in again["settings"]["start"]
    assert main(["calibrate", "nonsense"]) == 2


def test_a_robust_fit_costs_the_mean_over_the_neighbourhood():
    from ppr.fidelity.calibration import NEIGHBOUR_SEED
    from ppr.fidelity.targets import cost, needs, residuals
    from ppr.fidelity.evidence import gather

    base = spring_plant()
    targets = [Target(Breakaway(1), value=0.5, tolerance=0.005)]
    fit = calibrate(base, {"plant.friction.static_forward": (0.3, 0.8)}, targets, substep=100e-6,
                    maxiter=2, popsize=4, seed=3, neighbours=2, neighbour_substeps=(100e-6,))
    hood = neighbourhood(fit.plant, 2, 0.05, NEIGHBOUR_SEED)
    costs = [cost(targets, residuals(targets, gather(p, needs(targets), 100e-6))) for _, p in hood]
    assert fit.cost == pytest.approx(np.mean(costs), rel=1e-12)
    # the neighbours scale T_s by different factors, so their breakaways differ
    assert costs[0] != costs[1]


def test_the_search_history_records_every_simulation_and_what_was_met_together():
    base = spring_plant()
    targets = [Target(Breakaway(1), value=0.5, tolerance=0.05),
               Target(Breakaway(-1), value=0.3, tolerance=0.003)]  # below T_c: never met
    fit = calibrate(base, {"plant.friction.static_forward": (0.3, 0.8)}, targets, substep=100e-6,
                    maxiter=3, popsize=4, seed=3)
    assert fit.history.shape == (fit.evaluations, 2)
    summary = fit.met_together(targets)
    assert summary["simulations"] == fit.evaluations
    assert summary["met_alone_ever"] == {"breakaway forward": True, "breakaway backward": False}
    assert summary["most_met_at_once"] == 1
    assert summary["pairs_never_met_together"] == ["breakaway forward+breakaway backward"]


def test_every_calibrated_family_lies_inside_its_search_box():
    from ppr import presets
    from ppr.fidelity.families import bounds

    for family, run in presets.records().items():
        box = bounds(family)
        assert set(run["parameters"]) == set(box), family
        for path, value in run["parameters"].items():
            low, high = box[path]
            assert low <= value <= high, (family, path, value)


def test_a_claim_holds_at_its_nominal_point_and_on_half_its_neighbourhood():
    """Issue 22: holds = nominal and a pass rate >= HOLD_SHARE (50 %); the stretch asks
    STRETCH_SHARE (90 %) besides the nominal point."""
    from ppr.fidelity.claims import ClaimValue
    from ppr.fidelity.robust import HOLD_SHARE, STRETCH_SHARE, ClaimScore, RobustClaims

    assert (HOLD_SHARE, STRETCH_SHARE) == (0.5, 0.9)

    def score(nominal, rate):
        return ClaimScore(CLAIMS[0], ClaimValue(0.3, nominal, 0.0 if nominal else 1.0, ""), rate, np.array([rate]))

    verdicts = {(n, r): (score(n, r).holds, score(n, r).holds_stretch)
                for n in (True, False) for r in (0.49, 0.5, 0.89, 0.9, 1.0)}
    assert verdicts == {(True, 0.49): (False, False), (True, 0.5): (True, False), (True, 0.89): (True, False),
                        (True, 0.9): (True, True), (True, 1.0): (True, True),
                        **{(False, r): (False, False) for r in (0.49, 0.5, 0.89, 0.9, 1.0)}}
    both = RobustClaims((score(True, 0.6), score(True, 0.95), score(False, 1.0)), 1, 0.05, (1e-5,), 0)
    assert (both.holding, both.holding_stretch) == (2, 1)
    entry = both.to_json()
    assert (entry["claims_holding"], entry["claims_holding_stretch"]) == (2, 1)
    assert (entry["hold_share"], entry["stretch_share"]) == (0.5, 0.9)
    assert [(c["holds"], c["holds_stretch"], c["nominal_holds"]) for c in entry["claims"]] == [
        (True, False, True), (True, True, True), (False, False, False)]


def test_most_claims_prefers_more_claims_then_more_at_the_stretch_then_the_higher_mean_pass_rate():
    from ppr.fidelity.claims import ClaimValue
    from ppr.fidelity.recording import most_claims
    from ppr.fidelity.robust import ClaimScore, RobustClaims

    def fake(rates, nominal=(True,) * 7):
        scores = tuple(ClaimScore(c, ClaimValue(0.0, n, 0.0, ""), r, np.array([r]))
                       for c, r, n in zip(CLAIMS, rates, nominal))
        s = RobustClaims(scores, 1, 0.05, (1e-5,), 0)
        return {"claims_holding": s.holding, "claims_holding_stretch": s.holding_stretch,
                "mean_pass_rate": s.mean_pass_rate}

    a = fake([1, 1, 0, 0, 0, 0.3, 0.4])
    b = fake([1, 1, 0.2, 0, 0, 0, 0])
    c = fake([1, 0.95, 0.5, 0, 0, 0, 0])
    d = fake([1, 0.6, 0.6, 0, 0, 0, 0])
    failing_nominal = fake([1, 1, 1, 1, 0, 0, 0], nominal=(True, False, False, False, True, True, True))

    def best(**scored):
        return most_claims({"presets": scored})

    assert best(a=a, b=b) == "a"          # same count (2, both at the stretch), a's mean is higher
    assert best(a=a, b=b, c=c) == "c"     # three claims hold
    assert best(c=c, d=d) == "c"          # three each; two of c's at the stretch, one of d's
    assert best(a=a, f=failing_nominal) == "a"  # pass rates of 1 without the nominal point hold nothing
    assert best(y=a, x=a) == "x"          # ties: first name


def test_a_starting_guess_enters_the_first_population():
    """One generation from a tiny population meets a tight target only when the guess that
    meets it is put into the population (the same search without it does not)."""
    base = spring_plant()
    truth = evaluate_targets(with_values(base, {"plant.friction.static_forward": 0.6123}),
                             [Target(Breakaway(1), value=0.0)], substep=100e-6)[0].value
    targets = [Target(Breakaway(1), value=truth, tolerance=1e-4)]
    kw = dict(substep=100e-6, maxiter=1, popsize=2, seed=5)
    box = {"plant.friction.static_forward": (0.3, 0.8)}
    guessed = calibrate(base, box, targets, x0={"plant.friction.static_forward": 0.6123}, **kw)
    blind = calibrate(base, box, targets, **kw)
    assert guessed.residuals[0].met and guessed.cost <= 1e-12
    assert not blind.residuals[0].met
