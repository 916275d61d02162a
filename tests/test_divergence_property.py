"""Issue 14, property: any parameters give finite arrays, InvalidParameter or
SimulationDiverged, within seconds; never another exception, never a panic."""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import ppr

SPECIAL = [math.nan, math.inf, -math.inf, 0.0, -0.0, 1e-300, -1e-300, 1e300, -1e300, 1e-12, 1e12,
           -1.0, 1e6, 1e-6]
SIGNALS = ("position", "measured", "control", "velocity_estimate", "current", "speed",
           "friction_torque")


def wild(base: float) -> st.SearchStrategy[float]:
    scaled = st.integers(-300, 300).map(lambda k: base * 10.0 ** k if base else 10.0 ** k)
    return st.one_of(st.sampled_from(SPECIAL), scaled, st.floats(allow_nan=True, allow_infinity=True),
                     st.floats(0.1, 10.0).map(lambda f: base * f))


FRICTIONS = [None, ppr.LuGre.paper(), ppr.ElastoPlastic.paper(), ppr.Coulomb.paper(),
             ppr.StictionSpring.paper(), ppr.GMS.paper()]
CONTROLLERS = [ppr.PID.paper(), ppr.PPR.paper()]


def _floats(obj: object) -> list[str]:
    return [f.name for f in dataclasses.fields(obj)  # type: ignore[arg-type]
            if isinstance(getattr(obj, f.name), float) and not f.name.startswith("_")]


@st.composite
def perturbed(draw: st.DrawFn, base: object) -> object:
    names = _floats(base)
    chosen = draw(st.lists(st.sampled_from(names), max_size=3, unique=True)) if names else []
    changes = {n: draw(wild(getattr(base, n))) for n in chosen}
    return dataclasses.replace(base, **changes)  # type: ignore[type-var]


@st.composite
def cases(draw: st.DrawFn) -> dict:
    friction = draw(st.sampled_from(FRICTIONS))
    controller = draw(st.sampled_from(CONTROLLERS))
    plant = ppr.Plant.paper()
    out: dict = {}
    try:
        if friction is not None:
            friction = draw(perturbed(friction))
        plant = draw(perturbed(dataclasses.replace(plant, friction=friction)))
        if draw(st.booleans()):
            plant = dataclasses.replace(plant, voltage_limit=draw(wild(10.0)))
        out["controller"] = draw(perturbed(controller))
    except ppr.InvalidParameter:
        out["invalid"] = True
        return out
    out["plant"] = plant
    out["reference"] = draw(st.one_of(wild(0.1), st.just(0.1)))
    out["sample_rate"] = draw(st.one_of(st.just(250.0), st.sampled_from([1.0, 1e4, 1e6, 1e-3]), wild(250.0)))
    out["substep"] = draw(st.one_of(st.just(10e-6), st.sampled_from([1e-6, 1e-3, 1e-4]), wild(10e-6)))
    out["duration"] = draw(st.one_of(st.floats(1e-3, 0.05), st.sampled_from(SPECIAL)))
    return out


def _work(c: dict) -> float:
    with np.errstate(all="ignore"):
        fs, h, d = c["sample_rate"], c["substep"], c["duration"]
        if not all(math.isfinite(x) and x > 0 for x in (fs, h, d)):
            return 0.0
        per_sample = 1.0 / fs / h
        if not math.isfinite(per_sample) or not math.isfinite(d * fs):
            return 0.0  # rejected by the checks (sample rate and sub-step out of range)
        return max(1.0, d * fs) * max(1.0, per_sample)


@settings(max_examples=3000, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(cases())
def test_any_parameters_give_finite_arrays_or_a_clear_error(c: dict) -> None:
    if c.get("invalid"):
        return
    assume(_work(c) <= 2e5)  # a valid run this long is merely long (not the point here)
    start = time.perf_counter()
    try:
        r = ppr.simulate(c["plant"], c["controller"], reference=c["reference"],
                         duration=c["duration"], sample_rate=c["sample_rate"], substep=c["substep"])
    except (ppr.InvalidParameter, ppr.SimulationDiverged):
        pass
    else:
        for s in SIGNALS:
            assert np.isfinite(getattr(r, s)).all(), s
    assert time.perf_counter() - start < 3.0
