"""What ``ppr compare`` runs: the built-in controllers, the friction models, the steps.

Each built-in controller is one line of :data:`CONTROLLERS` (a name and a factory of its
parameter object), so a new compensator of the Rust core joins the comparison by one line.
The friction models are those of the friction registry with a ``compare_stepper``
(:data:`FRICTION`, from :data:`ppr.friction_registry.MODELS`): each runs its ``paper()``
preset (Table 1's levels) on that stepper. Beside them, named presets of the registry run as
friction entries (:data:`PRESET_FRICTION`, the plant of :func:`ppr.presets.get` on its
model's stepper); :data:`DEFAULT_FRICTION` is what runs by default: the four models and
``gms_constant_lag``, the preset that behaves most like the paper's table.
"""

from __future__ import annotations

from typing import Callable

from ..controllers import PID, PPR, Controller
from ..friction_registry import compared, compared_presets
from ..presets import GMS_CONSTANT_LAG
from ..pid_compensators import AntiHuntPID, DitherPID, LuGreObserverPID
from ..pulse_compensators import ImpulsiveControl, VariablePPR

__all__ = ["CONTROLLERS", "FRICTION", "PRESET_FRICTION", "DEFAULT_PRESET_FRICTION",
           "DEFAULT_FRICTION", "VARIED_FIELDS", "STEP_SIZES", "QUICK_TRIAL_BUDGET",
           "FULL_TRIALS_PER_STEP", "p_control", "quick_trials_per_step"]


def p_control() -> PID:
    """The paper's P controller, Eq. 10: ``K_p`` = 1 V/mm (Table 2's), no integral or derivative."""
    return PID(kp=PPR.paper().kp)


#: The built-in controllers: name (as the tables print it) -> factory of the controller.
#: The PID is the one the paper compares PPR with (Figs. 14-15, ``ppr reproduce``'s step
#: responses, :func:`ppr.experiments.step_comparison`): the best of its 80-candidate search
#: of Sec. 4, :meth:`ppr.PID.paper`.
CONTROLLERS: dict[str, Callable[[], Controller]] = {
    "PPR (Table 2)": PPR.paper,
    "PID (1, 10, 0.003)": PID.paper,
    "P (Eq. 10)": p_control,
    "VariablePPR (tuned)": VariablePPR.paper_tuned,
    "Impulsive (Yang-Tomizuka)": ImpulsiveControl.paper_tuned,
    "AntiHuntPID (tuned)": AntiHuntPID.paper_tuned,
    "LuGre observer + PD (tuned)": LuGreObserverPID.paper_tuned,
    "DitherPID (tuned)": DitherPID.paper_tuned,
}

#: The friction models compared: the names of :data:`ppr.friction_registry.MODELS` that have a
#: ``compare_stepper``, in the registry's order. Their trials run on it: ``"exact"`` for the
#: piecewise-affine stiction spring (exact to round-off and 20-26x faster than the fixed
#: step); the default ``"auto"`` for the others, the error-controlled adaptive stepper:
#: RODAS3 for LuGre and elasto-plastic, GMS's own (its ROS2 motor step) for GMS.
FRICTION: tuple[str, ...] = compared()

#: The presets of the friction registry that ``ppr compare`` runs as friction entries beside
#: the models (:func:`ppr.friction_registry.compared_presets`: gms_keeps_levels,
#: gms_keeps_table1, gms_measures_table1, gms_constant_lag): the cell runs the preset's plant
#: (:func:`ppr.presets.get`) on its model's stepper, named by the preset's name. A preset whose
#: friction is stochastic (:func:`ppr.fidelity.robust.stochastic`: GMS asperities or a random
#: position field; of these, gms_keeps_levels) has its tables drawn per trial
#: (:func:`ppr.comparison.run.sweep_of`).
PRESET_FRICTION: tuple[str, ...] = compared_presets()

#: The presets of the default run, full and ``--quick``: ``gms_constant_lag``, the preset
#: holding the most of the paper's claims C1-C7 (4 of 7 by the fidelity criterion; the user
#: guide's fidelity page). It is deterministic: its trials' tables are the +-10 % draws of
#: :data:`VARIED_FIELDS`, as for the models.
DEFAULT_PRESET_FRICTION: tuple[str, ...] = (GMS_CONSTANT_LAG,)

#: The friction entries ``ppr compare`` runs by default: the models, then the default presets.
DEFAULT_FRICTION: tuple[str, ...] = FRICTION + DEFAULT_PRESET_FRICTION

#: The friction fields varied per trial, each drawn uniformly within +-``variation`` of the
#: model's preset value (every model and preset above has them; a GMS's ``stiffness_*`` is its
#: elements' field stiffness): stiffness ``K_s`` (N m/rad), Coulomb level ``T_c`` and static
#: level ``T_s`` (N m), forward and backward.
VARIED_FIELDS: tuple[str, ...] = (
    "static_forward", "static_backward", "coulomb_forward", "coulomb_backward",
    "stiffness_forward", "stiffness_backward",
)

#: The step magnitudes, mm: 5 um to 0.5 mm, four per decade (log-spaced); each is run in both
#: directions.
STEP_SIZES: tuple[float, ...] = tuple(5e-3 * 10 ** (k / 4) for k in range(9))

#: Trials per signed step and cell (controller x friction model) of the full run (``ppr
#: compare``): 9 sizes x 2 directions x 56 = 1008 trials per cell.
FULL_TRIALS_PER_STEP = 56

#: The trials of ``ppr compare --quick`` in all, shared out among its cells (at least 2 per
#: signed step and cell, :func:`quick_trials_per_step`), so that more controllers keep the
#: quick run short.
QUICK_TRIAL_BUDGET = 1080


def quick_trials_per_step(cells: int, sizes: int = len(STEP_SIZES)) -> int:
    """Trials per signed step of ``ppr compare --quick`` with ``cells`` cells of ``sizes``
    step sizes: :data:`QUICK_TRIAL_BUDGET` shared out, at least 2."""
    return max(2, QUICK_TRIAL_BUDGET // (cells * 2 * sizes))
