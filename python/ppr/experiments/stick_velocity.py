"""Experiment 2, Sec. 3.2 and Fig. 8: the velocity estimate while the table sticks.

The paper tracks a reference with a PI controller (K_p = 1, K_i = 5), reads the first
difference of Eq. (6) while the table is stuck, and sets V_s to the band it stays in
(+-0.05 mm/s). The reference is not given; here a triangle (+-0.05 mm at 0.1 mm/s)
makes the PI loop stick and slip. "Stuck" is judged from the true motor
speed (below 1e-3 rad/s, 0.6 um/s at the table), which the simulation knows.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..controllers import PID
from ..plant import Plant
from ..simulation import SimulationResult, simulate


@dataclass(frozen=True)
class StickVelocity:
    """The tracking run and the velocity band while stuck (mm/s)."""

    run: SimulationResult
    stuck: np.ndarray
    stuck_band: float
    moving_minimum: float

    def to_json(self) -> dict[str, Any]:
        """The numbers."""
        return {"stuck_band_mm_s": self.stuck_band, "moving_minimum_mm_s": self.moving_minimum,
                "stuck_fraction": float(self.stuck.mean()),
                "count_step_mm_s": float(self.run.plant.sensor.resolution * self.run.sample_rate)}

    def plot(self, path: Path) -> None:
        """Fig. 8: position and velocity estimate, stuck samples marked."""
        import matplotlib.pyplot as plt

        r = self.run
        fig, (a, b) = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
        a.plot(r.time, r.reference * 1e3, "k--", lw=0.8, label="reference")
        a.plot(r.time, r.position * 1e3, label="position")
        a.set_ylabel("position [um]")
        a.legend(fontsize=8)
        b.plot(r.time, r.velocity_estimate, lw=0.7, label="velocity estimate, Eq. (6)")
        b.plot(r.time[self.stuck], r.velocity_estimate[self.stuck], ".", ms=3, color="tab:red",
               label="while stuck")
        b.axhspan(-0.05, 0.05, color="tab:green", alpha=0.2, label="paper's V_s = 0.05 mm/s")
        b.set_ylabel("velocity [mm/s]")
        b.set_xlabel("time [s]")
        b.legend(fontsize=8)
        fig.suptitle("Fig. 8 (simulated): PI tracking test (Kp = 1, Ki = 5) to determine V_s")
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)


def stick_velocity(plant: Plant, duration: float = 4.0) -> StickVelocity:
    """Run the tracking test and measure the velocity estimate while stuck."""
    def triangle(t: np.ndarray) -> np.ndarray:
        period = 2.0  # s: from -0.05 to +0.05 mm and back at 0.1 mm/s
        phase = (t % period) / period
        return 0.05 * (2 * (1 - np.abs(2 * phase - 1)) - 1)

    run = simulate(plant, PID(kp=1.0, ki=5.0), reference=triangle, duration=duration)
    stuck = np.abs(run.speed) < 1e-3
    band = float(np.max(np.abs(run.velocity_estimate[stuck]))) if stuck.any() else float("nan")
    moving = np.abs(run.velocity_estimate[~stuck])
    moving_min = float(moving[moving > 0].min()) if (moving > 0).any() else float("nan")
    return StickVelocity(run=run, stuck=stuck, stuck_band=band, moving_minimum=moving_min)
