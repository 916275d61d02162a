"""``ppr compare``: which controller for which table.

Every built-in controller (:data:`CONTROLLERS`) and any of yours, on every friction model
(:data:`FRICTION`) and presets of the friction registry (:data:`PRESET_FRICTION`; by default
:data:`DEFAULT_FRICTION`, the models and ``gms_constant_lag``), over steps of 5 um to 0.5 mm
in both directions and friction levels and stiffness within +-10 %, through the sweeps
engine; per controller and friction entry the share of trials that reach and keep 1 um
within 2 s, the settling-time percentiles, overshoot, final error and the longest stuck
period.

>>> import ppr
>>> c = ppr.compare(builtin=["PPR (Table 2)"], friction=["stiction_spring"], steps=[0.1],
...                 trials_per_step=2, progress=False)
>>> [(cell.controller, cell.friction, cell.trials) for cell in c.cells]
[('PPR (Table 2)', 'stiction_spring', 4)]
"""

from __future__ import annotations

from .cells import Cell
from .entries import (CONTROLLERS, DEFAULT_FRICTION, FRICTION, FULL_TRIALS_PER_STEP, PRESET_FRICTION,
                      QUICK_TRIAL_BUDGET, STEP_SIZES, VARIED_FIELDS, quick_trials_per_step)
from .result import Comparison, Settings
from .run import compare
from .comparison_folder import write

__all__ = ["compare", "Comparison", "Cell", "Settings", "write", "CONTROLLERS", "FRICTION",
           "PRESET_FRICTION", "DEFAULT_FRICTION",
           "VARIED_FIELDS", "STEP_SIZES", "QUICK_TRIAL_BUDGET", "FULL_TRIALS_PER_STEP",
           "quick_trials_per_step"]
