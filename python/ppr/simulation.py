"""The closed-loop simulation and its result."""

from __future__ import annotations

import reprlib
import warnings
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

from ._core import (
    sample_times as _sample_times,
    simulate as _simulate,
    simulate_python as _simulate_python,
    step_metrics as _step_metrics,
    DEFAULT_STEP_TOLERANCE,
)
from .controllers import AnyController, is_builtin, python_controller
from .errors import InvalidParameter, RangeWarning
from .plant import Plant

if TYPE_CHECKING:  # pragma: no cover
    import pandas

__all__ = ["simulate", "SimulationResult", "StepMetrics", "SIGNALS", "STEPPERS", "AMPLIFIER_RANGE"]

#: The range of a real voltage amplifier, V, where the plant sets no ``voltage_limit``: a
#: result whose command leaves ``+-AMPLIFIER_RANGE`` warns (:class:`ppr.RangeWarning`).
AMPLIFIER_RANGE = 10.0

#: The names of the plant steppers (``stepper=``), the default first; the core checks them.
STEPPERS: tuple[str, ...] = ("auto", "fixed", "exact", "split", "adaptive")

#: Per-sample signals of a :class:`SimulationResult`, with units.
SIGNALS: dict[str, str] = {
    "reference": "mm",
    "position": "mm",
    "measured": "mm",
    "control": "V",
    "region": "-",
    "velocity_estimate": "mm/s",
    "current": "A",
    "speed": "rad/s",
    "friction_torque": "N m",
}


@dataclass(frozen=True)
class StepMetrics:
    """Metrics of a step from the initial position to the final reference.

    Correspondence with python-control's ``step_info``: ``settling_time`` ~ ``SettlingTime``
    (but with an absolute band in mm instead of 2 % of the step), ``overshoot`` =
    ``Overshoot`` (percent), ``rise_time`` = ``RiseTime`` (10-90 %), ``peak`` / ``peak_time``
    = ``Peak`` / ``PeakTime``.

    Attributes
    ----------
    settling_time : float
        First sample time from which ``|r - y| <= tolerance`` holds to the end (true
        position), s; NaN if never.
    overshoot : float
        Largest excursion beyond the final reference, percent of the step.
    overshoot_abs : float
        The same, mm.
    final_error : float
        ``r - y`` at the last sample, mm.
    rise_time : float
        10 % to 90 % of the step, s; NaN if not reached.
    peak, peak_time : float
        Largest travel in the step's direction (mm) and its time (s).
    region_samples : tuple of int
        Samples in PPR regions 0, I, II, III.
    pulse_count : int
        Runs of consecutive region-I samples (each is one variable-width pulse).
    ramp_count : int
        Runs of region-II samples; single region-0 samples do not split a ramp.
    longest_stuck : float
        Longest stuck period, s: the longest run of samples over which the measured position
        does not change while the measured error ``|r - y_m|`` lies in ``stuck_band`` (the
        paper's long-lasting 2-3 um PID errors), counted to the first sample after it (or the
        last sample); 0 if none.
    tolerance : float
        The settling band used, mm.
    stuck_band : (float, float)
        The error band of ``longest_stuck``, mm.
    """

    settling_time: float
    overshoot: float
    overshoot_abs: float
    final_error: float
    rise_time: float
    peak: float
    peak_time: float
    region_samples: tuple[int, int, int, int]
    pulse_count: int
    ramp_count: int
    longest_stuck: float
    tolerance: float
    stuck_band: tuple[float, float] = (1.5e-3, 4e-3)

    def __repr__(self) -> str:
        """Every field with its unit; a time never reached reads "never" (not nan)."""
        def num(value: float, unit: str) -> str:
            return "never" if value != value else f"{value:.6g} {unit}"

        low, high = self.stuck_band
        return (f"StepMetrics(settling_time={num(self.settling_time, 's')}, "
                f"overshoot={num(self.overshoot, '%')}, overshoot_abs={num(self.overshoot_abs, 'mm')}, "
                f"final_error={num(self.final_error, 'mm')}, rise_time={num(self.rise_time, 's')}, "
                f"peak={num(self.peak, 'mm')}, peak_time={num(self.peak_time, 's')}, "
                f"region_samples={self.region_samples} samples in 0/I/II/III, "
                f"pulse_count={self.pulse_count}, ramp_count={self.ramp_count}, "
                f"longest_stuck={num(self.longest_stuck, 's')}, tolerance={self.tolerance:g} mm, "
                f"stuck_band=({low:g}, {high:g}) mm)")


