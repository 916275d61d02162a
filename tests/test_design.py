"""``ppr.design``: PPR parameters by the paper's rules (Secs. 3.2-3.6, Eq. 28, Table 2).

Applied to the true paper plant (Table 1) the rules give Table 2 up to the paper's rounding of
``u_m`` ("about 0.05 V"; Table 1's ``T_s`` give 42.2 / 64.3 mV, mean 53.2 mV), and exactly
Table 2 with that rounding. Applied to quantities identified from simulated logs (1 um sensor)
they give the same design within the identification's error, and the designed controller
points as the paper's does.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ppr
from ppr import design, identify

# Table 1 -> u_m by Eq. (5), presliding ranges by Eq. (24) at u_m, written out
K_A, K_T, R, G_R = 19.88, 0.278, 0.53, 4.0 / (2.0 * math.pi)
T_S = (0.44, 0.67)
K_S = (72.0, 79.0)
U_M = tuple(t * R / (K_A * K_T) for t in T_S)
Y_PD = tuple(G_R * t / k for t, k in zip(T_S, K_S))
TABLE_2 = dict(stick_velocity=0.05, kp=1.0, pulse_error_limit=3e-3, target_tolerance=0.5e-3,
               pulse_level=0.1, ramp_slope=1e-3)


def test_paper_plant_gives_table_2():
    d = design.controller(ppr.Plant.table1())
    print("\n" + d.table() + "\n" + "\n".join(d.rules()))
    c = d.controller
    assert d.breakaway_voltages == pytest.approx(U_M, rel=1e-9)
    assert d.presliding_ranges == pytest.approx(Y_PD, rel=1e-9)
    assert d.breakaway_voltage == pytest.approx(0.5 * (U_M[0] + U_M[1]))
    assert c.stick_velocity == 0.05 and c.kp == 1.0
    assert c.pulse_error_limit == pytest.approx(3e-3)  # 3 whole counts below 3.89 um
    assert d.pulse_error_counts == 3
    assert c.target_tolerance == pytest.approx(0.5e-3)
    # 2 u_m and u_m / (F_s T_r) with u_m = 53.2 mV instead of the paper's "about 0.05 V"
    assert c.pulse_level == pytest.approx(0.1, rel=0.07)
    assert c.ramp_slope == pytest.approx(1e-3, rel=0.07)
    assert c.pulse_level == pytest.approx(U_M[0] + U_M[1])
    rounded = design.controller(ppr.Plant.table1(), breakaway_rounding=0.01)
    assert rounded.breakaway_voltage == pytest.approx(0.05)
    assert rounded.controller == ppr.PPR.paper()
    for name, value in TABLE_2.items():
        assert getattr(rounded.controller, name) == pytest.approx(value, rel=1e-12), name
    assert design.TABLE_2 == TABLE_2


def test_each_rule_is_keyed_by_the_parameter_it_gives():
    d = design.controller(ppr.Plant.table1())
    rules = d.parameter_rules()
    symbols = dict(stick_velocity="V_s", kp="K_p", breakaway_voltage="u_m", pulse_level="u_PL",
                   pulse_error_limit="E_I", target_tolerance="E_II", ramp_slope="S_r")
    assert set(rules) == set(symbols)
    assert set(rules) - {"breakaway_voltage"} <= {f.name for f in dataclasses.fields(ppr.PPR)}
    for name, rule in rules.items():
        assert rule.split()[0] == symbols[name], (name, rule)
    assert d.rules() == list(rules.values())


def test_eq_29_example():
    """Sec. 3.5.2: u_m = 50 mV, F_s = 250 Hz, T_r = 0.2 s give 1 mV/sample."""
    d = design.controller(breakaway_voltages=(0.05, 0.05), presliding_ranges=(4e-3, 5e-3),
                          sensor_resolution=1e-3, sample_rate=250.0, ramp_time=0.2)
    assert d.controller.ramp_slope == pytest.approx(1e-3)
    assert d.controller.pulse_level == pytest.approx(0.1)
    # "about 4 um / 5 um ... we choose E_I = 3 um": strictly below 4 um
    assert d.controller.pulse_error_limit == pytest.approx(3e-3)
    faster = design.controller(breakaway_voltages=(0.05, 0.05), presliding_ranges=(4e-3, 5e-3),
                               sensor_resolution=1e-3, sample_rate=1000.0, ramp_time=0.1)
    assert faster.controller.ramp_slope == pytest.approx(0.5e-3)


@pytest.mark.parametrize(
    "ranges, resolution, counts",
    [((3.89e-3, 5.4e-3), 1e-3, 3), ((5.4e-3, 3.89e-3), 1e-3, 3), ((4e-3, 5e-3), 1e-3, 3),
     ((4.0001e-3, 5e-3), 1e-3, 4), ((3.89e-3, 5.4e-3), 0.5e-3, 7), ((1.01e-3, 2e-3), 1e-3, 1),
     ((3.89e-3, 5.4e-3), 0.1e-3, 38)],
)
def test_pulse_error_limit_is_whole_counts_strictly_below_the_smaller_range(ranges, resolution, counts):
    d = design.controller(breakaway_voltages=U_M, presliding_ranges=ranges, sensor_resolution=resolution)
    assert d.pulse_error_counts == counts
    assert d.controller.pulse_error_limit == pytest.approx(counts * resolution)
    assert d.controller.pulse_error_limit < min(ranges)
    assert d.controller.target_tolerance == pytest.approx(resolution / 2)


@settings(max_examples=50, deadline=None)
@given(
    u_f=st.floats(1e-3, 1.0), u_b=st.floats(1e-3, 1.0),
    y_f=st.floats(1.5e-3, 20e-3), y_b=st.floats(1.5e-3, 20e-3),
    rate=st.floats(50.0, 5000.0), ramp_time=st.floats(0.01, 2.0),
)
def test_rules_hold_for_any_axis(u_f, u_b, y_f, y_b, rate, ramp_time):
    d = design.controller(breakaway_voltages=(u_f, u_b), presliding_ranges=(y_f, y_b),
                          sensor_resolution=1e-3, sample_rate=rate, ramp_time=ramp_time)
    c = d.controller
    assert c.pulse_level == pytest.approx(u_f + u_b)
    assert c.pulse_level >= max(u_f, u_b)  # the pulse breaks stiction in both directions
    assert c.ramp_slope * rate * ramp_time == pytest.approx(d.breakaway_voltage)  # Eq. (28)
    assert c.pulse_error_limit < min(y_f, y_b) <= c.pulse_error_limit + 1e-3 * (1 + 1e-9)
    assert c.target_tolerance <= c.pulse_error_limit


@pytest.fixture(scope="module")
def identified() -> identify.Identification:
    """Table 1 identified from simulated logs with the 1 um sensor (see tests/test_identify.py)."""
    import test_identify as ti

    sensor = ppr.Sensor(resolution=1e-3, noise_std=0.0)
    lugre = ti.with_sensor(ppr.Plant.table1(), sensor)
    elasto = ti.with_sensor(ppr.Plant.table1(), sensor, ppr.ElastoPlastic.paper())
    return identify.table1(
        ti.MOTOR,
        steps_forward=ti.step_log(lugre, 1), steps_backward=ti.step_log(lugre, -1),
        ramp_forward=ti.ramp_log(elasto, 1), ramp_backward=ti.ramp_log(elasto, -1),
        presliding_forward=ti.presliding_log(elasto, 1), presliding_backward=ti.presliding_log(elasto, -1),
    )


def test_design_from_identified_quantities_matches_the_true_plant(identified):
    got = design.controller(identified)
    true = design.controller(ppr.Plant.table1())
    print("\nidentified:\n" + got.table() + "\n" + "\n".join(got.rules()))
    assert got.sensor_resolution == pytest.approx(1e-3)
    assert got.controller.pulse_error_limit == pytest.approx(true.controller.pulse_error_limit)
    assert got.controller.target_tolerance == pytest.approx(true.controller.target_tolerance)
    assert got.controller.pulse_level == pytest.approx(true.controller.pulse_level, rel=0.05)
    assert got.controller.ramp_slope == pytest.approx(true.controller.ramp_slope, rel=0.05)
    for got_range, true_range in zip(got.presliding_ranges, true.presliding_ranges):
        assert got_range == pytest.approx(true_range, rel=0.1)


@pytest.mark.parametrize("step", [0.1, -0.1])
def test_designed_controller_points_like_the_papers(identified, step):
    """The design from identified quantities settles a 0.1 mm step to one count within 0.5 s
    on the paper plant, as Table 2's controller does (tests/test_simulation.py)."""
    c = design.controller(identified).controller
    m = ppr.simulate(ppr.Plant.table1(), c, reference=step, duration=1.0).step_metrics(tolerance=1e-3)
    print(f"\n{step:+.1f} mm: settles at {m.settling_time:.3f} s, overshoot {m.overshoot_abs * 1e3:.2f} um, "
          f"{m.pulse_count} pulses, {m.ramp_count} ramps")
    assert m.settling_time <= 0.5
    assert abs(m.final_error) <= 1e-3


