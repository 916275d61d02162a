"""Monte Carlo and parameter sweeps of the closed loop (the Rust core runs the trials).

>>> import ppr
>>> sweep = ppr.MonteCarlo(plant=ppr.Plant.paper(), controller=ppr.PPR.paper(),
...                        vary={"plant.inertia": ppr.Normal(2.02e-3, 4.04e-5)},
...                        duration=0.2, seed=1)
>>> out = sweep.run(trials=4, progress=False)
>>> out.data["status"].tolist()
[0, 0, 0, 0]
"""

from __future__ import annotations

from .distributions import (Choice, Distribution, Fixed, Grid, LogNormal, Normal, SignedUniform,
                            Truncated, Uniform)
from .dataset_result import SweepDataset
from .result import DIAGNOSTICS, METRICS, STATUS, ReplayMismatch, SweepResult
from .run import run_chunk
from .sweep import MonteCarlo
from .summary import Summary

__all__ = ["MonteCarlo", "SweepResult", "SweepDataset", "Summary", "Fixed", "Uniform", "SignedUniform", "Normal", "LogNormal",
           "Truncated", "Choice", "Grid", "Distribution", "METRICS", "DIAGNOSTICS", "STATUS", "ReplayMismatch",
           "run_chunk"]
