"""The ``ppr`` command line."""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import sys
import warnings
from typing import TYPE_CHECKING, Any, Sequence

from . import presets, rig_commands
from ._core import DEFAULT_STEP_TOLERANCE, __version__
from .comparison import command as compare_command
from .controllers import PID, PPR
from .errors import InvalidParameter, SweepChunkFailed
from .friction_registry import MODELS, calibration_families, model, model_of, preset
from .monte_carlo.config import CONTROLLER
from .files import WriteError, atomic_write, check_writable, spare_path
from .parameter_files import load_controller, load_plant
from .plant import Plant
from .simulation import SIGNALS, STEPPERS, SimulationResult, simulate

if TYPE_CHECKING:  # pragma: no cover
    from .monte_carlo import SweepResult

__all__ = ["main"]

#: The compensators ``ppr simulate --controller`` offers beside ppr, pid and p (tuned
#: defaults): those of the TOML config.
_COMPENSATORS = {name: make for name, make in CONTROLLER.items() if name not in ("ppr", "pid", "p")}


_PRESET_HELP = ("the simulated table, a name of ppr.presets (default: paper); each is Table 1's "
                "motor, amplifier, screw and sensor with a friction: "
                + "; ".join(f"{n}: {preset(n).keeps}" for n in presets.names()).replace("%", "%%"))
