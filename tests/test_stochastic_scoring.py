"""The stochastic table of the robust scores: a draw is a neighbourhood point and a table (its
own seeds for the GMS asperities and the friction field over position); per-table claims are
rated over the draws, the population claims C4 and C7 over the points, each over its tables."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import ppr
from ppr import presets
from ppr.fidelity import CLAIMS, robust_claims
from ppr.fidelity.claims import by_id, evaluate, evaluate_tables
from ppr.fidelity.evidence import Evidence, Loading, StepRow, gather
from ppr.fidelity.robust import stochastic, table_seeds, with_table

STEPS = (0.05, 0.1, 0.2, -0.05, -0.1, -0.2)
C6, C7 = by_id("C6"), by_id("C7")


def table(pid_settling=(1.5, 1.6, 1.8, 1.2, 2.0, 1.7), ppr_settling=(0.3,) * 6,
          forward=(2e-3, 3.5e-3), backward=(1.5e-3, 4e-3)) -> Evidence:
    """The evidence of one table, made to meet every claim unless changed (mm, s)."""
    ppr_rows = tuple(StepRow(s, t, 0.5, 1e-3, 0.0) for s, t in zip(STEPS, ppr_settling))
    stuck = (0.4, 0.35, 0.0, 0.0, 0.0, 0.0)
    over = (12, 20, 30, 0, 15, 40)
    pid_rows = tuple(StepRow(s, t, o, o * abs(s) / 100, k)
                     for s, t, o, k in zip(STEPS, pid_settling, over, stuck))
    return Evidence(substep=1e-5, ppr=ppr_rows, pid=pid_rows,
                    loading=(Loading(1, 4e-3, 0.43, 0.44), Loading(-1, 5e-3, 0.66, 0.67)),
                    pulses={1: np.array(forward), -1: np.array(backward)})


def gms() -> ppr.Plant:
    plant = presets.get("gms_keeps_levels")
    assert plant.friction.asperity_spread > 0
    return plant


def lugre_with_variation(seed: int = 0) -> ppr.Plant:
    variation = ppr.FrictionVariation(static_amplitude=0.2, coulomb_amplitude=0.2,
                                      stiffness_amplitude=0.2, seed=seed)
    paper = ppr.Plant.paper()
    return dataclasses.replace(paper, friction=dataclasses.replace(paper.friction, variation=variation))


# -- the definitions: one per claim, a population of one table is the single-table claim -------

def test_only_c4_and_c7_are_population_claims():
    assert [c.id for c in CLAIMS if c.unit_of_rate == "points"] == ["C4", "C7"]
    assert all(c.unit_of_rate == "tables" for c in CLAIMS if c.pooled is None)
    with pytest.raises(ValueError, match="per table"):
        C6.decide_tables((table(), table()))


@pytest.mark.parametrize("ev", [
    table(),
    table(pid_settling=(0.5, 0.6, 0.5, 0.4, 0.9, 1.7)),
    table(pid_settling=(1.5, math.nan, 1.8, math.nan, 2.0, math.nan)),
    table(forward=(2e-3, 2.5e-3, 6.5e-3, 0.5e-3, 3e-3, 3e-3, 2e-3, 1.5e-3)),
], ids=["holding", "fast", "never", "scattered"])
def test_population_claims_of_one_table_and_of_its_copies_are_the_single_table_claim(ev):
    """Deciding on one evidence is the population of one table; copies of a table (a
    deterministic plant's identical tables) decide as the table (medians and the empirical
    percentiles do not change when every value is repeated)."""
    single = evaluate(ev)
    for tables in ((ev,), (ev,) * 8):
        pooled = evaluate_tables(tables)
        assert set(pooled) == {"C4", "C7"}
        for k, a in pooled.items():
            b = single[k]
            assert (a.holds, a.margin) == (b.holds, b.margin), k
            assert a.number == b.number or (math.isnan(a.number) and math.isnan(b.number)), k
        if len(tables) == 1:
            assert all(pooled[k].detail == single[k].detail for k in pooled)


def test_c4_is_the_median_over_the_tables_of_their_median_pid_settling_time():
    fast, slow = table(pid_settling=(0.5, 0.6, 0.7, 0.4, 0.9, 0.8)), table(pid_settling=(2.6, 2.7, 3.0, 2.8, 2.9, 3.1))
    good = table()  # median 1.65 s
    assert not by_id("C4").decide(fast).holds and not by_id("C4").decide(slow).holds
    c4 = evaluate_tables((fast, good, slow))["C4"]
    assert c4.holds and c4.number == pytest.approx(1.65) and "over 3 tables" in c4.detail
    # two tables of three too slow: the median is theirs
    c4 = evaluate_tables((good, slow, slow))["C4"]
    assert not c4.holds and c4.number == pytest.approx(2.85) and c4.margin == pytest.approx(0.35)
    # most tables never settling: the median is "never"
    never = table(pid_settling=(1.5, math.nan, 1.8, math.nan, 2.0, math.nan))
    c4 = evaluate_tables((never, never, good))["C4"]
    assert not c4.holds and math.isnan(c4.number) and c4.margin > 0 and "never" in c4.detail
    # twice PPR's worst, the median over the tables of the PPR worsts (0.3, 0.9, 0.9 -> 0.9 s)
    late_ppr = table(ppr_settling=(0.3, 0.3, 0.9, 0.3, 0.3, 0.3))
    c4 = evaluate_tables((good, late_ppr, late_ppr))["C4"]
    assert not c4.holds and c4.margin == pytest.approx(2 * 0.9 - 1.65)
    assert evaluate_tables((late_ppr, good, good))["C4"].holds


def test_c7_pools_the_pulses_of_every_table_per_direction():
    low, high = table(forward=(2e-3, 2.5e-3)), table(forward=(3e-3, 3.5e-3))
    assert not C7.decide(low).holds and not C7.decide(high).holds  # each spreads 0.5 um
    pooled = C7.pooled((low, high))
    assert pooled.holds and pooled.number == pytest.approx(1.5)  # backward 1.5-4 um
    assert "over 2 tables" in pooled.detail
    # a single stray pulse (0.5 um) fails C7 on up to 19 pulses, not on the 5 % tail of 22
    stray = table(forward=(0.5e-3, 3.5e-3))
    nine, eleven = (stray, *[table()] * 8), (stray, *[table()] * 10)
    assert not C7.pooled(nine).holds and C7.pooled(nine).number == pytest.approx(0.5)
    assert C7.pooled(eleven).holds and C7.pooled(eleven).number == pytest.approx(1.5)
    # every pulse the same on every table: identical pulses do not differ
    same = table(forward=(3e-3, 3e-3))
    assert not C7.pooled((same,) * 4).holds


# -- the tables ------------------------------------------------------------------------------

def test_stochastic_plants_are_those_with_a_random_friction():
    assert not stochastic(presets.get("paper"))
    assert stochastic(gms()) and stochastic(lugre_with_variation())
    flat = dataclasses.replace(ppr.Plant.paper().friction, variation=ppr.FrictionVariation())
    assert not stochastic(dataclasses.replace(ppr.Plant.paper(), friction=flat))


def test_every_table_has_its_own_seeds_reproducibly():
    a, b = table_seeds(0, 8), table_seeds(1, 8)
    assert a == table_seeds(0, 8) and a[:3] == table_seeds(0, 3)
    seeds = [s for pair in a + b for s in pair]
    assert len(set(seeds)) == len(seeds) == 32
    assert table_seeds(0, 2, seed=7) != table_seeds(0, 2)
    on = with_table(gms(), a[1])
    assert on.friction.seed == a[1][0] and on.friction.asperity_spread == gms().friction.asperity_spread
    varied = with_table(lugre_with_variation(), a[1])
    assert varied.friction.variation.seed == a[1][1]
    assert varied.friction.variation.static_amplitude == 0.2
    assert with_table(presets.get("paper"), a[1]) == presets.get("paper")


def test_the_tables_of_a_random_friction_differ_and_a_deterministic_ones_do_not():
    """Spread 0: every draw has the nominal parameters, so only the tables tell them apart."""
    kw = dict(points=1, tables=3, spread=0.0, claims=(C6,))
    random = robust_claims(gms(), **kw)
    assert random.stochastic and random.tables == 3
    assert len(set(random.score("C6").numbers)) == 3
    fixed = robust_claims(presets.get("paper"), **kw)
    assert not fixed.stochastic and len(set(fixed.score("C6").numbers)) == 1
    assert fixed.score("C6").numbers[0] == fixed.score("C6").nominal.number


# -- the scoring -----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def scored() -> tuple:
    kw = dict(points=2, tables=2, claims=(C6, C7))
    return (robust_claims(gms(), threads=1, **kw), robust_claims(gms(), threads=2, **kw),
            robust_claims(gms(), threads=2, seed=2005, **kw))


def test_the_stochastic_scoring_does_not_depend_on_the_thread_count(scored):
    one, two, _ = scored
    assert one.to_json() == two.to_json()
    for c in ("C6", "C7"):
        assert np.array_equal(one.score(c).numbers, two.score(c).numbers)


def test_the_stochastic_scoring_is_seed_reproducible(scored):
    one, _, other = scored
    again = robust_claims(gms(), points=2, tables=2, claims=(C6, C7), threads=2)
    assert again.to_json() == one.to_json()
    assert not np.array_equal(other.score("C6").numbers, one.score("C6").numbers)
    assert not np.array_equal(other.score("C7").numbers, one.score("C7").numbers)


def test_per_table_rates_count_draws_and_population_rates_points(scored):
    one = scored[0]
    c6, c7 = one.score("C6"), one.score("C7")
    assert (c6.unit_of_rate, len(c6.numbers)) == ("tables", 4)
    assert (c7.unit_of_rate, len(c7.numbers)) == ("points", 2)
    entry = one.to_json()
    assert (entry["tables"], entry["stochastic"]) == (2, True)
    assert [(c["unit_of_rate"], c["rate_over"]) for c in entry["claims"]] == [("tables", 4), ("points", 2)]
    assert c6.pass_rate in (0.0, 0.25, 0.5, 0.75, 1.0) and c7.pass_rate in (0.0, 0.5, 1.0)


def test_a_lugre_variation_seed_makes_its_tables_pulses_differ():
    plant = lugre_with_variation()
    a, b = (gather(with_table(plant, s), C7.needs).pulses[1] for s in table_seeds(0, 2))
    assert a.shape == b.shape == (8,) and not np.array_equal(a, b)
