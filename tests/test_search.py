"""ppr.fidelity.search: the Table 1 friction search (determinism, budget, Table 1 kept,
conflicts, checkpoints, bad inputs). Tiny budgets on a coarse sub-step keep it to seconds."""

from __future__ import annotations

import dataclasses
import importlib
import json
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

import ppr
from ppr.fidelity.robust import stochastic, with_table
from ppr.fidelity.evidence import LOADING_KP, LOADING_SPEED
from ppr.experiments.identification import PRESLIDING_RATE

#: the module (``ppr.fidelity.search`` is the function)
S = importlib.import_module("ppr.fidelity.search")

#: A small space (GMS.paper()'s other free values) and a coarse sub-step: seconds per search.
SPACE = (S.Choice("element_law", ("equal_stiffness", "equal_force")),
         S.Choice("stiffness_kept", ("breakaway", "initial")),
         S.Integer("elements", 2, 4),
         S.Real("stribeck_velocity", 0.01, 0.3, log=True),
         S.Real("asperity_spread", 0.05, 0.4, zero=0.5))
START = {"element_law": "equal_stiffness", "stiffness_kept": "breakaway", "elements": 4,
         "stribeck_velocity": 0.2, "asperity_spread": 0.0}
QUICK = dict(budget=7, screen=4, keep=1, children=2, tables=2, substep=50e-6, starts=[START])


def _history(result: S.SearchResult) -> str:
    return json.dumps(result.to_json()["history"], sort_keys=True)


@pytest.fixture(scope="module")
def one_worker() -> S.SearchResult:
    return S.search(SPACE, workers=1, **QUICK)


def test_same_history_on_1_and_2_threads_and_a_process_pool(one_worker):
    two = S.search(SPACE, workers=2, **QUICK)
    with ProcessPoolExecutor(2) as pool:
        processes = S.search(SPACE, executor=pool, **QUICK)
    assert _history(two) == _history(one_worker) == _history(processes)
    assert one_worker.rounds >= 1 and {c.round for c in one_worker.candidates} == set(range(one_worker.rounds + 1))


def test_another_seed_another_history(one_worker):
    other = S.search(SPACE, workers=2, **{**QUICK, "seed": 1})
    assert _history(other) != _history(one_worker)


def test_budget_respected_and_tables_per_candidate(one_worker):
    r = one_worker
    assert r.evaluations <= QUICK["budget"]
    # the next candidate did not fit: a stochastic one needs 2 tables, a deterministic one 1
    assert r.evaluations >= QUICK["budget"] - 1
    for c in r.candidates:
        a = c.parameters["asperity_spread"]
        assert len(c.evaluations) == (QUICK["tables"] if a > 0 else 1)
        assert [e.table for e in c.evaluations] == list(range(len(c.evaluations)))
    assert r.candidates[0].parameters == START
    assert r.seconds > 0 and r.rate > 0


def test_every_candidate_keeps_table1(one_worker):
    t1 = ppr.Plant.paper().friction
    laws = set()
    for c in one_worker.candidates:
        g = c.friction()
        assert S.keeps_table1(g)
        assert [getattr(g, k) for k in S.LEVELS] == [getattr(t1, k) for k in S.LEVELS]
        kept = S.initial_stiffness(g) if c.parameters["stiffness_kept"] == "initial" else S.breakaway_stiffness(g)
        assert kept == pytest.approx((t1.stiffness_forward, t1.stiffness_backward), rel=1e-12)
        laws.add(g.element_law)
    assert laws == {"equal_stiffness", "equal_force"}


