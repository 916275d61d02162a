"""Plant and controller files (ppr.parameter_files): exact round trips, units stated and
checked, bad files refused naming the key."""

from __future__ import annotations

import ast
import dataclasses
import math
import re
from pathlib import Path

import pytest

import ppr
from ppr import parameter_files, presets
from ppr.parameter_files import CONTROLLER_CLASSES, FRICTION_CLASSES, UNITS


def _bits(obj: object) -> str:
    """repr of a parameter object: floats by repr, so equal text is equal bits."""
    return repr(obj)


@pytest.mark.parametrize("name", presets.names())
def test_every_preset_round_trips_exactly(tmp_path, name):
    plant = presets.get(name)
    path = tmp_path / "plant.toml"
    plant.save(path)
    back = ppr.Plant.load(path)
    assert back == plant
    assert _bits(back) == _bits(plant)


def _variants() -> list[ppr.Plant]:
    p = ppr.Plant.paper()
    lugre = dataclasses.replace(
        p.friction, variation=ppr.FrictionVariation(static_amplitude=0.3, coulomb_amplitude=0.1,
                                                    stiffness_amplitude=0.2, correlation_length=0.05,
                                                    seed=2**64 - 1, modes=7, start_position=-1.25),
        dwell=ppr.DwellStiction(gain=0.2, time_constant=0.3, stuck_speed=2e-3, initial_dwell=1.0))
    out = [dataclasses.replace(p, friction=lugre, voltage_limit=10.0,
                               sensor=ppr.Sensor(resolution=0.0, noise_std=1e-7 / 3)),
           dataclasses.replace(p, friction=None, inertia=math.pi * 1e-3)]
    out += [dataclasses.replace(p, friction=make()) for make in (
        ppr.ElastoPlastic.paper, ppr.Coulomb.paper, ppr.StictionSpring.paper, ppr.GMS.paper)]
    return out


@pytest.mark.parametrize("plant", _variants(), ids=lambda p: type(p.friction).__name__)
def test_variants_round_trip_exactly(tmp_path, plant):
    path = tmp_path / "plant.toml"
    plant.save(path)
    assert _bits(ppr.Plant.load(path)) == _bits(plant)


def _controllers() -> list[object]:
    out = [ppr.PPR.paper(), ppr.PID.paper(), ppr.PID(kp=1 / 3, derivative="error"),
           ppr.OpenLoop([0.1, -0.2, 1 / 7]), ppr.VariablePPR.paper_tuned(),
           ppr.ImpulsiveControl.paper_tuned(), ppr.AntiHuntPID.paper_tuned(),
           ppr.AntiHuntPID(kp=1.0, integral_limit=math.inf), ppr.LuGreObserverPID.paper_tuned(),
           ppr.DitherPID.paper_tuned()]
    assert {type(c) for c in out} == set(CONTROLLER_CLASSES.values())  # every class
    return out


@pytest.mark.parametrize("controller", _controllers(), ids=lambda c: type(c).__name__)
def test_every_controller_class_round_trips_exactly(tmp_path, controller):
    path = tmp_path / "ctrl.toml"
    controller.save(path)
    assert _bits(type(controller).load(path)) == _bits(controller)
    assert _bits(ppr.load_controller(path)) == _bits(controller)


def test_every_float_field_has_a_unit():
    for cls in [ppr.Plant, ppr.Sensor, ppr.FrictionVariation, ppr.DwellStiction,
                *FRICTION_CLASSES.values(), *CONTROLLER_CLASSES.values()]:
        floats = {f.name for f in dataclasses.fields(cls) if "float" in str(f.type)}
        assert floats == set(UNITS[cls]), cls


def test_the_file_format_imports_no_parameter_class():
    """ppr.parameter_toml reads what it needs from the classes (units, kinds, type hints):
    from ppr it imports only the error and the atomic write, so the classes can import it."""
    source = Path(ppr.__file__).with_name("parameter_toml.py").read_text()
    imported = {n.module for n in ast.walk(ast.parse(source)) if isinstance(n, ast.ImportFrom) and n.level}
    assert imported == {"errors", "files"}


