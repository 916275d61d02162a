"""Controllers, sample by sample: measured position in (mm), voltage out (V).

Each parameter object runs in :func:`ppr.simulate` and, through :meth:`stepper`, against a
real axis with the same Rust code::

    c = ppr.PPR.paper().stepper(sample_rate=250.0)
    u = c.step(reference_mm, measured_mm)   # volts, once per sample
    c.region                                 # 0-3 for PPR

A controller written in Python runs in :func:`ppr.simulate` and :class:`ppr.MonteCarlo`
too: an object with ``step(reference, measured) -> voltage`` (:class:`StepController`) or a
plain function ``f(time, reference, measured) -> voltage`` (:data:`ControllerFunction`).
"""

from __future__ import annotations

import reprlib
from dataclasses import dataclass
from typing import Any, Callable, ClassVar, Literal, Protocol, Sequence, Union, runtime_checkable

import numpy as np

from ._core import (
    ControllerStepper as _ControllerStepper,
    validate_controller as _validate_controller,
)
from .parameter_description import described
from .errors import InvalidParameter
from .numeric_fields import checked, is_number
from .parameter_toml import read_file, write_file

__all__ = ["PID", "PPR", "OpenLoop", "Controller", "ControllerStepper", "StepController",
           "ControllerFunction", "AnyController", "is_builtin", "python_controller", "save"]

ControllerStepper = _ControllerStepper


class _Steppable:
    #: A controller file names the class by ``kind = "<_kind>"`` (:mod:`ppr.parameter_files`).
    _kind_key: ClassVar[str] = "kind"

    def stepper(self, sample_rate: float = 250.0) -> _ControllerStepper:
        """A stateful controller for a real axis at ``sample_rate`` (Hz).

        Returns
        -------
        ControllerStepper
            With ``step(reference, measured) -> volts`` (positions in mm), ``region``
            (0-3 for PPR and the pulse compensators, -1 otherwise), ``ramp`` (PPR's ``u_r`` in
            V) and ``reset()``.
        """
        return _ControllerStepper(self, sample_rate)

    def save(self, path: str) -> None:
        """Write the controller's parameters to the TOML file ``path``, each with its unit
        (whole or not at all; :mod:`ppr.parameter_files`)."""
        save(self, path)

    @classmethod
    def load(cls, path: str) -> Any:
        """The controller of this class in the TOML file ``path`` (:meth:`save`, ``ppr
        design``); :func:`ppr.load_controller` reads any.

        Raises
        ------
        InvalidParameter
            A file of another controller, an unknown or missing key, a wrong unit or a value
            out of range, naming the key and the file.
        """
        return read_file("controller", path, (cls,))[0]


def save(controller: Any, path: str) -> None:
    """Write a controller of one of ppr's controller classes (:func:`check_file_controller`) to
    the TOML file ``path`` (as its ``save``; :func:`ppr.load_controller` reads it back whatever
    its class).

    Raises
    ------
    InvalidParameter
        ``controller`` is not one of ppr's controller classes (naming ``controller``).
    """
    check_file_controller(controller)
    write_file("controller", controller, path)


def check_file_controller(controller: Any) -> None:
    """Refuse what a controller file cannot hold: anything but an object of one of ppr's
    controller classes, each of which a file names by its ``kind``
    (:data:`ppr.parameter_files.CONTROLLER_CLASSES`; a subclass of one is refused too).

    Raises
    ------
    InvalidParameter
        Naming ``controller``.
    """
    if not (is_builtin(controller) and "_kind" in vars(type(controller))):
        allowed = ("one of ppr's controllers: ppr.PID, ppr.PPR, ppr.OpenLoop or a compensator of "
                   "ppr.pulse_compensators or ppr.pid_compensators")
        raise InvalidParameter(f"invalid parameter controller = {type(controller).__name__}: must be {allowed}",
                               "controller", type(controller).__name__, allowed)


