"""Each parameter described once (the core's ``parameters`` module), and everything Python
reads from it: the classes' fields and units, the sweep paths, the conversion both ways, the
range errors by name, the core's presets."""

from __future__ import annotations

import dataclasses
import math
import typing

import pytest

import ppr
from ppr import _core
from ppr import parameter_description as pd
from ppr.monte_carlo import paths
from ppr.parameter_files import CONTROLLER_CLASSES, FRICTION_CLASSES

#: One instance of every parameter class, its optional parts present.
_VARIATION = ppr.FrictionVariation(static_amplitude=0.1, seed=3)
_DWELL = ppr.DwellStiction(gain=0.2, time_constant=1.0)


def _instances() -> list[object]:
    frictions = [ppr.LuGre.paper(), ppr.ElastoPlastic.paper(), ppr.Coulomb.paper(),
                 ppr.StictionSpring.paper(), ppr.GMS.paper()]
    frictions += [dataclasses.replace(f, variation=_VARIATION, dwell=_DWELL) for f in frictions
                  if "variation" in {x.name for x in dataclasses.fields(f)}]
    controllers = [ppr.PID.paper(), ppr.PPR.paper(), ppr.OpenLoop((0.1, -0.2)),
                   ppr.VariablePPR.paper_tuned(), ppr.ImpulsiveControl.paper_tuned(),
                   ppr.AntiHuntPID(kp=1.0, integral_limit=math.inf), ppr.LuGreObserverPID.paper_tuned(),
                   ppr.DitherPID.paper_tuned()]
    plants = [ppr.Plant.paper(), dataclasses.replace(ppr.Plant.paper(), friction=None, voltage_limit=2.0)]
    out = [*plants, ppr.Sensor.paper(), _VARIATION, _DWELL, *frictions, *controllers]
    kinds = {type(o)._kind for o in out}
    assert kinds == set(pd.DESCRIPTION) - {"target"}  # every described kind has an instance
    return out


INSTANCES = _instances()


def _id(obj: object) -> str:
    return type(obj).__name__


@pytest.mark.parametrize("kind", sorted(set(pd.DESCRIPTION) - {"target"}))
def test_every_described_kind_is_a_class_with_exactly_its_fields(kind):
    cls = pd.classes()[kind]
    assert cls._kind == kind
    assert {f.name for f in dataclasses.fields(cls)} == {f.name for f in pd.fields(kind)}


@pytest.mark.parametrize("kind", sorted(pd.DESCRIPTION))
def test_every_real_field_has_a_unit_a_range_and_a_doc(kind):
    for f in pd.fields(kind):
        assert f.doc, (kind, f.name)
        if f.slot in ("real", "sequence"):
            assert f.unit, (kind, f.name)
        if f.slot in ("real", "count"):
            assert f.low <= f.high and f.allowed, (kind, f.name)
            assert paths.unit(f.name) == f.unit or f.slot == "count", (kind, f.name)


def test_the_classes_units_are_the_description_and_the_hints_match_the_slots():
    for kind, cls in pd.classes().items():
        assert cls._units == pd.units(kind)
        hints = typing.get_type_hints(cls)
        for f in pd.fields(kind):
            members = set(typing.get_args(hints[f.name])) or {hints[f.name]}
            if f.slot == "real":
                assert float in members, (kind, f.name)
            elif f.slot in ("seed", "count"):
                assert members == {int}, (kind, f.name)
            elif f.slot == "choice":
                assert set(typing.get_args(hints[f.name])) == set(f.choices), (kind, f.name)


@pytest.mark.parametrize("obj", INSTANCES, ids=_id)
def test_every_object_converts_to_the_core_and_back_bit_identically(obj):
    back = pd.build(_core.parameters_of(obj))
    assert back == obj
    assert repr(back) == repr(obj)  # the same floats, not only equal ones


def test_the_core_presets_are_the_python_presets():
    presets = _core.core_presets()
    assert set(presets) >= {"plant", "sensor", "lugre", "gms", "pid", "ppr"}
    for kind, values in presets.items():
        cls = pd.classes()[kind]
        assert repr(pd.build(values)) == repr(cls.paper()), kind


