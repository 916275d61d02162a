"""What the paper's evidence is made of, simulated for one plant: :class:`Evidence`.

* the six pointing steps (+-0.05, +-0.1, +-0.2 mm) under Table 2's PPR and the paper's best
  PID (1, 10, 0.003), through the Monte Carlo engine (one sweep per controller, the steps as a
  ``Grid``; only metrics are kept);
* the presliding loading of Fig. 12: a 2 um/s position ramp under P control with
  ``K_p = 3`` V/mm at 250 Hz, which loads a stuck contact at
  ``K_p * 2 um/s * K_A K_T / R`` = 0.0626 N m/s ("about 0.065 N m/s"); the friction peak is
  the largest ``|T_f|`` before the first breakaway (:func:`first_peak`), the presliding
  the displacement there;
* trains of single 0.1 V, 4 ms pulses from rest (Figs. 9-11): at each of four positions along
  the travel, after a 0.4 s dwell, one conditioning pulse and then ``MEASURED_PULSES``
  identical pulses 0.3 s apart, in each direction.

Every run starts at rest at 0 mm; the pulse positions place the run along the friction's
position variation (``FrictionVariation.start_position``) when the model has one.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from ..controllers import PID, PPR, OpenLoop
from ..errors import InvalidParameter
from ..experiments.common import COUNT, PID_DURATION, PPR_DURATION, STEPS
from ..experiments.identification import (PRESLIDING_KP, PRESLIDING_SPEED, first_peak,
                                          presliding_peak, presliding_run)
from ..experiments.pulses import SAMPLE_RATE, at_position
from ..monte_carlo.distributions import Grid
from ..monte_carlo.sweep import MonteCarlo
from ..plant import Plant
from ..simulation import SimulationResult, simulate

__all__ = ["Evidence", "gather", "EXPERIMENTS", "PPR_DURATION", "PID_DURATION", "first_peak",
           "step_rows"]

#: Fig. 12's loading: position ramp (mm/s), P gain (V/mm), as the identification's log.
LOADING_SPEED, LOADING_KP = PRESLIDING_SPEED, PRESLIDING_KP
#: Pulses (Figs. 9-11): level V, width in samples, dwell and rest s, positions mm.
PULSE_LEVEL, PULSE_WIDTH, PULSE_DWELL, PULSE_REST = 0.1, 1, 0.4, 0.3
PULSE_POSITIONS = (0.0, 0.3, 0.6, 0.9)
MEASURED_PULSES = 2
#: The experiments a quantity may ask for.
EXPERIMENTS = ("ppr_steps", "pid_steps", "loading", "pulses")


@dataclass(frozen=True)
class StepRow:
    """Metrics of one step (units of :class:`ppr.StepMetrics`)."""

    step: float
    settling_time: float
    overshoot: float
    overshoot_abs: float
    longest_stuck: float


@dataclass(frozen=True)
class Loading:
    """The Fig. 12 loading in one direction: displacement (mm) and friction torque (N m) at
    the friction peak, and the static level ``T_s`` (N m) of that side."""

    direction: int
    displacement: float
    peak_torque: float
    static_level: float


@dataclass(frozen=True)
class Evidence:
    """The simulated evidence of one plant at one sub-step (only what was asked for).

    Attributes
    ----------
    ppr, pid : tuple of StepRow
        The six steps, in the order of ``STEPS``.
    loading : tuple of Loading
        Forward, then backward.
    pulses : dict
        ``{+1: array, -1: array}`` of pulse displacements (mm, signed in the pulse's
        direction), every measured pulse of every position.
    """

    substep: float
    ppr: tuple[StepRow, ...] = ()
    pid: tuple[StepRow, ...] = ()
    loading: tuple[Loading, ...] = ()
    pulses: dict[int, np.ndarray] = dataclasses.field(default_factory=dict)


def _steps(plant: Plant, controller: Any, duration: float, substep: float,
           steps: Sequence[float], computation_delay: bool) -> tuple[StepRow, ...]:
    spec = MonteCarlo(plant, controller, vary={"reference": Grid(list(steps))},
                      duration=duration, substep=substep, tolerance=COUNT,
                      computation_delay=computation_delay)
    data = spec.run(threads=1, progress=False).data
    return tuple(StepRow(float(r["reference"]), float(r["settling_time"]), float(r["overshoot"]),
                         float(r["overshoot_abs"]), float(r["longest_stuck"])) for r in data)


def step_rows(steps: Sequence[float], metrics: Sequence[Any]) -> tuple[StepRow, ...]:
    """:class:`StepRow` s of step runs already made (``metrics``: one
    :class:`ppr.StepMetrics` per step of ``steps``, mm, settling band ``COUNT``); the
    report's Figs. 14-15 runs give the evidence of C1-C5 this way, with the protocol of
    :func:`gather` (the same durations and sub-step)."""
    return tuple(StepRow(float(s), float(m.settling_time), float(m.overshoot), float(m.overshoot_abs),
                         float(m.longest_stuck)) for s, m in zip(steps, metrics))


def loading_of(run: SimulationResult, plant: Plant, direction: int) -> Loading:
    """The :class:`Loading` read from a run of Fig. 12's loading
    (:func:`ppr.experiments.identification.presliding_run`, the identification's log)."""
    friction = plant.friction
    static = friction.static_forward if direction > 0 else friction.static_backward
    k = presliding_peak(run, plant, direction)
    return Loading(direction, float(abs(run.position[k])), float(abs(run.friction_torque[k])), float(static))


def _loading(plant: Plant, direction: int, substep: float) -> Loading:
    return loading_of(presliding_run(plant, direction, substep), plant, direction)


def pulse_train(plant: Plant, direction: int, position: float = 0.0,
                substep: float = 10e-6) -> np.ndarray:
    """Displacements (mm, signed in ``direction``) of the measured pulses of one train: after
    the dwell, one conditioning pulse and ``MEASURED_PULSES`` more, each followed by the rest."""
    per = int(round(PULSE_REST * SAMPLE_RATE))
    dwell = int(round(PULSE_DWELL * SAMPLE_RATE))
    pulse = np.r_[np.full(PULSE_WIDTH, direction * PULSE_LEVEL), np.zeros(per)]
    u = np.r_[np.zeros(dwell), np.tile(pulse, 1 + MEASURED_PULSES)]
    run = simulate(at_position(plant, position), OpenLoop(u), reference=0.0,
                   duration=len(u) / SAMPLE_RATE, sample_rate=SAMPLE_RATE, substep=substep)
    starts = dwell + len(pulse) * np.arange(2 + MEASURED_PULSES)
    y = run.position[np.minimum(starts, len(run.position) - 1)]
    return direction * np.diff(y)[1:]


def gather(plant: Plant, needs: Sequence[str] = EXPERIMENTS, substep: float = 10e-6,
           steps: Sequence[float] = STEPS, *, ppr: PPR | None = None,
           computation_delay: bool = False) -> Evidence:
    """Run the experiments in ``needs`` (names of ``EXPERIMENTS``) on ``plant`` with the
    integrator sub-step ``substep`` (s); sequential (callers parallelise over plants). The
    PPR steps run ``ppr`` (default Table 2, :meth:`ppr.PPR.paper`). With
    ``computation_delay`` the closed-loop steps (PPR and PID) apply each ``u(k)`` one sample
    late (:class:`ppr.MonteCarlo`'s ``computation_delay``). The Fig. 12 loading (a position
    ramp under P control, :func:`ppr.identify.protocol.presliding_run`) and the open-loop pulse
    trains run without it."""
    unknown = set(needs) - set(EXPERIMENTS)
    if unknown:
        raise InvalidParameter(f"invalid parameter needs = {sorted(unknown)}: unknown experiments; known: "
                               f"{', '.join(EXPERIMENTS)}", "needs", repr(sorted(unknown)), ", ".join(EXPERIMENTS))
    out: dict[str, Any] = {"substep": substep}
    if "ppr_steps" in needs:
        out["ppr"] = _steps(plant, PPR.paper() if ppr is None else ppr, PPR_DURATION, substep, steps,
                            computation_delay)
    if "pid_steps" in needs:
        out["pid"] = _steps(plant, PID.paper(), PID_DURATION, substep, steps, computation_delay)
    if "loading" in needs:
        out["loading"] = tuple(_loading(plant, d, substep) for d in (1, -1))
    if "pulses" in needs:
        out["pulses"] = {d: np.concatenate([pulse_train(plant, d, p, substep) for p in PULSE_POSITIONS])
                         for d in (1, -1)}
    return Evidence(**out)
