"""The friction registry is the one table of friction models and presets: presets, the CLI,
TOML sweeps, ``ppr compare`` and the calibration read it, unknown and retired names are
refused by name, and what each entry says it keeps is what its plant keeps."""

from __future__ import annotations

import typing

import pytest

import ppr
from ppr import friction_registry as registry
from ppr import presets
from ppr.cli import _parser, main
from ppr.comparison import FRICTION
from ppr.fidelity.families import base_plant, bounds
from ppr.fidelity.rescore import main as rescore_main
from ppr.monte_carlo.config import ConfigError, parse_config
from ppr.simulation import STEPPERS


def _choices(subcommand: str, option: str) -> list[str] | None:
    sub = next(a for a in _parser()._actions if a.dest == "command").choices[subcommand]
    return next(a for a in sub._actions if option in a.option_strings).choices


def test_every_reader_takes_its_names_from_the_registry():
    assert set(_choices("simulate", "--friction")) == set(registry.MODELS)
    assert FRICTION == registry.compared() == ("lugre", "elastoplastic", "stiction_spring", "gms")
    assert set(presets.names()) == set(registry.PRESETS) and presets.names()[0] == "paper"
    assert registry.calibration_families() == tuple(sorted(
        n for n, p in registry.PRESETS.items() if p.box is not None))
    for name in registry.MODELS:  # TOML [base] friction
        assert parse_config({"base": {"friction": name}}).spec.plant.friction == registry.model(name).preset()
    for name in presets.names():  # TOML [base] plant
        assert parse_config({"base": {"plant": name}}).spec.plant == presets.get(name)


def test_every_friction_class_has_one_model_entry_and_dispatch_is_by_class():
    classes = set(typing.get_args(ppr.FrictionModel))
    assert classes == {m.kind for m in registry.MODELS.values() if m.kind is not None}
    for name, entry in registry.MODELS.items():
        friction = entry.preset()
        assert (friction is None) if entry.kind is None else type(friction) is entry.kind, name
        assert registry.model_of(friction) is entry
        assert entry.compare_stepper is None or entry.compare_stepper in STEPPERS
        assert entry.keeps and "\n" not in entry.keeps
    with pytest.raises(ppr.InvalidParameter, match="plant.friction"):
        registry.model_of(ppr.FrictionVariation())  # not a friction model: no fallback


@pytest.mark.parametrize("name", sorted(registry.PRESETS))
def test_a_preset_entry_says_what_its_plant_keeps(name):
    entry = registry.PRESETS[name]
    plant = presets.get(name)
    friction = plant.friction
    assert entry.model in registry.MODELS and type(friction) is registry.MODELS[entry.model].kind
    assert type(entry.start()) is type(friction)
    assert ("every Table 1 value" in entry.keeps) == presets.keeps_table1(friction), entry.keeps
    table1 = ppr.Plant.paper().friction
    levels = all(getattr(friction, k) == getattr(table1, k) for k in presets.LEVELS)
    assert levels == ("every Table 1 value" in entry.keeps or "Table 1's levels kept" in entry.keeps)
    assert ("moved off Table 1" in entry.keeps) == (entry.source == "calibrated")


@pytest.mark.parametrize("name", registry.calibration_families())
def test_a_calibrated_preset_is_its_start_with_the_box_it_was_calibrated_in(name):
    """One start friction per preset: the calibration starts from it and the recorded
    parameters replace it, and the record sets exactly the box's paths (``paper``: none)."""
    entry = registry.PRESETS[name]
    assert base_plant(name).friction == entry.start()
    if entry.source == "calibrated":
        assert set(presets.record(name)["parameters"]) == set(bounds(name))
    else:
        assert entry.source == "table1" and bounds(name) == {} and presets.get(name) == base_plant(name)


def test_every_record_of_calibrated_json_is_a_calibrated_preset():
    calibrated = {n for n, p in registry.PRESETS.items() if p.source == "calibrated"}
    assert set(presets.records()) == calibrated


@pytest.mark.parametrize("lookup, parameter", [(registry.model, "friction"), (registry.preset, "preset"),
                                               (registry.calibration_family, "family")])
@pytest.mark.parametrize("bad", ["nope", "", "LUGRE", 3, None])
def test_an_unknown_name_is_refused_naming_the_allowed_names(lookup, parameter, bad):
    with pytest.raises(ppr.InvalidParameter) as info:
        lookup(bad)
    assert info.value.name == parameter and info.value.value == repr(bad)
    assert "lugre" in info.value.allowed and "lugre" in str(info.value)


def test_the_searched_preset_is_not_a_calibration_family():
    with pytest.raises(ppr.InvalidParameter, match="must be one of elastoplastic, gms, gms_keeps_levels"):
        base_plant("gms_keeps_table1")


RETIRED = [("gms_table1", "gms_keeps_levels"), ("table1_gms", "gms_keeps_table1")]


@pytest.mark.parametrize("old, new", RETIRED)
def test_a_retired_name_is_refused_everywhere_naming_the_new_one(old, new, capsys, tmp_path):
    assert registry.RETIRED[old] == new and old not in presets.names()
    with pytest.raises(ppr.InvalidParameter, match=f"preset = '{old}': renamed {new} ") as info:
        presets.get(old)
    assert info.value.name == "preset"
    with pytest.raises(ConfigError, match=f"base.plant: invalid parameter preset = '{old}': renamed {new} "):
        parse_config({"base": {"plant": old}})
    with pytest.raises(ppr.InvalidParameter, match=f"family = '{old}': renamed {new} "):
        base_plant(old)  # ppr calibrate FAMILY
    for argv in (["simulate", "--preset", old],
                 ["reproduce", "--quick", "--preset", old, "--out", str(tmp_path / "r")]):
        assert main(argv) == 2
        assert f"renamed {new} ({registry.PRESETS[new].keeps})" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()
    with pytest.raises(SystemExit) as exit_info:  # python -m ppr.fidelity.rescore --only NAME
        rescore_main(["--out", str(tmp_path / "scores.json"), "--only", old])
    assert exit_info.value.code == 2 and f"renamed {new} " in capsys.readouterr().err
    assert not (tmp_path / "scores.json").exists()


def test_the_sweep_example_lists_every_stepper_friction_model_and_preset():
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "examples" / "sweep.toml").read_text()
    base = text.split("[vary]")[0]
    for name in (*STEPPERS, *registry.MODELS, *presets.names()):
        assert name in base, name
