"""Experiment 3, Figs. 9-11: how much a single pulse moves the table, and how much that varies.

The paper applies identical pulses at four positions (Fig. 9), pulses of different widths
(Fig. 10) and levels (Fig. 11), and finds the displacements vary so much that computing a
pulse shape is pointless. It attributes the spread to stiction that varies with position,
dwell time, lubrication. Each pulse here starts from rest after a dwell, at a position of a
set spread over a millimetre, and its displacement is read when the table has stopped. The
friction variants switch on, one at a time, a seeded smooth position-dependent variation of
the static level, the Coulomb level, the contact stiffness, all three, or a static friction
rising with dwell time (with dwells that differ per position), to measure which of them
produces a spread like the paper's.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..controllers import OpenLoop
from ..friction import DwellStiction, FrictionVariation
from ..plant import Plant
from ..simulation import simulate
from ..formatting import fmt, markdown_table
from .common import parallel_map

SAMPLE_RATE = 250.0
#: Positions of the pulses, mm (Fig. 9 uses four; the spread statistics use all).
POSITIONS = tuple(np.round(np.linspace(0.0, 1.0, 12), 6))
WIDTHS = (1, 2, 3, 4, 6, 8)  # samples of 4 ms
LEVELS = (0.05, 0.075, 0.1, 0.15, 0.2, 0.3)  # V
DWELLS = (0.1, 0.4, 1.0, 2.5)  # s of rest before the pulse, cycled over positions
CORRELATION_LENGTH = 0.1  # mm


def variants(base: Any) -> dict[str, Any]:
    """The friction variants of ``base`` compared in the study (amplitudes relative, +-30 %).

    Every variant carries a (possibly zero-amplitude) :class:`FrictionVariation`, whose
    ``start_position`` places each run along the same field; zero amplitudes are bit-identical
    to no variation.
    """
    def varied(static: float = 0.0, coulomb: float = 0.0, stiffness: float = 0.0) -> Any:
        return dataclasses.replace(base, variation=FrictionVariation(
            static_amplitude=static, coulomb_amplitude=coulomb, stiffness_amplitude=stiffness,
            correlation_length=CORRELATION_LENGTH, seed=1))

    return {
        "none": varied(),
        "static +-30 %": varied(static=0.3),
        "Coulomb +-30 %": varied(coulomb=0.3),
        "stiffness +-30 %": varied(stiffness=0.3),
        "all three +-30 %": varied(0.3, 0.3, 0.3),
        "dwell-time stiction +30 %": dataclasses.replace(varied(), dwell=DwellStiction(gain=0.3, time_constant=0.5)),
    }


def at_position(plant: Plant, position: float) -> Plant:
    """``plant`` started at ``position`` (mm) along its friction's variation field
    (``FrictionVariation.start_position``); unchanged when the friction has no variation."""
    variation = getattr(plant.friction, "variation", None)
    if variation is None:
        return plant
    return dataclasses.replace(plant, friction=dataclasses.replace(
        plant.friction, variation=dataclasses.replace(variation, start_position=position)))


def pulse_displacement(plant: Plant, position: float, width: int = 1, level: float = 0.1,
                       dwell: float = 0.4, settle: float = 0.3) -> tuple[float, np.ndarray, np.ndarray]:
    """Displacement (mm) of one pulse of ``width`` samples at ``level`` V from rest at
    ``position`` (mm) along the friction's variation field, after ``dwell`` s at rest; also
    the time (s, from the pulse) and the displacement signal (mm) for plotting."""
    plant = at_position(plant, position)
    before = int(round(dwell * SAMPLE_RATE))
    after = int(round(settle * SAMPLE_RATE))
    voltages = np.r_[np.zeros(before), np.full(width, level), np.zeros(after)]
    duration = (len(voltages)) / SAMPLE_RATE
    run = simulate(plant, OpenLoop(voltages), reference=0.0, duration=duration,
                   sample_rate=SAMPLE_RATE)
    moved = run.position[before:] - run.position[before]
    return float(moved[-1]), run.time[before:] - run.time[before], moved


@dataclass(frozen=True)
class PulseStudy:
    """Single-pulse displacements (mm) per friction variant, position, width and level."""

    variant_names: tuple[str, ...]
    positions: tuple[float, ...]
    single: dict[str, tuple[float, ...]]           # variant -> displacement per position (0.1 V, 4 ms)
    single_backward: dict[str, tuple[float, ...]]  # the same for -0.1 V
    widths: dict[int, tuple[float, ...]]           # width -> per position, variant "all three"
    levels: dict[float, tuple[float, ...]]         # level -> per position, variant "all three"
    traces: tuple[tuple[np.ndarray, np.ndarray], ...]  # Fig. 9: four positions, "all three"
    spread_variant: str

    def spread(self, name: str, backward: bool = False) -> dict[str, float]:
        """Mean, std, min and max of the single-pulse displacement of variant ``name``, um."""
        d = np.abs(np.array((self.single_backward if backward else self.single)[name])) * 1e3
        return {"mean_um": float(d.mean()), "std_um": float(d.std()), "min_um": float(d.min()),
                "max_um": float(d.max())}

    def table(self) -> str:
        """Spread per variant, markdown."""
        rows = []
        for name in self.variant_names:
            f, b = self.spread(name), self.spread(name, backward=True)
            rows.append((name, fmt(f["mean_um"], 2), fmt(f["std_um"], 2), f"{f['min_um']:.2f}-{f['max_um']:.2f}",
                         fmt(b["mean_um"], 2), fmt(b["std_um"], 2), f"{b['min_um']:.2f}-{b['max_um']:.2f}"))
        return markdown_table(["friction", "forward mean [um]", "std [um]", "range [um]",
                               "backward mean [um]", "std [um]", "range [um]"], rows)

    def to_json(self) -> dict[str, Any]:
        """Every displacement, mm."""
        return {"positions_mm": list(self.positions),
                "single_pulse_mm": {k: list(v) for k, v in self.single.items()},
                "single_pulse_backward_mm": {k: list(v) for k, v in self.single_backward.items()},
                "width_samples_mm": {str(k): list(v) for k, v in self.widths.items()},
                "level_v_mm": {str(k): list(v) for k, v in self.levels.items()},
                "spread_variant": self.spread_variant}

    def plot(self, folder: Path) -> list[str]:
        """Figs. 9, 10 and 11; returns the file names."""
        import matplotlib.pyplot as plt

        names = []
        fig, ax = plt.subplots(figsize=(6.5, 3.8))
        for (t, y), x in zip(self.traces, self.positions[:: max(len(self.positions) // 4, 1)]):
            ax.plot(t * 1e3, y * 1e3, label=f"at {x:.2f} mm")
        ax.set_xlabel("time after the pulse [ms]")
        ax.set_ylabel("displacement [um]")
        ax.set_title(f"Fig. 9 (simulated): identical 0.1 V, 4 ms pulses ({self.spread_variant})")
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(folder / "fig09_identical_pulses.png", dpi=110)
        plt.close(fig)
        names.append("fig09_identical_pulses.png")
        for key, data, xlabel, title, fname in (
            ("width", self.widths, "pulse width [ms]", "Fig. 10 (simulated): displacement against pulse width (0.1 V)",
             "fig10_pulse_width.png"),
            ("level", self.levels, "pulse level [V]", "Fig. 11 (simulated): displacement against pulse level (4 ms)",
             "fig11_pulse_level.png"),
        ):
            fig, ax = plt.subplots(figsize=(6.5, 3.8))
            xs = [k * 4.0 if key == "width" else k for k in data]
            for j in range(len(self.positions)):
                ax.plot(xs, [data[k][j] * 1e3 for k in data], "o", ms=3, color="tab:blue", alpha=0.5,
                        label="one position" if j == 0 else None)
            ax.plot(xs, [np.mean(data[k]) * 1e3 for k in data], "-", color="k", label="mean over positions")
            ax.set_xlabel(xlabel)
            ax.set_ylabel("displacement [um]")
            ax.set_title(f"{title}, {self.spread_variant}", fontsize=9)
            ax.legend(fontsize=8)
            fig.tight_layout()
            fig.savefig(folder / fname, dpi=110)
            plt.close(fig)
            names.append(fname)
        return names


def pulse_study(plant: Plant, positions: Sequence[float] = POSITIONS,
                widths: Sequence[int] = WIDTHS, levels: Sequence[float] = LEVELS) -> PulseStudy:
    """Run the pulse experiments on every friction variant of ``plant.friction`` (a model
    without position variation, the stiction spring or GMS, is replaced by the elasto-plastic
    model of the same contact, :func:`ppr.experiments.identification.elastoplastic`)."""
    if not hasattr(plant.friction, "variation"):
        from .identification import elastoplastic

        plant = elastoplastic(plant)
    table = variants(plant.friction)
    names = tuple(table)
    plants = {n: dataclasses.replace(plant, friction=f) for n, f in table.items()}
    dwell = {x: DWELLS[i % len(DWELLS)] for i, x in enumerate(positions)}

    def one(job: tuple[str, float, int, float]) -> float:
        name, x, width, level = job
        return pulse_displacement(plants[name], x, width, level, dwell[x])[0]

    jobs = [(n, x, 1, s * 0.1) for n in names for s in (1, -1) for x in positions]
    spread = "all three +-30 %"
    jobs += [(spread, x, w, 0.1) for w in widths for x in positions]
    jobs += [(spread, x, 1, lv) for lv in levels for x in positions]
    out = iter(parallel_map(one, jobs))
    single, backward = {}, {}
    for n in names:
        single[n] = tuple(next(out) for _ in positions)
        backward[n] = tuple(next(out) for _ in positions)
    by_width = {w: tuple(next(out) for _ in positions) for w in widths}
    by_level = {lv: tuple(next(out) for _ in positions) for lv in levels}
    four = positions[:: max(len(positions) // 4, 1)][:4]
    traces = tuple(pulse_displacement(plants[spread], x, 1, 0.1, dwell[x])[1:] for x in four)
    return PulseStudy(variant_names=names, positions=tuple(positions), single=single,
                      single_backward=backward, widths=by_width, levels=by_level, traces=traces,
                      spread_variant=spread)
