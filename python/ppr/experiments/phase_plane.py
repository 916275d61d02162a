"""Experiment 10, Fig. 6: the PPR regions in the (e, y-dot) phase plane, with a trajectory."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..controllers import PPR
from ..simulation import SimulationResult


def plot_phase_plane(run: SimulationResult, controller: PPR, path: Path) -> None:
    """Draw the regions of ``controller`` (Table 2) and the (e, v) samples of ``run``.

    ``e = r - y`` (measured) in um, ``v`` the first-difference estimate of Eq. (6) in mm/s;
    both axes are symmetric-log (linear inside ``E_I`` and ``V_s``) so that the small regions
    near the target stay visible next to the large errors of the approach.
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    e = (run.reference - run.measured) * 1e3
    v = run.velocity_estimate
    vs = controller.stick_velocity
    e1, e2 = controller.pulse_error_limit * 1e3, controller.target_tolerance * 1e3
    span = max(float(np.max(np.abs(e))), 4 * e1)
    fig, ax = plt.subplots(figsize=(8.5, 4.5))
    ax.set_yscale("symlog", linthresh=vs)
    ax.set_xscale("symlog", linthresh=e1)
    vmax = max(float(np.max(np.abs(v))), 10 * vs) * 1.5
    ax.add_patch(Rectangle((-span, -vmax), 2 * span, 2 * vmax, color="tab:blue", alpha=0.08,
                           label="0: P control, |v| > V_s"))
    for lo, hi, colour, label in ((e1, span, "tab:red", "I: pulse, |e| > E_I"),
                                  (e2, e1, "tab:green", "II: ramp, E_II < |e| <= E_I")):
        for sign in (1, -1):
            ax.add_patch(Rectangle((sign * lo if sign > 0 else -hi, -vs), hi - lo, 2 * vs,
                                   color=colour, alpha=0.3, label=label if sign > 0 else None))
    ax.add_patch(Rectangle((-e2, -vs), 2 * e2, 2 * vs, color="0.4", alpha=0.5,
                           label="III: target, |e| <= E_II"))
    ax.plot(e, v, "-o", ms=2.5, lw=0.6, color="k", label="trajectory (samples)")
    ax.set_xlim(-span, span)
    ax.set_ylim(-vmax, vmax)
    from matplotlib.ticker import FixedLocator, NullLocator

    # a few labelled ticks: the region edges and the decades beyond them
    xt = sorted({0.0, e1, -e1, *(d for d in 10.0 ** np.arange(1, 4) if d < span)}
                | {-d for d in 10.0 ** np.arange(1, 4) if d < span})
    yt = sorted({0.0, vs, -vs, *(d for d in 10.0 ** np.arange(0, 3) if vs < d < vmax)}
                | {-d for d in 10.0 ** np.arange(0, 3) if vs < d < vmax})
    ax.xaxis.set_major_locator(FixedLocator(xt))
    ax.yaxis.set_major_locator(FixedLocator(yt))
    ax.xaxis.set_minor_locator(NullLocator())
    ax.yaxis.set_minor_locator(NullLocator())
    ax.set_xticklabels([f"{x:g}" for x in xt], fontsize=8)
    ax.set_yticklabels([f"{y:g}" for y in yt], fontsize=8)
    ax.set_xlabel("error e = r - y [um] (symlog)")
    ax.set_ylabel("velocity estimate [mm/s] (symlog)")
    ax.set_title(f"Fig. 6 (simulated): PPR regions and a {run.reference[-1]:+.2f} mm step")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
