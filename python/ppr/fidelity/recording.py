"""The recorded robust scores of every preset: make, read and check the recording.

Scoring every preset robustly (:func:`~ppr.fidelity.robust_claims`, 16 neighbours x 8
tables, one sub-step) takes minutes, so ppr ships the scores in ``ppr/data/fidelity_scores.json``
(written by ``python -m ppr.fidelity.rescore``) and the report reads them. The recording
holds, per preset name, everything the report prints (each claim's pass rate, number and
detail at the calibrated parameters, the claims holding, the mean pass rate), and, to tell
when it no longer describes the code, the ppr version and UTC date it was scored, the
neighbourhood used, and fingerprints: one of each preset's plant and one of the claim
definitions (statements, thresholds, the evidence's protocol constants and the hold rate).
:func:`stale` compares them with the installed code.
"""

from __future__ import annotations

import dataclasses
import datetime
import hashlib
import json
from importlib import resources
from typing import Any, Sequence

from .. import presets
from .._core import __version__
from ..plant import Plant
from ..progress import announce
from ..experiments import identification
from . import evidence
from .claims import CLAIMS
from .robust import HOLD_RATE, SEED, RobustClaims, evaluations, robust_claims

__all__ = ["POINTS", "TABLES", "SPREAD", "SUBSTEPS", "SEED", "COMPARED_PRESET", "claims_fingerprint",
           "plant_fingerprint", "score", "load", "stale", "most_claims"]

#: The recorded draws: neighbourhood points, tables per point, relative spread, sub-steps (s),
#: and the seed (:data:`ppr.fidelity.robust.SEED`). One sub-step: the adaptive stepper of the LuGre presets runs 10 and 5 us alike.
POINTS, TABLES, SPREAD, SUBSTEPS = 16, 8, 0.05, (10e-6,)
#: The preset the fidelity section sets beside ``paper`` (Table 1 + LuGre), claim by claim.
COMPARED_PRESET = "gms_keeps_table1"
#: The evidence's protocol: the constants of :mod:`ppr.fidelity.evidence` the claims rest on.
_PROTOCOL = ("PPR_DURATION", "PID_DURATION", "LOADING_SPEED", "LOADING_KP", "ARMED", "DROP",
             "PULSE_LEVEL", "PULSE_WIDTH", "PULSE_DWELL", "PULSE_REST", "PULSE_POSITIONS",
             "MEASURED_PULSES", "STEPS")


def _digest(value: Any) -> str:
    text = json.dumps(value, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def plant_fingerprint(plant: Plant) -> str:
    """A short hash of every parameter of ``plant`` and its friction model's type."""
    return _digest({"friction_model": type(plant.friction).__name__, **dataclasses.asdict(plant)})


def _numbers(code: Any) -> list[float]:
    """The float constants of a function's code, its nested code included (its thresholds)."""
    out: list[float] = []
    for c in code.co_consts:
        if isinstance(c, float):
            out.append(c)
        elif isinstance(c, tuple):
            out.extend(x for x in c if isinstance(x, float))
        elif hasattr(c, "co_consts"):
            out.extend(_numbers(c))
    return out


def claims_fingerprint() -> str:
    """A short hash of the claim definitions: each claim's id, statement, number and unit,
    what its pass rate counts, the thresholds in its decisions (float constants of ``decide``
    and ``pooled``), the evidence's protocol and the hold rate."""
    claims = [(c.id, c.statement, c.number_name, c.unit, list(c.needs), c.unit_of_rate,
               sorted(set(_numbers(c.decide.__code__)
                          + (_numbers(c.pooled.__code__) if c.pooled is not None else []))))
              for c in CLAIMS]
    protocol = {name: getattr(evidence, name, None) for name in _PROTOCOL}
    protocol.update({name: getattr(identification, name) for name, v in protocol.items() if v is None})
    return _digest({"claims": claims, "protocol": protocol, "hold_rate": HOLD_RATE})


def _entry(scores: RobustClaims, plant: Plant) -> dict[str, Any]:
    return {**scores.to_json(), "mean_pass_rate": scores.mean_pass_rate,
            "fingerprint": plant_fingerprint(plant)}


def score(points: int = POINTS, names: Sequence[str] | None = None, tables: int = TABLES) -> dict[str, Any]:
    """Score every preset (or ``names``) over ``points`` neighbours x ``tables`` tables x
    :data:`SUBSTEPS`; the recording, stamped with this ppr's version and the UTC time (a
    section's progress bar, if one is active, counts the simulated draws)."""
    names = list(presets.names()) if names is None else list(names)
    plants = {n: presets.get(n) for n in names}
    announce(sum(evaluations(p, points, tables, SUBSTEPS) for p in plants.values()))
    entries = {n: _entry(robust_claims(p, points=points, tables=tables, spread=SPREAD, substeps=SUBSTEPS,
                                       seed=SEED), p)
               for n, p in plants.items()}
    return {"ppr_version": __version__,
            "scored_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "points": points, "tables": tables, "spread": SPREAD, "substeps_s": list(SUBSTEPS),
            "seed": SEED, "hold_rate": HOLD_RATE, "claims_fingerprint": claims_fingerprint(),
            "presets": dict(sorted(entries.items()))}


def load() -> dict[str, Any]:
    """The recording shipped with ppr (``ppr/data/fidelity_scores.json``)."""
    text = resources.files("ppr").joinpath("data", "fidelity_scores.json").read_text()
    record: dict[str, Any] = json.loads(text)
    return record


def stale(record: dict[str, Any]) -> list[str]:
    """Why ``record`` no longer describes the installed code, one reason a line (empty when
    it does): claim definitions changed, a preset's parameters changed, a preset missing or
    one scored that is no longer a preset."""
    reasons = []
    if record.get("claims_fingerprint") != claims_fingerprint():
        reasons.append("the claim definitions (statements, thresholds or protocol) changed since")
    scored = record.get("presets", {})
    for name in presets.names():
        if name not in scored:
            reasons.append(f"preset {name!r} was not scored")
        elif scored[name].get("fingerprint") != plant_fingerprint(presets.get(name)):
            reasons.append(f"the parameters of preset {name!r} changed since")
    reasons += [f"{name!r} is no longer a preset" for name in scored if name not in presets.names()]
    return reasons


def most_claims(record: dict[str, Any]) -> str:
    """The preset with the most claims holding robustly; ties by the mean pass rate, then the
    first name in sorted order."""
    scored = record["presets"]
    return max(sorted(scored), key=lambda n: (scored[n]["claims_holding"], scored[n]["mean_pass_rate"]))