_PLANT_HELP = ("the simulated table from a plant file (TOML, units stated: ppr identify, "
               "ppr.Plant.save) instead of a preset (not with another --preset than paper)")


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="ppr",
        description="Simulate precision pointing with stick-slip friction: the PPR controller "
        "of Huang, Chen and Lee (JDSMC 2004) against PID on the paper's table. "
        "Units: mm, s, V, N m, rad.",
    )
    parser.add_argument("--version", action="version", version=f"ppr {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    rep = sub.add_parser(
        "reproduce",
        help="rerun every experiment of the paper; writes a report",
        description="Rerun the paper's experiments on the simulated table and write report.md, "
        "report.html (self-contained), PNG figures and results.json (every number, and the "
        "claims table under 'claims') into --out. Positions mm, time s, voltage V.",
    )
    rep.add_argument("--out", default="ppr-report", metavar="DIR",
                     help="output folder (default: ppr-report): new, empty, or written by ppr before; a folder holding other files is refused before the run and left untouched")
    rep.add_argument("--preset", default=presets.PAPER, metavar="NAME",
                     help=_PRESET_HELP)
    rep.add_argument("--plant", metavar="FILE.toml", help=_PLANT_HELP)
    rep.add_argument("--quick", action="store_true",
                     help="reduced run for tests, about 4 s on 2 cores (the full run: about 5 s)")
    rep.add_argument("--rescore", action="store_true",
                     help="score every preset's fidelity in this run (about 95 s of CPU: under a "
                     "minute on 2 idle cores, 4-5 minutes measured under a load of 7-11) instead "
                     "of reading the recorded scores")
    rep.add_argument("--fidelity-points", type=int, metavar="N",
                     help="neighbours per preset when rescoring (default: 16, --quick 3; each with 8 "
                     "tables, --quick 2); implies "
                     "--rescore")
    sim = sub.add_parser(
        "simulate",
        help="one closed-loop step response; prints its metrics",
        description="Simulate one step of the paper's table (a preset of ppr.presets; default: "
        "Table 1 as printed with LuGre friction) and print its step metrics.",
    )
    sim.add_argument("--controller", choices=["ppr", "pid", "p", *_COMPENSATORS], default="ppr",
                     help="ppr: Table 2; pid: the paper's best PID (1, 10, 0.003) unless "
                     "--kp/--ki/--kd are given; p: P control, Eq. 10; or a compensator with its "
                     "tuned defaults (ppr.VariablePPR, ppr.ImpulsiveControl, ppr.AntiHuntPID, "
                     "ppr.LuGreObserverPID, ppr.DitherPID), --kp/--ki/--kd replacing the gains "
                     "it has (default: ppr)")
    sim.add_argument("--step", type=float, default=0.1, metavar="MM",
                     help="reference step from rest at 0, mm (default: 0.1)")
    sim.add_argument("--controller-file", metavar="FILE.toml",
                     help="run the controller of this file (TOML, units stated: ppr design, "
                     "PPR.save) instead of --controller")
    sim.add_argument("--preset", default=presets.PAPER, metavar="NAME",
                     help=_PRESET_HELP)
    sim.add_argument("--plant", metavar="FILE.toml", help=_PLANT_HELP)
    sim.add_argument("--friction", choices=sorted(MODELS),
                     help="replace the preset's friction by this model's paper() preset, with "
                     "Table 1's levels (default: the preset's own; paper: lugre)")
    sim.add_argument("--duration", type=float, default=2.0, metavar="S",
                     help="length of the run, s (default: 2)")
    sim.add_argument("--sample-rate", type=float, default=250.0, metavar="HZ",
                     help="controller sample rate, Hz (default: 250)")
    sim.add_argument("--substep", type=float, default=10e-6, metavar="S",
                     help="integrator sub-step, s, 1e-6 to 1e-3 (default: 1e-5)")
    sim.add_argument("--stepper", choices=STEPPERS,
                     default="auto",
                     help="plant stepper: auto (adaptive for lugre, elastoplastic, gms or none "
                     "friction, fixed for the others), fixed sub-step (ROS2), exact (matrix exponentials and "
                     "located mode switches; stiction_spring or none friction only), or split "
                     "(cheaper explicit split step; lugre or none friction, a contact not stiff "
                     "at the sub-step: substep * sqrt(K_s / J) <= 0.5, checked), or adaptive "
                     "(RODAS3, ROS2 on a position-varying contact, with error-controlled step lengths up to 1 ms; lugre, "
                     "elastoplastic or none friction; GMS's own adaptive stepper for gms) (default: auto)")
    sim.add_argument("--step-tolerance", type=float, default=DEFAULT_STEP_TOLERANCE,
                     metavar="MM", help="local error per step of --stepper adaptive, mm, 1e-12 "
                     f"to 1e-3 (default: {DEFAULT_STEP_TOLERANCE:g})")
    sim.add_argument("--tolerance", type=float, default=1e-3, metavar="MM",
                     help="settling band, mm (default: 0.001, one sensor count)")
    sim.add_argument("--kp", type=float, metavar="V/MM", help="proportional gain, V/mm")
    sim.add_argument("--ki", type=float, metavar="V/(MM S)", help="integral gain (pid), V/(mm s)")
    sim.add_argument("--kd", type=float, metavar="V S/MM", help="derivative gain (pid), V s/mm")
    sim.add_argument("--ramp-reset", choices=["pulse", "motion", "never"],
                     help="when the PPR ramp resets (default: pulse)")
    sim.add_argument("--ramp-on-sign-change", choices=["unwind", "restart", "flip"],
                     help="what the PPR ramp does when the error changes sign while ramping: "
                     "unwind by S_r a sample (Eq. 19), restart from zero, or flip its sign (Eq. 18) "
                     f"(default: {PPR.paper().ramp_on_sign_change})")
    sim.add_argument("--plot", metavar="FILE.png",
                     help="also draw position [mm] and control [V] against time [s] to FILE.png")
    sim.add_argument("--csv", metavar="FILE",
                     help="also write every per-sample signal to FILE (CSV; units in the header)")
    swp = sub.add_parser(
        "sweep",
        help="Monte Carlo / parameter sweep from a TOML file; prints a summary",
        description="Run a Monte Carlo / grid sweep of step responses described by CONFIG.toml "
        "(see examples/sweep.toml): [base] plant \"paper\" (a preset, or a plant file \"plant.toml\", "
        "relative to CONFIG.toml), friction, controller "
        "(ppr|pid|p|variable_ppr|impulsive|anti_hunt_pid|lugre_observer_pid|dither_pid) and gains, reference (mm), duration (s), seed, "
        "tolerance (settling band, mm); [vary] dotted paths with distributions in the unit of "
        "the field (reference mm, plant.inertia N m s^2, friction levels N m, controller.kp V/mm, ...); [criteria] settled_within (s) and "
        "overshoot_below (mm); optional stepper (auto|fixed|exact|split|adaptive), step_tolerance (mm) and "
        "computation_delay (true: each u(k) one sample late). Prints a progress bar (on a "
        "terminal) and a summary table. Exit code 0 even when trials fail the criteria, 2 for a "
        "bad configuration, 1 when a chunk failed on the scheduler; Ctrl-C discards the run. "
        "A failed or interrupted sweep writes nothing, except with --out FILE.parquet, which streams "
        "the rows chunk by chunk and keeps the finished chunks for --resume.",
    )
    swp.add_argument("config", metavar="CONFIG.toml", help="the sweep configuration")
    swp.add_argument("--trials", type=int, metavar="N",
                     help="number of trials (default: base.trials, else the grid size)")
    swp.add_argument("--threads", type=int, metavar="N",
                     help="threads of the Rust engine (default: all cores; the results do not "
                     "depend on it)")
    swp.add_argument("--out", metavar="FILE",
                     help="save one row per trial to FILE: .npz or .csv (units in the header), "
                     "written at the end, checked before the run; if FILE cannot be written after "
                     "it, the rows go to a new file in the system temp folder, named in the error "
                     "(exit code 1). FILE.parquet (needs pyarrow) is a folder the rows stream into "
                     "as they come: one Parquet file per chunk (part-000000.parquet, ...; column "
                     "trial, each field's unit in its metadata) and the spec in _ppr_sweep.json; "
                     "memory stays a few chunks; a new or empty folder, or see --resume. With "
                     "--scheduler the workers write the chunks: FILE must be a path they reach")
    swp.add_argument("--resume", action="store_true",
                     help="with --out FILE.parquet: continue the sweep stopped there (crash, kill, "
                     "Ctrl-C): the configuration must be the one recorded (else exit code 2, naming "
                     "what differs); the finished chunks are kept, the rest run; the result is the "
                     "same, bit for bit, as an undisturbed run's")
    swp.add_argument("--stepper", choices=STEPPERS,
                     help="plant stepper of every trial: auto (adaptive where it runs the "
                     "friction model, else fixed), fixed sub-step, exact (stiction_spring "
                     "or none friction only) or split (LuGre or none, within its stability "
                     "bounds) or adaptive (error-controlled RODAS3 for LuGre, elasto-plastic or none; "
                     "GMS's own adaptive stepper for GMS) "
                     "(default: base.stepper, else auto)")
    swp.add_argument("--scheduler", metavar="ADDRESS",
                     help="run the chunks on a dask.distributed scheduler, e.g. tcp://host:8786; "
                     "a chunk whose worker is lost is rerun (the rows are the same bits), up to "
                     "the scheduler's allowed-failures; past that the sweep fails naming the chunk "
                     "(exit code 1) and writes nothing")
    swp.add_argument("--chunk-size", type=int, metavar="N",
                     help="trials per chunk (default: 1000; does not change the results)")
    compare_command.add_parser(sub)
    rig_commands.add_parsers(sub)
    cal = sub.add_parser(
        "calibrate",
        help="calibrate a friction family to the paper's seven claims (needs scipy)",
        description="Fit a friction family's parameters (levels within +-20 % of Table 1, "
        "stiffness N m/rad, Stribeck velocity rad/s, damping N m s/rad, ...) to the claims "
        "C1-C7 by differential evolution; prints every claim's margin and, with --out, records "
        "the run (parameters, settings, residuals) in a JSON file under the family's name.",
    )
    cal.add_argument("family", help="friction family: " + ", ".join(calibration_families()))
    cal.add_argument("--maxiter", type=int, default=12, metavar="N", help="generations (default: 12)")
    cal.add_argument("--popsize", type=int, default=5, metavar="N",
                     help="population per parameter (default: 5)")
    cal.add_argument("--seed", type=int, default=0, help="seed of the optimiser (default: 0)")
    cal.add_argument("--substep", type=float, default=10e-6, metavar="S",
                     help="integrator sub-step of the evaluations, s (default: 1e-5)")
    cal.add_argument("--threads", type=int, metavar="N", help="candidates at once (default: all cores)")
    cal.add_argument("--out", metavar="FILE.json", help="record the run in FILE.json")
    cal.add_argument("--neighbours", type=int, default=0, metavar="K",
                     help="robust fit: the cost of a candidate is its mean over K neighbours "
                     "(friction parameters +-5 %%, sub-steps 10 and 5 us in turn); K times slower "
                     "(default: 0, the candidate alone)")
    cal.add_argument("--start", metavar="FILE.json",
                     help="put the family's parameters recorded in FILE.json (instead of its "
                     "paper() preset) into the initial population: continue a calibration")
    return parser


