"""How far the identification procedure reads a friction model's values off, measured.

The six experiments (:mod:`ppr.identify.protocol`) assume the paper's contact: a linear
presliding spring up to a sharp breakaway at ``T_s``. A model that departs from it is read
off by the procedure itself: LuGre's bristles creep under the slow ramps, so the axis breaks
away below ``T_s`` after more presliding, and Eqs. (5) and (24) read ``T_s`` and ``K_s``
low. :func:`procedure_bias` measures this by running the procedure on Table 1's plant with
the model's preset and comparing with the preset's own values; :func:`bias_warnings` says
it in words.
"""

from __future__ import annotations

import dataclasses
import functools

from ..plant import Plant
from ._common import _invalid
from .breakaway import breakaway
from .constants import MotorConstants
from .log import Log
from .presliding import presliding
from .protocol import run_experiment
from .step_response import step_response
from .table import _model

__all__ = ["procedure_bias", "bias_warnings", "QUANTITIES"]

#: Quantity -> (symbol, the fields of the truth forward and backward).
QUANTITIES = {
    "inertia": ("J", "inertia", "inertia"),
    "damping": ("D", "damping_forward", "damping_backward"),
    "coulomb": ("T_c", "friction.coulomb_forward", "friction.coulomb_backward"),
    "static": ("T_s", "friction.static_forward", "friction.static_backward"),
    "stiffness": ("K_s", "friction.stiffness_forward", "friction.stiffness_backward"),
}


def _truth(plant: Plant, path: str) -> float:
    obj: object = plant
    for part in path.split("."):
        obj = getattr(obj, part)
    return float(obj)  # type: ignore[arg-type]


@functools.lru_cache(maxsize=None)
def procedure_bias(friction: str) -> dict[str, tuple[float, float]]:
    """The relative error (identified / true - 1) of each quantity, forward and backward, when
    the six experiments are run and identified on Table 1's plant with the ``friction``
    model's preset (:data:`ppr.friction_registry.MODELS`). Measured when first asked (about
    0.3 s), then cached.

    Returns
    -------
    dict
        ``"inertia"``, ``"damping"``, ``"coulomb"``, ``"static"`` and, for a model with a
        contact stiffness, ``"stiffness"`` -> (forward, backward); e.g. ``-0.345`` is 34.5 %
        low.
    """
    plant = dataclasses.replace(Plant.paper(), friction=_model(friction))
    motor = MotorConstants.from_plant(plant)

    def log(name: str) -> tuple:  # type: ignore[type-arg]
        r = Log.from_result(run_experiment(plant, name))
        return r.time, r.voltage, r.position

    steps = [step_response(*log(f"step_{side}"), motor) for side in ("forward", "backward")]
    ramps = [breakaway(*log(f"breakaway_{side}"), motor) for side in ("forward", "backward")]
    found = {
        "inertia": (steps[0].inertia, steps[1].inertia),
        "damping": (steps[0].damping, steps[1].damping),
        "coulomb": (steps[0].coulomb, steps[1].coulomb),
        "static": (ramps[0].static_friction, ramps[1].static_friction),
    }
    if hasattr(plant.friction, "stiffness_forward"):
        found["stiffness"] = tuple(  # type: ignore[assignment]
            presliding(*log(f"presliding_{side}"), motor, coulomb=steps[k].coulomb).stiffness
            for k, side in enumerate(("forward", "backward")))
    return {q: (v[0] / _truth(plant, QUANTITIES[q][1]) - 1.0, v[1] / _truth(plant, QUANTITIES[q][2]) - 1.0)
            for q, v in found.items()}


def bias_warnings(friction: str, threshold: float = 0.02) -> list[str]:
    """One warning per quantity that :func:`procedure_bias` reads off by more than
    ``threshold`` (relative) in either direction on the ``friction`` model, with the sizes."""
    out = []
    for q, (fwd, bwd) in procedure_bias(friction).items():
        if max(abs(fwd), abs(bwd)) <= threshold:
            continue

        def word(e: float) -> str:
            return f"{100 * abs(e):.1f} % {'low' if e < 0 else 'high'}"

        out.append(f"warning: on a plant with {friction} friction this procedure reads {QUANTITIES[q][0]} {word(fwd)} "
                   f"forward and {word(bwd)} backward (measured: the same six experiments identified "
                   f"on Table 1's plant with the {friction} preset); the file keeps the values as "
                   "identified")
    return out
