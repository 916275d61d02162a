"""Figures of a comparison (matplotlib, without pyplot): settling-time distributions per
controller and the success map over step size and friction model."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

    from .result import Comparison

__all__ = ["settling_figure", "success_map"]


def _settled_times(rows: np.ndarray) -> np.ndarray:
    """Settling times of the ok trials that settle, s (sorted)."""
    t = rows["settling_time"][rows["status"] == 0]
    return np.sort(t[~np.isnan(t)])


def settling_figure(c: "Comparison") -> "Figure":
    """One panel per controller: the share of trials settled by time t (all trials counted, so
    each curve ends at the share that ever settles within the run), one curve per friction
    model; the dashed line is the deadline ``settled_within``."""
    from matplotlib.figure import Figure

    s = c.settings
    n = len(c.controllers)
    cols = min(n, 3)
    rows = -(-n // cols)
    fig = Figure(figsize=(4.6 * cols, 3.4 * rows), layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False, sharey=True)
    for ax, controller in zip(axes.ravel(), c.controllers):
        for model in c.friction:
            trial_rows = c.rows(controller, model)
            t = _settled_times(trial_rows)
            share = np.arange(1, len(t) + 1) / len(trial_rows)
            cell = c.cell(controller, model)
            ax.step(np.concatenate(([0.0], t, [s.duration])),
                    np.concatenate(([0.0], share, [share[-1] if len(t) else 0.0])) * 100,
                    where="post", label=f"{model} ({cell.share:.0%} by {s.settled_within:g} s)")
        ax.axvline(s.settled_within, color="k", ls="--", lw=0.8)
        ax.set_xlim(0, s.duration)
        ax.set_ylim(0, 100)
        ax.set_title(controller, fontsize=10)
        ax.set_xlabel(f"settling time to +-{s.tolerance * 1e3:g} um [s]")
        ax.set_ylabel("trials settled [%]")
        ax.legend(fontsize=7, loc="lower right")
        ax.grid(alpha=0.3)
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    fig.suptitle(f"Settling-time distributions, {s.trials_per_cell} trials per curve", fontsize=10)
    return fig


def success_map(c: "Comparison") -> "Figure":
    """One panel per controller: the share of trials settled within ``settled_within`` for
    each signed step (columns) and friction model (rows), in percent."""
    from matplotlib.figure import Figure

    s = c.settings
    steps = sorted({float(x) for x in c.trials["reference"]})
    fig = Figure(figsize=(max(7.0, 0.62 * len(steps) + 2.5), 0.5 * len(c.friction) * len(c.controllers)
                          + 1.3 * len(c.controllers)), layout="constrained")
    axes = fig.subplots(len(c.controllers), 1, squeeze=False)[:, 0]
    image = None
    for ax, controller in zip(axes, c.controllers):
        grid = np.empty((len(c.friction), len(steps)))
        for i, model in enumerate(c.friction):
            rows = c.rows(controller, model)
            ok = (rows["status"] == 0) & (rows["settling_time"] <= s.settled_within)  # NaN: False
            for j, step in enumerate(steps):
                at = rows["reference"] == step
                grid[i, j] = ok[at].mean() * 100
        image = ax.imshow(grid, cmap="RdYlGn", vmin=0, vmax=100, aspect="auto")
        for i in range(grid.shape[0]):
            for j in range(grid.shape[1]):
                ax.text(j, i, f"{grid[i, j]:.0f}", ha="center", va="center", fontsize=7)
        ax.set_yticks(range(len(c.friction)), c.friction, fontsize=8)
        ax.set_xticks(range(len(steps)), [f"{x * 1e3:+.3g}" for x in steps], fontsize=7)
        ax.set_title(controller, fontsize=10)
    axes[-1].set_xlabel("step [um]")
    fig.colorbar(image, ax=list(axes), label=f"settled within {s.settled_within:g} s [%]", shrink=0.8)
    fig.suptitle(f"Success map: share of the {s.trials_per_step} trials per step and model that reach "
                 f"and keep +-{s.tolerance * 1e3:g} um within {s.settled_within:g} s", fontsize=10)
    return fig
