"""Figures of a sweep (matplotlib)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .paths import unit

__all__ = ["plot"]


def plot(result: Any, settled_within: float | None = None) -> Any:
    """Histograms of settling time and overshoot; settling time against each varied path."""
    import matplotlib.pyplot as plt

    data = result.data
    ok = data[data["status"] == 0]
    columns = result.columns
    n = 2 + len(columns)
    ncols = min(n, 3)
    nrows = math.ceil(n / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(4.2 * ncols, 3.3 * nrows), squeeze=False)
    flat = axes.ravel()
    settling = ok["settling_time"]
    settled = ~np.isnan(settling)
    ax = flat[0]
    ax.hist(settling[settled], bins=50)
    ax.set_xlabel("settling time [s]")
    ax.set_ylabel("trials")
    never = int((~settled).sum())
    ax.set_title(f"{len(ok)} ok trials" + (f", {never} never settled" if never else ""), fontsize=9)
    if settled_within is not None:
        ax.axvline(settled_within, color="k", ls="--", lw=0.8)
    ax = flat[1]
    ax.hist(ok["overshoot_abs"] * 1e3, bins=50)
    ax.set_xlabel("overshoot [um]")
    ax.set_ylabel("trials")
    for ax, path in zip(flat[2:], columns):
        ax.plot(ok[path][settled], settling[settled], ".", ms=2, alpha=0.5)
        u = unit(path)
        ax.set_xlabel(f"{path} [{u}]" if u else path)
        ax.set_ylabel("settling time [s]")
    for ax in flat[n:]:
        ax.set_visible(False)
    fig.tight_layout()
    return fig
