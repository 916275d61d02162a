"""ppr.presets and Plant.paper(): Table 1 exactly, the same plant in Python and Rust, and the
calibrated friction under its own names."""

from __future__ import annotations

import dataclasses
import math

import pytest

import ppr
from ppr import _core, parameter_description, presets

SIX_STEPS = (0.05, 0.1, 0.2, -0.05, -0.1, -0.2)  # mm, Figs. 14-15

# Table 1 as printed (SI units of the fields; G_r = 4 / 2 pi mm/rad, L = 1.1 mH).
TABLE1 = {
    "inertia": 2.02e-3, "damping_forward": 50.46e-3, "damping_backward": 13.85e-3,
    "screw_ratio": 4.0 / (2.0 * math.pi), "amplifier_gain": 19.88, "back_emf_constant": 0.278,
    "torque_constant": 0.278, "inductance": 1.1e-3, "resistance": 0.53,
    "friction.stiffness_forward": 72.0, "friction.stiffness_backward": 79.0,
    "friction.coulomb_forward": 0.20, "friction.coulomb_backward": 0.41,
    "friction.static_forward": 0.44, "friction.static_backward": 0.67,
    "sensor.resolution": 1e-3,
}


def _value(plant: ppr.Plant, path: str) -> object:
    obj: object = plant
    for part in path.split("."):
        obj = getattr(obj, part)
    return obj


def test_plant_paper_holds_every_value_of_table1_as_printed():
    plant = ppr.Plant.paper()
    for path, value in TABLE1.items():
        assert _value(plant, path) == value, path
    assert isinstance(plant.friction, ppr.LuGre) and plant.friction == ppr.LuGre.paper()
    assert plant.sensor == ppr.Sensor.paper() and plant.voltage_limit is None
    assert ppr.Plant.table1() == plant == presets.paper() == presets.get("paper")


def test_python_and_rust_paper_presets_are_the_same_numbers():
    """The core's Plant::paper(), as it converts back, is ppr.Plant.paper() bit for bit."""
    rust = parameter_description.build(_core.core_presets()["plant"])
    assert repr(rust) == repr(ppr.Plant.paper())


def test_the_paper_headline_holds_under_the_paper_preset():
    """Sec. 4: PPR settles to 1 um within 0.5 s, overshoot at most 1.5 um, on the six steps."""
    plant = ppr.Plant.paper()
    for step in SIX_STEPS:
        m = ppr.simulate(plant, ppr.PPR.paper(), reference=step, duration=2.0).step_metrics()
        assert m.settling_time <= 0.5, (step, m.settling_time)
        assert m.overshoot_abs <= 1.5e-3, (step, m.overshoot_abs)


def test_lugre_is_the_only_table1_model_that_keeps_the_headline():
    """The rule that picks the paper preset's friction: of the models with all of Table 1's
    values (their ``paper()`` presets), those under which the headline holds; LuGre is the
    only one today, so a change that makes another qualify (or LuGre fail) is seen here."""
    holds = {}
    for model in (ppr.LuGre, ppr.ElastoPlastic, ppr.StictionSpring, ppr.Coulomb, ppr.GMS):
        plant = dataclasses.replace(ppr.Plant.paper(), friction=model.paper())
        metrics = [ppr.simulate(plant, ppr.PPR.paper(), reference=s, duration=2.0).step_metrics()
                   for s in SIX_STEPS]
        holds[model.__name__] = all(m.settling_time <= 0.5 and m.overshoot_abs <= 1.5e-3
                                    for m in metrics)
    assert holds == {"LuGre": True, "ElastoPlastic": False, "StictionSpring": False,
                     "Coulomb": False, "GMS": False}


def test_names_paper_first_then_every_calibrated_family_and_searched_preset():
    names = presets.names()
    assert names[0] == "paper" and len(set(names)) == len(names)
    assert set(names[1:]) == set(presets.records()) | {presets.GMS_KEEPS_TABLE1, presets.GMS_MEASURES_TABLE1,
                                                           presets.GMS_CONSTANT_LAG}
    assert {"stiction_spring", "lugre", "elastoplastic", "gms", "gms_keeps_levels"} <= set(names)


