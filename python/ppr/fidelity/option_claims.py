"""The physics options of issue 22, each tried on the presets ``paper`` and
``gms_keeps_table1``: the claims C1-C7 that hold with it (nominal and share), recorded.

Every option is off by default in the core; this catalogue switches one on at a time, at one
setting, on a base preset, and scores the result as the preset scores are scored
(:func:`ppr.fidelity.robust_claims` with the recording's draws, :data:`ppr.fidelity.recording.POINTS`
neighbours x :data:`~ppr.fidelity.recording.TABLES` tables, one 10 us sub-step, seed 2004): a
claim holds when it holds at the nominal point and on >= 50 % of the neighbourhood (90 % the
stretch). The first row, ``none``, is the base itself, so every row reads against it.

The settings, and why:

* ``periodic``: the screw's periodic part, ``FrictionVariation(periodic_amplitude=0.05)``
  (period 4 mm, the lead): issue 22 asks for "a few %" with the screw's period;
  ``benches/gms_options.py`` measures 0.02-0.3 on the pulse trains, and 5 % is the setting its
  cost study and BENCHMARKS.md use.
* ``texture``: the random texture, ``static_amplitude = coulomb_amplitude = 0.2`` (+-20 %
  relative standard deviation), correlation length 0.1 mm, 32 modes, drawn per table:
  ``benches/gms_options.py`` finds that C7's spread of identical pulses (>= 1 um, one count)
  needs about +-20 % on ``gms_keeps_table1`` (the two-mass probe's +-3 % moved a pulse by only
  0.1-0.15 um). ``stiffness_amplitude`` stays 0 on both bases (GMS refuses any other: its
  track varies the junctions' strength, not ``K_s``).
* ``dwell``: ``DwellStiction(gain=0.2, time_constant=0.3 s)``, static levels up to 20 % higher
  after a long stick, half of it after 0.3 s (``benches/gms_options.py``'s setting; the
  pulses' 0.4 s dwell sees 11 %). LuGre takes it too (its ``dwell`` field), so it is tried on
  both bases.
* ``constant_rate``: the reference simulator's lag law, ``lag_law="constant_rate"`` at
  ``relaxation_rate`` 300 1/s (``../shared/refsim/``'s rate); GMS only, skipped on LuGre.
* ``ripple``: motor torque ripple ``ripple_amplitude`` 0.02 N m with the default 24-slot
  period ``2 pi / 24`` rad: cogging of a brushed servomotor is typically 1-3 % of its
  continuous torque, about 1 N m for a ``K_T`` of 0.278 N m/A; 0.02 N m is 10 % of Table 1's
  forward ``T_c`` (BENCHMARKS.md's cost study uses it).
* ``d_a_12_bit``: ``command_resolution`` = 20 V / 4096 = 4.88 mV, a 12-bit D/A over +-10 V,
  the common data-acquisition card of the paper's time (the paper names no card); PPR's ramp
  rises by ``S_r`` = 1 mV a sample, so the D/A holds it for about five samples at each level.
* ``sensor_noise``: ``Sensor(resolution=1e-3, noise_std=3e-4)`` mm, Gaussian noise of 0.3 um
  before the 1 um quantisation: an inductive sensor's noise below its resolution (Sec. 2
  names the IDS's 1 um resolution, not its noise), so a reading near a count's edge flickers.
  The noise is seeded per run, not per table (:func:`ppr.fidelity.robust.stochastic` does not
  count it), so a deterministic base keeps one table per neighbour.
* ``ramp_unwind`` and ``ramp_flip``: Table 2's PPR with ``ramp_on_sign_change`` "unwind"
  (Eq. 19 read literally) and "flip" (:func:`ppr.fidelity.ramp_readings.reading`);
  :meth:`ppr.PPR.paper` restarts (so ``none`` is the "restart" row).

* ``computation_delay``: one sample of computation delay, each ``u(k)`` held over
  ``[(k+1) T, (k+2) T)`` (0 V over the first interval), in the PPR and PID steps
  (:class:`ppr.MonteCarlo`'s ``computation_delay``, as ``simulate(computation_delay=True)``);
  a run's option, not the plant's: a real loop computes ``u(k)`` after sampling ``y(k)``, and
  a controller whose computation takes most of a 4 ms sample applies it at the next. The
  Fig. 12 loading (P control) and the open-loop pulse trains run without it.

* ``amplifier_1_khz``: the voltage amplifier's bandwidth, ``amplifier_time_constant`` =
  1 / (2 pi 1 kHz) = 159 us (:mod:`ppr_core`'s chain lag on the adaptive steppers): the paper
  names neither the amplifier nor its bandwidth; 1 kHz is four times the 250 Hz sample rate,
  a linear or PWM servo amplifier's order of magnitude, and its lag adds to the armature's
  own ``L / R`` = 2.1 ms.
* ``sensor_1_khz``: the inductive sensor's bandwidth, ``Sensor.time_constant`` =
  1 / (2 pi 1 kHz) = 159 us: the sensor reads the table through that first-order lag (the
  paper names the IDS's resolution, not its bandwidth; 1 kHz as above).

Nothing of issue 22's list is left untried (:data:`NOT_TRIED` is empty).

``python -m ppr.fidelity.option_claims --rescore`` re-records ``ppr/data/option_scores.json``
(2 threads, a few minutes); :func:`stale` says why a recording no longer describes the code,
with the fingerprints of :mod:`ppr.fidelity.recording`.
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
import json
import math
import sys
import time
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Callable, Sequence

from .. import presets
from .._core import __version__
from ..controllers import PPR
from ..files import atomic_write
from ..friction import GMS, DwellStiction, FrictionVariation
from ..plant import Plant, Sensor
from ..progress import Sections, announce
from .ramp_readings import reading
from .recording import (POINTS, SPREAD, SUBSTEPS, TABLES, claims_fingerprints, digest,
                        neighbourhood_fingerprint, plant_fingerprint)
from .robust import HOLD_SHARE, SEED, STRETCH_SHARE, evaluations, robust_claims

__all__ = ["Option", "OPTIONS", "BASES", "NOT_TRIED", "THREADS", "option", "score", "load", "stale", "main"]

#: The presets every option is tried on.
BASES = (presets.PAPER, presets.GMS_KEEPS_TABLE1)
#: Threads of a rescoring (the machine's 2 cores; the scores do not depend on it).
THREADS = 2
#: Options of issue 22's list that are not in the catalogue, and why.
NOT_TRIED: dict[str, str] = {}
_RECORD = "option_scores.json"


@dataclass(frozen=True)
class Option:
    """One physics option at one setting.

    ``change`` turns a base plant into the plant with the option on; ``friction`` names the
    friction models it applies to (None: any), ``ramp_rule`` the PPR reading its steps run
    (None: :meth:`ppr.PPR.paper`); with ``computation_delay`` the closed-loop steps apply each
    ``u(k)`` one sample late."""

    name: str
    description: str
    change: Callable[[Plant], Plant]
    friction: tuple[type, ...] | None = None
    ramp_rule: str | None = None
    computation_delay: bool = False

    def skipped(self, base: Plant) -> str | None:
        """Why the option does not apply to ``base`` (None when it does)."""
        if self.friction is None or isinstance(base.friction, self.friction):
            return None
        names = ", ".join(t.__name__ for t in self.friction)
        return f"applies to {names} only, not {type(base.friction).__name__}"

    def plant(self, base: Plant) -> Plant:
        """``base`` with the option on."""
        if self.skipped(base):
            raise ValueError(f"option {self.name!r} {self.skipped(base)}")
        return self.change(base)

    def controller(self) -> PPR:
        """The PPR the claims' steps run."""
        return PPR.paper() if self.ramp_rule is None else reading(self.ramp_rule)


