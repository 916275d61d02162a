"""The six identification experiments as a rig runs them, and their log files.

What to record on a rig, one CSV file per experiment (:meth:`Log.to_csv`: the header
``time [s],voltage [V],position [mm]``, one row per controller sample: the time, the
voltage command ``u`` held over that sample, the position sensor's reading ``y``). Start
each from rest. The folder holds six files, by these names:

``step_forward.csv``, ``step_backward.csv`` (Eqs. 1-4: ``J``, ``D``, ``T_c``)
    Open loop, no reversal: the command steps through the levels :data:`STEP_LEVELS`
    (0.15, 0.6, 0.3, 1.0, 0.2, 0.8 V; negated for backward), each held :data:`STEP_HOLD`
    (0.25 s), logged at :data:`STEP_RATE` (2 kHz): 1.5 s, 3000 rows. The axis must slide
    through every level (the lowest above the breakaway voltage).
``breakaway_forward.csv``, ``breakaway_backward.csv`` (Eq. 5: ``u_m``, ``T_s``)
    Open loop from rest: a slow voltage ramp ``u = +-RAMP_SLOPE t`` (5 mV/s), logged at
    :data:`RAMP_RATE` (1 kHz), until the axis has clearly broken away and slides: to about
    1.15 times the breakaway voltage (on Table 1's plant 49 / 74 mV, 10 / 15 s).
``presliding_forward.csv``, ``presliding_backward.csv`` (Eq. 24: ``K_s``)
    Closed loop: P control with ``K_p`` = :data:`PRESLIDING_KP` (3 V/mm) on a position
    reference ramp of :data:`PRESLIDING_SPEED` (2 um/s, negated for backward) from the rest
    position, logged at :data:`PRESLIDING_RATE` (250 Hz), until 2 s past the breakaway
    (Fig. 12): the command rises slowly through the presliding regime to breakaway. The
    simulated template runs 1.5 ``T_s`` over the loading rate plus 2 s
    (:func:`presliding_run`; about 12 s forward and 18 s backward on Table 1's plant).

:func:`write_logs` runs exactly these on a simulated plant and writes the six files: the
template of what a rig should log. :func:`read_logs` reads such a folder and
:func:`from_folder` identifies Table 1 from it (:func:`ppr.identify.table1`).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Union

import numpy as np

from ..controllers import PID, OpenLoop
from ..errors import InvalidParameter
from ..files import staged_folder
from ..plant import Plant
from ..simulation import SimulationResult, simulate
from ._common import _invalid
from .constants import MotorConstants
from .log import Log
from .step_response import Method
from .table import Identification, table1

__all__ = ["LOG_NAMES", "presliding_run", "run_experiment", "write_logs", "read_logs", "from_folder"]

PathLike = Union[str, "os.PathLike[str]"]

STEP_LEVELS = (0.15, 0.6, 0.3, 1.0, 0.2, 0.8)  # V
STEP_HOLD, STEP_RATE = 0.25, 2000.0  # s, Hz
RAMP_SLOPE, RAMP_RATE = 5e-3, 1000.0  # V/s, Hz
PRESLIDING_SPEED, PRESLIDING_KP, PRESLIDING_RATE = 2e-3, 3.0, 250.0  # mm/s, V/mm, Hz
#: The breakaway ramp ends at this multiple of the plant's breakaway voltage.
RAMP_END = 1.15

#: The six logs, as the files are named (``NAME.csv``): experiment, then direction.
LOG_NAMES = ("step_forward", "step_backward", "breakaway_forward", "breakaway_backward",
             "presliding_forward", "presliding_backward")
#: The arguments of :func:`table1` that take them, in the same order.
_TABLE1_ARGUMENTS = ("steps_forward", "steps_backward", "ramp_forward", "ramp_backward",
                     "presliding_forward", "presliding_backward")


def run_experiment(plant: Plant, name: str) -> SimulationResult:
    """Run the experiment ``name`` (one of :data:`LOG_NAMES`) on ``plant`` (module notes),
    through the plant's own sensor (seeds 1, 2, 0 for steps, ramps, presliding)."""
    if name not in LOG_NAMES:
        raise _invalid("name", repr(name), "one of " + ", ".join(LOG_NAMES))
    kind, side = name.split("_")
    d = 1 if side == "forward" else -1
    if kind == "step":
        n = int(round(STEP_HOLD * STEP_RATE))
        u = np.concatenate([np.full(n, d * v) for v in STEP_LEVELS])
        return simulate(plant, OpenLoop(u), reference=0.0, duration=len(u) / STEP_RATE,
                        sample_rate=STEP_RATE, seed=1)
    if kind == "breakaway":
        per_volt = plant.amplifier_gain * plant.torque_constant / plant.resistance
        f = plant.friction
        end = RAMP_END * (f.static_forward if d > 0 else f.static_backward) / per_volt if f else 0.1
        duration = end / RAMP_SLOPE
        t = np.arange(int(duration * RAMP_RATE) + 1) / RAMP_RATE
        return simulate(plant, OpenLoop(d * RAMP_SLOPE * t), reference=0.0, duration=duration,
                        sample_rate=RAMP_RATE, seed=2)
    return presliding_run(plant, d)


