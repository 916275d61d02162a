"""ppr.fidelity.table1_identification: the paper's identification on a plant against Table 1 as printed."""

from __future__ import annotations

import dataclasses

import pytest

import ppr
from ppr import ElastoPlastic, Plant
from ppr.experiments.identification import identification_study
from ppr.fidelity import Table1Identification, table1_identification
from ppr.fidelity.table1_identification import QUANTITIES, TOLERANCE, table1_printed

#: Issue 22's bound, the one number typed here.
ISSUE_BOUND = 0.05
FIELDS = [f"{stem}_{side}" for _, stem, _ in QUANTITIES for side in ("forward", "backward")]


def test_the_bound_is_the_issues():
    assert TOLERANCE == ISSUE_BOUND


def test_table1_is_read_from_plant_paper():
    paper = Plant.paper()
    printed = table1_printed()
    assert set(printed) == set(FIELDS)
    assert printed["inertia_forward"] == printed["inertia_backward"] == paper.inertia
    for side in ("forward", "backward"):
        assert printed[f"damping_{side}"] == getattr(paper, f"damping_{side}")
        assert printed[f"static_{side}"] == getattr(paper.friction, f"static_{side}")
        assert printed[f"stiffness_{side}"] == getattr(paper.friction, f"stiffness_{side}")


def test_on_plant_paper_the_check_reports_exactly_the_misses_of_the_identification():
    paper = Plant.paper()
    study = identification_study(paper, "paper")
    truth = {"inertia_forward": paper.inertia, "inertia_backward": paper.inertia,
             **{f"damping_{s}": getattr(paper, f"damping_{s}") for s in ("forward", "backward")},
             **{f"{k}_{s}": getattr(paper.friction, f"{k}_{s}") for k in ("static", "stiffness")
                for s in ("forward", "backward")}}
    expected = {n: (getattr(study.identified, n) - truth[n]) / truth[n] for n in FIELDS}
    check = table1_identification(paper)
    assert [q.field for q in check.quantities] == FIELDS
    for q in check.quantities:
        assert q.identified == getattr(study.identified, q.field)  # the same identification, bit for bit
        assert q.error == pytest.approx(expected[q.field], rel=1e-12, abs=1e-15)
    misses = {n for n, e in expected.items() if abs(e) > ISSUE_BOUND}
    assert {q.field for q in check.misses} == misses
    assert misses, "Table 1 + LuGre measures as Table 1: the issue's misses are gone, update the test"
    assert check.holds is False
    assert check == Table1Identification.of_study(study)
    for q in check.misses:
        assert f"{q.symbol} {q.direction}" in check.summary()
    assert check.table().count("**no**") == len(misses)


def test_a_plant_with_inertia_10_percent_off_fails_j_and_passes_the_rest():
    # Table 1 with elasto-plastic friction (true stiction): the identification gives Table 1 back
    base = dataclasses.replace(Plant.paper(), friction=ElastoPlastic.paper())
    kept = table1_identification(base)
    assert kept.holds, kept.table()
    assert "measures as Table 1" in kept.summary()
    heavy = dataclasses.replace(base, inertia=1.1 * base.inertia)
    check = table1_identification(heavy)
    assert not check.holds
    assert {q.field for q in check.misses} == {"inertia_forward", "inertia_backward"}
    for q in check.misses:
        # J identified as the heavier plant's: the error is the plant's own 10 %, up to the fit
        assert q.identified == pytest.approx(heavy.inertia, rel=ISSUE_BOUND / 10)
        assert q.error > ISSUE_BOUND
    assert all(q.holds for q in check.quantities if q.symbol != "J")


@pytest.mark.parametrize("plant, name", [
    (None, "plant"), ("paper", "plant"), (ppr.PID(kp=1.0), "plant"),
    (dataclasses.replace(Plant.paper(), friction=None), "plant.friction"),
    (dataclasses.replace(Plant.paper(), friction=ppr.Coulomb.paper()), "plant.friction"),
])
def test_bad_input_is_refused_naming_it(plant, name):
    with pytest.raises(ppr.InvalidParameter, match=f"invalid parameter {name} = ") as info:
        table1_identification(plant)
    assert info.value.name == name
    if name == "plant.friction":
        assert "GMS" in info.value.allowed and "LuGre" in info.value.allowed


def test_of_study_and_of_refuse_what_is_no_identification():
    with pytest.raises(ppr.InvalidParameter, match="invalid parameter study = Plant"):
        Table1Identification.of_study(Plant.paper())  # type: ignore[arg-type]
    with pytest.raises(ppr.InvalidParameter, match="invalid parameter identified = dict"):
        Table1Identification.of({})  # type: ignore[arg-type]


def test_the_check_does_not_need_the_ppr_design(monkeypatch):
    """The check reads the identification, not the PPR design made from it (which refuses a
    presliding range under one sensor count, as some GMS candidates give)."""
    from ppr import design

    expected = table1_identification(Plant.paper())

    def refused(*args, **kwargs):
        raise ppr.InvalidParameter("invalid parameter presliding_ranges = ...", "presliding_ranges")

    monkeypatch.setattr(design, "controller", refused)
    with pytest.raises(ppr.InvalidParameter, match="presliding_ranges"):
        identification_study(Plant.paper(), "paper")
    assert table1_identification(Plant.paper()) == expected


def test_json_form_carries_every_quantity():
    check = table1_identification(Plant.paper())
    data = check.to_json()
    assert data["holds"] is check.holds and data["tolerance"] == TOLERANCE
    assert [d["field"] for d in data["quantities"]] == FIELDS
    assert [d["holds"] for d in data["quantities"]] == [q.holds for q in check.quantities]


def test_values_in_reads_table1_from_plant_paper():
    from ppr import presets
    from ppr.report.keeps_table1 import values_in

    assert values_in(Plant.paper())
    assert values_in(presets.get(presets.GMS_KEEPS_TABLE1))
    assert not values_in(presets.get("lugre"))  # calibrated: levels and K_s moved
    assert not values_in(dataclasses.replace(Plant.paper(), inertia=1.1 * Plant.paper().inertia))
    assert not values_in(dataclasses.replace(Plant.paper(), friction=None))


def test_the_report_says_why_a_plant_is_not_identified():
    from ppr.report.keeps_table1 import claim, measure

    m = measure(dataclasses.replace(Plant.paper(), friction=ppr.Coulomb.paper()))
    assert m.check is None and not m.keeps
    assert "invalid parameter plant.friction = Coulomb" in m.refused
    row = claim(m)
    assert row.holds is False and m.refused in row.note