@dataclass(frozen=True)
class SimulationResult:
    """Per-sample output of :func:`simulate` (one entry per sample ``t = k T``, ``k = 0..N``).

    In the spirit of python-control's ``TimeResponseData``: ``.time`` and named signals,
    ``.to_pandas()``, ``.plot()``.

    Attributes
    ----------
    time : ndarray
        s.
    reference, position, measured : ndarray
        ``r``, true table position ``y`` and the sensor's reading, mm.
    control : ndarray
        Controller output ``u(k)``, V (the plant sees it clipped to ``voltage_limit``, and one
        sample later with ``computation_delay``).
    region : ndarray of int8
        PPR region 0-3, -1 for other controllers.
    velocity_estimate : ndarray
        First difference of ``measured`` (Eq. 6), mm/s.
    current, speed, friction_torque : ndarray
        Armature current (A), motor speed (rad/s), friction torque ``T_f`` (N m).
    refinements : int
        Integrator sub-steps split because the fixed step could not follow the dynamics;
        0 means plain fixed-step ROS2 throughout.
    capped_samples : int
        Samples where ``stepper="exact"`` hit its cap of 64 mode switches per sample and
        finished the sample in the mode reached, without locating further switches (only a
        degenerate contact, ``T_c = T_s``, chattering between stick and slip asks for that);
        0 means every switch was located. Always 0 with the fixed step.
    steps : int
        Steps ``stepper="adaptive"`` accepted over the run (its rejected, retried steps are
        ``refinements``); 0 for the other steppers.
    plant, controller, sample_rate, substep, seed : the inputs of the run.
    peak_voltage : float
        The largest ``|control|``, V (property).
    voltage_range : float
        The range of the amplifier, V (property): the plant's ``voltage_limit``, or
        :data:`AMPLIFIER_RANGE` (10 V) where it sets none.
    leaves_voltage_range : bool
        Whether the voltage the plant saw left ``voltage_range`` (property): only possible
        without a ``voltage_limit`` (with one the plant sees the command clipped, as from a
        real amplifier). Such a result holds for no real table; :func:`simulate` warns
        with :class:`ppr.RangeWarning`.

    ``repr()`` and ``print()`` show a summary of a few lines, not the arrays.
    """

    time: np.ndarray
    reference: np.ndarray
    position: np.ndarray
    measured: np.ndarray
    control: np.ndarray
    region: np.ndarray
    velocity_estimate: np.ndarray
    current: np.ndarray
    speed: np.ndarray
    friction_torque: np.ndarray
    refinements: int
    capped_samples: int
    steps: int
    plant: Plant = field(repr=False)
    controller: AnyController = field(repr=False)
    sample_rate: float = 250.0
    substep: float = 10e-6
    seed: int = 0

    @property
    def peak_voltage(self) -> float:
        """The largest ``|control|`` of the run, V."""
        return float(np.max(np.abs(self.control))) if len(self.control) else 0.0

    @property
    def voltage_range(self) -> float:
        """The amplifier's range, V: the plant's ``voltage_limit``, else :data:`AMPLIFIER_RANGE`."""
        limit = self.plant.voltage_limit
        return AMPLIFIER_RANGE if limit is None else float(limit)

    @property
    def leaves_voltage_range(self) -> bool:
        """Whether the voltage the plant saw (the command, clipped to a ``voltage_limit`` if
        the plant has one) left :attr:`voltage_range`."""
        # with a limit the plant never sees more than it: only an unlimited command can leave
        return self.plant.voltage_limit is None and self.peak_voltage > AMPLIFIER_RANGE

    def __repr__(self) -> str:
        """A few lines: the run, the controller, the step's outcome and the command's peak."""
        n = len(self.time)
        duration = float(self.time[-1] - self.time[0]) if n else 0.0
        controller = repr(self.controller)
        if len(controller) > 100:
            controller = controller[:95] + " ...)"
        lines = [f"SimulationResult: {duration:g} s at {self.sample_rate:g} Hz, {n} samples",
                 f"  controller {controller}"]
        if n:
            m = self.step_metrics()
            settling = "never" if m.settling_time != m.settling_time else f"{m.settling_time:.3f} s"
            lines.append(f"  reference {self.reference[0]:g} -> {self.reference[-1]:g} mm: final error "
                         f"{m.final_error * 1e3:.3g} um, settling to +-1 um {settling}")
            peak = f"  peak command {self.peak_voltage:.3g} V"
            if self.leaves_voltage_range:
                peak += f", beyond the +-{self.voltage_range:g} V of a real amplifier"
            elif self.peak_voltage > self.voltage_range:
                peak += f", clipped to the plant's +-{self.voltage_range:g} V"
            lines.append(peak)
        return "\n".join(lines)

    def step_metrics(self, tolerance: float = 1e-3,
                     stuck_band: tuple[float, float] = (1.5e-3, 4e-3)) -> StepMetrics:
        """Step-response metrics settled within ``tolerance`` (mm, > 0; default one 1 um
        count), stuck periods within the measured error band ``stuck_band`` (mm,
        ``0 <= low <= high``; default 1.5-4 um)."""
        low, high = stuck_band
        m = _step_metrics(self.time, self.reference, self.position, self.measured,
                          self.region, tolerance, (low, high))
        m["region_samples"] = tuple(m["region_samples"])
        return StepMetrics(tolerance=float(tolerance), stuck_band=(float(low), float(high)), **m)

    def to_pandas(self) -> "pandas.DataFrame":
        """The signals as a DataFrame indexed by time (s); needs pandas."""
        try:
            import pandas as pd
        except ImportError as exc:  # pragma: no cover - depends on the environment
            raise ImportError("to_pandas() needs pandas: pip install 'ppr[pandas]'") from exc
        frame = pd.DataFrame({name: getattr(self, name) for name in SIGNALS})
        frame.index = pd.Index(self.time, name="time")
        return frame

    def plot(self, axes: Any = None, *, regions: bool = True) -> Any:
        """Position and control against time; PPR regions shaded. Needs matplotlib.

        Parameters
        ----------
        axes : pair of matplotlib Axes, optional
            Where to draw (position, control); new figure if None.
        regions : bool
            Shade the PPR regions (I pulse, II ramp, III target).

        Returns
        -------
        matplotlib.figure.Figure
        """
        import matplotlib.pyplot as plt

        if axes is None:
            fig, axes = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
        else:
            fig = axes[0].figure
        pos, ctl = axes
        pos.plot(self.time, self.reference, "k--", lw=0.8, label="reference r")
        pos.plot(self.time, self.position, label="position y")
        pos.step(self.time, self.measured, where="post", lw=0.8, label="measured")
        pos.set_ylabel("position [mm]")
        pos.legend(loc="best")
        ctl.step(self.time, self.control, where="post", label="control u")
        ctl.set_ylabel("control [V]")
        ctl.set_xlabel("time [s]")
        if regions:
            shade_regions(ctl, self)
        ctl.legend(loc="best")
        return fig


