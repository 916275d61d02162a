"""Experiments 1, 4 and 5: identification of the plant (Sec. 2, Figs. 3-4, Eqs. 2-5), the
presliding measurement (Fig. 12, Eq. 24), and the design of the PPR parameters from what was
identified (Secs. 3.4-3.6, Eq. 28, Table 2).

The logs are made as the paper made them: open-loop voltage steps of one sign per direction
(six levels of 0.25 s, logged at 2 kHz), a slow open-loop voltage ramp from rest (5 mV/s,
1 kHz) for the breakaway command, and a 2 um/s position ramp under P control with K_p = 3
(250 Hz) for the presliding; all through the plant's own sensor.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .. import design, identify
from ..plant import Plant
from ..simulation import SimulationResult
from ..formatting import fmt, markdown_table
from .common import parallel_map

# the protocol of the six experiments (what a rig logs) lives with the identification; its
# constants are also read from here (ppr.fidelity)
from ..identify.protocol import (PRESLIDING_KP, PRESLIDING_RATE, PRESLIDING_SPEED, RAMP_RATE,  # noqa: F401
                                 RAMP_SLOPE, STEP_HOLD, STEP_LEVELS, STEP_RATE, presliding_run,
                                 run_experiment)

__all__ = ["PRESLIDING_KP", "PRESLIDING_RATE", "PRESLIDING_SPEED", "RAMP_RATE", "RAMP_SLOPE",
           "STEP_HOLD", "STEP_LEVELS", "STEP_RATE", "UNITS", "plant_values", "first_peak", "presliding_peak", "presliding_run", "logs", "IdentificationStudy",
           "identify_plant", "identification_study", "elastoplastic"]
#: Breakaway: the friction, once above ARMED T_s, falls DROP T_s below its running maximum.
ARMED, DROP = 0.5, 0.2


def first_peak(torque: np.ndarray, static: float) -> int:
    """Index of the friction peak of the first breakaway in ``|T_f|`` samples (N m): the
    largest value before the friction, once above ``ARMED * static``, first falls
    ``DROP * static`` below its running maximum (the whole run if it never does: a contact
    that creeps). The presliding range is the displacement there (Fig. 12, claim C6)."""
    running = np.maximum.accumulate(torque)
    dropped = np.flatnonzero((running >= ARMED * static) & (torque <= running - DROP * static))
    end = int(dropped[0]) if dropped.size else len(torque)
    return int(np.argmax(torque[:end]))


def presliding_peak(run: SimulationResult, plant: Plant, direction: int) -> int:
    """The sample of the friction peak of the first breakaway of a :func:`presliding_run`
    (:func:`first_peak`; the largest friction where the plant has none)."""
    torque = np.abs(run.friction_torque)
    friction = plant.friction
    if friction is None:
        return int(np.argmax(torque))
    return first_peak(torque, friction.static_forward if direction > 0 else friction.static_backward)


#: The keys of :func:`logs` -> the experiment (:data:`ppr.identify.LOG_NAMES`).
_EXPERIMENTS = {"steps_forward": "step_forward", "steps_backward": "step_backward",
                "ramp_forward": "breakaway_forward", "ramp_backward": "breakaway_backward",
                "presliding_forward": "presliding_forward", "presliding_backward": "presliding_backward"}


def logs(plant: Plant) -> dict[str, SimulationResult]:
    """The six logs (steps, breakaway ramp, presliding ramp; forward and backward), run by
    :func:`ppr.identify.run_experiment` in parallel."""
    runs = parallel_map(lambda name: run_experiment(plant, name), list(_EXPERIMENTS.values()))
    return dict(zip(_EXPERIMENTS, runs))


#: The unit of each identified quantity, by the first word of its field name.
UNITS = {"inertia": "N m s^2", "damping": "N m/(rad/s)", "coulomb": "N m", "static": "N m",
         "stiffness": "N m/rad"}


def plant_values(plant: Plant) -> dict[str, float]:
    """The values of ``plant`` that the six logs identify, by the name of the
    :class:`ppr.identify.Identification` field they are compared with (``inertia_forward``,
    ..., ``stiffness_backward``; ``J`` has one value, compared with both directions' fits).
    ``plant.friction`` must have presliding (a ``stiffness_*``) and stiction levels."""
    f = plant.friction
    return {
        "inertia_forward": plant.inertia, "inertia_backward": plant.inertia,
        "damping_forward": plant.damping_forward, "damping_backward": plant.damping_backward,
        "coulomb_forward": f.coulomb_forward, "coulomb_backward": f.coulomb_backward,
        "static_forward": f.static_forward, "static_backward": f.static_backward,
        "stiffness_forward": f.stiffness_forward, "stiffness_backward": f.stiffness_backward,
    }


@dataclass(frozen=True)
class IdentificationStudy:
    """Identified against true quantities, for one plant."""

    label: str
    plant: Plant
    identified: identify.Identification
    logs: dict[str, SimulationResult]
    design: design.Design

    def truth(self) -> dict[str, float]:
        """The simulated plant's own values (Table 1 for the paper preset, :func:`plant_values`)."""
        return plant_values(self.plant)

    def rows(self) -> list[dict[str, Any]]:
        """Quantity, unit, true, identified, error (percent)."""
        out = []
        for name, true in self.truth().items():
            got = getattr(self.identified, name)
            out.append({"quantity": name, "unit": UNITS[name.split("_")[0]], "true": true,
                        "identified": got, "error_percent": 100 * (got - true) / true})
        return out

    def table(self) -> str:
        """Markdown table."""
        return markdown_table(["quantity", "unit", "true", "identified", "error [%]"],
                              [(r["quantity"], r["unit"], f"{r['true']:.4g}", f"{r['identified']:.4g}",
                                fmt(r["error_percent"], 1)) for r in self.rows()])

    def design_table(self) -> str:
        """The designed PPR parameters against Table 2, markdown."""
        c = self.design.controller
        rows = [(k, f"{design.TABLE_2[k]:g}", f"{getattr(c, k):.4g}",
                 fmt(100 * (getattr(c, k) - design.TABLE_2[k]) / design.TABLE_2[k], 1))
                for k in design.TABLE_2]
        return markdown_table(["parameter (units of Table 2: mm, V, V/sample)", "Table 2", "designed", "difference [%]"], rows)

    def presliding_at_peak(self) -> tuple[float, float]:
        """Displacement (mm) at the friction peak of the first breakaway (:func:`first_peak`)
        of the Fig. 12 logs, forward and backward: the simulator's own reading of the presliding
        range (it knows the friction torque), the definition of claim C6."""
        out = []
        for side, direction in (("forward", 1), ("backward", -1)):
            run = self.logs[f"presliding_{side}"]
            out.append(float(abs(run.position[presliding_peak(run, self.plant, direction)])))
        return out[0], out[1]

    def plot_steps(self, path: Path) -> None:
        """Figs. 3-4: the step inputs and the speed they produce, with the identified model."""
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(2, 2, figsize=(10, 5.5), sharex=True)
        for col, side in enumerate(("forward", "backward")):
            run = self.logs[f"steps_{side}"]
            speed = np.gradient(run.measured, run.time) / self.plant.screw_ratio
            fit = self.identified.steps[col]
            model = _model_speed(run, fit, self.identified.motor)
            axes[0, col].step(run.time, run.control, where="post")
            axes[0, col].set_ylabel("u [V]")
            axes[0, col].set_title(f"({'ab'[col]}) {side}")
            axes[1, col].plot(run.time, speed, lw=0.6, label="from the measured position")
            axes[1, col].plot(run.time, model, lw=1.0, label="identified model, Eq. (1)")
            axes[1, col].set_ylabel("speed [rad/s]")
            axes[1, col].set_xlabel("time [s]")
            axes[1, col].legend(fontsize=7)
        fig.suptitle(f"Figs. 3-4 (simulated, {self.label}): identification of the system")
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)

    def plot_presliding(self, path: Path) -> None:
        """Fig. 12: presliding displacement against the command under the 2 um/s ramp."""
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
        for col, side in enumerate(("forward", "backward")):
            run = self.logs[f"presliding_{side}"]
            ax = axes[col]
            peak = presliding_peak(run, self.plant, 1 if col == 0 else -1)
            stop = peak + 25
            ax.plot(np.abs(run.control[:stop]) * 1e3, np.abs(run.position[:stop]) * 1e3, lw=0.8,
                    label="true position (to just past the friction peak)")
            ax.plot(abs(run.control[peak]) * 1e3, abs(run.position[peak]) * 1e3, "o", ms=4,
                    label=f"friction peak: presliding {abs(run.position[peak]) * 1e3:.2f} um")
            k_s = self.identified.stiffness_forward if col == 0 else self.identified.stiffness_backward
            per_volt = self.identified.motor.torque_per_volt
            u = np.linspace(0, np.abs(run.control[:stop]).max(), 20)
            ax.plot(u * 1e3, u * per_volt * self.plant.screw_ratio / k_s * 1e3, "k--", lw=0.8,
                    label=f"Eq. (24), K_s = {k_s:.1f} N m/rad")
            ax.set_xlabel("|u| [mV]")
            ax.set_ylabel("|y| [um]")
            ax.set_title(f"({'ab'[col]}) {side}")
            ax.legend(fontsize=7)
        fig.suptitle(f"Fig. 12 (simulated, {self.label}): presliding displacement, Kp = 3, 2 um/s")
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)