def test_controllers_save_refuses_what_is_not_a_controller(tmp_path):
    with pytest.raises(ppr.InvalidParameter) as info:
        ppr.controllers.save(lambda t, r, y: 0.0, tmp_path / "c.toml")
    assert info.value.name == "controller"
    assert not (tmp_path / "c.toml").exists()


@pytest.mark.parametrize("save", [ppr.controllers.save, parameter_files.save_controller],
                         ids=["controllers.save", "save_controller"])
def test_both_saves_take_the_controller_classes_and_refuse_the_rest(tmp_path, save):
    path = tmp_path / "c.toml"
    for controller in _controllers():
        save(controller, path)
        assert _bits(ppr.load_controller(path)) == _bits(controller)
    path.unlink()

    class SubclassedPPR(ppr.PPR):
        pass

    for bad in (lambda t, r, y: 0.0, SubclassedPPR(**dataclasses.asdict(ppr.PPR.paper())), ppr.Plant.paper()):
        with pytest.raises(ppr.InvalidParameter) as info:
            save(bad, path)
        assert info.value.name == "controller" and info.value.value == type(bad).__name__
        assert not path.exists()


def test_the_file_states_units_beside_the_values(tmp_path):
    path = tmp_path / "plant.toml"
    ppr.Plant.paper().save(path)
    text = path.read_text()
    assert re.search(r"^inertia = 0\.00202  # J \[N m s\^2\]$", text, re.M)
    assert '"plant.friction.static_forward" = "N m"' in text
    assert 'model = "lugre"' in text


def _edit(tmp_path, old: str, new: str, plant: ppr.Plant | None = None):
    path = tmp_path / "plant.toml"
    (plant or ppr.Plant.paper()).save(path)
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize("old,new,key", [
    ("inertia = 0.00202", "inertia = 0.00202\ninertial_mass = 1.0", "plant.inertial_mass"),
    ("stribeck_velocity = 0.005", "stribeck_velocity = 0.005\nstribeck = 1.0", "plant.friction.stribeck"),
    ('"plant.inertia" = "N m s^2"', '"plant.inertia" = "kg m^2"', "units.plant.inertia"),
    ('"plant.sensor.resolution" = "mm"', '"plant.sensor.resolution" = "um"', "units.plant.sensor.resolution"),
    ('"plant.inertia" = "N m s^2"\n', '', "plant.inertia"),
    ('[units]\n', '[units]\n"plant.mass" = "kg"\n', "units.plant.mass"),
    ("inertia = 0.00202", "inertia = -0.00202", "plant.inertia"),
    ("static_forward = 0.44", "static_forward = 0.1", "plant.friction.static_forward"),
    ("inertia = 0.00202", 'inertia = "heavy"', "plant.inertia"),
    ("inertia = 0.00202", "", "plant.inertia"),
    ('model = "lugre"', 'model = "stribeck"', "plant.friction.model"),
    ('file = "plant"', 'file = "controller"', "ppr.file"),
    ("version = 1", "version = 2", "ppr.version"),
    ("[ppr]", "[extra]\nx = 1\n[ppr]", "extra"),
])
def test_bad_plant_files_are_refused_naming_the_key(tmp_path, old, new, key):
    path = _edit(tmp_path, old, new)
    with pytest.raises(ppr.InvalidParameter) as info:
        ppr.Plant.load(path)
    assert info.value.name == key
    assert str(path) in str(info.value)
    assert "\n" not in str(info.value)


def test_a_missing_friction_table_is_refused(tmp_path):
    path = tmp_path / "plant.toml"
    ppr.Plant.paper().save(path)
    text = path.read_text()
    start = text.index("[plant.friction]")
    path.write_text(text[:start] + text[text.index("[plant.sensor]"):])
    with pytest.raises(ppr.InvalidParameter) as info:
        ppr.Plant.load(path)
    assert info.value.name in ("plant.friction", "units.plant.friction.stiffness_forward")