@described("pid")
@dataclass(frozen=True)
class PID(_Steppable):
    """Discrete PID; ``PID(kp=1.0)`` is the paper's P controller (Eq. 10).

    At sample period ``T``: ``I(k) = I(k-1) + T e(k)`` (backward Euler, so ``e(k)`` acts at
    once); ``D(k) = -(y(k) - y(k-1)) / T`` on the measurement (default: no kick when the
    reference steps) or ``(e(k) - e(k-1)) / T`` on the error; ``D(0) = 0``;
    ``u(k) = kp e(k) + ki I(k) + kd D(k)`` with ``e = r - y``. No derivative filter and no
    anti-windup, as in the paper. Any finite gain is allowed; one so large that the loop runs
    away raises :class:`ppr.SimulationDiverged`, which a ``Plant.voltage_limit`` cures for
    the plant (the integral, without anti-windup, still overflows at absurd ``ki``).

    Parameters
    ----------
    kp : float
        ``K_p``, V/mm, >= 0.
    ki : float
        ``K_i``, V/(mm s), >= 0.
    kd : float
        ``K_d``, V s/mm, >= 0.
    derivative : {"measurement", "error"}
        What the derivative differentiates.
    """

    kp: float
    ki: float = 0.0
    kd: float = 0.0
    derivative: Literal["measurement", "error"] = "measurement"

    def __post_init__(self) -> None:
        checked(self, _validate_controller)

    @classmethod
    def paper(cls) -> "PID":
        """The best PID of the paper's 80-candidate search (Sec. 4): (1, 10, 0.003)."""
        return cls(kp=1.0, ki=10.0, kd=0.003)


@described("ppr")
@dataclass(frozen=True)
class PPR(_Steppable):
    """The PPR controller (proportional, pulse, ramp), Table 2.

    With ``e = r - y`` (measured) and ``v`` the first difference of Eq. (6):

    * region 0, ``|v| > V_s``: ``u = K_p e`` (Eq. 10);
    * region I, ``|e| > E_I`` and stuck: ``u = K_p e + u_PL sign(e)`` (Eq. 15), one sample at a
      time, so successive region-I samples form a wider pulse (Sec. 3.4);
    * region II, ``E_II < |e| <= E_I`` and stuck: ``u_r(k) = sign(e(k)) S_r + u_r(k-1)``,
      ``u = K_p e + u_r`` (Eqs. 17-19); when the error has changed sign against ``u_r``, as
      ``ramp_on_sign_change`` says;
    * region III, ``|e| <= E_II`` and stuck: ``u = K_p e + u_R``, the ramp held (Eq. 31).

    Thresholds compare with a relative slack of 1e-9, so a quantised error equal to ``E_I``
    up to round-off (0.1 - 0.097 mm) counts as equal, as Eq. (16) says.

    Parameters
    ----------
    kp : float
        ``K_p``, V/mm.
    stick_velocity : float
        ``V_s``, mm/s (Eq. 7).
    pulse_error_limit : float
        ``E_I``, mm (Eq. 14).
    target_tolerance : float
        ``E_II``, mm, <= ``pulse_error_limit`` (Eqs. 13, 30).
    pulse_level : float
        ``u_PL``, V (Eq. 15).
    ramp_slope : float
        ``S_r``, V/sample (Eq. 28).
    ramp_reset : {"pulse", "motion", "never"}
        When ``u_r`` returns to zero, which the paper leaves open. ``"motion"``: at every
        region-0 sample; with a 1 um sensor at 250 Hz any change of count reads as
        ``|v| >= 0.25 mm/s > V_s``, so this throws the ramp away at each count it gains.
        ``"pulse"`` (default): at every region-I sample, so each approach that follows a pulse
        ramps from zero while count changes during a ramp keep it. ``"never"``: only by
        ``reset()``. On the six steps of Fig. 14 with the paper presets ``"motion"`` settles
        (to 1 um) in up to 0.69 s, ``"pulse"`` and ``"never"`` within 0.25 s (0.35 s with
        ``ramp_on_sign_change="unwind"``; ``tests/test_controllers.py`` measures this); ``"pulse"`` is the default because it
        does not carry a ramp from one approach into the next.
    ramp_on_sign_change : {"unwind", "restart", "flip"}
        What ``u_r`` does at a region-II sample whose error has the sign opposite to
        ``u_r(k-1)`` (an overrun while ramping); independent of ``ramp_reset``. Eqs. 17-18
        write the ramp as ``u_r = sign(e) S_r t``, Eq. 19 as an accumulation; they differ only
        here. ``"unwind"``: Eq. 19 read literally, ``u_r(k) = sign(e(k)) S_r + u_r(k-1)``,
        so the ramp shrinks by ``S_r`` a sample and keeps pushing the old way until it crosses
        zero. ``"restart"`` (default): ``t`` starts again, ``u_r(k) = sign(e(k)) S_r``, then
        grows by ``S_r`` a sample in the new direction. ``"flip"``: ``t`` runs on,
        ``u_r(k) = sign(e(k)) (|u_r(k-1)| + S_r)``. ``"restart"`` is the default because
        Sec. 4 says the ~1 um overrun "triggered the second ramp", which "drove the system back
        to the target within 0.2 s": a new ramp, not the first one unwinding or turned round.
        ``benches/ramp_readings.py`` measures the three on the presets (on ``Plant.paper()``
        the slowest slip correction is 0.016 s restarting, 0.084 s unwinding; flipping turns
        the ramp into a limit cycle that never settles).
    """

    kp: float
    stick_velocity: float
    pulse_error_limit: float
    target_tolerance: float
    pulse_level: float
    ramp_slope: float
    ramp_reset: Literal["pulse", "motion", "never"] = "pulse"
    ramp_on_sign_change: Literal["unwind", "restart", "flip"] = "restart"

    def __post_init__(self) -> None:
        checked(self, _validate_controller)

    @classmethod
    def paper(cls) -> "PPR":
        """Table 2: V_s 0.05 mm/s, K_p 1 V/mm, E_I 3 um, E_II 0.5 um, u_PL 0.1 V, S_r 1 mV/sample;
        the ramp resets at each pulse and restarts when the error changes sign (class notes)."""
        return cls(
            kp=1.0,
            stick_velocity=0.05,
            pulse_error_limit=3e-3,
            target_tolerance=0.5e-3,
            pulse_level=0.1,
            ramp_slope=1e-3,
        )


