"""Experiment 7, Sec. 4: the paper's search of 80 PID candidates (see :data:`CRITERION`)."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

from ..controllers import PID
from ..errors import InvalidParameter
from ..plant import Plant
from ..simulation import simulate
from ..formatting import fmt, markdown_table
from .common import COUNT, STEPS, parallel_map

#: The selection criterion, which the paper does not give.
CRITERION = (
    "The paper names the winner, (1, 10, 0.003), but not the criterion. Ours is the one a "
    "pointing practitioner defends: a task is done when the table stays within one sensor "
    "count (1 um) of the target, and an axis is judged by its slowest task, so candidates are "
    "ranked by their **worst settling time over the six steps** (a candidate that leaves any "
    "step unsettled within the run ranks below every one that settles them all, ordered by how "
    "many it settles), ties broken by the mean settling time and then the worst overshoot."
)

#: The candidate gains of Sec. 4.
KP = (0.5, 1.0, 2.0, 3.0)
KI = (0.0, 5.0, 10.0, 20.0)
KD = (0.0, 0.001, 0.003, 0.005, 0.01)
PAPER_CHOICE = (1.0, 10.0, 0.003)


@dataclass(frozen=True)
class Candidate:
    """One PID candidate and its scores (times s, overshoot percent)."""

    kp: float
    ki: float
    kd: float
    settling_times: tuple[float, ...]
    overshoots: tuple[float, ...]

    @property
    def settled(self) -> int:
        """Steps that settle within the run."""
        return sum(math.isfinite(t) for t in self.settling_times)

    @property
    def worst_settling(self) -> float:
        """Worst settling time, s (NaN if a step never settles)."""
        return max(self.settling_times) if self.settled == len(self.settling_times) else math.nan

    @property
    def mean_settling(self) -> float:
        """Mean settling time of the settled steps, s."""
        done = [t for t in self.settling_times if math.isfinite(t)]
        return sum(done) / len(done) if done else math.nan

    @property
    def worst_overshoot(self) -> float:
        """Largest overshoot, percent."""
        return max(self.overshoots)

    def key(self) -> tuple[float, ...]:
        """Sort key: all steps settled first, then worst, mean settling, worst overshoot."""
        worst = self.worst_settling
        return (-self.settled, worst if math.isfinite(worst) else math.inf,
                self.mean_settling if math.isfinite(self.mean_settling) else math.inf,
                self.worst_overshoot)


@dataclass(frozen=True)
class PidSearch:
    """The ranked candidates; ``ranking[0]`` is the best."""

    ranking: tuple[Candidate, ...]
    steps: tuple[float, ...]
    duration: float

    def rank_of(self, gains: tuple[float, float, float]) -> int:
        """1-based rank of the candidate with ``gains`` (kp, ki, kd)."""
        for i, c in enumerate(self.ranking):
            if (c.kp, c.ki, c.kd) == gains:
                return i + 1
        raise InvalidParameter(f"invalid parameter gains = {gains!r}: not a candidate of the search",
                               "gains", repr(gains), "the (kp, ki, kd) of a candidate in ranking")

    def table(self, top: int = 10) -> str:
        """The best ``top`` candidates and the paper's choice, markdown."""
        rows = []
        paper = self.rank_of(PAPER_CHOICE)
        for i, c in enumerate(self.ranking):
            if i < top or i + 1 == paper:
                mark = " (paper's choice)" if i + 1 == paper else ""
                rows.append((f"{i + 1}{mark}", f"{c.kp:g}", f"{c.ki:g}", f"{c.kd:g}",
                             f"{c.settled}/{len(self.steps)}", fmt(c.worst_settling),
                             fmt(c.mean_settling), fmt(c.worst_overshoot, 1)))
        return markdown_table(["rank", "Kp [V/mm]", "Ki [V/(mm s)]", "Kd [V s/mm]", "settled",
                               "worst settling [s]", "mean settling [s]", "worst overshoot [%]"],
                              rows)

    def to_json(self) -> list[dict[str, Any]]:
        """Every candidate, ranked."""
        return [{"rank": i + 1, "kp": c.kp, "ki": c.ki, "kd": c.kd,
                 "settling_times_s": list(c.settling_times), "overshoots_percent": list(c.overshoots)}
                for i, c in enumerate(self.ranking)]

    def plot(self, path: Path) -> None:
        """One panel per Kp: a Ki x Kd grid coloured by the worst settling time (grey where a
        step never settles within the run), each cell labelled with the time in s or with
        the number of steps that settle; the paper's choice outlined."""
        import matplotlib.pyplot as plt
        import numpy as np
        from matplotlib.patches import Rectangle

        by_gains = {(c.kp, c.ki, c.kd): c for c in self.ranking}
        finite = [c.worst_settling for c in self.ranking if math.isfinite(c.worst_settling)]
        vmax = max(finite) if finite else self.duration
        cmap = plt.get_cmap("viridis_r").with_extremes(bad="0.85")
        fig, axes = plt.subplots(1, len(KP), figsize=(13, 3.9), sharey=True)
        image = None
        for ax, kp in zip(axes, KP):
            grid = np.array([[by_gains[(kp, ki, kd)].worst_settling for ki in KI] for kd in KD])
            image = ax.imshow(np.ma.masked_invalid(grid), cmap=cmap, vmin=0.0, vmax=vmax,
                              origin="lower", aspect="auto")
            for r, kd in enumerate(KD):
                for q, ki in enumerate(KI):
                    c = by_gains[(kp, ki, kd)]
                    text = (f"{c.worst_settling:.2f}" if math.isfinite(c.worst_settling)
                            else f"{c.settled}/{len(self.steps)}")
                    dark = math.isfinite(c.worst_settling) and c.worst_settling > 0.6 * vmax
                    ax.text(q, r, text, ha="center", va="center", fontsize=7,
                            color="white" if dark else "black")
                    if (kp, ki, kd) == PAPER_CHOICE:
                        ax.add_patch(Rectangle((q - 0.5, r - 0.5), 1, 1, fill=False, lw=2.2,
                                               color="tab:red"))
            ax.set_xticks(range(len(KI)), [f"{k:g}" for k in KI])
            ax.set_yticks(range(len(KD)), [f"{k:g}" for k in KD])
            ax.set_title(f"Kp = {kp:g} V/mm")
            ax.set_xlabel("Ki [V/(mm s)]")
        axes[0].set_ylabel("Kd [V s/mm]")
        fig.colorbar(image, ax=list(axes), label="worst settling to 1 um [s]", shrink=0.9)
        fig.suptitle(f"Sec. 4 (simulated): the 80 PID candidates, {len(self.steps)} steps, "
                     f"{self.duration:g} s runs; cell: worst settling [s], or grey with the steps "
                     f"settled when one never settles; red: the paper's (1, 10, 0.003)", fontsize=9)
        fig.savefig(path, dpi=110, bbox_inches="tight")
        plt.close(fig)


def pid_search(plant: Plant, steps: Sequence[float] = STEPS, duration: float = 2.0,
               kp: Sequence[float] = KP, ki: Sequence[float] = KI,
               kd: Sequence[float] = KD) -> PidSearch:
    """Simulate every (kp, ki, kd) on every step and rank them by :data:`CRITERION`."""
    gains = list(itertools.product(kp, ki, kd))
    jobs = [(g, s) for g in gains for s in steps]

    def run(job: tuple[tuple[float, float, float], float]) -> tuple[float, float]:
        (p, i, d), step = job
        m = simulate(plant, PID(kp=p, ki=i, kd=d), reference=step, duration=duration).step_metrics(COUNT)
        return m.settling_time, m.overshoot

    results = parallel_map(run, jobs)
    candidates = []
    for n, g in enumerate(gains):
        chunk = results[n * len(steps):(n + 1) * len(steps)]
        candidates.append(Candidate(*g, settling_times=tuple(t for t, _ in chunk),
                                    overshoots=tuple(o for _, o in chunk)))
    return PidSearch(ranking=tuple(sorted(candidates, key=Candidate.key)), steps=tuple(steps),
                     duration=duration)
