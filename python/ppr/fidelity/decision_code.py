"""What the claims' verdicts are computed by, as digests: the recording's staleness check
(:func:`ppr.fidelity.recording.stale`) compares them with the installed code.

Two digests, because each sees what the other cannot:

* :func:`code_digest` - the *code* that computes the evidence and decides the claims: the
  modules :mod:`ppr.fidelity.claims`, :mod:`ppr.fidelity.evidence`,
  :mod:`ppr.fidelity.robust` (the draws' grouping and the hold rule),
  :mod:`ppr.fidelity.parameter_neighbourhood` (the draws) and :mod:`ppr.experiments.common`
  (the step protocol) whole, the ppr functions they call in other modules (the presliding run
  and its friction peak, the pulses' positioning, the number formatting of the details), with
  the functions and constants those call in turn, and each claim's own ``decide`` and
  ``pooled`` as :data:`ppr.fidelity.claims.CLAIMS` holds them. It digests the syntax tree
  without docstrings, line numbers or comments, so an edit of the documentation does not make
  the recording stale and an edit of the computation does, whether or not it changes a
  threshold. It catches a change in the evidence (the protocol's code), which no fixed evidence
  can.
* :func:`decisions_digest` - each claim decided on fixed synthetic evidence (:data:`PROBES`:
  one meeting every threshold, one missing every one, one near C1's and C3's counts), number,
  verdict, margin and detail, and each population claim on the population of the probes. It
  catches what the code's text does not show: a threshold constant or a decision function
  replaced at run time (a monkeypatch, a setting read from elsewhere).

The simulator itself (:mod:`ppr.simulation`, :mod:`ppr.monte_carlo`, the Rust core) is
outside both: it computes the plant's response, not a claim; a plant's parameters are
digested by :func:`ppr.fidelity.recording.plant_fingerprint`.
"""

from __future__ import annotations

import ast
import hashlib
import inspect
import json
import textwrap
import types
from typing import Any, Iterator, Sequence

import numpy as np

from ..experiments import common
from . import claims, evidence, parameter_neighbourhood, robust
from .claims import ClaimSpec, ClaimValue
from .evidence import Evidence, Loading, StepRow

__all__ = ["CODE_MODULES", "PROBES", "code_digest", "decisions_digest", "called_functions", "text_tree"]

#: The modules digested whole.
CODE_MODULES: tuple[types.ModuleType, ...] = (claims, evidence, robust, parameter_neighbourhood, common)
#: Modules whose functions are the simulator, not a claim's computation: not followed.
_SIMULATOR = ("ppr.simulation", "ppr.monte_carlo", "ppr._core", "ppr.progress")


def _rows(settling: Sequence[float], overshoot: Sequence[float], overshoot_abs: Sequence[float],
          stuck: Sequence[float]) -> tuple[StepRow, ...]:
    return tuple(StepRow(s, t, o, a, k) for s, t, o, a, k in zip(common.STEPS, settling, overshoot, overshoot_abs, stuck))


#: Fixed synthetic evidence the claims are decided on (mm, s, %, N m): every claim holds on
#: the first, none on the second (each of its thresholds missed, so every margin term is
#: active), and the third sits near the counts (C1 with 4 of 6 within 0.5 s, C3 with 4 of 6
#: in its band, a step that never settles).
PROBES: tuple[Evidence, ...] = (
    Evidence(substep=10e-6,
             ppr=_rows([0.3] * 6, [0.5] * 6, [1e-3] * 6, [0.0] * 6),
             pid=_rows([1.5, 1.6, 1.8, 1.2, 2.0, 1.7], [12, 20, 30, 0, 15, 40],
                       [6e-3, 2e-2, 6e-2, 0.0, 1.5e-2, 8e-2], [0.4, 0.35, 0, 0, 0, 0]),
             loading=(Loading(1, 4e-3, 0.43, 0.44), Loading(-1, 5e-3, 0.66, 0.67)),
             pulses={1: np.array([2e-3, 3.5e-3]), -1: np.array([1.5e-3, 4e-3])}),
    Evidence(substep=10e-6,
             ppr=_rows([0.6, 0.7, 0.8, 0.9, 1.2, 1.5], [3.0] * 6, [2.5e-3] * 6, [0.0] * 6),
             pid=_rows([2.8, 2.9, 3.0, 3.1, 0.5, 0.4], [5, 70, 2, 80, 3, 1],
                       [2.5e-3, 7e-2, 4e-3, 8e-2, 3e-3, 2e-3], [0.2, 0.1, 0, 0, 0, 0]),
             loading=(Loading(1, 5e-3, 0.35, 0.44), Loading(-1, 4e-3, 0.55, 0.67)),
             pulses={1: np.array([6.5e-3, 6.8e-3]), -1: np.array([0.5e-3, 0.8e-3])}),
    Evidence(substep=10e-6,
             ppr=_rows([0.45, 0.5, 0.2, 0.3, 0.55, float("nan")], [0.5] * 6, [1.4e-3] * 6, [0.0] * 6),
             pid=_rows([1.0, 2.5, float("nan"), 1.9, 1.1, 2.4], [10, 60, 9, 61, 5, 30],
                       [5e-3, 6e-2, 4.5e-3, 6.1e-2, 2.5e-3, 6e-2], [0.3, 0.29, 0.31, 0, 0, 0]),
             loading=(Loading(1, 3.5e-3, 0.396, 0.44), Loading(-1, 6e-3, 0.603, 0.67)),
             pulses={1: np.array([1e-3, 2e-3]), -1: np.array([1e-3, 6e-3])}),
)