def _friction(plant: Plant, **change: Any) -> Plant:
    return dataclasses.replace(plant, friction=dataclasses.replace(plant.friction, **change))


def _variation(plant: Plant, **fields: Any) -> Plant:
    variation = plant.friction.variation or FrictionVariation()
    return _friction(plant, variation=dataclasses.replace(variation, **fields))


#: The texture's relative amplitude (static and Coulomb levels alike).
TEXTURE = 0.2
#: The 12-bit D/A over +-10 V, V.
D_A_12_BIT = 20.0 / 4096
#: The time constant of a 1 kHz first-order lag, s.
LAG_1_KHZ = 1.0 / (2.0 * math.pi * 1000.0)

OPTIONS: tuple[Option, ...] = (
    Option("none", "the base preset itself", lambda p: p),
    Option("periodic", "screw's periodic part of the levels: periodic_amplitude 0.05 (+-5 %), period 4 mm",
           lambda p: _variation(p, periodic_amplitude=0.05)),
    Option("texture", f"random texture: static and Coulomb amplitude {TEXTURE:g} (+-{100 * TEXTURE:g} % std), "
           "correlation length 0.1 mm, 32 modes, per table",
           lambda p: _variation(p, static_amplitude=TEXTURE, coulomb_amplitude=TEXTURE)),
    Option("dwell", "dwell stiction: T_s x (1 + 0.2 tau / (tau + 0.3 s)), stuck below 1e-3 rad/s",
           lambda p: _friction(p, dwell=DwellStiction(gain=0.2, time_constant=0.3))),
    Option("constant_rate", "GMS lag law constant_rate, relaxation_rate 300 1/s (the reference's)",
           lambda p: _friction(p, lag_law="constant_rate", relaxation_rate=300.0), friction=(GMS,)),
    Option("ripple", "motor torque ripple: ripple_amplitude 0.02 N m, period 2 pi / 24 rad (24 slots)",
           lambda p: dataclasses.replace(p, ripple_amplitude=0.02, ripple_period=math.tau / 24)),
    Option("d_a_12_bit", f"D/A resolution: command_resolution {1e3 * D_A_12_BIT:.3f} mV (12 bit over +-10 V)",
           lambda p: dataclasses.replace(p, command_resolution=D_A_12_BIT)),
    Option("sensor_noise", "sensor noise: noise_std 0.3 um before the 1 um quantisation",
           lambda p: dataclasses.replace(p, sensor=dataclasses.replace(p.sensor, noise_std=3e-4))),
    Option("ramp_unwind", "PPR ramp_on_sign_change unwind (Eq. 19 literally; PPR.paper() restarts)",
           lambda p: p, ramp_rule="unwind"),
    Option("ramp_flip", "PPR ramp_on_sign_change flip (the magnitude kept, the sign the error's)",
           lambda p: p, ramp_rule="flip"),
    Option("computation_delay", "computation delay, one sample: u(k) held over [(k+1) T, (k+2) T) "
           "in the PPR and PID steps", lambda p: p, computation_delay=True),
    Option("amplifier_1_khz", f"amplifier bandwidth 1 kHz: amplifier_time_constant {1e6 * LAG_1_KHZ:.1f} us",
           lambda p: dataclasses.replace(p, amplifier_time_constant=LAG_1_KHZ)),
    Option("sensor_1_khz", f"sensor bandwidth 1 kHz: sensor time_constant {1e6 * LAG_1_KHZ:.1f} us",
           lambda p: dataclasses.replace(p, sensor=dataclasses.replace(p.sensor, time_constant=LAG_1_KHZ))),
)