def _plant(args: argparse.Namespace) -> tuple[Plant, str]:
    """The plant of ``--preset`` or ``--plant`` (not with another preset than the default)
    and how to name it."""
    if args.plant is not None:
        if args.preset != presets.PAPER:
            raise InvalidParameter(f"invalid parameter --preset = {args.preset}: not with --plant "
                                   f"{args.plant}; give one", "--preset", args.preset, "absent with --plant")
        return load_plant(args.plant), args.plant
    return presets.get(args.preset), args.preset


def _controller(args: argparse.Namespace) -> Any:
    if args.controller_file is not None:
        given = [f"--{o.replace('_', '-')}" for o in ("kp", "ki", "kd", "ramp_reset",
                                                        "ramp_on_sign_change")
                 if getattr(args, o) is not None]
        if args.controller != "ppr":
            given.insert(0, "--controller")
        if given:
            raise InvalidParameter(f"invalid parameter {given[0]}: not with --controller-file "
                                   f"{args.controller_file} (the file sets the controller)",
                                   given[0], str(getattr(args, given[0][2:].replace("-", "_"))),
                                   "absent with --controller-file")
        return load_controller(args.controller_file)
    if args.controller in _COMPENSATORS:
        c = _COMPENSATORS[args.controller]()
        fields = {f.name for f in dataclasses.fields(c)}
        gains = {g: getattr(args, g) for g in ("kp", "ki", "kd") if getattr(args, g) is not None}
        for g in gains:
            if g not in fields:
                raise InvalidParameter(f"invalid parameter controller.{g} = {gains[g]!r}: "
                                       f"--controller {args.controller} has no {g}",
                                       f"controller.{g}", repr(gains[g]),
                                       f"not given for --controller {args.controller}")
        return dataclasses.replace(c, **gains)
    if args.controller == "ppr":
        c = PPR.paper()
        changes = {}
        if args.kp is not None:
            changes["kp"] = args.kp
        for rule in ("ramp_reset", "ramp_on_sign_change"):
            if getattr(args, rule) is not None:
                changes[rule] = getattr(args, rule)
        return dataclasses.replace(c, **changes)
    if args.controller == "p":
        return PID(kp=1.0 if args.kp is None else args.kp)
    base = PID.paper()
    return PID(
        kp=base.kp if args.kp is None else args.kp,
        ki=base.ki if args.ki is None else args.ki,
        kd=base.kd if args.kd is None else args.kd,
    )


