"""
Your own loop: ``ppr.Axis`` and the Gymnasium environment
=========================================================

``ppr.Axis`` is the simulated plant stepped one sample at a time from your loop:
``y = axis.step(volts)`` holds the voltage over one sample (zero-order hold) and returns the
sensor's reading in mm. A controller written for a real axis runs on it unchanged: the loop
``y = axis.step(c.step(r, y))`` with ``c = ppr.PPR.paper().stepper()`` is ``ppr.simulate``
bit for bit.

``ppr.gym.PointingEnv`` (``ppr/Pointing-v0``, ``pip install 'ppr[gym]'``) is the same axis as
a Gymnasium environment for learning controllers: the action is the voltage, the
observation the measured error (mm), its velocity estimate (mm/s) and the last voltage (V).
"""

import gymnasium
import matplotlib.pyplot as plt
import numpy as np

import ppr
import ppr.gym  # registers ppr/Pointing-v0

plant = ppr.Plant.paper()
axis = ppr.Axis(plant, sample_rate=250.0)
controller = ppr.PPR.paper().stepper(sample_rate=250.0)
reference = 0.1  # mm

y = axis.measured  # the reading at t = 0
readings, volts = [y], []
for _ in range(500):  # 2 s at 250 Hz
    u = controller.step(reference, y)
    y = axis.step(u)
    volts.append(u)
    readings.append(y)

batch = ppr.simulate(plant, ppr.PPR.paper(), reference=reference, duration=2.0)
print("the loop's readings equal simulate's, bit for bit:", np.array_equal(readings, batch.measured))
print("and its voltages:", np.array_equal(volts, batch.control[:-1]))

# %%
# The environment, driven by two hand-written policies over the same five episodes (the seed
# draws the step, its sign, the friction levels within +-10 % and the sensor noise): Table 2's
# PPR, which needs the reference (``info["reference"]``) and the measured position, and P
# control on the observed error.
env = gymnasium.make("ppr/Pointing-v0")


def episode(make_policy, seed):
    """One episode; returns its return and the error after each step, um."""
    obs, info = env.reset(seed=seed)
    policy = make_policy()  # a fresh controller state per episode
    total, errors = 0.0, []
    truncated = False
    while not truncated:
        action = policy(obs, info)
        obs, reward, terminated, truncated, info = env.step(np.array([action], dtype=np.float32))
        total += reward
        errors.append(info["error_um"])
    return total, np.array(errors)


def ppr_policy():
    c = ppr.PPR.paper().stepper(sample_rate=250.0)
    return lambda obs, info: c.step(info["reference"], info["reference"] - float(obs[0]))


def p_policy():
    return lambda obs, info: 1.0 * float(obs[0])


fig, axes = plt.subplots(1, 2, figsize=(10, 3.5), sharey=True)
for ax, (name, policy) in zip(axes, (("PPR (Table 2)", ppr_policy), ("P (Eq. 10)", p_policy))):
    for seed in range(5):
        total, errors = episode(policy, seed)
        ax.plot(np.arange(1, len(errors) + 1) / 250.0, errors, label=f"seed {seed}")
        print(f"{name:>14}, seed {seed}: return {total:10.1f}, final |e| {abs(errors[-1]):.2f} um")
    ax.set_title(name)
    ax.set_xlabel("time [s]")
    ax.set_yscale("symlog", linthresh=1.0)
axes[0].set_ylabel("error r - y [um]")
axes[1].legend(fontsize=8)
fig.tight_layout()
env.close()