def option(name: str) -> Option:
    """The option of the catalogue named ``name``."""
    found = [o for o in OPTIONS if o.name == name]
    if not found:
        raise KeyError(f"no option {name!r}; options: {', '.join(o.name for o in OPTIONS)}")
    return found[0]


def _fingerprints(o: Option, base: Plant) -> dict[str, str]:
    """What a row's scores rest on besides the claims: the option's plant, its neighbourhood
    and the PPR its steps run."""
    p = o.plant(base)
    out = {"fingerprint": plant_fingerprint(p), "neighbourhood": neighbourhood_fingerprint(p),
           "controller": digest(dataclasses.asdict(o.controller()))}
    if o.computation_delay:  # only where set, so the rows without it read as they did
        out["computation_delay"] = "one sample"
    return out


def _catalogue() -> list[list[str]]:
    return [[o.name, o.description] for o in OPTIONS]


def score(points: int = POINTS, tables: int = TABLES, threads: int = THREADS,
          options: Sequence[Option] = OPTIONS, bases: Sequence[str] = BASES) -> dict[str, Any]:
    """Score every option on every base (the recording's draws; skipped where it does not
    apply); the record, with its wall time (s) and fingerprints."""
    start = time.perf_counter()
    plants = {b: presets.get(b) for b in bases}
    announce(sum(evaluations(o.plant(p), points, tables, SUBSTEPS) for o in options
                 for p in plants.values() if not o.skipped(p)))
    rows: dict[str, dict[str, Any]] = {}
    for o in options:
        rows[o.name] = {}
        for b, base in plants.items():
            reason = o.skipped(base)
            if reason:
                rows[o.name][b] = {"skipped": reason}
                continue
            plant = o.plant(base)
            s = robust_claims(plant, points=points, tables=tables, spread=SPREAD, substeps=SUBSTEPS,
                              seed=SEED, threads=threads, ppr=o.controller(),
                              computation_delay=o.computation_delay)
            rows[o.name][b] = {**s.to_json(), "mean_pass_rate": s.mean_pass_rate, **_fingerprints(o, base)}
    fingerprints = claims_fingerprints()
    return {"ppr_version": __version__,
            "scored_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "seconds": time.perf_counter() - start, "threads": threads,
            "points": points, "tables": tables, "spread": SPREAD, "substeps_s": list(SUBSTEPS), "seed": SEED,
            "hold_share": HOLD_SHARE, "stretch_share": STRETCH_SHARE, "bases": list(bases),
            "options": _catalogue(), "not_tried": NOT_TRIED,
            "claims_fingerprint": digest(fingerprints), "claims_fingerprints": fingerprints, "scores": rows}