def test_keeps_table1_rejects_moved_values():
    g = S.gms_keeps_table1(elements=4, element_law="equal_force")
    assert S.keeps_table1(g)
    assert not S.keeps_table1(dataclasses.replace(g, static_forward=0.45))
    assert not S.keeps_table1(dataclasses.replace(g, stiffness_backward=g.stiffness_backward * 1.01))
    assert S.keeps_table1(ppr.Plant.paper().friction)
    assert S.keeps_table1(ppr.GMS.paper())  # equal stiffness: initial K_s 72 / 79
    assert not S.keeps_table1(dataclasses.replace(ppr.GMS.paper(), stiffness_forward=100.0))
    # N = 4, p = 1: the break-away stiffness is 2.5 / 4 of the initial one
    assert S.keeps_table1(dataclasses.replace(ppr.GMS.paper(), stiffness_forward=72.0 * 1.6,
                                              stiffness_backward=79.0 * 1.6))


def _reaches_static(plant: ppr.Plant, direction: int) -> float:
    """Fig. 12's loading: the table's displacement (um) when |T_f| first reaches 0.995 T_s."""
    f = plant.friction
    static = f.static_forward if direction > 0 else f.static_backward
    rate = LOADING_KP * LOADING_SPEED * plant.amplifier_gain * plant.torque_constant / plant.resistance
    run = ppr.simulate(plant, ppr.PID(kp=LOADING_KP), reference=lambda t: direction * LOADING_SPEED * t,
                       duration=1.5 * static / rate + 2.0, sample_rate=PRESLIDING_RATE, substep=10e-6)
    k = int(np.argmax(np.abs(run.friction_torque) >= 0.995 * static))
    assert abs(run.friction_torque[k]) >= 0.995 * static
    return float(abs(run.position[k])) * 1e3


def test_stiffness_kept_is_where_the_simulated_virgin_curve_reaches_static():
    """With K_s kept at the break-away, the friction of Fig. 12's loading reaches T_s at Eq.
    24's T_s / K_s (3.9 um forward, 5.4 um backward at the table) for both laws; kept as the
    initial stiffness, at T_s / K_s times initial / break-away stiffness."""
    t1 = ppr.Plant.paper().friction
    per_um = 1e-3 / ppr.Plant.paper().screw_ratio  # rad per um at the table
    eq24 = [t1.static_forward / t1.stiffness_forward / per_um, t1.static_backward / t1.stiffness_backward / per_um]
    assert eq24 == pytest.approx([3.89, 5.40], abs=0.01)
    for law in ("equal_stiffness", "equal_force"):
        for kept in ("breakaway", "initial"):
            g = S.gms_keeps_table1(element_law=law, stiffness_kept=kept, elements=4, stribeck_velocity=0.3,
                             attraction=300.0, bristle_damping=0.156)
            plant = dataclasses.replace(ppr.Plant.paper(), friction=g)
            um = [_reaches_static(plant, d) for d in (1, -1)]
            ratio = 1.0 if kept == "breakaway" else S.initial_stiffness(g)[0] / S.breakaway_stiffness(g)[0]
            assert um == pytest.approx([x * ratio for x in eq24], rel=0.03), (law, kept)


def test_conflicts_on_a_hand_made_history():
    ids = ("A", "B", "C", "D")
    h = np.array([[1, 1, 0, 0],
                  [1, 0, 1, 0],
                  [0, 1, 1, 0],
                  [1, 1, 0, 0],
                  [0, 0, 0, 1]], dtype=bool)
    out = S.conflicts(h, ids)
    assert out["simulations"] == 5
    assert out["met"] == {"A": 3, "B": 3, "C": 2, "D": 1}
    both = {tuple(p["claims"]): p["both"] for p in out["pairs"]}
    assert both == {("A", "B"): 2, ("A", "C"): 1, ("A", "D"): 0, ("B", "C"): 1, ("B", "D"): 0, ("C", "D"): 0}
    assert out["pairs_never_met_together"] == [["A", "D"], ["B", "D"], ["C", "D"]]
    # A, B, C: every pair met together somewhere, never all three
    assert out["triples_never_met_together"] == [["A", "B", "C"]]
    assert out["most_met_at_once"] == 2
    assert out["combinations"]["A+B"] == 2


