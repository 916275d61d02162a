"""The Generalized Maxwell-Slip friction model ``ppr.GMS`` (Lampaert, Al-Bender and Swevers
2003): preset, validation, simulation, determinism, sweeps. Units: mm, s, V, N m, rad.
"""

from __future__ import annotations

import dataclasses
import math
import pickle
import warnings

import numpy as np
import pytest

import ppr

GMS_PLANT = dataclasses.replace(ppr.Plant.table1(), friction=ppr.GMS.paper())
U_M = 0.44 / (19.88 * 0.278 / 0.53)  # forward breakaway voltage of Table 1, V


def pulses(starts: list[int], samples: int = 200) -> ppr.OpenLoop:
    """12 ms pulses of 1.5 u_m at the given samples (250 Hz), rest otherwise."""
    k = np.arange(samples)
    on = np.zeros(samples, dtype=bool)
    for s in starts:
        on |= (k >= s) & (k < s + 3)
    return ppr.OpenLoop(voltages=tuple(np.where(on, 1.5 * U_M, 0.0)))


def test_paper_preset_is_table_1_with_the_lugre_damping():
    m = ppr.GMS.paper()
    assert (m.stiffness_forward, m.stiffness_backward) == (72.0, 79.0)
    assert (m.coulomb_forward, m.coulomb_backward, m.static_forward, m.static_backward) == (
        0.20, 0.41, 0.44, 0.67)
    assert (m.elements, m.spread, m.attraction, m.stribeck_velocity, m.stribeck_shape) == (
        4, 1.0, 20.0, 5e-3, 2.0)
    assert m.bristle_damping == ppr.LuGre.paper().bristle_damping
    assert (m.viscous, m.asperity_spread, m.seed) == (0.0, 0.0, 0)
    assert "not calibrated" in ppr.GMS.paper.__doc__ and "starting point" in ppr.GMS.__doc__


def test_frozen_picklable_and_repr():
    m = ppr.GMS.paper()
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.elements = 3  # type: ignore[misc]
    assert pickle.loads(pickle.dumps(m)) == m
    assert hash(m) == hash(pickle.loads(pickle.dumps(m)))
    assert repr(m).startswith("GMS(stiffness_forward=72.0")
    assert "GMS" in ppr.__all__


@pytest.mark.parametrize("field, bad, allowed", [
    ("stiffness_forward", 0.0, "N m/rad"),
    ("stiffness_backward", 2e5, "N m/rad"),
    ("coulomb_forward", -0.1, ">= 0"),
    ("static_backward", 0.3, "Coulomb"),
    ("stribeck_velocity", 0.0, "> 0"),
    ("stribeck_shape", 0.0, "(0, 10]"),
    ("stribeck_shape", 11.0, "(0, 10]"),
    ("elements", 0, "[1, 16]"),
    ("elements", 17, "[1, 16]"),
    ("elements", -3, "[1, 16]"),
    ("spread", -1.0, "[0"),
    ("spread", math.nan, "[0"),
    ("attraction", 0.0, "> 0"),
    ("bristle_damping", -1.0, ">= 0"),
    ("viscous", math.inf, ">= 0"),
    ("asperity_spread", 1.0, "[0, 1)"),
    ("asperity_spread", -0.1, "[0, 1)"),
    ("seed", -1, "2**64"),
])
def test_every_bad_field_is_named_with_its_value_and_range(field, bad, allowed):
    with pytest.raises(ppr.InvalidParameter) as info:
        dataclasses.replace(ppr.GMS.paper(), **{field: bad})
    assert isinstance(info.value, ValueError)
    assert info.value.name == f"plant.friction.{field}"
    text = str(info.value)
    assert f"plant.friction.{field}" in text and allowed in text, text
    assert str(bad).lower().replace("inf", "inf") in text.lower(), text


def test_simulate_runs_and_repeats_bit_for_bit():
    a = ppr.simulate(GMS_PLANT, ppr.PPR.paper(), reference=0.1, duration=1.0)
    b = ppr.simulate(GMS_PLANT, ppr.PPR.paper(), reference=0.1, duration=1.0)
    assert np.array_equal(a.position, b.position) and np.array_equal(a.control, b.control)
    assert abs(a.position[-1] - 0.1) < 0.01, a.position[-1]
    # asperity_spread = 0: the seed changes no bit
    seeded = dataclasses.replace(GMS_PLANT, friction=dataclasses.replace(ppr.GMS.paper(), seed=7))
    c = ppr.simulate(seeded, ppr.PPR.paper(), reference=0.1, duration=1.0)
    assert np.array_equal(a.position, c.position)


