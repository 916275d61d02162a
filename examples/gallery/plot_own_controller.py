"""
Your own controller, written in Python
======================================

A controller is any function ``f(time, reference, measured) -> volts`` (s, mm, mm -> V), or
an object with ``step(reference, measured)``, an optional ``reset()`` (called before each
run) and an optional integer ``region`` (recorded in ``result.region``). ``ppr.simulate``
calls it once per 4 ms sample with the same sensor reading the built-in controllers see, and
returns the same result, metrics and plots.

Here: a P law with a Coulomb-friction feedforward that switches off inside a small error
band, beside the paper's PPR and plain P control (Eq. 10), on the +0.1 mm step.
"""

import matplotlib.pyplot as plt

import ppr

plant = ppr.Plant.paper()
# volts that balance Table 1's Coulomb friction: T_c R / (K_A K_T), forward and backward
per_volt = plant.amplifier_gain * plant.torque_constant / plant.resistance  # N m / V
u_forward = plant.friction.coulomb_forward / per_volt
u_backward = plant.friction.coulomb_backward / per_volt


def p_with_feedforward(t, r, y):
    """K_p e plus the Coulomb level in the error's direction, off within 1 um."""
    e = r - y
    if abs(e) <= 1e-3:
        return 1.0 * e
    return 1.0 * e + (u_forward if e > 0 else -u_backward)


# %%
# An object keeps state between samples: this one counts the samples it spent stuck (the
# reading unchanged) and reports a "region" of its own, 1 while stuck.
class Counting:
    def __init__(self):
        self.reset()

    def reset(self):
        self.last, self.region, self.stuck = None, 0, 0

    def step(self, r, y):
        self.region = int(y == self.last)
        self.stuck += self.region
        self.last = y
        return p_with_feedforward(0.0, r, y)


runs = {
    "P (Eq. 10)": ppr.simulate(plant, ppr.PID(kp=1.0), reference=0.1, duration=1.0),
    "P + Coulomb feedforward (a function)": ppr.simulate(plant, p_with_feedforward, reference=0.1, duration=1.0),
    "PPR (Table 2)": ppr.simulate(plant, ppr.PPR.paper(), reference=0.1, duration=1.0),
}
counting = Counting()
stateful = ppr.simulate(plant, counting, reference=0.1, duration=1.0)

for name, r in runs.items():
    m = r.step_metrics()
    print(f"{name:>38}: settling {m.settling_time:.3f} s, final error {1e3 * m.final_error:+.2f} um")
print("the object: samples stuck", counting.stuck, "= samples in its region 1:", int((stateful.region == 1).sum()))

# %%
fig, ax = plt.subplots(figsize=(8, 4))
for name, r in runs.items():
    ax.plot(r.time, 1e3 * r.position, label=name)
ax.axhline(100, color="0.5", lw=0.8)
ax.set_ylim(80, 105)
ax.set_xlabel("time [s]")
ax.set_ylabel("position y [um]")
ax.legend()
fig.tight_layout()
