"""
Your own rig: identification from logs, then a design
=====================================================

The paper identifies its table from three open-loop and closed-loop experiments per
direction (Sec. 2, Fig. 12) and designs PPR from what they give (Secs. 3.4-3.6). Here the
"rig" is a simulated table that is not Table 1 (inertia +20 %, static friction +30 %); its
six logs are made as the paper made them, then ``ppr.identify.table1`` reads ``J``, ``D``,
``T_c``, ``T_s`` and ``K_s`` from them, and ``ppr.design.controller`` gives the PPR
parameters by the paper's rules. On a real rig the same three experiments are logged as
``time`` (s), ``voltage`` (V) and ``position`` (mm) arrays.
"""

import dataclasses

import matplotlib.pyplot as plt

import ppr
from ppr import design, identify
from ppr.experiments.identification import logs

paper = ppr.Plant.paper()
rig = dataclasses.replace(
    paper,
    inertia=1.2 * paper.inertia,
    friction=dataclasses.replace(
        paper.friction,
        static_forward=1.3 * paper.friction.static_forward,
        static_backward=1.3 * paper.friction.static_backward,
    ),
)

# %%
# The six logs: open-loop voltage steps (2 kHz), a slow open-loop voltage ramp from rest
# (1 kHz, the breakaway), and a 2 um/s position ramp under P control with K_p = 3 V/mm
# (250 Hz, the presliding of Fig. 12), each forward and backward, through the 1 um sensor.
runs = logs(rig)
log = {name: identify.Log.from_result(run) for name, run in runs.items()}

fig, axes = plt.subplots(1, 3, figsize=(11, 3.2))
for ax, kind, unit in zip(axes, ("steps", "ramp", "presliding"), ("mm", "mm", "um")):
    for direction in ("forward", "backward"):
        one = log[f"{kind}_{direction}"]
        scale = 1e3 if unit == "um" else 1.0
        ax.plot(one.time, scale * one.position, label=direction)
    ax.set_title(kind)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"position [{unit}]")
axes[0].legend()
fig.tight_layout()

# %%
# Identify. The motor constants ``K_A``, ``K_B``, ``K_T``, ``R``, ``L`` and the screw ratio
# come from the data sheets (``identify.MotorConstants``); here they are Table 1's.
ident = identify.table1(
    identify.MotorConstants.paper(),
    steps_forward=log["steps_forward"], steps_backward=log["steps_backward"],
    ramp_forward=log["ramp_forward"], ramp_backward=log["ramp_backward"],
    presliding_forward=log["presliding_forward"], presliding_backward=log["presliding_backward"],
)
print(ident.table())

truth = {
    "J [N m s^2]": (rig.inertia, ident.inertia),
    "T_c forward [N m]": (rig.friction.coulomb_forward, ident.coulomb_forward),
    "T_s forward [N m]": (rig.friction.static_forward, ident.static_forward),
    "T_s backward [N m]": (rig.friction.static_backward, ident.static_backward),
}
for name, (true, found) in truth.items():
    print(f"{name:>20}: true {true:.4g}, identified {found:.4g} ({100 * (found / true - 1):+.1f} %)")

# %%
# ``J``, ``D`` and ``T_c`` come out within a fraction of a percent. ``T_s`` reads low on
# this LuGre table: its bristles creep under the slow ramp, so the friction peaks below
# ``T_s`` (see the fidelity page). The design takes the breakaway command ``u_m`` the ramp
# measured, which is what a pulse has to beat, and the presliding ranges; each parameter
# with the rule that gave it:
d = design.controller(ident)
print(d.table())
for rule in d.rules():
    print("-", rule)

# %%
# The designed controller against Table 2's on the rig, on the paper's six steps (settling to
# 1 um, true position). The rules give a working controller from the logs alone; they do not
# promise a faster one than Table 2's: compare the columns.
steps = ppr.experiments.STEPS
print(f"{'step [mm]':>10} {'Table 2 settling [s]':>21} {'designed settling [s]':>22}")
for s in steps:
    a = ppr.simulate(rig, ppr.PPR.paper(), reference=s, duration=2.0).step_metrics()
    b = ppr.simulate(rig, d.controller, reference=s, duration=2.0).step_metrics()
    print(f"{s:>10.2f} {a.settling_time:>21.3f} {b.settling_time:>22.3f}")