def test_result_conflicts_count_simulations(one_worker):
    per_sim = one_worker.conflicts("simulation")
    assert per_sim["simulations"] == one_worker.evaluations
    per_cand = one_worker.conflicts("candidate")
    assert per_cand["simulations"] == len(one_worker.candidates)
    assert set(per_sim["met"]) == {c.id for c in ppr.fidelity.CLAIMS}


def test_checkpoint_resumes_after_ctrl_c(tmp_path, one_worker):
    path = tmp_path / "ck.json"

    def stop(line: str) -> None:
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        S.search(SPACE, workers=2, checkpoint=path, progress=stop, **QUICK)
    recorded = json.loads(path.read_text())["evaluations"]
    round0 = [e for c in one_worker.candidates if c.round == 0 for e in c.evaluations]
    assert len(recorded) == len(round0)
    resumed = S.search(SPACE, workers=2, checkpoint=path, **QUICK)
    assert resumed.resumed == len(round0)
    assert _history(resumed) == _history(one_worker)
    # a larger budget extends the same search from the checkpoint
    longer = S.search(SPACE, workers=2, checkpoint=path, **{**QUICK, "budget": QUICK["budget"] + 2})
    assert longer.resumed == one_worker.evaluations
    assert longer.evaluations > one_worker.evaluations
    with pytest.raises(ppr.InvalidParameter, match="checkpoint"):
        S.search(SPACE, workers=2, checkpoint=path, **{**QUICK, "seed": 5})


@pytest.mark.parametrize("kwargs, name", [
    ({"space": (S.Real("static_forward", 0.4, 0.5),)}, "static_forward"),
    ({"space": (S.Real("stiffness_forward", 50.0, 100.0),)}, "stiffness_forward"),
    ({"space": (S.Real("attraction", 10.0, 1.0),)}, "attraction"),
    ({"space": (S.Real("attraction", 0.0, 10.0, log=True),)}, "attraction"),
    ({"space": (S.Integer("elements", 4, 2),)}, "elements"),
    ({"space": (S.Choice("element_law", ()),)}, "element_law"),
    ({"space": ()}, "space"),
    ({"budget": 0}, "budget"),
    ({"budget": 2.5}, "budget"),
    ({"tables": 0}, "tables"),
    ({"workers": 0}, "workers"),
    ({"step": 0.0}, "step"),
    ({"substep": -1e-6}, "substep"),
    ({"starts": [{**START, "elements": 9}]}, "elements"),
    ({"starts": [{"elements": 3}]}, "starts[0]"),
    ({"fixed": {"static_backward": 0.7}}, "static_backward"),
    ({"fixed": {"elements": 3}}, "elements"),
    ({"draws": -1}, "draws"),
    ({"draws": 1.5}, "draws"),
    ({"share": 0.0}, "share"),
    ({"share": 1.5}, "share"),
    ({"spread": 1.0}, "spread"),
])
def test_bad_inputs_name_the_parameter(kwargs, name):
    args = {"space": SPACE, **QUICK, **kwargs}
    with pytest.raises(ppr.InvalidParameter) as info:
        S.search(**args)
    assert info.value.name == name
    assert isinstance(info.value, ValueError)


def test_exported():
    assert ppr.fidelity.search is S.search and ppr.fidelity.gms_keeps_table1 is S.gms_keeps_table1


def test_gms_keeps_table1_refuses_fixed_values():
    with pytest.raises(ppr.InvalidParameter) as info:
        S.gms_keeps_table1(coulomb_forward=0.3)
    assert info.value.name == "coulomb_forward"
    with pytest.raises(ppr.InvalidParameter) as info:
        S.gms_keeps_table1(stiffness_kept="secant")
    assert info.value.name == "stiffness_kept"