def _plants_and_controllers() -> list[tuple[object, object]]:
    plants = [ppr.Plant.paper()] + [dataclasses.replace(ppr.Plant.paper(), friction=f)
                                    for f in INSTANCES if type(f)._kind in FRICTION_CLASSES]
    controllers = [c for c in INSTANCES if type(c)._kind in CONTROLLER_CLASSES]
    return [(p, c) for p in plants for c in controllers[:2]] + [(plants[0], c) for c in controllers]


def _paths_of(obj: object, prefix: str) -> set[str]:
    """Every numeric field of ``obj`` and of its parts, as dotted paths (from the description)."""
    out = set()
    for f in pd.fields(type(obj)._kind):
        value = getattr(obj, f.name)
        if f.numeric:
            out.add(f"{prefix}.{f.name}")
        elif f.slot in ("optional", "nested", "model") and value is not None:
            out |= _paths_of(value, f"{prefix}.{f.name}")
    return out


@pytest.mark.parametrize("plant,controller", _plants_and_controllers(),
                         ids=lambda o: _id(o) if not isinstance(o, ppr.Plant) else _id(o.friction))
def test_every_numeric_field_is_a_sweep_path(plant, controller):
    expected = _paths_of(plant, "plant") | _paths_of(controller, "controller") | {"reference"}
    assert set(_core.sweep_paths(plant, controller)) == expected


def _outside(f: pd.FieldDescription) -> list[float]:
    """Values just outside the field's range (an open infinite end: infinity)."""
    out = []
    for end, closed, away in ((f.low, f.low_closed, -1.0), (f.high, f.high_closed, 1.0)):
        if math.isfinite(end):
            out.append(end + away * max(abs(end), 1.0) if closed else end)
        elif not closed:
            out.append(end)
    return out


def _cases() -> list[tuple[object, str, float]]:
    cases = []
    for obj in INSTANCES:
        for f in pd.fields(type(obj)._kind):
            if f.slot == "real":
                cases += [(obj, f.name, v) for v in _outside(f)]
            elif f.slot == "count":
                cases += [(obj, f.name, int(v)) for v in _outside(f) if math.isfinite(v) and v >= 0]
    return cases


@pytest.mark.parametrize("obj,name,value", _cases(), ids=lambda x: _id(x) if dataclasses.is_dataclass(x) else str(x))
def test_every_field_is_refused_out_of_range_with_its_name(obj, name, value):
    kind = type(obj)._kind
    field = next(f for f in pd.fields(kind) if f.name == name)
    with pytest.raises(ppr.InvalidParameter) as info:
        dataclasses.replace(obj, **{name: value})
    assert info.value.name.rsplit(".", 1)[-1] == name
    assert info.value.allowed == field.allowed or field.allowed in str(info.value), str(info.value)


@pytest.mark.parametrize("obj", [o for o in INSTANCES if any(f.slot == "choice" for f in pd.fields(type(o)._kind))],
                         ids=_id)
def test_every_choice_refuses_a_bad_name_with_its_name_and_the_names(obj):
    for f in pd.fields(type(obj)._kind):
        if f.slot == "choice":
            with pytest.raises(ppr.InvalidParameter) as info:
                dataclasses.replace(obj, **{f.name: "no_such_rule"})
            assert info.value.name.rsplit(".", 1)[-1] == f.name
            assert all(c in str(info.value) for c in f.choices)


def test_one_field_name_has_one_unit_in_every_kind():
    seen: dict[str, str] = {}
    for kind, fields in pd.DESCRIPTION.items():
        for f in fields:
            if f.slot == "real":
                assert seen.setdefault(f.name, f.unit) == f.unit, (kind, f.name)
    assert pd.UNITS_BY_NAME == seen


def test_the_typed_stubs_of_core_are_generated_from_the_description():
    """``ppr/_core.pyi`` holds the parameter types as ``python -m ppr.parameter_description``
    writes them from the core's descriptions."""
    assert pd.stub_is_current(), "run python -m ppr.parameter_description"
    block = pd.stub_block()
    for kind, fields in pd.DESCRIPTION.items():
        assert f"class {pd._protocol(kind)}(Protocol):" in block
        for f in fields:
            assert f"    {f.name}: " in block, (kind, f.name)
