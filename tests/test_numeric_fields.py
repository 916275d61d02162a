"""Every numeric field of every public parameter dataclass refuses a non-number (issue 20).

A string, bytes, a bool (which the core's conversion read as 1.0), None where None is not
allowed, a complex number or a numpy array of strings or bools: each is an
``InvalidParameter`` naming the field, its value and the allowed range, the range being the
one the core gives for a number out of range (no second copy of the ranges in Python).
"""

from __future__ import annotations

import dataclasses
import math
import typing

import numpy as np
import pytest

import ppr

#: One instance of every public parameter dataclass, and the prefix of its fields' names.
OBJECTS: dict[str, tuple[typing.Any, str]] = {
    "Plant": (ppr.Plant.paper(), "plant"),
    "Sensor": (ppr.Sensor.paper(), "plant.sensor"),
    "LuGre": (ppr.LuGre.paper(), "plant.friction"),
    "ElastoPlastic": (ppr.ElastoPlastic.paper(), "plant.friction"),
    "Coulomb": (ppr.Coulomb.paper(), "plant.friction"),
    "StictionSpring": (ppr.StictionSpring.paper(), "plant.friction"),
    "GMS": (ppr.GMS.paper(), "plant.friction"),
    "FrictionVariation": (ppr.FrictionVariation(), "plant.friction.variation"),
    "DwellStiction": (ppr.DwellStiction(gain=0.3, time_constant=1.0), "plant.friction.dwell"),
    "PID": (ppr.PID.paper(), "controller"),
    "PPR": (ppr.PPR.paper(), "controller"),
    "VariablePPR": (ppr.VariablePPR(), "controller"),
    "ImpulsiveControl": (ppr.ImpulsiveControl(), "controller"),
    "AntiHuntPID": (ppr.AntiHuntPID(kp=1.0), "controller"),
    "LuGreObserverPID": (ppr.LuGreObserverPID.paper_tuned(), "controller"),
    "DitherPID": (ppr.DitherPID(kp=1.0), "controller"),
}


def numeric(obj: typing.Any) -> list[tuple[str, bool, bool]]:
    """(name, integer, optional) of the fields annotated float, int or float | None."""
    out = []
    for f in dataclasses.fields(obj):
        text = str(f.type).replace(" ", "")
        if text in ("float", "int", "float|None"):
            out.append((f.name, text == "int", text.endswith("None")))
    return out


CASES = [(cls, name, integer, optional) for cls, (obj, _) in OBJECTS.items()
         for name, integer, optional in numeric(obj)]
NON_NUMBERS = ["1", b"1", True, False, np.True_, None, 1 + 0j, np.array("0.1"), np.array(True)]


def test_every_class_has_its_numeric_fields_listed():
    assert len(CASES) >= 100  # 16 classes; a change of annotation style would empty the list
    assert ("Plant", "voltage_limit", False, True) in CASES
    assert ("GMS", "elements", True, False) in CASES


@pytest.mark.parametrize("cls, name, integer, optional", CASES, ids=lambda v: str(v))
def test_a_non_number_is_refused_naming_the_field_value_and_range(cls, name, integer, optional):
    obj, prefix = OBJECTS[cls]
    # the range is the core's own: the one it names for a value out of every range
    with pytest.raises(ppr.InvalidParameter) as core:
        dataclasses.replace(obj, **{name: -1 if integer else math.nan})
    for bad in NON_NUMBERS:
        if bad is None and optional:
            assert getattr(dataclasses.replace(obj, **{name: None}), name) is None
            continue
        with pytest.raises(ppr.InvalidParameter) as info:
            dataclasses.replace(obj, **{name: bad})
        err = info.value
        assert err.name == f"{prefix}.{name}", bad
        assert err.value == repr(bad)
        text = str(err)
        assert err.name in text and repr(bad) in text and err.allowed in text
        assert err.allowed == core.value.allowed and err.allowed


@pytest.mark.parametrize("cls, name, integer, optional", CASES, ids=lambda v: str(v))
def test_numpy_and_plain_numbers_stay_numbers(cls, name, integer, optional):
    obj, _ = OBJECTS[cls]
    value = getattr(obj, name)
    if value is None:
        return
    for same in ((int(value), np.int64(value)) if integer else (np.float64(value), float(value))):
        assert getattr(dataclasses.replace(obj, **{name: same}), name) == value


def test_the_papers_cases():
    """The cases of the issue: kp="1" and True are refused, not read as 1.0."""
    for bad in ("1", True):
        with pytest.raises(ppr.InvalidParameter, match=r"controller\.kp = .*must be finite and >= 0 V/mm"):
            dataclasses.replace(ppr.PPR.paper(), kp=bad)
    with pytest.raises(ppr.InvalidParameter, match=r"plant\.inertia = 'heavy'"):
        dataclasses.replace(ppr.Plant.paper(), inertia="heavy")


@pytest.mark.parametrize("seed", [-1, 2**64, 1.5, True, "3"])
def test_an_integer_field_out_of_its_type_is_an_invalid_parameter(seed):
    with pytest.raises(ppr.InvalidParameter) as info:
        ppr.FrictionVariation(seed=seed)
    assert info.value.name == "plant.friction.variation.seed"
    assert info.value.allowed == "an integer in [0, 2**64)"
    assert info.value.value == repr(seed)


@pytest.mark.parametrize("bad", [["0.1"], [True, 1.0], np.array(["0.1"]), np.array([True]), [0.1, None]],
                         ids=repr)
def test_open_loop_voltages_are_numbers(bad):
    with pytest.raises(ppr.InvalidParameter) as info:
        ppr.OpenLoop(bad)
    assert info.value.name == "controller.voltages"
    assert ppr.OpenLoop([0.1, np.float32(0.2), 1]).voltages == (0.1, float(np.float32(0.2)), 1.0)
