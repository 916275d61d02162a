"""The recorded robust scores of every preset: make, read and check the recording.

Scoring every preset robustly (:func:`~ppr.fidelity.robust_claims`, 16 neighbours x 8
tables, one sub-step) takes minutes, so ppr ships the scores in ``ppr/data/fidelity_scores.json``
(written by ``python -m ppr.fidelity.rescore``) and the report reads them. The recording
holds, per preset name, everything the report prints (each claim's pass rate, number and
detail at the calibrated parameters, the claims holding, the mean pass rate), and, to tell
when it no longer describes the code, the ppr version and UTC date it was scored, the
neighbourhood used, and fingerprints: one of each preset's plant and one of the claims
(:func:`claims_fingerprints`: their definitions - statements, the evidence's protocol constants
and controllers, the hold rule -, the code that computes the evidence and decides them, and
their decisions on fixed synthetic evidence, :mod:`ppr.fidelity.decision_code`). :func:`stale`
compares them with the installed code and names what changed.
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
from ..controllers import PID, PPR
from . import decision_code, evidence
from .claims import CLAIMS
from .parameter_neighbourhood import friction_paths
from .robust import HOLD_SHARE, SEED, STRETCH_SHARE, RobustClaims, evaluations, robust_claims

__all__ = ["digest", "POINTS", "TABLES", "SPREAD", "SUBSTEPS", "SEED", "COMPARED_PRESET", "claims_fingerprint",
           "claims_fingerprints", "plant_fingerprint", "score", "load", "stale", "most_claims"]

#: The recorded draws: neighbourhood points, tables per point, relative spread, sub-steps (s),
#: and the seed (:data:`ppr.fidelity.robust.SEED`). One sub-step: the adaptive stepper of the LuGre presets runs 10 and 5 us alike.
POINTS, TABLES, SPREAD, SUBSTEPS = 16, 8, 0.05, (10e-6,)
#: The preset the fidelity section sets beside ``paper`` (Table 1 + LuGre), claim by claim.
COMPARED_PRESET = "gms_keeps_table1"
#: The evidence's protocol: the constants of :mod:`ppr.fidelity.evidence` the claims rest on.
_PROTOCOL = ("PPR_DURATION", "PID_DURATION", "LOADING_SPEED", "LOADING_KP", "ARMED", "DROP",
             "PULSE_LEVEL", "PULSE_WIDTH", "PULSE_DWELL", "PULSE_REST", "PULSE_POSITIONS",
             "MEASURED_PULSES", "STEPS")


def digest(value: Any) -> str:
    """A short hash (16 hex digits) of ``value`` as sorted JSON (``repr`` for what JSON cannot
    hold): the one fingerprint of the recordings."""
    text = json.dumps(value, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


#: Parameters added to a class after scores were recorded, by class name: at the class's
#: default every simulation is what it was before them, bit for bit (tested), so a parameter
#: at its default is left out of a plant's fingerprint (adding it does not make the recorded
#: scores stale) and any other value is not.
ADDED_NEUTRAL: dict[str, tuple[str, ...]] = {
    "GMS": ("variation", "dwell", "lag_law", "relaxation_rate"),
    "FrictionVariation": ("periodic_amplitude", "period", "periodic_phase"),
    "Sensor": ("time_constant",),
}


def _parameters(value: Any) -> Any:
    """``dataclasses.asdict`` of ``value``, without the parameters of :data:`ADDED_NEUTRAL`
    at their class defaults."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        added = ADDED_NEUTRAL.get(type(value).__name__, ())
        return {f.name: _parameters(getattr(value, f.name)) for f in dataclasses.fields(value)
                if not (f.name in added and getattr(value, f.name) == f.default)}
    if isinstance(value, (list, tuple)):
        return type(value)(_parameters(v) for v in value)
    if isinstance(value, dict):
        return {k: _parameters(v) for k, v in value.items()}
    return value


#: The plant's options that change no bit of a run while switched off (0, the default): by
#: the field that switches each, the fields it brings. A plant with an option off has the
#: fingerprint it had before the option existed, so the recorded scores stay its scores.
_OPTIONS_OFF_AT_ZERO = {
    "ripple_amplitude": ("ripple_amplitude", "ripple_period", "ripple_phase"),
    "command_resolution": ("command_resolution",),
    "amplifier_time_constant": ("amplifier_time_constant",),
}


def plant_fingerprint(plant: Plant) -> str:
    """A short hash of every parameter of ``plant`` and its friction model's type (the
    parameters of :data:`ADDED_NEUTRAL` at their neutral values and the options switched off,
    :data:`_OPTIONS_OFF_AT_ZERO`, left out)."""
    values = _parameters(plant)
    for switch, fields in _OPTIONS_OFF_AT_ZERO.items():
        if values[switch] == 0.0:
            for name in fields:
                del values[name]
    return digest({"friction_model": type(plant.friction).__name__, **values})


def neighbourhood_fingerprint(plant: Plant) -> str:
    """A short hash of the friction parameters the neighbourhood of ``plant`` scales, in the
    order they are drawn (:func:`ppr.fidelity.parameter_neighbourhood.friction_paths`): a
    parameter added, removed or moved changes every neighbour's draws, though no preset's
    value changed."""
    return digest(friction_paths(plant))


