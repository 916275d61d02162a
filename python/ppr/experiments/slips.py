"""Experiment 9, Sec. 4: microscopic slips at the end of a ramp (see :data:`DEFINITION`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from ..controllers import PID, PPR
from ..plant import Plant
from ..simulation import SimulationResult, simulate
from ..formatting import fmt, markdown_table


#: What counts as a slip and how its correction is timed, against the paper's words.
DEFINITION = (
    "The paper: \"a microscopic slip occurs at the end of the first ramp ... the table ... overran "
    "the target by about 1 um. This event triggered the second ramp and drove the system back to "
    "the target within 0.2 s. ... it takes about 5 times longer for the PID controller to correct "
    "the same error.\" A slip here: after the table has reached the target (region III), the "
    "measured error leaves the target tolerance on the far side of the target (an overrun, sign "
    "opposite to the step). Its correction time runs from the first overrun sample to the next "
    "region-III sample. The PID comparison: the paper's best PID started at rest with the same "
    "error (the overrun, rounded to sensor counts) as a step, timed until it is back within the "
    "target tolerance for good (true position), because the paper does not say how it set up "
    "\"the same error\"."
)


@dataclass(frozen=True)
class Slip:
    """One overrun of the target and its correction (mm, s)."""

    step: float
    start_time: float
    overrun: float
    correction_time: float
    second_ramp: bool


def find_slips(run: SimulationResult, tolerance: float) -> list[Slip]:
    """The slips of one PPR run (see :data:`DEFINITION`); ``tolerance`` is E_II, mm."""
    step = float(run.reference[-1] - run.position[0])
    direction = np.sign(step)
    error = run.reference - run.measured
    reached = False
    slips: list[Slip] = []
    k, n = 0, len(error)
    while k < n:
        if run.region[k] == 3:
            reached = True
        elif reached and error[k] * direction < -tolerance:
            start = k
            end = start
            while end < n and run.region[end] != 3:
                end += 1
            overrun = float(np.max(-error[start:end] * direction)) if end > start else 0.0
            slips.append(Slip(
                step=step, start_time=float(run.time[start]), overrun=overrun,
                correction_time=float(run.time[end] - run.time[start]) if end < n else float("nan"),
                second_ramp=bool(np.any(run.region[start:end] == 2)),
            ))
            k = end
            continue
        k += 1
    return slips


@dataclass(frozen=True)
class SlipStudy:
    """Slips of PPR runs and the PID's correction of the same errors."""

    slips: tuple[Slip, ...]
    pid_correction_times: tuple[float, ...]

    @property
    def ratio(self) -> float:
        """Median PID correction time over median PPR correction time (NaN without slips)."""
        ppr = [s.correction_time for s in self.slips if np.isfinite(s.correction_time)]
        pid = [t for t in self.pid_correction_times if np.isfinite(t)]
        if not ppr or not pid:
            return float("nan")
        return float(np.median(pid) / np.median(ppr))

    def table(self, top: int = 5) -> str:
        """Markdown table of the ``top`` slips the claims depend on (slowest PPR correction
        first: the 0.2 s claim is decided by the worst), the rest summarised below it."""
        pairs = sorted(zip(self.slips, self.pid_correction_times),
                       key=lambda p: -p[0].correction_time if np.isfinite(p[0].correction_time) else -np.inf)
        table = markdown_table(
            ["step [mm]", "slip at [s]", "overrun [um]", "second ramp", "PPR correction [s]",
             "PID correction of the same error [s]"],
            [(f"{s.step:+.2f}", fmt(s.start_time), fmt(s.overrun, 1, 1e3), "yes" if s.second_ramp else "no",
              fmt(s.correction_time), fmt(t)) for s, t in pairs[:top]])
        rest = pairs[top:]
        if not rest:
            return table
        ppr = [s.correction_time for s, _ in rest]
        over = [s.overrun * 1e3 for s, _ in rest]
        return table + (f"\n\nSlowest {top} of {len(pairs)} slips shown; the other {len(rest)}: "
                        f"overrun {min(over):.1f}-{max(over):.1f} um, PPR correction "
                        f"{fmt(min(ppr))}-{fmt(max(ppr))} s.")

    def to_json(self) -> dict[str, Any]:
        """Every slip and the ratio."""
        return {"slips": [s.__dict__ for s in self.slips],
                "pid_correction_times_s": list(self.pid_correction_times), "pid_over_ppr": self.ratio}


def slip_study(plant: Plant, runs: Sequence[SimulationResult], controller: PPR | None = None,
               pid: PID | None = None, duration: float = 4.0) -> SlipStudy:
    """Find the slips of PPR ``runs`` and time the PID correcting the same errors."""
    controller = PPR.paper() if controller is None else controller
    pid = PID.paper() if pid is None else pid
    slips = [s for run in runs for s in find_slips(run, controller.target_tolerance)]
    resolution = plant.sensor.resolution or 1e-3
    times = []
    for s in slips:
        error = max(round(s.overrun / resolution), 1) * resolution * -np.sign(s.step)
        m = simulate(plant, pid, reference=error, duration=duration).step_metrics(controller.target_tolerance)
        times.append(m.settling_time)
    return SlipStudy(slips=tuple(slips), pid_correction_times=tuple(times))