def _format(value: float, scale: float = 1.0, digits: int = 3) -> str:
    return "never" if math.isnan(value) else f"{value * scale:.{digits}f}"


def _check_output(parser: argparse.ArgumentParser, option: str, path: str | None) -> None:
    """Exit 2 before any work when an output file cannot be written."""
    if path is None:
        return
    if option == "--plot" and not path.lower().endswith(".png"):
        parser.error(f"--plot {path}: must be a .png file")
    try:
        check_writable(path)
    except WriteError as exc:
        parser.error(f"{option} {exc}")


def _simulate(args: argparse.Namespace) -> int:
    plant, plant_name = _plant(args)
    if args.friction is not None:
        plant = dataclasses.replace(plant, friction=model(args.friction).preset())
    friction = model_of(plant.friction).name
    controller = _controller(args)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = simulate(plant, controller, reference=args.step, duration=args.duration,
                          sample_rate=args.sample_rate, substep=args.substep, stepper=args.stepper,
                          step_tolerance=args.step_tolerance)
    for warning in caught:  # one line each (RangeWarning: the command left +-10 V)
        print(f"ppr simulate: warning: {warning.message}", file=sys.stderr)
    m = result.step_metrics(tolerance=args.tolerance)
    rows = [
        ("controller", repr(controller)),
        ("plant file" if args.plant else "preset", plant_name),
        ("friction", friction),
        ("step [mm]", f"{args.step:g}"),
        (f"settling time to +-{args.tolerance * 1e3:g} um [s]", _format(m.settling_time)),
        ("overshoot [%]", _format(m.overshoot, digits=2)),
        ("overshoot [um]", _format(m.overshoot_abs, 1e3, 2)),
        ("final error [um]", _format(m.final_error, 1e3, 2)),
        ("rise time 10-90 % [s]", _format(m.rise_time)),
    ]
    if getattr(controller, "_kind", None) in ("ppr", "variable_ppr"):
        rows += [
            ("samples in regions 0/I/II/III", "/".join(str(n) for n in m.region_samples)),
            ("pulses", str(m.pulse_count)),
            ("ramps", str(m.ramp_count)),
        ]
    width = max(len(k) for k, _ in rows)
    for key, value in rows:
        print(f"{key:<{width}}  {value}")
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        fig = result.plot()
        fig.suptitle(f"{type(controller).__name__} step of {args.step:g} mm, {plant_name}, {friction} friction")
        atomic_write(args.plot, lambda f: fig.savefig(f, format="png", dpi=110))
        print(f"{'plot':<{width}}  {args.plot}")
    if args.csv:
        _write_csv(result, args.csv)
        print(f"{'csv':<{width}}  {args.csv}")
    return 0


