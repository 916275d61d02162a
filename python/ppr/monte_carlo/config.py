"""The TOML sweep configuration of ``ppr sweep`` (see ``examples/sweep.toml``).

::

    [base]
    plant = "paper"             # a preset of ppr.presets (ppr.friction_registry.PRESETS): paper
                                # (Table 1, LuGre), a calibrated family or gms_keeps_table1,
                                # or a plant file "path/to/plant.toml" (ppr identify, ppr.Plant.save;
                                # a relative path is relative to this config file)
    friction = "lugre"          # optional, replaces the preset's friction by its paper() model
                                # (ppr.friction_registry.MODELS):
                                # lugre | elastoplastic | coulomb | stiction_spring | gms | none
    controller = "ppr"          # ppr (Table 2) | pid (1, 10, 0.003) | p (kp 1)
                                # | variable_ppr (ppr.VariablePPR(), growing pulse level)
                                # | impulsive (ppr.ImpulsiveControl(), pulse-width control)
                                # | anti_hunt_pid (ppr.AntiHuntPID.paper_tuned())
                                # | lugre_observer_pid (ppr.LuGreObserverPID.paper_tuned())
                                # | dither_pid (ppr.DitherPID.paper_tuned())
    gains = { kp = 1.0 }        # optional: any field of the controller
    reference = 0.1             # mm
    duration = 2.0              # s
    seed = 42
    tolerance = 1e-3            # mm, settling band
    stuck_band = [1.5e-3, 4e-3] # optional: mm, error band of longest_stuck
    trials = 1000               # optional (default: the grid size)
    stepper = "auto"            # optional: auto (the default: adaptive for lugre, elastoplastic,
                                # gms, none; fixed for the others) | fixed | exact (stiction_spring
                                # or none friction only) | split | adaptive; see ppr.MonteCarlo
    computation_delay = false   # optional: true applies each u(k) one sample late

    [vary]
    "plant.inertia" = { normal = [2.02e-3, 4.04e-5] }
    reference = { choice = [-0.1, 0.1] }
    "controller.kp" = { grid = [0.5, 1, 2] }
    "plant.friction.static_forward" = { normal = [0.44, 0.05], truncate = [0.3, 0.6] }

    [criteria]
    settled_within = 0.5        # s
    overshoot_below = 1.5e-3    # mm
"""

from __future__ import annotations

import dataclasses
import os
import tomllib
from dataclasses import dataclass
from typing import Any

from ..controllers import PID, PPR
from ..pulse_compensators import ImpulsiveControl, VariablePPR
from ..errors import InvalidParameter, PprError
from ..pid_compensators import AntiHuntPID, DitherPID, LuGreObserverPID
from .. import presets
from ..friction_registry import model
from ..parameter_files import load_plant
from .distributions import Choice, Fixed, Grid, LogNormal, Normal, SignedUniform, Truncated, Uniform
from .sweep import MonteCarlo

__all__ = ["ConfigError", "SweepConfig", "load_config", "parse_config"]

CONTROLLER = {"ppr": PPR.paper, "pid": PID.paper, "p": lambda: PID(kp=1.0)}
CONTROLLER["variable_ppr"] = VariablePPR.paper_tuned
CONTROLLER["impulsive"] = ImpulsiveControl.paper_tuned
CONTROLLER["anti_hunt_pid"] = AntiHuntPID.paper_tuned
CONTROLLER["lugre_observer_pid"] = LuGreObserverPID.paper_tuned
CONTROLLER["dither_pid"] = DitherPID.paper_tuned
_BASE_KEYS = {"plant", "friction", "controller", "gains", "reference", "duration", "seed",
              "tolerance", "sample_rate", "substep", "trials", "stuck_band", "stepper",
              "step_tolerance", "computation_delay"}
_PAIR = {"uniform": Uniform, "signed_uniform": SignedUniform, "normal": Normal,
         "lognormal": LogNormal}


class ConfigError(PprError, ValueError):
    """A bad sweep configuration; ``key`` names the offending entry."""

    def __init__(self, key: str, message: str) -> None:
        super().__init__(f"{key}: {message}")
        self.key = key