#: Shading of the PPR regions I-III in plots: colour and label.
REGION_COLOURS = {1: ("tab:red", "I pulse"), 2: ("tab:green", "II ramp"), 3: ("0.6", "III target")}


def shade_regions(ax: Any, run: "SimulationResult", alpha: float = 0.15) -> None:
    """Shade the samples of ``run`` spent in PPR regions I-III on ``ax`` (full height)."""
    for code, (colour, label) in REGION_COLOURS.items():
        on = run.region == code
        if on.any():
            ax.fill_between(run.time, 0, 1, where=on, step="post", color=colour, alpha=alpha,
                            transform=ax.get_xaxis_transform(), label=label)


_ALLOWED_REFERENCE = "a number, an array of numbers or a function of the sample times (mm)"


def _numbers(reference: Any, shown: str) -> np.ndarray:
    """``reference`` as floats; strings, bools, None and other non-numbers are rejected
    (``np.asarray(..., dtype=float)`` alone would read ``"0.1"`` as 0.1 and True as 1).
    ``shown``: the value as the error message names it."""
    values = np.asarray(reference)
    if values.dtype.kind not in "iuf":
        raise InvalidParameter(
            f"invalid parameter reference = {shown}: must be {_ALLOWED_REFERENCE}",
            "reference", shown, _ALLOWED_REFERENCE,
        )
    return values.astype(float, copy=False)


