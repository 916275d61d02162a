"""``ppr.calibrate``: fit friction (or any plant) parameters to simulated targets.

The optimiser is SciPy's differential evolution (Storn & Price 1997): derivative-free and
global, which the objective needs (the claims count discrete events, the PID responses are
chaotic in the parameters, so the cost is piecewise constant with jumps and has no useful
gradient); box bounds are native; with ``updating="deferred"`` a whole generation is
evaluated as one batch, here on a thread pool (the simulations release the GIL), and the
result does not depend on the number of threads; it is reproducible from ``seed``. CMA-ES
(pycma) is the usual alternative for smooth continuous problems, but it would be a further
dependency and its step-size adaptation gains nothing on a piecewise-constant cost.

Every evaluation simulates the experiments the targets need (:mod:`.evidence`; the step
responses through the Monte Carlo engine) once for the candidate parameters.
"""

from __future__ import annotations

import itertools
import math
import os
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from ..controllers import PID
from ..errors import InvalidParameter, SimulationDiverged
from ..monte_carlo import paths as _paths
from ..monte_carlo.sweep import MonteCarlo
from ..plant import Plant
from . import targets as _targets
from .parameter_neighbourhood import neighbourhood, with_values
from .evidence import gather
from .targets import CLAIM_TARGETS, Target

__all__ = ["calibrate", "CalibrationResult", "TargetResidual", "evaluate_targets"]

#: Cost of a candidate the parameter objects reject (e.g. T_c above T_s).
INVALID_COST = 1e12
#: Seed of the neighbourhood of a robust fit (common to all candidates).
NEIGHBOUR_SEED = 7


@dataclass(frozen=True)
class TargetResidual:
    """One target at the calibrated parameters: simulated ``value`` (in ``unit``), its
    ``residual`` and whether it is ``met``."""

    name: str
    wanted: str
    unit: str
    value: float
    residual: float
    met: bool


@dataclass(frozen=True)
class CalibrationResult:
    """What :func:`calibrate` found.

    Attributes
    ----------
    parameters : dict
        Path -> calibrated value, in the unit of the field.
    plant : Plant
        The plant with those values.
    cost : float
        Weighted sum of squared residuals there.
    residuals : tuple of TargetResidual
    evaluations, generations : int
    seconds : float
    message : str
        The optimiser's stopping reason.
    history : numpy.ndarray
        Every simulation of the search (rows: a candidate, or one of its neighbours in a
        robust fit; columns: the targets' simulated values), sorted (the order of a parallel
        search is not reproducible, the set is).
    """

    parameters: dict[str, float]
    plant: Plant = field(repr=False)
    cost: float
    residuals: tuple[TargetResidual, ...]
    evaluations: int
    generations: int
    seconds: float
    message: str
    history: np.ndarray = field(repr=False, default_factory=lambda: np.empty((0, 0)))

    def table(self) -> str:
        """The calibrated parameters and the residuals as markdown tables, every value with
        its unit (a residual is in tolerances of its target; "n/a" where a value could not
        be measured)."""
        from ..formatting import markdown_table

        def with_unit(value: float, unit: str) -> str:
            return "n/a" if not math.isfinite(value) else f"{value:.4g} {unit}".rstrip()

        parameters = [(p, f"{v:.6g}", _paths.unit(p) or "?") for p, v in self.parameters.items()]
        rows = [(r.name, r.wanted, with_unit(r.value, r.unit), with_unit(r.residual, ""),
                 "yes" if r.met else "**no**") for r in self.residuals]
        return (markdown_table(["parameter", "value", "unit"], parameters) + "\n\n"
                + markdown_table(["target", "wanted", "simulated", "residual [tolerances]", "met"], rows))

    def met_together(self, targets: Sequence[Target] = CLAIM_TARGETS) -> dict[str, Any]:
        """Which targets the search ever met at once: over every simulated parameter set of
        the search, the most met together, the most frequent combinations met, and the pairs
        never met together (evidence of a conflict within the searched box)."""
        met = np.array([[t.met(x) for t, x in zip(targets, row)] for row in self.history], dtype=bool)
        names = [getattr(t.quantity, "claim", t.name) for t in targets]
        combos: dict[str, int] = {}
        for row in met:
            key = "+".join(n for n, m in zip(names, row) if m) or "none"
            combos[key] = combos.get(key, 0) + 1
        never = [f"{a}+{b}" for i, a in enumerate(names) for j, b in enumerate(names)
                 if i < j and met.size and not np.any(met[:, i] & met[:, j])]
        return {"simulations": int(len(met)), "most_met_at_once": int(met.sum(axis=1).max()) if met.size else 0,
                "met_alone_ever": {n: bool(met[:, i].any()) for i, n in enumerate(names)} if met.size else {},
                "top_combinations": dict(sorted(combos.items(), key=lambda kv: (-kv[1], kv[0]))[:8]),
                "pairs_never_met_together": never}

    def to_json(self) -> dict[str, Any]:
        return {"parameters": self.parameters, "cost": self.cost, "evaluations": self.evaluations,
                "generations": self.generations, "seconds": self.seconds, "message": self.message,
                "residuals": [{"name": r.name, "wanted": r.wanted, "unit": r.unit,
                               "value": r.value if math.isfinite(r.value) else None,
                               "residual": r.residual if math.isfinite(r.residual) else None,
                               "met": r.met} for r in self.residuals]}