@dataclass(frozen=True)
class SweepConfig:
    """A parsed configuration: the spec, the trial count (or None) and the criteria."""

    spec: MonteCarlo
    trials: int | None
    settled_within: float
    overshoot_below: float


def _number(key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(key, f"must be a number, got {value!r}")
    return float(value)


def _numbers(key: str, value: Any, count: int | None = None) -> list[float]:
    if not isinstance(value, list):
        raise ConfigError(key, f"must be a list of numbers, got {value!r}")
    if count is not None and len(value) != count:
        raise ConfigError(key, f"must be a list of {count} numbers, got {value!r}")
    if not value:
        raise ConfigError(key, "must not be empty")
    return [_number(key, v) for v in value]


def distribution(key: str, table: Any) -> Any:
    """A distribution from its TOML table, e.g. ``{ normal = [mean, std] }``."""
    if not isinstance(table, dict):
        raise ConfigError(key, "must be a table such as { uniform = [low, high] }, { signed_uniform = [low, high] }, "
                          "{ normal = [mean, std] }, "
                          "{ lognormal = [mu, sigma] }, { choice = [...] }, { grid = [...] } or { fixed = v }")
    table = dict(table)
    truncate = table.pop("truncate", None)
    if len(table) != 1:
        raise ConfigError(key, f"must name exactly one distribution (fixed, uniform, signed_uniform, normal, "
                          f"lognormal, choice, grid), got {sorted(table) or 'none'}")
    (kind, arg), = table.items()
    where = f"{key}.{kind}"
    try:
        if kind in _PAIR:
            dist = _PAIR[kind](*_numbers(where, arg, 2))
        elif kind == "fixed":
            dist = Fixed(_number(where, arg))
        elif kind == "choice":
            dist = Choice(_numbers(where, arg))
        elif kind == "grid":
            dist = Grid(_numbers(where, arg))
        else:
            raise ConfigError(key, f"unknown distribution {kind!r} (fixed, uniform, signed_uniform, normal, lognormal, "
                              "choice, grid)")
        if truncate is not None:
            if isinstance(dist, Grid):
                raise ConfigError(f"{key}.truncate", "a grid cannot be truncated")
            dist = Truncated(dist, *_numbers(f"{key}.truncate", truncate, 2))
    except InvalidParameter as exc:
        raise ConfigError(where, str(exc)) from exc
    return dist


def _base_plant(preset: Any, base_dir: str | None) -> Any:
    """The plant of ``base.plant``: a preset name, or a plant file (``.toml``) relative to
    ``base_dir`` (the config file's folder; None: the working folder)."""
    if isinstance(preset, str) and preset.lower().endswith(".toml"):
        path = preset if os.path.isabs(preset) or base_dir is None else os.path.join(base_dir, preset)
        try:
            return load_plant(path)
        except InvalidParameter as exc:
            raise ConfigError("base.plant", str(exc)) from exc
    try:
        return presets.get(preset)
    except InvalidParameter as exc:  # an unknown or retired name: the registry names the allowed ones
        raise ConfigError("base.plant", f"{exc} (or a plant file, .toml)") from exc


def parse_config(doc: dict[str, Any], base_dir: str | None = None) -> SweepConfig:
    """A :class:`SweepConfig` from a parsed TOML document; a plant file named in it is read
    relative to ``base_dir`` (:func:`load_config`: the config file's folder)."""
    unknown = sorted(set(doc) - {"base", "vary", "criteria"})
    if unknown:
        raise ConfigError(unknown[0], "unknown section (allowed: base, vary, criteria)")
    base = doc.get("base", {})
    if not isinstance(base, dict):
        raise ConfigError("base", "must be a table")
    unknown = sorted(set(base) - _BASE_KEYS)
    if unknown:
        raise ConfigError(f"base.{unknown[0]}", f"unknown key (allowed: {', '.join(sorted(_BASE_KEYS))})")
    plant = _base_plant(base.get("plant", presets.PAPER), base_dir)
    try:
        friction = None if base.get("friction") is None else model(base["friction"])
    except InvalidParameter as exc:
        raise ConfigError("base.friction", str(exc)) from exc
    name = base.get("controller", "ppr")
    if name not in CONTROLLER:
        raise ConfigError("base.controller", f"must be one of {', '.join(CONTROLLER)}, got {name!r}")
    controller = CONTROLLER[name]()
    gains = base.get("gains", {})
    if not isinstance(gains, dict):
        raise ConfigError("base.gains", "must be a table such as { kp = 1.0 }")
    fields = {f.name for f in dataclasses.fields(controller)}
    for k, v in gains.items():
        if k not in fields:
            raise ConfigError(f"base.gains.{k}", f"not a field of {type(controller).__name__} "
                              f"({', '.join(sorted(fields))})")
    try:
        controller = dataclasses.replace(controller, **gains)
    except InvalidParameter as exc:
        raise ConfigError(f"base.gains.{exc.name or ''}".rstrip("."), str(exc)) from exc
    if friction is not None:
        plant = dataclasses.replace(plant, friction=friction.preset())
    kwargs: dict[str, Any] = {}
    for k in ("reference", "duration", "tolerance", "sample_rate", "substep", "step_tolerance"):
        if k in base:
            kwargs[k] = _number(f"base.{k}", base[k])
    if "stuck_band" in base:
        band = base["stuck_band"]
        if not isinstance(band, list) or len(band) != 2:
            raise ConfigError("base.stuck_band", f"must be [low, high] in mm, got {band!r}")
        kwargs["stuck_band"] = (_number("base.stuck_band[0]", band[0]), _number("base.stuck_band[1]", band[1]))
    if "stepper" in base:  # its value is the core's to check (named base.stepper below)
        kwargs["stepper"] = base["stepper"]
    if "computation_delay" in base:
        if not isinstance(base["computation_delay"], bool):
            raise ConfigError("base.computation_delay",
                              f"must be true or false, got {base['computation_delay']!r}")
        kwargs["computation_delay"] = base["computation_delay"]
    if "seed" in base:
        if isinstance(base["seed"], bool) or not isinstance(base["seed"], int) or base["seed"] < 0:
            raise ConfigError("base.seed", f"must be an integer >= 0, got {base['seed']!r}")
        kwargs["seed"] = base["seed"]
    trials = base.get("trials")
    if trials is not None and (isinstance(trials, bool) or not isinstance(trials, int) or trials < 1):
        raise ConfigError("base.trials", f"must be an integer >= 1, got {trials!r}")
    vary_doc = doc.get("vary", {})
    if not isinstance(vary_doc, dict):
        raise ConfigError("vary", "must be a table of \"path\" = { distribution }")
    vary = {path: distribution(f"vary.{path}", table) for path, table in vary_doc.items()}
    criteria = doc.get("criteria", {})
    if not isinstance(criteria, dict):
        raise ConfigError("criteria", "must be a table")
    unknown = sorted(set(criteria) - {"settled_within", "overshoot_below"})
    if unknown:
        raise ConfigError(f"criteria.{unknown[0]}", "unknown key (allowed: settled_within, overshoot_below)")
    settled = _number("criteria.settled_within", criteria.get("settled_within", 0.5))
    over = _number("criteria.overshoot_below", criteria.get("overshoot_below", 1.5e-3))
    try:
        spec = MonteCarlo(plant=plant, controller=controller, vary=vary, **kwargs)
    except InvalidParameter as exc:
        name = exc.name or ""
        key = f"vary.{name}" if name in vary else (f"base.{name}" if name in kwargs else (name or "vary"))
        raise ConfigError(key, str(exc)) from exc
    return SweepConfig(spec, trials, settled, over)


def load_config(path: str) -> SweepConfig:
    """Read and parse a TOML sweep configuration (ConfigError for any problem)."""
    try:
        with open(path, "rb") as f:
            doc = tomllib.load(f)
    except OSError as exc:
        raise ConfigError(path, f"cannot read: {exc.strerror or exc}") from exc
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(path, f"not valid TOML: {exc}") from exc
    return parse_config(doc, os.path.dirname(os.path.abspath(path)))