def _digest(value: Any) -> str:
    text = json.dumps(value, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _without_docstrings(tree: ast.AST) -> ast.AST:
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if (isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) and body
                and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant)
                and isinstance(body[0].value.value, str)):
            node.body = body[1:] or [ast.Pass()]
    return tree


def _shape(node: Any) -> Any:
    """A syntax tree as plain data: node types and their non-empty fields, without positions
    or contexts (the same text gives the same data on every Python >= 3.11)."""
    if isinstance(node, ast.AST):
        return [type(node).__name__, *((name, _shape(value)) for name, value in ast.iter_fields(node)
                                       if name not in ("ctx", "kind", "type_comment")
                                       and value is not None and value != [])]
    if isinstance(node, list):
        return [_shape(x) for x in node]
    return repr(node)


def text_tree(source: str) -> Any:
    """The syntax tree of Python ``source`` as plain data, without docstrings, comments,
    line numbers or contexts: what :func:`code_digest` digests."""
    return _shape(_without_docstrings(ast.parse(textwrap.dedent(source))))


def _source_tree(obj: Any) -> Any:
    """:func:`text_tree` of a module's or a function's source (its qualified name when it
    has no source, a built-in)."""
    try:
        source = inspect.getsource(obj)
    except (OSError, TypeError):
        return f"{getattr(obj, '__module__', '')}.{getattr(obj, '__qualname__', repr(obj))}"
    return text_tree(source)


def _names(code: types.CodeType) -> Iterator[str]:
    yield from code.co_names
    for c in code.co_consts:
        if isinstance(c, types.CodeType):
            yield from _names(c)


def _followed(obj: Any, digested: set[str]) -> bool:
    module = getattr(obj, "__module__", "") or ""
    return (inspect.isfunction(obj) and module.startswith("ppr.") and module not in digested
            and not module.startswith(_SIMULATOR))


def called_functions() -> list[types.FunctionType]:
    """The ppr functions outside :data:`CODE_MODULES` (and outside the simulator) that those
    modules reach: imported into them, and, in turn, called by those functions."""
    digested = {m.__name__ for m in CODE_MODULES}
    todo = [obj for m in CODE_MODULES for obj in vars(m).values() if _followed(obj, digested)]
    seen: dict[str, types.FunctionType] = {}
    while todo:
        f = todo.pop()
        key = f"{f.__module__}.{f.__qualname__}"
        if key in seen:
            continue
        seen[key] = f
        todo += [f.__globals__[n] for n in _names(f.__code__)
                 if n in f.__globals__ and _followed(f.__globals__[n], digested)]
    return [seen[k] for k in sorted(seen)]


def _constants(functions: Sequence[types.FunctionType]) -> dict[str, str]:
    """The module-level constants (numbers, text, tuples) the ``functions`` read."""
    out = {}
    for f in functions:
        for n in _names(f.__code__):
            value = f.__globals__.get(n)
            if isinstance(value, (bool, int, float, str, tuple)):
                out[f"{f.__module__}.{n}"] = repr(value)
    return out


def code_digest(claim_specs: Sequence[ClaimSpec] = claims.CLAIMS) -> str:
    """A short hash of the code that computes the evidence and decides ``claim_specs`` (the
    module's description): docstrings and comments aside, any edit of it changes the hash."""
    functions = called_functions()
    decisions = [(c.id, _source_tree(c.decide), None if c.pooled is None else _source_tree(c.pooled))
                 for c in claim_specs]
    return _digest({"modules": {m.__name__: _source_tree(m) for m in CODE_MODULES},
                    "called": {f"{f.__module__}.{f.__qualname__}": _source_tree(f) for f in functions},
                    "constants": _constants(functions), "decisions": decisions})


def _value(v: ClaimValue) -> list[Any]:
    return [repr(float(v.number)), bool(v.holds), repr(float(v.margin)), v.detail]


def decisions_digest(claim_specs: Sequence[ClaimSpec] = claims.CLAIMS) -> str:
    """A short hash of ``claim_specs`` decided on :data:`PROBES`: each claim on each probe,
    and each population claim on the probes as one population."""
    return _digest({c.id: {"decide": [_value(c.decide(ev)) for ev in PROBES],
                           "pooled": None if c.pooled is None else _value(c.pooled(PROBES))}
                    for c in claim_specs})
