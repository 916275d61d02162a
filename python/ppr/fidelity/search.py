"""``ppr.fidelity.search``: the friction that keeps Table 1 and holds the most claims C1-C7.

Table 1's printed friction values are fixed: the levels ``T_c`` 0.20 / 0.41 and ``T_s``
0.44 / 0.67 N m, and ``K_s`` 72 / 79 N m/rad. Only what the paper did not measure moves: the
Stribeck velocity and shape, the friction lag (the GMS attraction ``C``), the bristle damping,
the GMS element count, law and spread, and the asperity spread (the model GMS, which has no
position variation or dwell).

What "``K_s`` kept" means for a multi-element contact
-----------------------------------------------------
Table 1's ``K_s`` is one number; a GMS contact has a concave virgin presliding curve, so it has
an initial stiffness (all elements stuck) and a secant stiffness ``T_s / delta_N`` up to the
break-away of its last element (the presliding range of Eq. 24 is ``T_s / K_s``). One of them
can be Table 1's ``K_s``, not both. The search treats this as a free choice, the categorical
``stiffness_kept``:

* ``"initial"``: the initial stiffness is ``K_s`` (equal-stiffness law: the field
  ``stiffness_* = K_s``; equal-force law: the field is ``K_s / H_N``); the break-away then
  comes later than 3.9 / 5.4 um;
* ``"breakaway"``: the virgin curve reaches ``T_s`` at Eq. 24's ``T_s / K_s`` = 3.9 / 5.4 um
  at the table (equal-force law: the field ``stiffness_* = K_s``; equal-stiffness law: the
  field is ``K_s N / sum_i (i/N)**p``, GMS-A's construction); the initial stiffness is higher.

(:func:`ppr.presets.gms_keeps_table1`). Every candidate is checked (:func:`keeps_table1`): levels
exactly Table 1's, and its initial or its break-away stiffness Table 1's ``K_s`` on both sides.

Objective and tables
--------------------
A candidate with an asperity spread ``a > 0`` or a ``texture`` is a stochastic table: it is
simulated as ``tables`` tables, the GMS ``seed`` and its position field's ``seed`` = 0 ..
``tables - 1``; otherwise it is one deterministic table. With ``draws`` > 0 it is instead simulated on the first ``draws`` draws
of the robust scoring (neighbourhood point ``k`` on its first table), so the search aims at
pass rates, not at one lucky nominal run. Every table or draw is one evaluation of the budget
(one :func:`gather` of all four experiments and :func:`evaluate` of the seven claims). A
candidate *holds* a claim when it holds on at least ``share`` of its evaluations (default
all); its score is, first, the number of claims it holds
(more is better), then the sum over the claims of the mean margin over its tables (less is
better), then its index (earlier first).

Algorithm
---------
Screening, then local refinement, all in the unit cube of the space (:class:`Real`,
:class:`Integer`, :class:`Choice`, in :mod:`ppr.fidelity.search_space`):

* round 0: the ``starts`` (given points), then a scrambled Sobol sequence (seed ``seed``)
  until ``screen`` evaluations are planned;
* round ``r`` >= 1: the ``keep`` best candidates so far each get ``children`` children:
  every real and integer coordinate moved by a normal step of standard deviation
  ``step * shrink**(r - 1)`` (at least ``min_step``), reflected into the cube, every choice
  switched to another option with probability ``switch``; the random stream is
  ``numpy.random.default_rng([seed, r])``;
* rounds go on until the next candidate's tables would exceed ``budget``.

A round is submitted whole to the executor and scored in candidate order once all of it is
back, so the history does not depend on the number of workers or the order in which they
finish. The jobs are the module-level :func:`evaluate_table` on a picklable plant: any
``concurrent.futures`` executor runs them (a process pool, or
``dask.distributed.Client(...).get_executor()``).

A ``checkpoint`` file holds every evaluation done (written atomically after each round, every
``checkpoint_every`` seconds within one, and on Ctrl-C); a search started again with the same
settings (the budget may differ) takes the recorded evaluations instead of simulating them.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
import os
import time
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ThreadPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from ..errors import InvalidParameter, SimulationDiverged
from ..files import atomic_write
from ..friction import GMS
from ..plant import Plant
from ..presets import (FREE, LEVELS, breakaway_stiffness, initial_stiffness, keeps_table1,
                       gms_keeps_table1)
from .claims import CLAIMS, evaluate
from .evidence import EXPERIMENTS, gather
from .parameter_neighbourhood import SEED as ROBUST_SEED
from .parameter_neighbourhood import neighbourhood
from .robust import stochastic, table_seeds, with_table
from .search_space import (EQUAL_FORCE_STUDY, GMS_A, Choice, Dimension, Integer, Real, round3_linear_space,
                           round3_linear_starts, round3_single_space, round3_single_starts, round3_space,
                           round3_starts, table1_space)

__all__ = ["search", "SearchResult", "Candidate", "Evaluation", "Real", "Integer", "Choice",
           "table1_space", "round3_space", "round3_starts", "round3_single_space",
           "round3_single_starts", "round3_linear_space", "round3_linear_starts", "gms_keeps_table1", "keeps_table1",
           "initial_stiffness", "breakaway_stiffness", "conflicts", "evaluate_table", "GMS_A", "EQUAL_FORCE_STUDY", "FREE", "LEVELS"]

_IDS = tuple(c.id for c in CLAIMS)


# --------------------------------------------------------------------------- Table 1 kept

# --------------------------------------------------------------------------- one table

def evaluate_table(plant: Plant, substep: float) -> dict[str, Any]:
    """Simulate every experiment on ``plant`` and decide the seven claims: ``holds``,
    ``margins``, ``numbers`` (lists in claim order; a diverged run fails every claim with
    infinite margins, ``diverged`` True). Module level, so process pools and Dask can run it."""
    try:
        result = evaluate(gather(plant, EXPERIMENTS, substep))
    except SimulationDiverged:
        n = len(_IDS)
        return {"holds": [False] * n, "margins": [math.inf] * n, "numbers": [math.nan] * n,
                "diverged": True}
    return {"holds": [bool(result[i].holds) for i in _IDS],
            "margins": [float(result[i].margin) for i in _IDS],
            "numbers": [float(result[i].number) for i in _IDS], "diverged": False}


# --------------------------------------------------------------------------- records

@dataclass(frozen=True)
class Evaluation:
    """One simulated table: candidate index, table (GMS seed), the claims' ``holds``,
    ``margins`` and ``numbers`` in the order of :data:`ppr.fidelity.CLAIMS`."""

    candidate: int
    table: int
    holds: tuple[bool, ...]
    margins: tuple[float, ...]
    numbers: tuple[float, ...]
    diverged: bool = False

    def to_json(self) -> dict[str, Any]:
        return {"candidate": self.candidate, "table": self.table, "holds": list(self.holds),
                "margins": [_num(m) for m in self.margins], "numbers": [_num(x) for x in self.numbers],
                "diverged": self.diverged}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> Evaluation:
        return cls(int(d["candidate"]), int(d["table"]), tuple(bool(h) for h in d["holds"]),
                   tuple(math.inf if m is None else float(m) for m in d["margins"]),
                   tuple(math.nan if x is None else float(x) for x in d["numbers"]), bool(d["diverged"]))


def _num(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


@dataclass(frozen=True)
class Candidate:
    """One point of the search: its ``index``, ``round``, ``parameters`` (the space's names),
    its tables' evaluations, the claims it ``held`` (on every table), their ``count`` and the
    sum of mean margins ``margin``."""

    index: int
    round: int
    parameters: dict[str, Any]
    evaluations: tuple[Evaluation, ...] = field(repr=False)
    #: The share of its evaluations on which a claim must hold to count as held (1: all).
    share: float = 1.0

    @property
    def held(self) -> tuple[bool, ...]:
        return tuple(rate >= self.share - 1e-12 for rate in self.pass_rates)

    @property
    def count(self) -> int:
        return sum(self.held)

    @property
    def margin(self) -> float:
        return float(sum(np.mean([e.margins[k] for e in self.evaluations]) for k in range(len(_IDS))))

    @property
    def pass_rates(self) -> tuple[float, ...]:
        """Per claim, the fraction of its tables where it holds."""
        return tuple(float(np.mean([e.holds[k] for e in self.evaluations])) for k in range(len(_IDS)))

    def key(self) -> tuple[float, float, int]:
        return (-self.count, self.margin, self.index)

    def friction(self) -> GMS:
        return gms_keeps_table1(**self.parameters)

    def to_json(self) -> dict[str, Any]:
        return {"index": self.index, "round": self.round, "parameters": self.parameters,
                "tables": len(self.evaluations), "held": [i for i, h in zip(_IDS, self.held) if h],
                "count": self.count, "margin": _num(self.margin),
                "pass_rates": dict(zip(_IDS, self.pass_rates))}


def conflicts(holds: np.ndarray, ids: Sequence[str] = _IDS, triples: bool = True) -> dict[str, Any]:
    """What ``holds`` (rows: simulations, columns: claims ``ids``) says about claims met
    together: per claim how often it was met, per pair (and triple) how often both (all) were,
    the pairs (triples) never met together in the ``simulations`` rows (a triple only when each
    of its pairs was met together somewhere), the most met at once and the commonest
    combinations."""
    h = np.asarray(holds, dtype=bool).reshape(-1, len(ids))
    n = int(len(h))
    met = {i: int(h[:, k].sum()) for k, i in enumerate(ids)}
    pairs = []
    for a, b in itertools.combinations(range(len(ids)), 2):
        pairs.append({"claims": [ids[a], ids[b]], "met": [met[ids[a]], met[ids[b]]],
                      "both": int((h[:, a] & h[:, b]).sum())})
    never = [p["claims"] for p in pairs if p["both"] == 0]
    out: dict[str, Any] = {"simulations": n, "met": met, "pairs": pairs, "pairs_never_met_together": never,
                           "most_met_at_once": int(h.sum(axis=1).max()) if n else 0}
    if triples:
        both = {tuple(p["claims"]): p["both"] for p in pairs}
        out["triples_never_met_together"] = [
            [ids[a], ids[b], ids[c]] for a, b, c in itertools.combinations(range(len(ids)), 3)
            if not (h[:, a] & h[:, b] & h[:, c]).any()
            and all(both[(ids[x], ids[y])] > 0 for x, y in ((a, b), (a, c), (b, c)))]
    combos: dict[str, int] = {}
    for row in h:
        key = "+".join(i for i, m in zip(ids, row) if m) or "none"
        combos[key] = combos.get(key, 0) + 1
    out["combinations"] = dict(sorted(combos.items(), key=lambda kv: (-kv[1], kv[0]))[:12])
    return out


@dataclass(frozen=True)
class SearchResult:
    """What :func:`search` did: every candidate (with its tables' evaluations) in index order,
    the ``budget``, the ``evaluations`` made (tables simulated or taken from the checkpoint),
    ``seconds`` of wall time (this session; ``resumed`` evaluations came from the checkpoint)
    and the ``settings``."""

    candidates: tuple[Candidate, ...]
    budget: int
    seconds: float
    settings: dict[str, Any]
    resumed: int = 0
    rounds: int = 0

    @property
    def evaluations(self) -> int:
        return sum(len(c.evaluations) for c in self.candidates)

    @property
    def rate(self) -> float:
        """Evaluations simulated per second of wall time (this session)."""
        done = self.evaluations - self.resumed
        return done / self.seconds if self.seconds > 0 else math.nan

    def best(self, n: int = 1) -> list[Candidate]:
        return sorted(self.candidates, key=Candidate.key)[:n]

    def history(self) -> list[Evaluation]:
        return [e for c in self.candidates for e in c.evaluations]

    def conflicts(self, per: str = "simulation") -> dict[str, Any]:
        """:func:`conflicts` over every simulated table (``per="simulation"``) or every
        candidate's claims held on all its tables (``per="candidate"``)."""
        if per == "simulation":
            rows = [e.holds for e in self.history()]
        elif per == "candidate":
            rows = [c.held for c in self.candidates]
        else:
            raise InvalidParameter(f"invalid parameter per = {per!r}: must be 'simulation' or 'candidate'",
                                   "per", repr(per), "simulation, candidate")
        return conflicts(np.array(rows, dtype=bool).reshape(-1, len(_IDS)))

    def to_json(self, best: int = 10, history: bool = True) -> dict[str, Any]:
        out = {"claims": list(_IDS), "budget": self.budget, "evaluations": self.evaluations,
               "candidates": len(self.candidates), "rounds": self.rounds, "seconds": self.seconds,
               "resumed_evaluations": self.resumed, "evaluations_per_second": _num(self.rate),
               "settings": self.settings, "best": [c.to_json() for c in self.best(best)],
               "most_claims_held": max((c.count for c in self.candidates), default=0),
               "conflicts_per_simulation": self.conflicts("simulation"),
               "conflicts_per_candidate": self.conflicts("candidate")}
        if history:
            out["history"] = [{**c.to_json(), "evaluations": [e.to_json() for e in c.evaluations]}
                              for c in self.candidates]
        return out


# --------------------------------------------------------------------------- the search

def _check_space(space: Sequence[Dimension]) -> tuple[Dimension, ...]:
    space = tuple(space)
    if not space:
        raise InvalidParameter("invalid parameter space = (): name at least one free parameter",
                               "space", "()", ", ".join(FREE))
    names = [d.name for d in space]
    for d in space:
        if not isinstance(d, (Real, Integer, Choice)):
            raise InvalidParameter(f"invalid parameter space: {d!r} is not a Real, Integer or Choice",
                                   "space", repr(d), "Real, Integer, Choice")
        if d.name not in FREE:
            raise InvalidParameter(f"invalid parameter {d.name}: not free (Table 1's values are fixed); "
                                   f"free are {', '.join(FREE)}", d.name, repr(d), ", ".join(FREE))
        d.check()
    if len(set(names)) != len(names):
        raise InvalidParameter(f"invalid parameter space: repeated names {names}", "space", repr(names),
                               "distinct names")
    return space


def _positive_int(name: str, value: Any, low: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
        raise InvalidParameter(f"invalid parameter {name} = {value!r}: must be an integer >= {low}",
                               name, repr(value), f"integers >= {low}")
    return int(value)


def _reflect(u: np.ndarray) -> np.ndarray:
    u = np.mod(u, 2.0)
    u = np.where(u > 1.0, 2.0 - u, u)
    return np.clip(u, 0.0, 1.0 - 1e-12)


class _Checkpoint:
    def __init__(self, path: str | os.PathLike[str] | None, fingerprint: str) -> None:
        self.path = None if path is None else Path(path)
        self.fingerprint = fingerprint
        self.done: dict[tuple[int, int], Evaluation] = {}
        self.written = time.monotonic()
        if self.path is not None and self.path.exists():
            data = json.loads(self.path.read_text())
            if data.get("fingerprint") != fingerprint:
                raise InvalidParameter(f"invalid parameter checkpoint = {str(self.path)!r}: written by a search "
                                       "with other settings (space, seed, starts, screen, rounds, tables, "
                                       "substep)", "checkpoint", repr(str(self.path)),
                                       "a checkpoint of the same search, or a new path")
            for d in data["evaluations"]:
                e = Evaluation.from_json(d)
                self.done[(e.candidate, e.table)] = e
        self.resumed = len(self.done)

    def write(self, settings: Mapping[str, Any]) -> None:
        if self.path is None:
            return
        data = {"fingerprint": self.fingerprint, "settings": settings,
                "evaluations": [e.to_json() for _, e in sorted(self.done.items())]}
        atomic_write(self.path, (json.dumps(data) + "\n").encode())
        self.written = time.monotonic()


def search(space: Sequence[Dimension] | None = None, *, budget: int, seed: int = 0,
           starts: Sequence[Mapping[str, Any]] = (), screen: int | None = None, keep: int = 8,
           children: int = 8, step: float = 0.15, shrink: float = 0.8, min_step: float = 0.02,
           switch: float = 0.15, tables: int = 3, substep: float = 10e-6, base: Plant | None = None,
           fixed: Mapping[str, Any] | None = None, executor: Executor | None = None, workers: int = 2,
           checkpoint: str | os.PathLike[str] | None = None, checkpoint_every: float = 60.0,
           draws: int = 0, spread: float = 0.05, share: float = 1.0,
           progress: Callable[[str], None] | None = None) -> SearchResult:
    """Search ``space`` for the Table 1 GMS friction holding the most claims C1-C7.

    Parameters
    ----------
    space : sequence of Real, Integer, Choice
        The free parameters (names of :data:`FREE`); default :func:`table1_space`.
    budget : int
        Evaluations (simulated tables) at most.
    seed : int
        Seed of the Sobol screening and the refinement's random steps.
    starts : sequence of mapping
        Points (name -> value, every name of ``space``) evaluated first.
    screen : int, optional
        Evaluations planned for round 0 (default: half the budget).
    keep, children, step, shrink, min_step, switch
        The refinement (module docstring).
    tables : int
        Tables (asperity seeds 0 .. tables-1) of a candidate with an asperity spread.
    substep : float
        Integrator sub-step, s.
    base : Plant, optional
        The plant whose friction is replaced (default :meth:`ppr.Plant.paper`).
    fixed : mapping, optional
        Free parameters held at a value outside the space (names of :data:`FREE`).
    executor : concurrent.futures.Executor, optional
        Runs the tables (:func:`evaluate_table`); default a thread pool of ``workers``.
    checkpoint : path, optional
        JSON file of the evaluations done, resumed from when it exists.
    draws, spread : int, float
        With ``draws`` > 0 a candidate is evaluated as ``draws`` draws of the robust
        scoring (:func:`ppr.fidelity.robust_claims`): draw ``k`` is its ``k``-th
        neighbourhood point (every friction parameter scaled by a factor in ``1 +- spread``,
        :func:`ppr.fidelity.neighbourhood`, seed 2004) on that point's first table
        (:func:`ppr.fidelity.robust.table_seeds`), whatever its asperity spread; the
        objective then targets pass rates over the neighbourhood, not one lucky run
        (``tables`` is unused). 0 (default): the nominal candidate on its ``tables``.
    share : float
        In (0, 1]: a claim counts as held by a candidate when it holds on at least this share
        of its evaluations (1, the default: on all of them).
    progress : callable, optional
        ``f(line)`` after each round.

    Raises
    ------
    InvalidParameter
        A parameter that is not free, bad bounds, a start outside the space, a bad budget,
        count or step, or a checkpoint of another search; before any simulation.
    """
    space = _check_space(table1_space() if space is None else space)
    budget = _positive_int("budget", budget)
    tables = _positive_int("tables", tables)
    keep = _positive_int("keep", keep)
    children = _positive_int("children", children)
    workers = _positive_int("workers", workers)
    draws = _positive_int("draws", draws, low=0)
    screen = budget // 2 if screen is None else _positive_int("screen", screen)
    for name, v, lo, hi in (("step", step, 0.0, 1.0), ("shrink", shrink, 0.0, 1.0),
                            ("min_step", min_step, 0.0, 1.0), ("switch", switch, 0.0, 1.0),
                            ("substep", substep, 0.0, 1e-3), ("spread", spread, 0.0, 0.99),
                            ("share", share, 0.0, 1.0)):
        if not (isinstance(v, (int, float)) and lo < v <= hi) and not (name == "switch" and v == 0.0):
            raise InvalidParameter(f"invalid parameter {name} = {v!r}: must be in ({lo:g}, {hi:g}]",
                                   name, repr(v), f"({lo:g}, {hi:g}]")
    fixed = dict(fixed or {})
    names = [d.name for d in space]
    bad = sorted((set(fixed) - set(FREE)) | (set(fixed) & set(names)))
    if bad:
        raise InvalidParameter(f"invalid parameter fixed[{bad[0]!r}]: must be a free parameter outside the "
                               f"space ({', '.join(n for n in FREE if n not in names)})", bad[0],
                               repr(fixed[bad[0]]), ", ".join(n for n in FREE if n not in names))
    base = Plant.paper() if base is None else base
    start_units = []
    for k, s in enumerate(starts):
        if set(s) != set(names):
            raise InvalidParameter(f"invalid parameter starts[{k}] = {dict(s)!r}: must give exactly the "
                                   f"space's names {names}", f"starts[{k}]", repr(dict(s)),
                                   f"values of {names}")
        start_units.append(np.array([d.unit(s[d.name]) for d in space]))
    gms_keeps_table1(**fixed, **{d.name: d.value(0.5) for d in space})  # fixed values valid

    settings = {"space": [dataclasses.asdict(d) | {"kind": type(d).__name__} for d in space],
                "seed": seed, "starts": [dict(s) for s in starts], "screen": screen, "keep": keep,
                "children": children, "step": step, "shrink": shrink, "min_step": min_step,
                "switch": switch, "tables": tables, "substep_s": substep, "fixed": fixed,
                "base_plant": repr(dataclasses.replace(base, friction=None)),
                "draws": draws, "spread": spread, "share": share,
                "table_rule": ("a claim is held by a candidate when it holds on every one of its tables"
                               if share == 1.0 else
                               f"a claim is held by a candidate when it holds on {share:g} of its evaluations"),
                "objective": "claims held (more first), then the sum of mean margins (less first)"}
    fingerprint = hashlib.sha256(json.dumps(settings, sort_keys=True, default=str).encode()).hexdigest()
    store = _Checkpoint(checkpoint, fingerprint)

    own = executor is None
    pool = ThreadPoolExecutor(max_workers=workers) if own else executor
    assert pool is not None
    start_time = time.perf_counter()
    candidates: list[Candidate] = []
    planned = 0
    rounds = 0

    def params_of(u: np.ndarray) -> dict[str, Any]:
        return {d.name: d.value(float(x)) for d, x in zip(space, u)}

    def plant_of(p: Mapping[str, Any]) -> Plant:
        return dataclasses.replace(base, friction=gms_keeps_table1(**fixed, **p))

    def tables_of(p: Mapping[str, Any]) -> int:
        if draws:
            return draws
        return tables if stochastic(plant_of(p)) else 1

    def plants_of(p: Mapping[str, Any], n: int) -> list[Plant | None]:
        plant = plant_of(p)
        if not draws:  # nominal table t: the asperity and the field seeds t
            return [with_table(plant, (t, t)) for t in range(n)]
        hood = neighbourhood(plant, n, spread, ROBUST_SEED)
        return [None if q is None else with_table(q, table_seeds(k, 1, ROBUST_SEED)[0])
                for k, (_, q) in enumerate(hood)]

    def run_round(points: list[tuple[np.ndarray, dict[str, Any]]], r: int) -> None:
        nonlocal planned
        batch = []
        for u, p in points:
            n = tables_of(p)
            if planned + n > budget:
                break
            batch.append((len(candidates) + len(batch), p, n))
            planned += n
        jobs: dict[Future[dict[str, Any]], tuple[int, int]] = {}
        try:
            for index, p, n in batch:
                for t, plant in enumerate(plants_of(p, n)):
                    if (index, t) in store.done:
                        continue
                    if plant is None:  # a neighbour the parameter types reject fails every claim
                        k = len(_IDS)
                        store.done[(index, t)] = Evaluation(index, t, (False,) * k, (math.inf,) * k,
                                                            (math.nan,) * k, True)
                        continue
                    jobs[pool.submit(evaluate_table, plant, substep)] = (index, t)
            pending = set(jobs)
            while pending:
                finished, pending = wait(pending, timeout=checkpoint_every, return_when=FIRST_COMPLETED)
                for f in finished:
                    index, t = jobs[f]
                    d = f.result()
                    store.done[(index, t)] = Evaluation(index, t, tuple(d["holds"]), tuple(d["margins"]),
                                                        tuple(d["numbers"]), bool(d["diverged"]))
                if time.monotonic() - store.written > checkpoint_every:
                    store.write(settings)
        except BaseException:
            for f in jobs:
                f.cancel()
            store.write(settings)
            raise
        store.write(settings)
        for index, p, n in batch:
            candidates.append(Candidate(index, r, p, tuple(store.done[(index, t)] for t in range(n)),
                                        share))
        if progress is not None and batch:
            b = min(candidates, key=Candidate.key)
            progress(f"round {r}: {len(batch)} candidates, {planned} of {budget} evaluations, "
                     f"{time.perf_counter() - start_time:.0f} s; best #{b.index} holds {b.count} "
                     f"({', '.join(i for i, h in zip(_IDS, b.held) if h)}), margin {b.margin:.3g}")

    try:
        from scipy.stats import qmc

        # round 0: the starts, then Sobol points until `screen` evaluations are planned
        sobol = qmc.Sobol(len(space), scramble=True, seed=seed)
        points, want = [], 0
        for u, s in zip(start_units, starts):
            p = {n: s[n] for n in names}
            points.append((u, p))
            want += tables_of(p)
        while want < min(screen, budget):
            u = sobol.random(1)[0]
            p = params_of(u)
            points.append((u, p))
            want += tables_of(p)
        unit_of = {}
        run_round(points, 0)
        for c, (u, _) in zip(candidates, points):
            unit_of[c.index] = u
        while planned < budget:
            rounds += 1
            rng = np.random.default_rng([seed, rounds])
            sigma = max(step * shrink ** (rounds - 1), min_step)
            parents = sorted(candidates, key=Candidate.key)[:keep]
            kids = []
            for parent in parents:
                for _ in range(children):
                    u = unit_of[parent.index].copy()
                    jump = rng.normal(0.0, sigma, len(space))
                    flip = rng.random(len(space))
                    other = rng.random(len(space))
                    for k, d in enumerate(space):
                        if isinstance(d, Choice):
                            if flip[k] < switch and len(d.options) > 1:
                                i = d.options.index(d.value(u[k]))
                                j = (i + 1 + int(other[k] * (len(d.options) - 1))) % len(d.options)
                                u[k] = (j + 0.5) / len(d.options)
                        else:
                            u[k] = jump[k] + u[k]
                    u = _reflect(u)
                    kids.append((u, params_of(u)))
            first = len(candidates)
            run_round(kids, rounds)
            for c, (u, _) in zip(candidates[first:], kids):
                unit_of[c.index] = u
            if len(candidates) == first:  # the next candidate does not fit the budget
                rounds -= 1
                break
    finally:
        if own:
            pool.shutdown(wait=True, cancel_futures=True)
    return SearchResult(tuple(candidates), budget, time.perf_counter() - start_time, settings,
                        resumed=min(store.resumed, sum(len(c.evaluations) for c in candidates)),
                        rounds=rounds)