def test_asperities_make_identical_pulses_move_differently():
    starts = [0, 50, 100, 150]

    def moves(model: ppr.GMS) -> np.ndarray:
        plant = dataclasses.replace(ppr.Plant.table1(), friction=model)
        r = ppr.simulate(plant, pulses(starts), reference=0.0, duration=0.8)
        return np.array([r.position[s + 49] - r.position[s] for s in starts])

    plain = moves(ppr.GMS.paper())
    rough = moves(dataclasses.replace(ppr.GMS.paper(), asperity_spread=0.3, seed=11))
    assert np.ptp(rough) > 5 * max(np.ptp(plain), 1e-6), (plain, rough)


def test_exact_stepper_rejects_gms_clearly():
    with pytest.raises(ppr.InvalidParameter) as info:
        ppr.simulate(GMS_PLANT, ppr.PPR.paper(), reference=0.1, duration=0.1, stepper="exact")
    assert info.value.name == "stepper"
    assert "GMS" in str(info.value) and '"fixed"' in str(info.value)


def test_sweep_rows_equal_replays_and_single_runs():
    sweep = ppr.MonteCarlo(plant=GMS_PLANT, controller=ppr.PPR.paper(),
                           vary={"plant.friction.static_forward": ppr.Uniform(0.40, 0.48),
                                 "plant.friction.attraction": ppr.Uniform(10.0, 40.0)},
                           duration=0.5, seed=3)
    out = sweep.run(trials=10)  # more than one batch of 8 lanes
    for i in [0, 7, 9]:
        row = out.data[i]
        with warnings.catch_warnings():
            warnings.simplefilter("error", ppr.monte_carlo.ReplayMismatch)
            r = out.replay(i)
        model = dataclasses.replace(ppr.GMS.paper(),
                                    static_forward=float(row["plant.friction.static_forward"]),
                                    attraction=float(row["plant.friction.attraction"]))
        single = ppr.simulate(dataclasses.replace(GMS_PLANT, friction=model), ppr.PPR.paper(),
                              reference=0.1, duration=0.5)
        assert np.array_equal(single.position, r.position)
        m = single.step_metrics(out.spec.tolerance)
        for name in ("settling_time", "overshoot", "final_error", "rise_time"):
            got, want = getattr(m, name), row[name]
            assert got == want or (math.isnan(got) and math.isnan(want)), name
    assert len(set(out.data["plant.friction.attraction"])) == 10


def test_valid_paths_list_the_gms_fields():
    sweep = ppr.MonteCarlo(plant=GMS_PLANT, controller=ppr.PPR.paper(),
                           vary={"plant.friction.elements": ppr.Fixed(3)}, duration=0.1)
    paths = sweep.paths()
    for f in ["stiffness_forward", "stribeck_shape", "elements", "spread", "attraction",
              "asperity_spread", "seed", "static_backward", "bristle_damping", "viscous"]:
        assert f"plant.friction.{f}" in paths, f


def test_toml_config_and_cli_know_gms():
    import ppr.cli
    from ppr.monte_carlo.config import parse_config

    assert isinstance(parse_config({"base": {"friction": "gms"}}).spec.plant.friction, ppr.GMS)
    assert ppr.cli.main(["simulate", "--friction", "gms", "--duration", "0.5"]) == 0


EQUAL_FORCE = dataclasses.replace(ppr.GMS.paper(), element_law="equal_force")


@pytest.mark.parametrize("bad", ["harmonic", "", 3, None])
def test_a_bad_element_law_is_named_with_the_allowed_names(bad):
    with pytest.raises(ppr.InvalidParameter) as info:
        dataclasses.replace(ppr.GMS.paper(), element_law=bad)
    assert info.value.name == "plant.friction.element_law"
    assert "one of 'equal_stiffness', 'equal_force'" in str(info.value), str(info.value)