def _reference_array(reference: Any, duration: Any, sample_rate: Any, substep: Any) -> np.ndarray:
    if type(reference) is float or type(reference) is int:
        return np.array([reference], dtype=float)
    if callable(reference):
        t = _sample_times(duration, sample_rate, substep)  # checks the run's size first
        out = reference(t)
        values = _numbers(out, f"{reprlib.repr(reference)} returning {reprlib.repr(out)}")
        return np.broadcast_to(values, t.shape).astype(float)
    values = _numbers(reference, reprlib.repr(reference))
    if values.ndim > 1:
        raise InvalidParameter(
            f"invalid parameter reference with shape {values.shape}: must be a number or a 1-d array (mm)",
            "reference", str(values.shape), "a number or a 1-d array (mm)",
        )
    return np.atleast_1d(values)


def simulate(
    plant: Plant,
    controller: AnyController,
    *,
    reference: float | np.ndarray | Callable[[np.ndarray], np.ndarray],
    duration: float,
    sample_rate: float = 250.0,
    substep: float = 10e-6,
    seed: int = 0,
    computation_delay: bool = False,
    stepper: str = "auto",
    step_tolerance: float = DEFAULT_STEP_TOLERANCE,
) -> SimulationResult:
    """Simulate the sampled closed loop.

    The controller reads the sensor at ``t = k T`` and its output is held (zero-order hold)
    over ``[k T, (k+1) T)``; everything starts at rest at position 0.

    Parameters
    ----------
    plant : Plant
        The axis, its friction and its sensor.
    controller : PID, PPR, OpenLoop, object with ``step``, or callable
        The controller. Besides ppr's own (also :mod:`ppr.pulse_compensators`), one written in Python: an object with
        ``step(reference, measured) -> voltage`` and optionally ``reset()`` (called once
        before the run) and an integer ``region`` (read after each step into
        ``result.region``; see :class:`ppr.StepController`), or a plain function
        ``f(time, reference, measured) -> voltage`` (s, mm, mm -> V). It is called once per
        sample with the sensor reading the built-in controllers see, and the run holds the
        GIL (well under 1 us per sample on top of the callback's own time:
        ``benches/python_controller.py`` measured 0.04 us at a low load and 0.2-0.6 us under
        a load of 10 on 2 cores; BENCHMARKS.md). An exception
        it raises propagates unchanged, with a note naming the sample and its time.
    reference : float, array or callable
        ``r`` in mm: a constant (a step at t = 0), one value per sample (``N + 1`` values,
        ``N = round(duration * sample_rate)``), or a function of the sample times (s).
    duration : float
        s, in (0, 3600].
    sample_rate : float
        ``F_s``, Hz (paper: 250).
    substep : float
        Integrator sub-step, s, in [1e-6, 1e-3] and at most the sample period; the step used
        is the largest no longer that divides the sample period evenly.
    seed : int
        Seed of the sensor noise (ChaCha8), >= 0.
    computation_delay : bool
        Apply ``u(k)`` one sample late.
    stepper : {"auto", "fixed", "exact", "split", "adaptive"}
        How the plant is advanced over a sample: ``"auto"`` (the default): chosen per run from the friction model, ``"adaptive"`` for
        :class:`~ppr.LuGre`, :class:`~ppr.ElastoPlastic`, :class:`~ppr.GMS` and no friction,
        ``"fixed"`` for the others (Coulomb, stiction spring); both keep the paper's six steps within 0.2 nm
        of a tight reference with identical readings (BENCHMARKS.md); ``"fixed"``, the fixed sub-step
        ``substep`` (ROS2, every friction model; the reference of the tests); ``"exact"``, matrix exponentials with the mode
        switches located to round-off (``substep`` unused), only for
        :class:`~ppr.StictionSpring` friction or none; ``"split"``, a cheaper explicit split
        step at the fixed ``substep`` (predicted speed, exact current and bristle
        relaxations, explicit mechanics; second order), only for :class:`~ppr.LuGre`
        friction without ``variation`` and ``dwell``, or none. It is stable only where the
        contact is not stiff at the sub-step, and each run checks that from the parameters:
        ``substep * sqrt(K_s / J) <= 0.5`` (``K_s`` the larger stiffness, N m/rad, ``J`` the
        inertia, N m s^2), ``substep * c / J <= 0.5`` with
        ``c = bristle_damping + viscous + max(D) + K_T K_B / R`` (N m s/rad), and the
        contact's damping at least four times the scheme's own anti-damping; a run outside
        raises :class:`InvalidParameter` naming ``substep`` (or
        ``plant.friction.bristle_damping``) and the bound, it does not fall back;
        ``"adaptive"``, the third-order L-stable Rosenbrock method RODAS3 (ROS2, a W-method,
        where the contact varies with position: the sparse Jacobian leaves out its
        derivative in the angle) with error-controlled step lengths (1 ns to 1 ms, at most the
        sample period; ``substep`` then only sets the work budget, that of the fixed step), for
        :class:`~ppr.LuGre` and :class:`~ppr.ElastoPlastic` friction (with or without
        ``variation`` and ``dwell``), :class:`~ppr.GMS` friction (its own adaptive stepper on
        the same error control, element transitions located inside the steps) or none; each
        sample instant is hit exactly and the step
        sequence depends only on the inputs (bit-identical across ``simulate``, ``Axis`` and
        sweeps). Other friction models are refused by name.
    step_tolerance : float
        The local error ``stepper="adaptive"`` allows per step, mm of table position, in
        [1e-12, 1e-3] (default 2e-9 mm: within 0.02 nm of a tight reference, with identical
        readings, on the six paper steps; see BENCHMARKS.md); the speed and current
        scales follow from it. Checked for every stepper, used by that one only.

    Returns
    -------
    SimulationResult

    Raises
    ------
    InvalidParameter
        Any input outside its range, or not a number where a number is expected (a string,
        a bool, None: ``reference="0.1"`` is rejected, not read); the message names it, its
        value and the range. A ``controller`` that is none of the above; a Python
        controller's output that is not a finite number (naming ``controller``, the sample
        and its time; the run stops there).
    SimulationDiverged
        The run ran away (a state or voltage not finite or beyond 1e12, or the sub-step
        refinement out of budget): raised at the sample where it shows, naming the time, the
        state and the controller output there. Cure: a ``Plant.voltage_limit``, smaller
        gains, or a shorter ``substep``. A returned result holds only finite numbers.
    KeyboardInterrupt
        Ctrl-C (or any signal handler that raises) during a run: the run stops within about
        0.1 s and nothing is returned. Python signal handlers run during the run.

    Warns
    -----
    RangeWarning
        The plant has no ``voltage_limit`` and the command left +-10 V
        (:data:`AMPLIFIER_RANGE`), the range of a real amplifier: the run is returned, but
        it holds for no real table (``result.leaves_voltage_range``). Set the plant's
        ``voltage_limit``.
    """
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**64:
        raise InvalidParameter(
            f"invalid parameter seed = {seed!r}: must be an integer in [0, 2**64)",
            "seed", repr(seed), "an integer in [0, 2**64)",
        )
    # a float is one constant value as it is; the core checks it like an array's
    r = reference if type(reference) is float else np.ascontiguousarray(
        _reference_array(reference, duration, sample_rate, substep), dtype=float)
    if is_builtin(controller):
        out = _simulate(plant, controller, r, duration, sample_rate, substep, int(seed),
                        computation_delay, str(stepper), step_tolerance)
    else:
        call, takes_time, region_of = python_controller(controller)
        reset = getattr(controller, "reset", None) if not takes_time else None
        if callable(reset):
            reset()
        out = _simulate_python(plant, controller, call, takes_time, region_of, r, duration,
                               sample_rate, substep, int(seed), computation_delay, str(stepper),
                               step_tolerance)
    # the core returns every field, its arrays read-only, in field order, and the peak
    # command: it becomes the frozen result's __dict__ (no __init__, no copy)
    peak = out.pop("peak_voltage")
    result = object.__new__(SimulationResult)
    object.__setattr__(result, "__dict__", out)
    if peak > AMPLIFIER_RANGE and plant.voltage_limit is None:  # result.leaves_voltage_range
        warnings.warn(
            f"the command reached {peak:.3g} V, beyond the +-{AMPLIFIER_RANGE:g} V of a "
            "real amplifier, on a plant without voltage_limit: the result holds for no real table "
            "(set Plant.voltage_limit to the amplifier's)",
            RangeWarning, stacklevel=2)
    return result