@described("open_loop")
@dataclass(frozen=True)
class OpenLoop(_Steppable):
    """Plays ``voltages[k]`` (V) at sample ``k``; past the end the last value is held.

    For identification tests and replay of logged commands.

    Parameters
    ----------
    voltages : sequence of float
        At least one finite voltage, V.
    """

    voltages: tuple[float, ...]

    def __init__(self, voltages: Sequence[float] | np.ndarray) -> None:
        # not "0.1" read as 0.1, nor True as 1: an array by its dtype, anything else by its items
        listed = not isinstance(voltages, np.ndarray)
        values = np.ravel(np.asarray(voltages, dtype=object if listed else None))
        if not (all(is_number(v, integer=False) for v in values) if listed
                else values.dtype.kind in "iuf"):
            shown = reprlib.repr(voltages)
            allowed = "a sequence of finite numbers (V), at least one"
            raise InvalidParameter(f"invalid parameter controller.voltages = {shown}: must be {allowed}",
                                   "controller.voltages", shown, allowed)
        object.__setattr__(self, "voltages", tuple(float(v) for v in values))
        checked(self, _validate_controller)


Controller = Union[PID, PPR, OpenLoop]


@runtime_checkable
class StepController(Protocol):
    """A controller written in Python, as :func:`ppr.simulate` runs it.

    ``step(reference, measured)`` is called once per sample with the reference and the
    sensor's reading (mm) and returns the voltage (V). Optional: ``reset()``, called once
    before each run (so one object can run several times); an integer attribute ``region``
    (or None for -1), read after each step into ``SimulationResult.region``. A
    :class:`ControllerStepper` (``ppr.PPR.paper().stepper()``) is one.
    """

    def step(self, reference: float, measured: float) -> float:
        """The voltage (V) for reference and measured position (mm)."""
        ...  # pragma: no cover


#: A controller written as a plain function ``f(time, reference, measured) -> voltage``
#: (s, mm, mm -> V), called once per sample.
ControllerFunction = Callable[[float, float, float], float]

#: What ``controller`` of :func:`ppr.simulate` and :class:`ppr.MonteCarlo` takes.
AnyController = Union[PID, PPR, OpenLoop, StepController, ControllerFunction]

_ALLOWED = ("ppr.PID, ppr.PPR, ppr.OpenLoop, an object with step(reference, measured) -> voltage, "
            "or a function f(time, reference, measured) -> voltage")


def is_builtin(controller: Any) -> bool:
    """Whether ``controller`` is one of ppr's parameter objects (run by the Rust core alone):
    these, and the compensators of :mod:`ppr.pulse_compensators` and
    :mod:`ppr.pid_compensators` (all have :meth:`stepper`)."""
    return isinstance(controller, _Steppable)


def python_controller(controller: Any) -> tuple[Callable[..., Any], bool, Any]:
    """How the core calls a controller written in Python: ``(call, takes_time, region_of)``.

    An object with ``step`` is called as ``step(reference, measured)`` (even if it is also
    callable), its ``region`` read after each step when it has one; a plain callable as
    ``f(time, reference, measured)``.

    Raises
    ------
    InvalidParameter
        ``controller`` is neither (naming ``controller``).
    """
    if not isinstance(controller, type):  # a class is callable, but not a controller
        step = getattr(controller, "step", None)
        if callable(step):
            return step, False, controller if hasattr(controller, "region") else None
        if callable(controller):
            return controller, True, None
    raise InvalidParameter(f"invalid parameter controller = {controller!r}: must be {_ALLOWED}",
                           "controller", repr(controller), _ALLOWED)