def test_the_equal_force_law_is_its_own_model_and_sweeps_bit_identically_on_any_threads():
    plant = dataclasses.replace(GMS_PLANT, friction=EQUAL_FORCE)
    equal_force = ppr.simulate(plant, ppr.PPR.paper(), reference=0.05, duration=1.0)
    equal_stiffness = ppr.simulate(GMS_PLANT, ppr.PPR.paper(), reference=0.05, duration=1.0)
    assert not np.array_equal(equal_force.position, equal_stiffness.position)
    sweep = ppr.MonteCarlo(plant=plant, controller=ppr.PPR.paper(),
                           vary={"plant.friction.static_forward": ppr.Uniform(0.40, 0.48),
                                 "plant.friction.elements": ppr.Choice([2, 4, 7]),
                                 "reference": ppr.SignedUniform(0.02, 0.1)},
                           duration=0.5, seed=5)
    one, two = sweep.run(trials=12, threads=1), sweep.run(trials=12, threads=2)
    for name in one.data.dtype.names:
        assert np.array_equal(one.data[name], two.data[name], equal_nan=True), name
    row = one.data[3]
    model = dataclasses.replace(EQUAL_FORCE,
                                static_forward=float(row["plant.friction.static_forward"]),
                                elements=int(row["plant.friction.elements"]))
    single = ppr.simulate(dataclasses.replace(plant, friction=model), ppr.PPR.paper(),
                          reference=float(row["reference"]), duration=0.5)
    assert single.step_metrics(one.spec.tolerance).settling_time == row["settling_time"] or (
        math.isnan(row["settling_time"])
        and math.isnan(single.step_metrics(one.spec.tolerance).settling_time))


def test_auto_runs_gms_on_the_adaptive_stepper_and_fixed_is_kept():
    auto = ppr.simulate(GMS_PLANT, ppr.PPR.paper(), reference=0.1, duration=0.5)
    adaptive = ppr.simulate(GMS_PLANT, ppr.PPR.paper(), reference=0.1, duration=0.5,
                            stepper="adaptive")
    fixed = ppr.simulate(GMS_PLANT, ppr.PPR.paper(), reference=0.1, duration=0.5,
                         stepper="fixed")
    assert np.array_equal(auto.position, adaptive.position)
    assert auto.steps == adaptive.steps > 0
    assert fixed.steps == 0 and not np.array_equal(fixed.position, adaptive.position)
    with pytest.raises(ppr.InvalidParameter) as info:
        ppr.simulate(GMS_PLANT, ppr.PPR.paper(), reference=0.1, duration=0.1,
                     stepper="adaptive", step_tolerance=0.0)
    assert info.value.name == "step_tolerance"


@pytest.mark.parametrize("step", [0.1, -0.1])
def test_adaptive_gms_is_closer_to_the_fixed_microsecond_step_than_the_fixed_10_us_step(step):
    def run(stepper: str, substep: float) -> np.ndarray:
        return ppr.simulate(GMS_PLANT, ppr.PPR.paper(), reference=step, duration=2.0,
                            stepper=stepper, substep=substep).position

    fine, coarse, adaptive = run("fixed", 1e-6), run("fixed", 10e-6), run("adaptive", 10e-6)

    def errors(y: np.ndarray) -> tuple[float, float]:
        peak = lambda v: np.max(np.sign(step) * v)  # noqa: E731
        return abs(y[-1] - fine[-1]), abs(peak(y) - peak(fine))

    got, bar = errors(adaptive), errors(coarse)
    assert got[0] <= bar[0] and got[1] <= bar[1], (got, bar)


def test_adaptive_gms_sweeps_are_bit_identical_across_threads():
    rough = dataclasses.replace(ppr.GMS.paper(), element_law="equal_force", asperity_spread=0.2)
    sweep = ppr.MonteCarlo(plant=dataclasses.replace(GMS_PLANT, friction=rough),
                           controller=ppr.PPR.paper(),
                           vary={"plant.friction.seed": ppr.Fixed(5),
                                 "plant.friction.static_forward": ppr.Uniform(0.40, 0.48)},
                           duration=0.4, seed=3, stepper="adaptive")
    one, two = sweep.run(trials=6, threads=1), sweep.run(trials=6, threads=2)
    for name in ("settling_time", "overshoot", "final_error", "peak", "pulse_count"):
        assert np.array_equal(one.data[name], two.data[name], equal_nan=True), name
    assert np.all(one.data["status"] == 0)
    r = one.replay(4)
    assert r.steps > 0 and r.step_metrics(one.spec.tolerance).peak == one.data["peak"][4]