def presliding_run(plant: Plant, direction: int, substep: float = 10e-6) -> SimulationResult:
    """Fig. 12's loading in one direction (``direction`` +1 or -1): a ``PRESLIDING_SPEED``
    position ramp under P control (``PRESLIDING_KP``) at ``PRESLIDING_RATE``, from rest.

    The one run behind every reading of the presliding range: the identification's log
    (Eq. 24), the report's presliding section and Fig. 12, and claim C6
    (:mod:`ppr.fidelity`). It lasts 1.5 ``T_s`` over the loading rate
    ``K_p v K_A K_T / R`` (N m/s) plus 2 s, long enough for the first breakaway (10 s without
    friction). Where the friction never drops (a contact that creeps), the first peak is
    the largest friction of the whole run, so the range read depends on this length.
    """
    friction = plant.friction
    if friction is None:
        duration = 10.0
    else:
        static = friction.static_forward if direction > 0 else friction.static_backward
        rate = PRESLIDING_KP * PRESLIDING_SPEED * plant.amplifier_gain * plant.torque_constant / plant.resistance
        duration = 1.5 * static / rate + 2.0
    return simulate(plant, PID(kp=PRESLIDING_KP), reference=lambda t: direction * PRESLIDING_SPEED * t,
                    duration=duration, sample_rate=PRESLIDING_RATE, substep=substep)


def write_logs(plant: Plant, folder: PathLike) -> Path:
    """Run the six identification experiments on the simulated ``plant`` and write their logs
    (the sensor's ``measured`` position) into ``folder`` as ``step_forward.csv``, ...,
    ``presliding_backward.csv`` (module notes), with ppr's manifest.

    ``folder`` must be new, empty or written by ppr before (:func:`ppr.files.staged_folder`):
    a folder holding other files is refused, nothing touched. Returns the folder.

    Raises
    ------
    ppr.files.WriteError
        ``folder`` is refused or cannot be written.
    """
    if not isinstance(plant, Plant):
        raise _invalid("plant", type(plant).__name__, "a ppr.Plant")
    runs = {name: run_experiment(plant, name) for name in LOG_NAMES}
    with staged_folder(folder, command="ppr.identify.write_logs") as staging:
        for name, run in runs.items():
            Log.from_result(run).to_csv(staging / f"{name}.csv")
    return Path(os.path.abspath(folder))


def read_logs(folder: PathLike) -> dict[str, Log]:
    """The six logs of ``folder`` (:data:`LOG_NAMES`, each ``NAME.csv``, :meth:`Log.from_csv`).

    Raises
    ------
    InvalidParameter
        ``folder`` is not a folder, a log is missing (naming it), or a log's header or rows
        are not as :meth:`Log.from_csv` reads them.
    """
    base = Path(folder)
    if not base.is_dir():
        raise _invalid("folder", repr(os.fspath(folder)), "a folder holding the six logs "
                       + ", ".join(f"{n}.csv" for n in LOG_NAMES))
    missing = [n for n in LOG_NAMES if not (base / f"{n}.csv").is_file()]
    if missing:
        raise _invalid("folder", repr(os.fspath(folder)), "a folder holding the six logs "
                       + ", ".join(f"{n}.csv" for n in LOG_NAMES), f"missing: {', '.join(n + '.csv' for n in missing)}")
    return {n: Log.from_csv(base / f"{n}.csv") for n in LOG_NAMES}


def from_folder(folder: PathLike, motor: MotorConstants | Plant | None = None, *,
                method: Method = "armature") -> Identification:
    """Identify Table 1 from the six logs of ``folder`` (:func:`read_logs`, :func:`table1`).

    Parameters
    ----------
    folder : str or path-like
    motor : MotorConstants or Plant, optional
        The data-sheet constants; default Table 1's (:meth:`MotorConstants.paper`).
    method : {"armature", "first_order"}
        Of :func:`step_response`.

    Raises
    ------
    InvalidParameter
        As :func:`read_logs` and :func:`table1`, naming the log (its file name, e.g.
        ``step_forward.position``).
    """
    logs = read_logs(folder)
    arguments = dict(zip(_TABLE1_ARGUMENTS, LOG_NAMES))
    try:
        return table1(MotorConstants.paper() if motor is None else motor,
                      **{a: logs[n] for a, n in arguments.items()}, method=method)
    except InvalidParameter as exc:  # named by table1's argument: name the file instead
        name = exc.name or ""
        head, _, rest = name.partition(".")
        if head not in arguments:
            raise
        label = arguments[head] + (f".{rest}" if rest else "")
        message = str(exc).replace(f"parameter {name} ", f"parameter {label} ", 1)
        raise InvalidParameter(f"{message} (log {os.path.join(os.fspath(folder), arguments[head] + '.csv')})",
                               label, exc.value, exc.allowed) from None
