"""
PPR against PID on the paper's six steps
========================================

The paper's Fig. 14: steps of +-0.05, 0.1 and 0.2 mm from rest on the table of Table 1, under
the PPR controller of Table 2 and under the PID control it is compared with,
``ppr.PID.paper()`` (K_p 1 V/mm, K_i 10 V/(mm s), K_d 0.003 V s/mm). Both see the 1 um
sensor at 250 Hz.
"""

import matplotlib.pyplot as plt
import numpy as np

import ppr
from ppr.experiments import STEPS

plant = ppr.Plant.paper()  # Table 1, LuGre friction
runs = {
    "PPR (Table 2)": [ppr.simulate(plant, ppr.PPR.paper(), reference=s, duration=2.0) for s in STEPS],
    "PID (1, 10, 0.003)": [ppr.simulate(plant, ppr.PID.paper(), reference=s, duration=2.0) for s in STEPS],
}

# %%
# The step metrics: settling time to a 1 um band around the target (true position) and the
# overshoot, in um.
print(f"{'step [mm]':>10} {'controller':>20} {'settling [s]':>13} {'overshoot [um]':>15}")
for name, results in runs.items():
    for step, r in zip(STEPS, results):
        m = r.step_metrics()
        print(f"{step:>10.2f} {name:>20} {m.settling_time:>13.3f} {1e3 * m.overshoot_abs:>15.2f}")

# %%
# The error ``r - y`` of each run, in um, on a scale where the last micrometres show: PPR's
# pulses and ramp close the gap that friction leaves under P control within a few hundred
# milliseconds, where the PID's integrator waits for the torque to build up.
fig, axes = plt.subplots(2, 3, figsize=(10, 5.5), sharex=True, sharey=True)
for ax, i in zip(axes.flat, range(len(STEPS))):
    for name, results in runs.items():
        r = results[i]
        ax.plot(r.time, 1e3 * (r.reference - r.position), label=name)
    ax.axhspan(-1, 1, color="0.9")
    ax.set_title(f"step {1e3 * STEPS[i]:+.0f} um")
    ax.set_ylim(-15, 15)
for ax in axes[-1]:
    ax.set_xlabel("time [s]")
for ax in axes[:, 0]:
    ax.set_ylabel("error r - y [um]")
axes[0, 0].legend(loc="upper right", fontsize=8)
fig.tight_layout()

# %%
# PPR's regions over one run (+0.1 mm): 0 = P, I = pulse, II = ramp, III = target (Table 2).
r = runs["PPR (Table 2)"][1]
fig, (a, b) = plt.subplots(2, 1, figsize=(8, 4.5), sharex=True)
a.plot(r.time, r.control)
a.set_ylabel("u [V]")
b.step(r.time, r.region, where="post")
b.set_yticks([0, 1, 2, 3], ["0 (P)", "I (pulse)", "II (ramp)", "III (target)"])
b.set_xlabel("time [s]")
b.set_xlim(0, 0.6)
fig.tight_layout()
print("samples per region 0, I, II, III:", r.step_metrics().region_samples)
print("largest |u| [V]:", np.abs(r.control).max())
