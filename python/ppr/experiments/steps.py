"""Experiment 6, Figs. 14-15: step responses of PPR against the best PID."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..controllers import PID, PPR, Controller
from ..plant import Plant
from ..simulation import SimulationResult, StepMetrics, shade_regions
from ..formatting import fmt, markdown_table
from .common import COUNT, PID_DURATION, PPR_DURATION, STEPS, step_runs
from .signals import pulse_widths, time_to_band


@dataclass(frozen=True)
class StepComparison:
    """PPR and PID on the same steps.

    Attributes
    ----------
    steps : tuple of float
        Step sizes, mm.
    ppr, pid : tuple of SimulationResult
        One run per step.
    tolerance : float
        Settling band, mm.
    """

    steps: tuple[float, ...]
    ppr: tuple[SimulationResult, ...]
    pid: tuple[SimulationResult, ...]
    tolerance: float = COUNT

    def metrics(self, which: str) -> list[StepMetrics]:
        """Step metrics of the ``"ppr"`` or ``"pid"`` runs."""
        return [r.step_metrics(self.tolerance) for r in getattr(self, which)]

    def rows(self) -> list[dict[str, Any]]:
        """One record per (controller, step) with every number of the table."""
        out = []
        for which in ("ppr", "pid"):
            for step, run, m in zip(self.steps, getattr(self, which), self.metrics(which)):
                out.append({
                    "controller": which.upper(), "step_mm": step,
                    "settling_time_s": m.settling_time, "overshoot_percent": m.overshoot,
                    "overshoot_um": m.overshoot_abs * 1e3, "final_error_um": m.final_error * 1e3,
                    "time_to_band_s": time_to_band(run, self.tolerance),
                    "pulses": m.pulse_count, "pulse_widths_samples": pulse_widths(run),
                    "ramps": m.ramp_count,
                    "longest_stuck_error_s": m.longest_stuck,
                })
        return out

    def table(self) -> str:
        """The metrics table, markdown."""
        rows = [
            (r["controller"], f"{r['step_mm']:+.2f}", fmt(r["settling_time_s"]),
             fmt(r["time_to_band_s"]), fmt(r["overshoot_percent"], 1), fmt(r["overshoot_um"], 2),
             fmt(r["final_error_um"], 2), r["pulses"] if r["controller"] == "PPR" else "-",
             ",".join(map(str, r["pulse_widths_samples"])) or "-", fmt(r["longest_stuck_error_s"], 2))
            for r in self.rows()
        ]
        return markdown_table(
            ["controller", "step [mm]", "settling to 1 um [s]", "first in band [s]",
             "overshoot [%]", "overshoot [um]", "final error [um]", "pulses",
             "pulse widths [samples]", "stuck 1.5-4 um [s]"], rows)

    def _panels(self, draw: Any, ylabel: str, title: str, path: Path, legend: str,
                xmax: float | None = None) -> None:
        """One panel per step (positive steps on top): ``draw(ax, step, ppr_run, pid_run)``."""
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(2, 3, figsize=(11, 6), sharex=True)
        for ax, step, p, q in zip(axes.ravel(), self.steps, self.ppr, self.pid):
            draw(ax, step, p, q)
            if xmax is not None:
                ax.set_xlim(0, xmax)
            ax.set_title(f"step {step:+.2f} mm")
            ax.set_ylabel(ylabel)
        for ax in axes[-1]:
            ax.set_xlabel("time [s]")
        axes[0, 0].legend(loc=legend, fontsize=7)
        fig.suptitle(title)
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)

    def plot_positions(self, path: Path) -> None:
        """Fig. 14: positions of PPR and PID, one panel per step."""
        def draw(ax: Any, step: float, p: SimulationResult, q: SimulationResult) -> None:
            ax.plot(q.time, q.position * 1e3, color="tab:orange", label="PID (1, 10, 0.003)")
            ax.plot(p.time, p.position * 1e3, color="tab:blue", label="PPR (Table 2)")
            ax.axhline(step * 1e3, color="k", ls="--", lw=0.8, label="reference")

        self._panels(draw, "position [um]", "Fig. 14 (simulated): responses to input steps",
                     path, "lower right")

    def plot_controls(self, path: Path) -> None:
        """Fig. 15: control efforts, PPR regions shaded."""
        def draw(ax: Any, step: float, p: SimulationResult, q: SimulationResult) -> None:
            ax.step(q.time, q.control, where="post", color="tab:orange", lw=0.8, label="PID")
            ax.step(p.time, p.control, where="post", color="tab:blue", lw=0.9, label="PPR")
            shade_regions(ax, p, alpha=0.18)

        self._panels(draw, "control u [V]",
                     "Fig. 15 (simulated): control efforts, PPR regions shaded (first 1 s)",
                     path, "upper right", xmax=1.0)


def step_comparison(plant: Plant, ppr: Controller | None = None, pid: Controller | None = None,
                    steps: Sequence[float] = STEPS, duration: float = PPR_DURATION,
                    pid_duration: float = PID_DURATION) -> StepComparison:
    """Run PPR (default Table 2) and PID (default the paper's best, (1, 10, 0.003)) on ``steps``.

    Parameters
    ----------
    plant : Plant
    ppr, pid : controllers, optional
    steps : sequence of float
        Step sizes, mm.
    duration, pid_duration : float
        Length of each PPR and PID run, s (the protocol of the claims C1-C5: 2 s and 3.5 s).
    """
    ppr = PPR.paper() if ppr is None else ppr
    pid = PID.paper() if pid is None else pid
    return StepComparison(
        steps=tuple(steps),
        ppr=tuple(step_runs(plant, ppr, steps, duration)),
        pid=tuple(step_runs(plant, pid, steps, pid_duration)),
    )


def band_summary(runs: Sequence[SimulationResult], tolerance: float = COUNT) -> dict[str, float]:
    """Worst and best settling time and overshoot (percent) over runs."""
    m = [r.step_metrics(tolerance) for r in runs]
    settle = np.array([x.settling_time for x in m])
    over = np.array([x.overshoot for x in m])
    return {
        "settling_min_s": float(np.nanmin(settle)) if np.isfinite(settle).any() else float("nan"),
        "settling_max_s": float(np.max(settle)) if np.isfinite(settle).all() else float("nan"),
        "overshoot_min_percent": float(over.min()),
        "overshoot_max_percent": float(over.max()),
    }