def evaluate_targets(plant: Plant, targets: Sequence[Target] = CLAIM_TARGETS,
                     substep: float = 10e-6) -> list[TargetResidual]:
    """Simulate what ``targets`` need on ``plant`` and return every target's residual."""
    ev = gather(plant, _targets.needs(targets), substep)
    return [TargetResidual(t.name, t.wanted(), t.quantity.unit, x, r, t.met(x))
            for t, (x, r) in zip(targets, _targets.residuals(targets, ev))]


def _check_parameters(plant: Plant, parameters: Mapping[str, Sequence[float]]) -> list[tuple[str, float, float]]:
    if not parameters:
        raise InvalidParameter("invalid parameter parameters = {}: name at least one path to fit",
                               "parameters", "{}", "a non-empty mapping of plant paths to (low, high)")
    valid = set(MonteCarlo(plant, PID.paper()).paths())
    out = []
    for path, bounds in parameters.items():
        if path not in valid or not path.startswith("plant."):
            raise InvalidParameter(f"invalid parameter path {path!r}: must be one of the plant's paths "
                                   f"({', '.join(sorted(p for p in valid if p.startswith('plant.')))})",
                                   path, repr(path), "a plant.* path of MonteCarlo.paths()")
        try:
            low, high = (float(b) for b in bounds)
        except (TypeError, ValueError):
            raise InvalidParameter(f"invalid parameter parameters[{path!r}] = {bounds!r}: must be (low, high)",
                                   path, repr(bounds), "a pair (low, high) of finite numbers") from None
        if not (math.isfinite(low) and math.isfinite(high) and low < high):
            raise InvalidParameter(f"invalid parameter parameters[{path!r}] = {bounds!r}: must be finite with low < high",
                                   path, repr(bounds), "finite numbers with low < high")
        out.append((path, low, high))
    return out


