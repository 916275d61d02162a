"""Experiment 8, Fig. 16: the table loaded with a 20 kgw block, PPR designed for no load.

The paper: the load raises T_s by about 12 % and T_c by 5 %, and J and D by about 2 %.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

from ..controllers import PPR
from ..plant import Plant
from ..simulation import SimulationResult
from ..formatting import fmt, markdown_table
from .common import COUNT, STEPS, step_runs

#: Relative changes of the 20 kgw load (Sec. 4).
LOAD = {"static": 0.12, "coulomb": 0.05, "inertia": 0.02, "damping": 0.02}


def loaded(plant: Plant, load: dict[str, float] = LOAD) -> Plant:
    """``plant`` with the load's changes applied to its friction levels, J and D."""
    friction = plant.friction
    if friction is not None:
        changes = {}
        for side in ("forward", "backward"):
            changes[f"static_{side}"] = getattr(friction, f"static_{side}") * (1 + load["static"])
            changes[f"coulomb_{side}"] = getattr(friction, f"coulomb_{side}") * (1 + load["coulomb"])
        friction = dataclasses.replace(friction, **changes)
    return dataclasses.replace(
        plant, friction=friction, inertia=plant.inertia * (1 + load["inertia"]),
        damping_forward=plant.damping_forward * (1 + load["damping"]),
        damping_backward=plant.damping_backward * (1 + load["damping"]))


@dataclass(frozen=True)
class Robustness:
    """PPR on the unloaded and the loaded table, the same controller."""

    steps: tuple[float, ...]
    unloaded: tuple[SimulationResult, ...]
    loaded: tuple[SimulationResult, ...]

    def rows(self) -> list[dict[str, Any]]:
        """One record per (load, step)."""
        out = []
        for name, runs in (("unloaded", self.unloaded), ("loaded", self.loaded)):
            for step, run in zip(self.steps, runs):
                m = run.step_metrics(COUNT)
                out.append({"load": name, "step_mm": step, "settling_time_s": m.settling_time,
                            "overshoot_um": m.overshoot_abs * 1e3,
                            "final_error_um": m.final_error * 1e3, "pulses": m.pulse_count})
        return out

    def table(self) -> str:
        """Markdown table."""
        return markdown_table(
            ["table", "step [mm]", "settling to 1 um [s]", "overshoot [um]", "final error [um]", "pulses"],
            [(r["load"], f"{r['step_mm']:+.2f}", fmt(r["settling_time_s"]), fmt(r["overshoot_um"], 2),
              fmt(r["final_error_um"], 2), r["pulses"]) for r in self.rows()])

    def plot(self, path: Path) -> None:
        """Fig. 16: loaded responses, positive and negative commands."""
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), sharex=True)
        for step, u, l in zip(self.steps, self.unloaded, self.loaded):
            ax = axes[0] if step > 0 else axes[1]
            line, = ax.plot(l.time, l.position * 1e3, label=f"{step:+.2f} mm, loaded")
            ax.plot(u.time, u.position * 1e3, ls=":", color=line.get_color(), label=f"{step:+.2f} mm, unloaded")
        for ax, title in zip(axes, ("(a) positive command", "(b) negative command")):
            ax.set_title(title)
            ax.set_xlabel("time [s]")
            ax.set_ylabel("position [um]")
            ax.set_xlim(0, 1.0)
            ax.legend(fontsize=7)
        fig.suptitle("Fig. 16 (simulated): PPR designed for no load, table loaded with 20 kgw")
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)


def robustness(plant: Plant, controller: PPR | None = None, steps: Sequence[float] = STEPS,
               duration: float = 2.0) -> Robustness:
    """Run ``controller`` (default Table 2) on ``plant`` and on :func:`loaded` ``plant``."""
    controller = PPR.paper() if controller is None else controller
    return Robustness(steps=tuple(steps),
                      unloaded=tuple(step_runs(plant, controller, steps, duration)),
                      loaded=tuple(step_runs(loaded(plant), controller, steps, duration)))