def _write_csv(result: SimulationResult, path: str) -> None:
    """Every per-sample signal, one row per sample; written whole or not at all."""
    import csv
    import io

    names = ["time", *SIGNALS]
    buffer = io.StringIO()
    writer = csv.writer(buffer)
    writer.writerow(["time [s]"] + [f"{n} [{SIGNALS[n]}]" for n in SIGNALS])
    columns = [getattr(result, n).tolist() for n in names]  # plain floats and ints
    writer.writerows(zip(*columns))
    atomic_write(path, buffer.getvalue().encode())


def _reproduce(args: argparse.Namespace) -> int:
    from .report import reproduce

    if args.fidelity_points is not None and args.fidelity_points < 1:
        print(f"ppr reproduce: error: --fidelity-points {args.fidelity_points}: must be >= 1", file=sys.stderr)
        return 2
    try:
        check_writable(args.out, folder=True)
    except WriteError as exc:
        print(f"ppr reproduce: error: --out {exc}", file=sys.stderr)
        return 2
    try:
        result = reproduce(args.out, quick=args.quick, plant=_plant(args)[0],
                           rescore=args.rescore, fidelity_points=args.fidelity_points)
    except WriteError:
        raise
    except OSError as exc:  # the folder went away or became read-only during the run
        raise WriteError(args.out, _one_line(exc)) from exc
    claims = [c for s in result.sections for c in s.claims]
    held = sum(c.holds for c in claims)
    print(f"wrote {result.folder}/report.md, report.html, results.json and "
          f"{sum(len(s.figures) for s in result.sections)} figures in {result.seconds:.0f} s; "
          f"{held} of {len(claims)} claims of the paper hold")
    for c in claims:
        if not c.holds:
            print(f"  does not hold: {c.name}: paper {c.paper}, simulated {c.value_text()}")
    return 0