def test_gms_keeps_table1_preset_keeps_every_table1_value():
    """The searched preset: Table 1's plant, and its friction Table 1's levels and K_s (in the
    recorded sense), the same as Plant.paper()'s and GMS.paper()'s."""
    from ppr import presets

    assert presets.GMS_KEEPS_TABLE1 in presets.names()
    plant = presets.get(presets.GMS_KEEPS_TABLE1)
    paper = ppr.Plant.paper()
    assert dataclasses.replace(plant, friction=paper.friction) == paper
    g = plant.friction
    assert isinstance(g, ppr.GMS) and S.keeps_table1(g)
    for k in S.LEVELS:
        assert getattr(g, k) == getattr(paper.friction, k) == getattr(ppr.GMS.paper(), k), k
    record = presets._searched_record(presets.GMS_KEEPS_TABLE1)
    kept = S.initial_stiffness(g) if record["parameters"]["stiffness_kept"] == "initial" else S.breakaway_stiffness(g)
    ks = (paper.friction.stiffness_forward, paper.friction.stiffness_backward)
    assert ks == (ppr.GMS.paper().stiffness_forward, ppr.GMS.paper().stiffness_backward)
    assert kept == pytest.approx(ks, rel=1e-12)
    assert set(record["parameters"]) <= set(S.FREE)
    assert g == S.gms_keeps_table1(**record["parameters"])


ROBUST = dict(budget=6, screen=3, keep=1, children=1, substep=50e-6, starts=[START], draws=3)


def test_robust_draws_are_the_robust_scorings_and_held_means_the_share():
    """With ``draws`` each candidate is evaluated on the robust scoring's neighbourhood points
    (each on its first table), the same on any worker count; ``share`` sets how many of them
    a held claim needs."""
    one = S.search(SPACE, workers=1, share=2 / 3, **ROBUST)
    two = S.search(SPACE, workers=2, share=2 / 3, **ROBUST)
    assert _history(one) == _history(two)
    assert all(len(c.evaluations) == ROBUST["draws"] for c in one.candidates)
    # draw k of the start is robust_claims' neighbourhood point k on its first table
    start = one.candidates[0]
    plant = dataclasses.replace(ppr.Plant.paper(), friction=S.gms_keeps_table1(**start.parameters))
    robust = importlib.import_module("ppr.fidelity.robust")
    for k, (_, neighbour) in enumerate(robust.neighbourhood(plant, ROBUST["draws"])):
        table = robust.with_table(neighbour, robust.table_seeds(k, 1)[0])
        expected = S.evaluate_table(table, ROBUST["substep"])
        assert list(start.evaluations[k].holds) == expected["holds"]
        assert start.evaluations[k].margins == pytest.approx(expected["margins"], rel=0, abs=0)
    # held: on at least 2 of 3 draws; the same evaluations with share 1 hold no more
    for c in one.candidates:
        rates = c.pass_rates
        assert c.held == tuple(r >= 2 / 3 - 1e-12 for r in rates)
        strict = dataclasses.replace(c, share=1.0)
        assert strict.held == tuple(r == 1.0 for r in rates)
        assert strict.count <= c.count
    # the neighbours differ from the nominal candidate: not every draw decides alike
    assert any(len({e.margins for e in c.evaluations}) > 1 for c in one.candidates)


# ----------------------------------------------------------------- round 3: lag law, position field

def test_round3_starts_lie_in_the_round3_space_and_keep_table1():
    space = S.round3_space()
    names = {d.name for d in space}
    assert names <= set(S.FREE)
    starts = S.round3_starts()
    for s in starts:
        assert set(s) == names
        for d in space:  # in the space: the unit round-trips to the value
            back = d.value(d.unit(s[d.name]))
            assert back == s[d.name] if isinstance(d, S.Choice) else back == pytest.approx(s[d.name], rel=1e-9)
        assert S.keeps_table1(S.gms_keeps_table1(**s))
    # D1 mapped onto ppr: the reference's constant 300 1/s lag, and Lampaert's law at C 80-130
    lags = {(s["lag_law"], s["attraction"] if s["lag_law"] == "lampaert" else s["relaxation_rate"])
            for s in starts if s["element_law"] == "equal_force"}
    assert lags == {("constant_rate", 300.0), ("lampaert", 80.0), ("lampaert", 100.0), ("lampaert", 130.0)}
    # the round-2 preset, read from its record
    assert ppr.presets.get(ppr.presets.GMS_KEEPS_TABLE1).friction in {S.gms_keeps_table1(**s) for s in starts}


