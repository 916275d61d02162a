"""Shared pieces of the paper's experiments: the step set, the run lengths, parallel runs."""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from typing import Callable, Iterable, Sequence, TypeVar

from ..controllers import Controller
from ..plant import Plant
from ..progress import track
from ..simulation import SimulationResult, simulate

T = TypeVar("T")
R = TypeVar("R")

#: The six pointing tasks of Figs. 14-15, mm.
STEPS: tuple[float, ...] = (0.05, 0.1, 0.2, -0.05, -0.1, -0.2)
#: One count of the paper's 1 um sensor, mm: the settling band of the pointing claims.
COUNT = 1e-3
#: Lengths of the step runs of the pointing claims, s: PPR's claim is about 0.5 s, PID's about
#: 1.5-2 s; the runs go on well past both so that "settled for good" means something.
PPR_DURATION, PID_DURATION = 2.0, 3.5


def parallel_map(function: Callable[[T], R], items: Iterable[T], threads: int | None = None) -> list[R]:
    """``[function(x) for x in items]`` on a thread pool, in order.

    ``ppr.simulate`` releases the GIL, so the runs use every core; results keep the order
    of ``items``, so the outcome does not depend on the number of threads. Each item done is
    a sub-step of the running report section (:func:`ppr.progress.track`).
    """
    items = list(items)
    workers = threads or min(len(items), os.cpu_count() or 1) or 1
    if workers == 1:
        return list(track(map(function, items), len(items)))
    with ThreadPoolExecutor(max_workers=workers) as pool:
        return list(track(pool.map(function, items), len(items)))


def step_runs(plant: Plant, controller: Controller, steps: Sequence[float] = STEPS,
              duration: float = 2.0, **options: object) -> list[SimulationResult]:
    """One closed-loop run per step (mm), from rest at 0, in parallel."""
    return parallel_map(
        lambda step: simulate(plant, controller, reference=step, duration=duration, **options),
        steps,
    )