CALIBRATED = [n for n in presets.names() if n in presets.records()]


@pytest.mark.parametrize("name", CALIBRATED)
def test_a_calibrated_preset_is_table1_but_its_friction(name):
    plant = presets.calibrated(name)
    assert plant == presets.get(name)
    paper = ppr.Plant.paper()
    assert dataclasses.replace(plant, friction=paper.friction) == paper
    assert plant.friction != paper.friction
    for path, value in presets.record(name)["parameters"].items():
        assert _value(plant, path.removeprefix("plant.")) == value, path


def test_calibrated_preset_is_what_the_calibration_recorded():
    """The leaf reader builds the same plant as the fidelity package's dotted-path setter."""
    from ppr.fidelity.parameter_neighbourhood import with_values
    from ppr.fidelity.families import base_plant

    for name in CALIBRATED:
        assert presets.get(name) == with_values(base_plant(name), presets.record(name)["parameters"])


@pytest.mark.parametrize("bad", ["nope", "", "PAPER", "lugre_table1"])
def test_unknown_preset_names_the_parameter_and_the_choices(bad):
    with pytest.raises(ppr.InvalidParameter) as info:
        presets.get(bad)
    assert info.value.name == "preset" and repr(bad) in str(info.value)
    assert "stiction_spring" in info.value.allowed and "paper" in info.value.allowed
    with pytest.raises(ppr.InvalidParameter):
        presets.calibrated("paper")  # the paper preset is not calibrated


def test_records_are_copies():
    presets.records()["stiction_spring"]["parameters"].clear()
    assert presets.record("stiction_spring")["parameters"]


def test_cli_sweep_example_and_python_run_the_same_paper_plant():
    """``ppr simulate``, ``examples/sweep.toml`` and ``ppr.Plant.paper()`` are one plant."""
    from pathlib import Path

    from ppr.cli import _parser
    from ppr.monte_carlo.config import load_config, parse_config

    example = Path(__file__).resolve().parents[1] / "examples" / "sweep.toml"
    assert load_config(str(example)).spec.plant == ppr.Plant.paper()
    args = _parser().parse_args(["simulate"])
    assert presets.get(args.preset) == ppr.Plant.paper() and args.friction is None
    calibrated = parse_config({"base": {"plant": "stiction_spring"}}).spec.plant
    assert calibrated == presets.calibrated("stiction_spring")
    with pytest.raises(ValueError, match="base.plant"):
        parse_config({"base": {"plant": "table1"}})


def test_gms_measures_table1_measures_as_table1_and_keeps_it():
    """Issue 22's "keeps Table 1" in both senses: the printed values are in the preset, and the
    paper's identification on it gives back J, D, T_s and K_s within 5 %."""
    from ppr.fidelity.table1_identification import table1_identification

    plant = presets.get(presets.GMS_MEASURES_TABLE1)
    g = plant.friction
    assert presets.keeps_table1(g)
    assert (g.elements, g.asperity_spread, g.variation) == (1, 0.0, None)
    check = table1_identification(plant)
    assert check.holds, check.summary()
    record = presets.search_record(presets.GMS_MEASURES_TABLE1)
    assert record["preset"]["identification"]["holds"]
    assert g == presets.gms_keeps_table1(**record["preset"]["parameters"])


def test_gms_constant_lag_keeps_table1_values_and_is_its_search_record():
    plant = presets.get(presets.GMS_CONSTANT_LAG)
    g = plant.friction
    assert presets.keeps_table1(g)
    assert (g.element_law, g.lag_law) == ("equal_force", "constant_rate")
    assert g.variation is not None and g.variation.periodic_amplitude > 0.0
    record = presets.search_record(presets.GMS_CONSTANT_LAG)
    assert g == presets.gms_keeps_table1(**record["preset"]["parameters"])
    # the robust score the search recorded is the recording's (same draws, same criterion)
    from ppr.fidelity import recording

    scored = recording.load()["presets"][presets.GMS_CONSTANT_LAG]
    assert scored["claims_holding"] == record["preset"]["claims_holding"]