def check_invalid(call, name: str, fragment: str) -> None:
    with pytest.raises(ppr.InvalidParameter) as info:
        call()
    err = info.value
    message = str(err)
    assert err.name == name, message
    assert name in message and err.value in message and err.allowed in message, message
    assert fragment in message, message


def test_bad_inputs_are_rejected():
    ok = dict(breakaway_voltages=U_M, presliding_ranges=Y_PD, sensor_resolution=1e-3)
    check_invalid(lambda: design.controller(**{**ok, "breakaway_voltages": None}), "breakaway_voltages", "given")
    check_invalid(lambda: design.controller(**{**ok, "breakaway_voltages": (0.04, -0.06)}),
                  "breakaway_voltages", "> 0")
    check_invalid(lambda: design.controller(**{**ok, "presliding_ranges": 4e-3}), "presliding_ranges", "pair")
    check_invalid(lambda: design.controller(**{**ok, "presliding_ranges": (0.9e-3, 5e-3)}),
                  "presliding_ranges", "larger than one sensor count")
    check_invalid(lambda: design.controller(**{**ok, "sensor_resolution": 0.0}), "sensor_resolution", "> 0")
    check_invalid(lambda: design.controller(**{**ok, "sample_rate": float("nan")}), "sample_rate", "finite")
    check_invalid(lambda: design.controller(**{**ok, "ramp_time": -1.0}), "ramp_time", "> 0")
    check_invalid(lambda: design.controller(**{**ok, "breakaway_rounding": 1.0}), "breakaway_rounding", "above zero")
    check_invalid(lambda: design.controller("paper"), "source", "Identification")
    exact = dataclasses.replace(ppr.Plant.table1(), sensor=ppr.Sensor(resolution=0.0))
    check_invalid(lambda: design.controller(exact), "sensor_resolution", "> 0")
    coulomb = dataclasses.replace(ppr.Plant.table1(), friction=ppr.Coulomb.paper())
    check_invalid(lambda: design.controller(coulomb), "presliding_ranges", "stiffness")
    # explicit values override the source
    d = design.controller(coulomb, presliding_ranges=(4e-3, 5e-3))
    assert d.breakaway_voltages == pytest.approx(U_M)
    assert np.isclose(d.controller.pulse_error_limit, 3e-3)


@pytest.mark.parametrize("rule", ["unwind", "restart", "flip"])
def test_the_ramp_rule_is_passed_to_the_controller(rule, tmp_path):
    d = design.controller(ppr.Plant.paper(), ramp_on_sign_change=rule)
    assert d.controller.ramp_on_sign_change == rule
    path = tmp_path / "designed.toml"
    d.controller.save(path)
    assert ppr.PPR.load(path) == d.controller
    check_invalid(lambda: design.controller(ppr.Plant.paper(), ramp_on_sign_change="reverse"),
                  "controller.ramp_on_sign_change", "one of 'unwind', 'restart', 'flip'")