def test_unreadable_and_non_toml_files_are_refused(tmp_path):
    with pytest.raises(ppr.InvalidParameter, match="readable"):
        ppr.Plant.load(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[plant\n")
    with pytest.raises(ppr.InvalidParameter, match="valid TOML"):
        ppr.Plant.load(bad)


def test_a_controller_file_of_another_class_is_refused(tmp_path):
    path = tmp_path / "ctrl.toml"
    ppr.PID.paper().save(path)
    with pytest.raises(ppr.InvalidParameter) as info:
        ppr.PPR.load(path)
    assert info.value.name == "controller.kind"
    with pytest.raises(ppr.InvalidParameter) as info:
        ppr.Plant.load(path)
    assert info.value.name == "ppr.file"


@pytest.mark.parametrize("old,new,key", [
    ("kp = 1.0", "kp = -1.0", "controller.kp"),
    ('"controller.kp" = "V/mm"', '"controller.kp" = "V/um"', "units.controller.kp"),
    ('kind = "ppr"', 'kind = "fuzzy"', "controller.kind"),
    ("kp = 1.0", "kp = 1.0\ngain = 2.0", "controller.gain"),
    ('ramp_reset = "pulse"', "ramp_reset = 1", "controller.ramp_reset"),
    ('ramp_on_sign_change = "restart"', 'ramp_on_sign_change = "reverse"', "controller.ramp_on_sign_change"),
])
def test_bad_controller_files_are_refused_naming_the_key(tmp_path, old, new, key):
    path = tmp_path / "ctrl.toml"
    ppr.PPR.paper().save(path)
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))
    with pytest.raises(ppr.InvalidParameter) as info:
        ppr.load_controller(path)
    assert info.value.name == key


def test_the_observers_model_is_lugre_only(tmp_path):
    """LuGreObserverPID.friction is typed LuGre: its file takes model = "lugre" only, not
    another member of FrictionModel, nor "none"."""
    path = tmp_path / "ctrl.toml"
    ppr.LuGreObserverPID.paper_tuned().save(path)
    text = path.read_text()
    for model in ("coulomb", "none"):
        path.write_text(text.replace('model = "lugre"', f'model = "{model}"', 1))
        with pytest.raises(ppr.InvalidParameter) as info:
            ppr.LuGreObserverPID.load(path)
        assert info.value.name == "controller.friction.model"
        assert info.value.allowed == "one of lugre"


def test_a_plant_with_friction_none_says_so(tmp_path):
    path = tmp_path / "plant.toml"
    dataclasses.replace(ppr.Plant.paper(), friction=None).save(path)
    assert '[plant.friction]\nmodel = "none"' in path.read_text()
    assert ppr.Plant.load(path).friction is None


def test_assumed_keys_are_read_back_and_checked(tmp_path):
    path = tmp_path / "plant.toml"
    parameter_files.save_plant(ppr.Plant.paper(), path,
                               assumed={"plant.friction.bristle_damping": "from LuGre.paper()"})
    text = path.read_text()
    assert "ASSUMED: from LuGre.paper()" in text
    assert parameter_files.read_plant(path).assumed == ("plant.friction.bristle_damping",)
    path.write_text(text.replace('keys = ["plant.friction.bristle_damping"]', 'keys = ["plant.mass"]'))
    with pytest.raises(ppr.InvalidParameter) as info:
        parameter_files.read_plant(path)
    assert info.value.name == "assumed.keys"


def test_a_failed_save_leaves_the_old_file(tmp_path):
    path = tmp_path / "plant.toml"
    ppr.Plant.paper().save(path)
    before = path.read_bytes()
    with pytest.raises(ppr.InvalidParameter):
        parameter_files.save_plant("not a plant", path)  # type: ignore[arg-type]
    assert path.read_bytes() == before