def calibrate(plant: Plant, parameters: Mapping[str, Sequence[float]],
              targets: Sequence[Target] = CLAIM_TARGETS, *, substep: float = 10e-6, seed: int = 0,
              maxiter: int = 20, popsize: int = 8, tol: float = 1e-3, threads: int | None = None,
              x0: Mapping[str, float] | None = None, neighbours: int = 0, spread: float = 0.05,
              neighbour_substeps: Sequence[float] = (10e-6, 5e-6),
              progress: Callable[[int, float], None] | None = None) -> CalibrationResult:
    """Fit ``parameters`` of ``plant`` to ``targets`` by differential evolution.

    Parameters
    ----------
    plant : Plant
        The base plant; only the fitted paths change.
    parameters : mapping of str to (low, high)
        Dotted plant paths (``"plant.friction.static_forward"``, see
        :meth:`ppr.MonteCarlo.paths`) and their search bounds, in the unit of the field.
    targets : sequence of Target
        What to fit; default :data:`ppr.fidelity.CLAIM_TARGETS`, the paper's seven claims.
    substep : float
        Integrator sub-step of the evaluations, s.
    seed : int
        Seed of the optimiser (the simulations are deterministic).
    maxiter, popsize, tol : int, int, float
        Differential evolution's generations, population per parameter and relative
        convergence tolerance (``scipy.optimize.differential_evolution``).
    threads : int, optional
        Candidates simulated at once (default: all cores). Does not change the result.
    x0 : mapping, optional
        A starting guess (path -> value, clipped into the bounds) put into the initial
        population.
    neighbours, spread, neighbour_substeps : int, float, sequence of float
        With ``neighbours`` > 0 the cost of a candidate is the mean cost over that many
        neighbours (every friction parameter scaled by a factor in ``1 +- spread``, the same
        factors for every candidate: :func:`ppr.fidelity.neighbourhood`), simulated with the
        sub-steps ``neighbour_substeps`` in turn: a robust fit, for targets scored by pass
        rates (:func:`ppr.fidelity.robust_claims`); ``neighbours`` times the cost. 0 (default):
        the candidate itself at ``substep``.
    progress : callable, optional
        ``f(generation, best_cost)`` after each generation.

    Returns
    -------
    CalibrationResult

    Raises
    ------
    InvalidParameter
        An unknown path, bad bounds, or a bad target, before any simulation.
    ImportError
        Without SciPy (``pip install 'ppr[calibrate]'``).
    """
    try:
        from scipy.optimize import differential_evolution
    except ImportError as exc:
        raise ImportError("ppr.calibrate needs SciPy: pip install 'ppr[calibrate]'") from exc

    targets = tuple(targets)
    if not targets or not all(isinstance(t, Target) for t in targets):
        raise InvalidParameter("invalid parameter targets: must be a non-empty sequence of ppr.fidelity.Target",
                               "targets", repr(targets), "Target objects")
    fitted = _check_parameters(plant, parameters)
    names = [p for p, _, _ in fitted]
    bounds = [(lo, hi) for _, lo, hi in fitted]
    need = _targets.needs(targets)
    counter = itertools.count(1)

    def cost(x: np.ndarray) -> float:
        next(counter)
        try:
            candidate = with_values(plant, dict(zip(names, map(float, x))))
        except InvalidParameter:
            return INVALID_COST
        if neighbours == 0:
            return single(candidate, substep)
        hood = neighbourhood(candidate, neighbours, spread, NEIGHBOUR_SEED)
        hs = tuple(neighbour_substeps)
        return float(np.mean([single(p, hs[k % len(hs)]) if p is not None else INVALID_COST
                              for k, (_, p) in enumerate(hood)]))

    history: list[tuple[float, ...]] = []

    def single(candidate: Plant, h: float) -> float:
        try:
            ev = gather(candidate, need, h)
        except SimulationDiverged:  # a point whose runs diverge meets no target
            return INVALID_COST
        values = _targets.residuals(targets, ev)
        history.append(tuple(x for x, _ in values))
        return _targets.cost(targets, values)

    generation = 0

    def callback(xk: np.ndarray, convergence: float = 0.0) -> None:
        nonlocal generation
        generation += 1
        if progress is not None:
            progress(generation, cost_of.get(tuple(xk), math.nan))

    cost_of: dict[tuple[float, ...], float] = {}

    def remembered(x: np.ndarray) -> float:
        c = cost(x)
        cost_of[tuple(x)] = c
        return c

    init: Any = "latinhypercube"
    if x0 is not None:
        rng = np.random.default_rng(seed)
        n = max(5, popsize * len(names))
        pop = np.column_stack([rng.uniform(lo, hi, n) for lo, hi in bounds])
        pop[0] = [min(max(float(x0[p]), lo), hi) for p, (lo, hi) in zip(names, bounds)]
        init = pop
    start = time.perf_counter()
    workers = threads or os.cpu_count() or 1
    with ThreadPoolExecutor(max_workers=workers) as pool:
        res = differential_evolution(remembered, bounds, seed=seed, maxiter=maxiter, popsize=popsize,
                                     tol=tol, init=init, polish=False, updating="deferred",
                                     workers=pool.map, callback=callback)
    best = dict(zip(names, map(float, res.x)))
    fitted_plant = with_values(plant, best)
    rows = tuple(evaluate_targets(fitted_plant, targets, substep))
    evaluations = next(counter) - 1
    return CalibrationResult(best, fitted_plant, float(res.fun), rows, evaluations, generation,
                             time.perf_counter() - start, str(res.message),
                             np.array(sorted(history), dtype=float).reshape(-1, len(targets)))