def test_round2_parameters_build_the_round2_preset_unchanged():
    record = ppr.presets.search_record()["preset"]["parameters"]
    g = S.gms_keeps_table1(**record)
    assert g == ppr.presets.get(ppr.presets.GMS_KEEPS_TABLE1).friction
    assert g.variation is None and g.lag_law == "lampaert"


def test_texture_and_periodic_part_build_a_position_field_around_table1():
    g = S.gms_keeps_table1(texture=0.2, correlation_length=0.05, periodic_amplitude=0.1, lag_law="constant_rate",
                           relaxation_rate=250.0)
    v = g.variation
    assert (v.static_amplitude, v.coulomb_amplitude, v.correlation_length, v.periodic_amplitude) == (
        0.2, 0.2, 0.05, 0.1)
    assert v.stiffness_amplitude == 0.0 and v.seed == 0
    assert (g.lag_law, g.relaxation_rate) == ("constant_rate", 250.0)
    assert S.keeps_table1(g)  # the levels are the field's means: Table 1's
    assert S.gms_keeps_table1(texture=0.0, periodic_amplitude=0.0).variation is None
    with pytest.raises(ppr.InvalidParameter, match="static_amplitude"):
        S.gms_keeps_table1(texture=-0.1, periodic_amplitude=0.1)


def test_a_textured_candidate_is_a_stochastic_table_with_a_field_per_table():
    space = (S.Real("texture", 0.1, 0.3, zero=0.5), S.Integer("elements", 2, 3))
    start = {"texture": 0.2, "elements": 2}
    r = S.search(space, workers=1, budget=5, screen=3, keep=1, children=1, tables=2, substep=50e-6,
                 starts=[start])
    assert r.candidates[0].parameters == start
    for c in r.candidates:
        assert len(c.evaluations) == (2 if c.parameters["texture"] > 0 else 1)
    g = S.gms_keeps_table1(**start)
    plant = dataclasses.replace(ppr.Plant.paper(), friction=g)
    assert stochastic(plant)
    # the search's nominal table t: both seeds t
    tables = [with_table(plant, (t, t)).friction for t in range(2)]
    assert [(t.seed, t.variation.seed) for t in tables] == [(0, 0), (1, 1)]
    assert not stochastic(dataclasses.replace(ppr.Plant.paper(), friction=S.gms_keeps_table1(
        elements=2, periodic_amplitude=0.1)))  # the periodic part alone is one deterministic table


def test_round3_single_starts_are_one_element_contacts_that_measure_linear():
    space = S.round3_single_space()
    assert {d.name for d in space} == {d.name for d in S.round3_space()} - {"spread"}
    for s in S.round3_single_starts():
        assert set(s) == {d.name for d in space}
        g = S.gms_keeps_table1(**s)
        assert g.elements == 1 and S.keeps_table1(g)
        # one element: the initial and the break-away stiffness are both Table 1's K_s
        assert S.initial_stiffness(g) == pytest.approx(S.breakaway_stiffness(g), rel=1e-15)


def test_round3_linear_starts_are_deterministic_one_element_contacts():
    space = S.round3_linear_space()
    names = {d.name for d in space}
    assert names == {d.name for d in S.round3_single_space()} - {
        "asperity_spread", "texture", "correlation_length", "periodic_amplitude"}
    starts = S.round3_linear_starts()
    assert starts and all(set(s) == names for s in starts)
    for s in starts:
        g = S.gms_keeps_table1(**s)
        assert g.elements == 1 and g.asperity_spread == 0.0 and g.variation is None
