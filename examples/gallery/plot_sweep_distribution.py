"""
A sweep's distribution (Monte Carlo)
====================================

How PPR's settling time spreads when the table is not quite Table 1: 400 trials of a step
whose size and sign are drawn, with the static friction levels and the inertia drawn around
Table 1's values. Every trial has its own random stream, so the rows are the same bits for any
thread count or chunking, and any trial can be replayed alone.
"""

import matplotlib.pyplot as plt
import numpy as np

import ppr

plant = ppr.Plant.paper()
sweep = ppr.MonteCarlo(
    plant=plant,
    controller=ppr.PPR.paper(),
    vary={
        "plant.friction.static_forward": ppr.Uniform(0.35, 0.55),  # N m, Table 1: 0.44
        "plant.friction.static_backward": ppr.Uniform(0.55, 0.80),  # N m, Table 1: 0.67
        "plant.inertia": ppr.Normal(2.02e-3, 0.02 * 2.02e-3),  # N m s^2, 2 % spread
        "reference": ppr.SignedUniform(0.05, 0.2),  # +-(0.05..0.2) mm
    },
    duration=2.0,
    seed=42,
)
out = sweep.run(trials=400)

# %%
# The summary: the share settled within 0.5 s with at most 1.5 um overshoot (the paper's
# headline for PPR), and the distribution of the metrics.
print(out.summary(settled_within=0.5, overshoot_below=1.5e-3))

# %%
# ``SweepResult.plot`` draws the histograms of settling time and overshoot and the settling
# time against each varied parameter.
fig = out.plot(settled_within=0.5)
fig.set_size_inches(11, 6)
fig.tight_layout()

# %%
# The rows are a numpy structured array, ``out.data`` (``out.to_pandas()`` gives a
# DataFrame). The slowest trial, replayed alone, is the same run bit for bit (``replay``
# warns with ``ppr.monte_carlo.ReplayMismatch`` where it is not):
rows = out.data
slowest = int(np.nanargmax(rows["settling_time"]))
replay = out.replay(slowest)
print("slowest trial", slowest, "settling", rows["settling_time"][slowest], "s;",
      "replayed:", replay.step_metrics().settling_time, "s")