def _model_speed(run: SimulationResult, fit: Any, motor: Any) -> np.ndarray:
    """Speed of Eq. (1) with the identified J, D and T_c under the logged voltage (L neglected)."""
    dt = run.time[1] - run.time[0]
    gain = motor.torque_per_volt
    back = motor.electrical_damping
    omega = np.zeros_like(run.time)
    substeps = 20
    h = dt / substeps
    for k in range(1, len(run.time)):
        w = omega[k - 1]
        for _ in range(substeps):
            drive = gain * run.control[k - 1] - back * w - fit.damping * w
            torque = drive - fit.direction * fit.coulomb
            w = max(w + h * torque / fit.inertia, 0.0) if fit.direction > 0 else min(w + h * torque / fit.inertia, 0.0)
        omega[k] = w
    return omega


def identify_plant(plant: Plant) -> tuple[identify.Identification, dict[str, SimulationResult]]:
    """Table 1 identified from ``plant``'s six simulated logs (:func:`logs`,
    :func:`ppr.identify.table1`), and the logs; no design (:func:`identification_study`)."""
    runs = logs(plant)
    log = {k: identify.Log.from_result(r) for k, r in runs.items()}
    ident = identify.table1(
        identify.MotorConstants.from_plant(plant),
        steps_forward=log["steps_forward"], steps_backward=log["steps_backward"],
        ramp_forward=log["ramp_forward"], ramp_backward=log["ramp_backward"],
        presliding_forward=log["presliding_forward"], presliding_backward=log["presliding_backward"])
    return ident, runs


def identification_study(plant: Plant, label: str) -> IdentificationStudy:
    """Identify ``plant`` from its simulated logs (:func:`identify_plant`) and design PPR from
    the result."""
    ident, runs = identify_plant(plant)
    return IdentificationStudy(label=label, plant=plant, identified=ident, logs=runs,
                               design=design.controller(ident))


def elastoplastic(plant: Plant) -> Plant:
    """``plant`` with the elasto-plastic model of the same contact (true stiction); fields the
    contact lacks (a stiction spring's Stribeck velocity and viscous term) are LuGre.paper()'s."""
    from ..friction import ElastoPlastic

    from ..friction import LuGre

    f, lugre = plant.friction, LuGre.paper()
    # a contact without a Stribeck velocity or viscous term (stiction spring) takes LuGre's
    fields = {k: getattr(f, k, getattr(lugre, k))
              for k in ("stiffness_forward", "stiffness_backward", "coulomb_forward",
                        "coulomb_backward", "static_forward", "static_backward",
                        "stribeck_velocity", "bristle_damping", "viscous")}
    return dataclasses.replace(plant, friction=ElastoPlastic(**fields))