def load() -> dict[str, Any]:
    """The recording shipped with ppr (``ppr/data/option_scores.json``)."""
    record: dict[str, Any] = json.loads(resources.files("ppr").joinpath("data", _RECORD).read_text())
    return record


def stale(record: dict[str, Any]) -> list[str]:
    """Why ``record`` no longer describes the installed code, one reason a line (empty when it
    does): the draws, the claims (:func:`ppr.fidelity.recording.claims_fingerprints`), the
    catalogue (names, descriptions, bases), or a row's plant, neighbourhood, controller or
    applicability changed."""
    reasons = []
    if (record.get("points"), record.get("tables")) != (POINTS, TABLES):
        reasons.append(f"scored with {record.get('points')} points x {record.get('tables')} tables, not "
                       f"{POINTS} x {TABLES}")
    if record.get("claims_fingerprint") != digest(claims_fingerprints()):
        reasons.append("the claims (definitions, their code or decisions) changed since")
    if record.get("options") != _catalogue() or record.get("bases") != list(BASES):
        reasons.append("the catalogue of options or the bases changed since")
    scores = record.get("scores", {})
    for o in OPTIONS:
        for b in BASES:
            base = presets.get(b)
            row = scores.get(o.name, {}).get(b)
            reason = o.skipped(base)
            if row is None:
                reasons.append(f"option {o.name!r} on {b!r} was not scored")
            elif bool(reason) != ("skipped" in row):
                reasons.append(f"option {o.name!r} on {b!r}: whether it applies changed since")
            elif not reason and any(row.get(k) != v for k, v in _fingerprints(o, base).items()):
                changed = [k for k, v in _fingerprints(o, base).items() if row.get(k) != v]
                reasons.append(f"option {o.name!r} on {b!r}: its {', '.join(changed)} changed since")
    return reasons


