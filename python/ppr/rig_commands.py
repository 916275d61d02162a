"""``ppr identify`` and ``ppr design``: a rig's logs to a plant file, a plant file to a PPR
controller file (the parser is :mod:`ppr.cli`'s)."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from . import design, identify
from .errors import InvalidParameter
from .files import WriteError, check_writable
from .friction_registry import MODELS
from .parameter_files import load_plant, save_controller

__all__ = ["add_parsers", "run_identify", "run_design"]

_MODELS = [n for n, m in MODELS.items() if m.kind is not None]


def add_parsers(subcommands: Any) -> None:
    """Add ``identify`` and ``design`` to the subcommands of ``ppr``."""
    ide = subcommands.add_parser(
        "identify",
        help="identify Table 1 (J, D, T_c, T_s, K_s) from a folder of six rig logs; writes a plant file",
        description="Identify J, D (Eqs. 1-4), T_c (Eq. 4), T_s (Eq. 5) and K_s (Eq. 24), forward "
        "and backward, from the six CSV logs in FOLDER (step_forward.csv, step_backward.csv, "
        "breakaway_forward.csv, breakaway_backward.csv, presliding_forward.csv, "
        "presliding_backward.csv; header 'time [s],voltage [V],position [mm]'; the protocol: "
        "ppr.identify.protocol, the user guide's 'Your own rig', and ppr.identify.write_logs, which "
        "writes them for a simulated plant). Prints the identified values, each fit's quality and, "
        "where the procedure is known to read the chosen friction model off, a warning with the "
        "size of that bias (measured on Table 1's plant). Writes --out, a plant file (TOML, units "
        "stated) for --plant FILE, ppr design and ppr.Plant.load: the identified values, the "
        "data-sheet constants as given, everything else from the friction model's preset, listed "
        "under [assumed].",
    )
    ide.add_argument("folder", metavar="FOLDER", help="the folder of the six logs")
    ide.add_argument("--out", required=True, metavar="PLANT.toml", help="the plant file to write")
    ide.add_argument("--friction", choices=_MODELS, default="lugre",
                     help="the friction model of the plant file; what the logs do not identify "
                     "(Stribeck velocity, bristle damping, ...) comes from its Table 1 preset "
                     "(default: lugre)")
    ide.add_argument("--motor", metavar="PLANT.toml",
                     help="a plant file whose data-sheet constants (K_A, K_B, K_T, R, L, G_r) the "
                     "identification takes as known (default: Table 1's)")
    ide.add_argument("--method", choices=["armature", "first_order"], default="armature",
                     help="the step-response model: with the armature inductance L (default) or "
                     "the paper's first-order Eq. (2)")
    des = subcommands.add_parser(
        "design",
        help="PPR parameters from a plant file by the paper's rules (Secs. 3.2-3.6); writes a controller file",
        description="Design the PPR controller for the plant in PLANT.toml by the paper's rules "
        "(ppr.design.controller): u_PL = 2 u_m (Sec. 3.4), E_I whole sensor counts below the "
        "presliding range G_r T_s / K_s (Sec. 3.5.1), E_II half a count (Sec. 3.6), S_r = u_m / "
        "(F_s T_r) (Eq. 28); V_s and K_p given. Prints each parameter with its rule and writes "
        "--out, a controller file (TOML, units stated, the rule beside each value) for ppr "
        "simulate --controller-file and ppr.PPR.load.",
    )
    des.add_argument("plant", metavar="PLANT.toml", help="the plant file (ppr identify, ppr.Plant.save)")
    des.add_argument("--out", required=True, metavar="CTRL.toml", help="the controller file to write")
    des.add_argument("--sample-rate", type=float, default=250.0, metavar="HZ",
                     help="F_s, the controller's sample rate, Hz (default: 250)")
    des.add_argument("--ramp-time", type=float, default=0.2, metavar="S",
                     help="T_r, the time the ramp may take to reach u_m, s (Eq. 28; default: 0.2)")
    des.add_argument("--stick-velocity", type=float, default=0.05, metavar="MM/S",
                     help="V_s, mm/s (Sec. 3.2; default: 0.05, Table 2)")
    des.add_argument("--kp", type=float, default=1.0, metavar="V/MM",
                     help="K_p, V/mm (Sec. 3.3; default: 1, Table 2)")
    des.add_argument("--breakaway-rounding", type=float, metavar="V",
                     help="round u_m to a multiple of this, V (the paper's 'about 0.05 V': 0.01; "
                     "default: no rounding)")


def _fail(command: str, message: str, code: int = 2) -> int:
    print(f"ppr {command}: error: {message}", file=sys.stderr)
    return code


def run_identify(args: argparse.Namespace) -> int:
    """``ppr identify``: exit code 0, 2 for bad logs or arguments (before writing)."""
    try:
        check_writable(args.out)
    except WriteError as exc:
        return _fail("identify", f"--out {exc}")
    motor = None if args.motor is None else identify.MotorConstants.from_plant(load_plant(args.motor))
    ident = identify.from_folder(args.folder, motor, method=args.method)
    warnings = identify.bias_warnings(args.friction)
    print(ident.table())
    print("fit quality:")
    for line in ident.quality():
        print(f"  {line}")
    for w in warnings:
        print(w, file=sys.stderr)
    source = "Table 1's" if args.motor is None else args.motor
    header = [f"Identified by ppr identify from {args.folder} (data-sheet constants: {source});",
              f"friction model {args.friction}.", *warnings]
    ident.save_plant(args.out, args.friction, header=header)
    assumed = ident.assumed(args.friction)
    print(f"wrote {args.out}: {args.friction} friction; assumed (not identified): "
          + ", ".join(k.split(".")[-1] for k in assumed))
    return 0


def run_design(args: argparse.Namespace) -> int:
    """``ppr design``: exit code 0, 2 for a bad plant file or argument."""
    try:
        check_writable(args.out)
    except WriteError as exc:
        return _fail("design", f"--out {exc}")
    plant = load_plant(args.plant)
    try:
        d = design.controller(plant, sample_rate=args.sample_rate, ramp_time=args.ramp_time,
                              stick_velocity=args.stick_velocity, kp=args.kp,
                              breakaway_rounding=args.breakaway_rounding)
    except InvalidParameter as exc:
        raise InvalidParameter(f"{args.plant}: {exc}", exc.name, exc.value, exc.allowed) from None
    rules = d.parameter_rules()
    notes = {f"controller.{name}": rule for name, rule in rules.items() if name != "breakaway_voltage"}
    notes["controller.pulse_level"] += f"; {rules['breakaway_voltage']}"
    notes["controller.ramp_reset"] = "when u_r returns to 0 (the paper leaves it open; ppr's default)"
    notes["controller.ramp_on_sign_change"] = ("what u_r does when e changes sign while ramping "
                                               "(Eq. 18 against Eq. 19; ppr's default)")
    save_controller(d.controller, args.out, notes=notes,
                    header=[f"Designed by ppr design from {args.plant} (Secs. 3.2-3.6):", *d.rules()])
    for line in d.rules():
        print(line)
    print(d.table())
    print(f"wrote {args.out}")
    return 0