def _sweep(args: argparse.Namespace) -> int:
    from .monte_carlo.config import ConfigError, load_config

    def fail(message: str, code: int = 2) -> int:
        print(f"ppr sweep: error: {' '.join(message.split())}", file=sys.stderr)
        return code

    try:
        cfg = load_config(args.config)
    except ConfigError as exc:
        return fail(str(exc))
    spec = cfg.spec
    if args.stepper is not None and args.stepper != spec.stepper:
        try:
            spec = dataclasses.replace(spec, stepper=args.stepper)
        except InvalidParameter as exc:
            return fail(f"--stepper {args.stepper}: {exc}")
    trials = args.trials if args.trials is not None else cfg.trials
    if trials is None and not spec.grid:
        return fail("base.trials: required when [vary] has no grid (or give --trials)")
    for option, value in (("--trials", args.trials), ("--threads", args.threads),
                          ("--chunk-size", args.chunk_size)):
        if value is not None and value < 1:
            return fail(f"{option} {value}: must be >= 1")
    ext = "" if args.out is None else os.path.splitext(args.out.rstrip("/\\"))[1].lower()
    stream = ext == ".parquet"
    if args.resume and not stream:
        return fail("--resume: needs --out FILE.parquet (the streamed sweep to continue)")
    if args.out is not None:
        if ext not in (".npz", ".csv", ".parquet"):
            return fail(f"--out {args.out}: must end in .npz, .csv or .parquet")
        if ext == ".parquet":
            try:
                import pyarrow  # noqa: F401
            except ImportError:
                return fail(f"--out {args.out}: .parquet needs pyarrow (pip install 'ppr[parquet]')")
        else:
            try:
                check_writable(args.out)
            except WriteError as exc:
                return fail(f"--out {exc}")
    executor, client = None, None
    if args.scheduler:
        try:
            from dask.distributed import Client
        except ImportError:
            return fail("--scheduler: needs dask.distributed (pip install 'dask[distributed]')")
        try:
            client = Client(args.scheduler, timeout=30)
        except OSError as exc:
            return fail(f"--scheduler {args.scheduler}: cannot connect: {exc}")
        executor = client.get_executor()
    from .monte_carlo.dataset import DatasetExists

    def kept() -> str:
        n = len(_parts(args.out)) if os.path.isdir(args.out) else 0
        return f"{n} finished chunks are kept in {args.out}: --resume runs the rest" if n else "no chunk finished"

    try:
        streaming = {"out": args.out, "resume": args.resume} if stream else {}
        result = spec.run(trials, threads=args.threads, executor=executor,
                          chunk_size=args.chunk_size, **streaming)
    except KeyboardInterrupt:
        print(f"ppr sweep: interrupted; {kept() if stream else 'nothing written'}", file=sys.stderr)
        return 130
    except SweepChunkFailed as exc:
        return fail(str(exc) if stream else f"{exc}; nothing written", code=1)
    except WriteError as exc:  # only a streamed sweep writes while it runs
        return fail(f"--out {exc}" if isinstance(exc, DatasetExists) else f"--out {exc}; {kept()}", code=1)
    except InvalidParameter as exc:  # --resume with another configuration
        return fail(f"--out {args.out}: {exc}")
    finally:
        if client is not None:
            client.close()
    print(result.summary(cfg.settled_within, cfg.overshoot_below))
    if stream:
        print(f"wrote {len(result)} rows to {args.out} "
              f"({len(_parts(args.out))} part files and _ppr_sweep.json)")
    elif args.out is not None:
        try:
            result.save(args.out)
        except WriteError as exc:
            return fail(f"{exc}; {_rescue(result, args.out)}", code=1)
        print(f"wrote {len(result)} rows to {args.out}")
    return 0


def _compare(args: argparse.Namespace) -> int:
    try:
        return compare_command.run(args)
    except WriteError:
        raise
    except OSError as exc:  # the folder went away or became read-only during the run
        raise WriteError(args.out, _one_line(exc)) from exc


def _parts(folder: str) -> list[str]:
    """The part files of a streamed sweep's folder."""
    return [n for n in os.listdir(folder) if n.startswith("part-") and n.endswith(".parquet")]


def _rescue(result: "SweepResult", out: str) -> str:
    """Save a finished sweep that ``out`` could not take to a new file in the system temp
    folder; says where (or that this failed too)."""
    try:
        spare = spare_path(out)
        result.save(spare)
    except WriteError as exc:
        return f"saving the {len(result)} rows elsewhere failed too: {exc}"
    return f"the {len(result)} rows were saved to {spare} instead"


def _one_line(exc: OSError) -> str:
    """An OS error as one line: its reason and, if it has one, the file it concerns."""
    reason = exc.strerror or str(exc).splitlines()[0]
    return f"{reason}: {exc.filename}" if exc.filename else reason


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``ppr`` command; returns the exit code (2 for bad arguments)."""
    parser = _parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    if args.command == "simulate":
        _check_output(parser, "--plot", args.plot)
        _check_output(parser, "--csv", args.csv)
    try:
        if args.command == "reproduce":
            return _reproduce(args)
        if args.command == "sweep":
            return _sweep(args)
        if args.command == "compare":
            return _compare(args)
        if args.command == "identify":
            return rig_commands.run_identify(args)
        if args.command == "design":
            return rig_commands.run_design(args)
        if args.command == "calibrate":
            from .fidelity.command import run

            try:
                import scipy  # noqa: F401
            except ImportError:
                print("ppr calibrate: error: needs SciPy: pip install 'ppr[calibrate]'", file=sys.stderr)
                return 2
            return run(args.family, maxiter=args.maxiter, popsize=args.popsize, seed=args.seed,
                       substep=args.substep, threads=args.threads, out=args.out, start=args.start,
                       neighbours=args.neighbours)
        return _simulate(args)
    except InvalidParameter as exc:
        print(f"ppr {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except WriteError as exc:  # after the work: the output could not be written
        print(f"ppr {args.command}: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