def _default_out() -> Path:
    return Path(__file__).resolve().parent.parent / "data" / _RECORD


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m ppr.fidelity.option_claims",
                                     description="Score every physics option on every base and record it.")
    parser.add_argument("--rescore", action="store_true", help="score and write the recording")
    parser.add_argument("--out", type=Path, default=_default_out(), help="the recording (default: the packaged one)")
    parser.add_argument("--points", type=int, default=POINTS, help=f"neighbours (default {POINTS})")
    parser.add_argument("--tables", type=int, default=TABLES, help=f"tables per neighbour (default {TABLES})")
    parser.add_argument("--threads", type=int, default=THREADS, help=f"threads (default {THREADS})")
    parser.add_argument("--only", nargs="+", metavar="OPTION", default=None,
                        help="with --rescore: score only these options and merge their rows into the "
                             "recording, whose other rows must still describe this code")
    args = parser.parse_args(argv)
    if not args.rescore:
        reasons = stale(load())
        print("\n".join(reasons) if reasons else "the recorded option scores describe this code")
        return 1 if reasons else 0
    for flag in ("points", "tables", "threads"):
        if getattr(args, flag) < 1:
            parser.error(f"--{flag} {getattr(args, flag)}: must be >= 1")
    if args.only is not None:
        return _rescore_only(args)
    with Sections(1).section(f"scoring {len(OPTIONS)} options on {len(BASES)} bases"):
        record = score(args.points, args.tables, args.threads)
    atomic_write(args.out, (json.dumps(record, indent=2, sort_keys=True) + "\n").encode())
    for name, by_base in record["scores"].items():
        print(f"{name}: " + "; ".join(f"{b} " + (r["skipped"] if "skipped" in r else f"{r['claims_holding']} hold")
                                      for b, r in by_base.items()), file=sys.stderr)
    print(f"wrote {args.out} in {record['seconds']:.0f} s")
    return 0


def merged(record: dict[str, Any], rows: dict[str, Any]) -> dict[str, Any]:
    """``record`` with the options of ``rows`` (a :func:`score` of some options) put in, the
    catalogue brought to today's, and the rescoring noted in ``partial_rescorings``."""
    out = dict(record)
    out["scores"] = {**record["scores"], **rows["scores"]}
    out["options"], out["not_tried"] = _catalogue(), NOT_TRIED
    out["partial_rescorings"] = [*record.get("partial_rescorings", []),
                                 {"options": sorted(rows["scores"]), "scored_utc": rows["scored_utc"],
                                  "seconds": rows["seconds"], "threads": rows["threads"]}]
    return out


def _rescore_only(args: argparse.Namespace) -> int:
    chosen = [option(n) for n in args.only]
    record = json.loads(args.out.read_text()) if args.out.exists() else load()
    if (args.points, args.tables) != (record.get("points"), record.get("tables")):
        raise SystemExit(f"--only merges into a recording of {record.get('points')} x {record.get('tables')} "
                         f"draws, not {args.points} x {args.tables}")
    with Sections(1).section(f"scoring {len(chosen)} options on {len(BASES)} bases"):
        rows = score(args.points, args.tables, args.threads, options=chosen)
    out = merged(record, rows)
    names = {o.name for o in chosen}
    left = stale(out)
    if left:
        raise SystemExit("the recording's other rows do not describe this code; rescore them all:\n"
                         + "\n".join(left))
    atomic_write(args.out, (json.dumps(out, indent=2, sort_keys=True) + "\n").encode())
    print(f"merged {', '.join(sorted(names))} into {args.out} in {rows['seconds']:.0f} s")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
