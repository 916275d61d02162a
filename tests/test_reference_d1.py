"""ppr.fidelity.reference_d1 and its report section: D1's contact under ppr's two lag laws
and both ramp readings, computed."""

from __future__ import annotations

import pytest

import ppr
from ppr.fidelity import reference_d1
from ppr.presets import breakaway_stiffness, initial_stiffness
from ppr.report.reference_d1_section import reference_d1_section


@pytest.fixture(scope="module")
def rows():
    return reference_d1.measure()


def test_d1_keeps_table1_with_the_reference_contact():
    g = reference_d1.d1().friction
    t1 = ppr.Plant.paper().friction
    assert (g.element_law, g.elements) == ("equal_force", 4)
    assert breakaway_stiffness(g) == pytest.approx((t1.stiffness_forward, t1.stiffness_backward), rel=1e-12)
    assert initial_stiffness(g)[0] / t1.stiffness_forward == pytest.approx(1 + 1 / 2 + 1 / 3 + 1 / 4, rel=1e-12)
    assert reference_d1.d1(lag_law="constant_rate").friction.lag_law == "constant_rate"


def test_rows_cover_every_lag_and_ramp(rows):
    assert [(r["lag"], r["ramp"]) for r in rows] == [
        (label, rule) for label, _ in reference_d1.VARIANTS for rule in reference_d1.RAMPS]
    for r in rows:
        # the loading does not depend on the controller's ramp
        same = [q for q in rows if q["lag"] == r["lag"]]
        assert all(q["presliding_um"] == r["presliding_um"] for q in same)


def test_the_fast_lampaert_lag_runs_away_below_static_and_d1_mapped_reaches_it(rows):
    by = {(r["lag"], r["ramp"]): r for r in rows}
    fast, mapped = (label for label, _ in reference_d1.VARIANTS[:2])
    # C = 300 N m/s: the contact runs away before T_s (the diagnosis: 0.88 T_s after 2.57 um)
    assert max(by[fast, "restart"]["peak_over_static"]) < 0.9
    assert not by[fast, "restart"]["holds"]["C6"]
    # D1 mapped: T_s reached at Eq. 24's presliding, C6 holds
    assert min(by[mapped, "restart"]["peak_over_static"]) > 0.99
    assert by[mapped, "restart"]["holds"]["C6"]


def test_the_restarting_ramp_overshoots_less_than_the_unwinding_one_on_d1(rows):
    for label, _ in reference_d1.VARIANTS[1:]:
        by = {r["ramp"]: r for r in rows if r["lag"] == label}
        assert by["restart"]["worst_overshoot_um"] < by["unwind"]["worst_overshoot_um"]


def test_section_renders_the_computed_table(rows):
    s = reference_d1_section()
    assert s.key == "reference_d1"
    for r in s.data["rows"]:
        assert f"{r['worst_overshoot_um']:.2f}" in s.body
    harmonic = sum(1 / i for i in range(1, reference_d1.d1().friction.elements + 1))
    assert "two_mass.md" in s.body and f"{harmonic:.2f} times K_s" in s.body