#: What each part of :func:`claims_fingerprints` covers, as :func:`stale` names it.
_PARTS = {"definitions": "the claim definitions (statements, protocol, controllers or hold rule)",
          "code": "the code that computes the evidence or decides the claims",
          "decisions": "the claims' decisions on the fixed synthetic evidence"}


def _definitions() -> str:
    claims = [(c.id, c.statement, c.number_name, c.unit, list(c.needs), c.unit_of_rate) for c in CLAIMS]
    protocol = {name: getattr(evidence, name, None) for name in _PROTOCOL}
    protocol.update({name: getattr(identification, name) for name, v in protocol.items() if v is None})
    controllers = {"PPR": dataclasses.asdict(PPR.paper()), "PID": dataclasses.asdict(PID.paper())}
    return digest({"claims": claims, "protocol": protocol, "controllers": controllers,
                    "hold_share": HOLD_SHARE, "stretch_share": STRETCH_SHARE})


def claims_fingerprints() -> dict[str, str]:
    """Short hashes of what the claims' verdicts rest on: ``definitions`` (each claim's id,
    statement, number and unit, what its pass rate counts, the evidence's protocol constants,
    the controllers the evidence runs, ``HOLD_SHARE`` and ``STRETCH_SHARE``), ``code`` (the
    code that computes the evidence and decides the claims,
    :func:`ppr.fidelity.decision_code.code_digest`) and ``decisions`` (the claims decided on
    fixed synthetic evidence, :func:`ppr.fidelity.decision_code.decisions_digest`)."""
    return {"definitions": _definitions(), "code": decision_code.code_digest(CLAIMS),
            "decisions": decision_code.decisions_digest(CLAIMS)}


def claims_fingerprint() -> str:
    """One short hash of :func:`claims_fingerprints` (what ``rescore --only`` compares)."""
    return digest(claims_fingerprints())


def _entry(scores: RobustClaims, plant: Plant) -> dict[str, Any]:
    return {**scores.to_json(), "mean_pass_rate": scores.mean_pass_rate,
            "fingerprint": plant_fingerprint(plant), "neighbourhood": neighbourhood_fingerprint(plant)}


def score(points: int = POINTS, names: Sequence[str] | None = None, tables: int = TABLES) -> dict[str, Any]:
    """Score every preset (or ``names``) over ``points`` neighbours x ``tables`` tables x
    :data:`SUBSTEPS`; the recording, stamped with this ppr's version and the UTC time (a
    section's progress bar, if one is active, counts the simulated draws)."""
    names = list(presets.names()) if names is None else list(names)
    plants = {n: presets.get(n) for n in names}
    fingerprints = claims_fingerprints()
    announce(sum(evaluations(p, points, tables, SUBSTEPS) for p in plants.values()))
    entries = {n: _entry(robust_claims(p, points=points, tables=tables, spread=SPREAD, substeps=SUBSTEPS,
                                       seed=SEED), p)
               for n, p in plants.items()}
    return {"ppr_version": __version__,
            "scored_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "points": points, "tables": tables, "spread": SPREAD, "substeps_s": list(SUBSTEPS),
            "seed": SEED, "hold_share": HOLD_SHARE, "stretch_share": STRETCH_SHARE,
            "claims_fingerprint": digest(fingerprints), "claims_fingerprints": fingerprints,
            "presets": dict(sorted(entries.items()))}


def load() -> dict[str, Any]:
    """The recording shipped with ppr (``ppr/data/fidelity_scores.json``)."""
    text = resources.files("ppr").joinpath("data", "fidelity_scores.json").read_text()
    record: dict[str, Any] = json.loads(text)
    return record


def stale(record: dict[str, Any]) -> list[str]:
    """Why ``record`` no longer describes the installed code, one reason a line (empty when
    it does): the claims' definitions, the code that computes or decides them, or their
    decisions changed (:func:`claims_fingerprints`, each named), a preset's parameters
    changed, the parameters its neighbourhood scales or their order changed
    (:func:`neighbourhood_fingerprint`), a preset missing or one scored that is no longer a preset."""
    reasons = []
    now = claims_fingerprints()
    if record.get("claims_fingerprint") != digest(now):
        then = record.get("claims_fingerprints", {})
        changed = [f"{_PARTS[part]} changed since" for part in _PARTS if then.get(part) != now[part]]
        reasons += changed or ["the claims' fingerprint changed since"]
    scored = record.get("presets", {})
    for name in presets.names():
        if name not in scored:
            reasons.append(f"preset {name!r} was not scored")
        elif scored[name].get("fingerprint") != plant_fingerprint(presets.get(name)):
            reasons.append(f"the parameters of preset {name!r} changed since")
        elif scored[name].get("neighbourhood") != neighbourhood_fingerprint(presets.get(name)):
            reasons.append(f"the neighbourhood of preset {name!r} (the parameters it scales, or "
                           "their order) changed since")
    reasons += [f"{name!r} is no longer a preset" for name in scored if name not in presets.names()]
    return reasons


def most_claims(record: dict[str, Any]) -> str:
    """The preset with the most claims holding (at the nominal point and on >= ``HOLD_SHARE``
    of the neighbourhood); ties by the most holding at the stretch (``STRETCH_SHARE``), then
    the mean pass rate, then the first name in sorted order."""
    scored = record["presets"]
    return max(sorted(scored), key=lambda n: (scored[n]["claims_holding"], scored[n]["claims_holding_stretch"],
                                              scored[n]["mean_pass_rate"]))
