"""All of Table 1 from the six logs, and the :class:`Identification` that holds it."""

from __future__ import annotations

import dataclasses
import os
import warnings
from dataclasses import dataclass, field
from typing import Sequence, Union

import numpy as np

from ..friction_registry import MODELS
from ..errors import InvalidParameter
from ..plant import Plant, Sensor
from ._common import _invalid
from .breakaway import BreakawayFit, breakaway
from .constants import MotorConstants, _motor
from .log import Log, _check_position_units, _log
from .presliding import PreslidingFit, presliding
from .step_response import Method, StepResponseFit, step_response

PathLike = Union[str, "os.PathLike[str]"]

#: The friction fields the six logs identify (the rest of a model comes from its preset).
IDENTIFIED_FRICTION = ("coulomb_forward", "coulomb_backward", "static_forward", "static_backward",
                       "stiffness_forward", "stiffness_backward")
#: The plant fields they identify; the data-sheet constants are given, not identified.
IDENTIFIED_PLANT = ("inertia", "damping_forward", "damping_backward")
_DATA_SHEET = ("screw_ratio", "amplifier_gain", "back_emf_constant", "torque_constant", "inductance",
               "resistance")


@dataclass(frozen=True)
class Identification:
    """The Table 1 quantities identified from the six logs, with the fits behind them.

    Attributes
    ----------
    motor : MotorConstants
        The data-sheet constants used.
    inertia : float
        ``J``, N m s^2: mean of the two directions.
    inertia_forward, inertia_backward : float
        ``J`` from each direction's steps, N m s^2.
    damping_forward, damping_backward : float
        ``D``, N m/(rad/s).
    coulomb_forward, coulomb_backward : float
        ``T_c`` magnitudes, N m.
    static_forward, static_backward : float
        ``T_s`` magnitudes, N m.
    stiffness_forward, stiffness_backward : float
        ``K_s``, N m/rad.
    steps, breakaways, preslidings : pairs (forward, backward)
        The fits.
    """

    motor: MotorConstants
    inertia: float
    inertia_forward: float
    inertia_backward: float
    damping_forward: float
    damping_backward: float
    coulomb_forward: float
    coulomb_backward: float
    static_forward: float
    static_backward: float
    stiffness_forward: float
    stiffness_backward: float
    steps: tuple[StepResponseFit, StepResponseFit] = field(repr=False)
    breakaways: tuple[BreakawayFit, BreakawayFit] = field(repr=False)
    preslidings: tuple[PreslidingFit, PreslidingFit] = field(repr=False)

    @property
    def breakaway_voltage(self) -> tuple[float, float]:
        """``u_m`` forward and backward, V (Eq. 5)."""
        return (self.breakaways[0].breakaway_voltage, self.breakaways[1].breakaway_voltage)

    @property
    def presliding_range(self) -> tuple[float, float]:
        """Eq. (24) at ``u_r = u_m``: ``G_r T_s / K_s`` forward and backward, mm."""
        g = self.motor.screw_ratio
        return (g * self.static_forward / self.stiffness_forward,
                g * self.static_backward / self.stiffness_backward)

    @property
    def sensor_resolution(self) -> float:
        """The quantum seen in the presliding logs, mm (0 if they are not quantised)."""
        return max(p.resolution for p in self.preslidings)

    def table(self) -> str:
        """Table 1's identified rows as text."""
        rows = [
            ("J", "N m s^2", self.inertia_forward, self.inertia_backward),
            ("D", "N m/(rad/s)", self.damping_forward, self.damping_backward),
            ("T_c", "N m", self.coulomb_forward, self.coulomb_backward),
            ("T_s", "N m", self.static_forward, self.static_backward),
            ("K_s", "N m/rad", self.stiffness_forward, self.stiffness_backward),
            ("u_m", "V", *self.breakaway_voltage),
        ]
        lines = ["quantity  forward      backward     unit"]
        lines += [f"{s:<8}  {f:<11.5g}  {b:<11.5g}  {unit}" for s, unit, f, b in rows]
        return "\n".join(lines)

    def quality(self) -> list[str]:
        """How well each fit explains its log, one line per log: R^2 and the RMS residual of
        the signal it fits (:class:`FitQuality`)."""
        out = []
        for side, k in (("forward", 0), ("backward", 1)):
            s, b, p = self.steps[k], self.breakaways[k], self.preslidings[k]
            q = s.quality
            out.append(f"step_{side}: J, D, T_c ({s.method} model) fitted to the {q.signal}: R^2 = "
                       f"{q.r_squared:.6f}, rms residual {q.rms_residual:.3g} ({100 * q.nrmse:.2f} % of its "
                       f"range), position rms {s.position_rms:.3g} mm, {q.samples} samples; Eq. (4) "
                       f"T_c at {len(s.coulomb_steps)} steps {min(s.coulomb_steps):.4g} to "
                       f"{max(s.coulomb_steps):.4g} N m")
            q = b.quality
            out.append(f"breakaway_{side}: u_m = {b.breakaway_voltage * 1e3:.2f} mV (+- "
                       f"{b.voltage_uncertainty * 1e3:.2f} mV detection lag), ramp line R^2 = "
                       f"{q.r_squared:.6f}, rms {q.rms_residual:.3g} V")
            q = p.quality
            out.append(f"presliding_{side}: K_s from {p.displacement_range * 1e3:.2f} um over "
                       f"{p.voltage_range * 1e3:.2f} mV: R^2 = {q.r_squared:.4f}, rms residual "
                       f"{q.rms_residual * 1e3:.3g} um, {q.samples} samples")
        return out

    def plant(self, friction: str = "lugre") -> Plant:
        """The identified plant, with the friction model ``friction``.

        ``J`` (the mean of the two directions), ``D``, ``T_c``, ``T_s`` and ``K_s`` per
        direction as identified, the motor constants as given (:attr:`motor`) and the sensor
        quantum seen in the presliding logs; every other value (the model's Stribeck velocity,
        bristle damping, ..., the sensor noise, no voltage limit) from the model's Table 1
        preset (:data:`ppr.friction_registry.MODELS`, :meth:`ppr.Sensor.paper`), as
        :meth:`assumed` lists them. The coulomb model has no stiffness: ``K_s`` is not used.
        For a GMS, ``K_s`` sets its ``stiffness_*`` fields.

        Raises
        ------
        InvalidParameter
            ``friction`` is not a friction model name, or the identified values are not a
            valid plant of that model (named).
        """
        model = _model(friction)
        fields = {f.name for f in dataclasses.fields(model)}
        values = {k: getattr(self, k) for k in IDENTIFIED_FRICTION if k in fields}
        m = self.motor
        return Plant(
            inertia=self.inertia, damping_forward=self.damping_forward,
            damping_backward=self.damping_backward,
            **{k: getattr(m, k) for k in _DATA_SHEET},
            friction=dataclasses.replace(model, **values),
            sensor=Sensor(resolution=self.sensor_resolution or Sensor.paper().resolution,
                          noise_std=Sensor.paper().noise_std),
            voltage_limit=None,
        )

    def assumed(self, friction: str = "lugre") -> dict[str, str]:
        """The values of :meth:`plant` that were not identified, by dotted key
        (``plant.friction.bristle_damping``), each with where it comes from."""
        model = _model(friction)
        source = f"not identified, from the {friction} preset {type(model).__name__}.paper()"
        out = {f"plant.friction.{f.name}": source for f in dataclasses.fields(model)
               if f.name not in IDENTIFIED_FRICTION and getattr(model, f.name) is not None}
        if not self.sensor_resolution:
            out["plant.sensor.resolution"] = "not seen in the logs (not quantised), from Sensor.paper()"
        out["plant.sensor.noise_std"] = "not identified, from Sensor.paper()"
        out["plant.voltage_limit"] = "not identified: no limit (set your amplifier's, V)"
        return out

    def save_plant(self, path: PathLike, friction: str = "lugre", *, header: Sequence[str] = ()) -> Plant:
        """Write :meth:`plant` to the TOML file ``path`` (:meth:`ppr.Plant.save`), with the
        values of :meth:`assumed` under ``[assumed]`` and marked ASSUMED beside them, the
        given data-sheet constants marked as given, and ``header`` plus :meth:`quality` as
        comments at the top. Returns the plant."""
        from ..parameter_files import save_plant

        plant = self.plant(friction)
        notes = {f"plant.{k}": "given (data sheet), not identified" for k in _DATA_SHEET}
        notes["plant.inertia"] = (f"identified: mean of {self.inertia_forward:.6g} forward and "
                                  f"{self.inertia_backward:.6g} backward")
        for k in IDENTIFIED_PLANT[1:]:
            notes[f"plant.{k}"] = "identified"
        for k in IDENTIFIED_FRICTION:
            if hasattr(plant.friction, k):
                notes[f"plant.friction.{k}"] = "identified"
        if self.sensor_resolution:
            notes["plant.sensor.resolution"] = "identified: the quantum of the presliding logs"
        lines = [*header, "Fit quality:", *("  " + q for q in self.quality())]
        save_plant(plant, path, assumed=self.assumed(friction), notes=notes, header=lines)
        return plant


def _model(friction: str):  # type: ignore[no-untyped-def]
    models = {n: m.preset for n, m in MODELS.items() if m.kind is not None}
    if friction not in models:
        raise _invalid("friction", repr(friction), "one of " + ", ".join(models))
    return models[friction]()


# --------------------------------------------------------------------------------------
# all of Table 1


def table1(
    motor: MotorConstants | Plant,
    *,
    steps_forward: Log | Sequence[np.ndarray],
    steps_backward: Log | Sequence[np.ndarray],
    ramp_forward: Log | Sequence[np.ndarray],
    ramp_backward: Log | Sequence[np.ndarray],
    presliding_forward: Log | Sequence[np.ndarray],
    presliding_backward: Log | Sequence[np.ndarray],
    method: Method = "armature",
) -> Identification:
    """All of Table 1 from six logs: steps, breakaway ramps and presliding ramps per direction.

    Runs :func:`step_response`, :func:`breakaway` and :func:`presliding` (the latter with
    the direction's identified ``T_c``). Each log is a :class:`Log` or a
    ``(time, voltage, position)`` triple; each must move in its named direction.

    Returns
    -------
    Identification

    Raises
    ------
    InvalidParameter
        As the three functions, naming the log (e.g. ``steps_forward.position``), or a log
        that moves the other way.
    """
    mc = _motor(motor)

    def run(name: str, expected: int, func, log, **kw):  # type: ignore[no-untyped-def]
        t, u, y = _log(name, log)
        try:
            _check_position_units(t, u, y, mc)
            with warnings.catch_warnings(), np.errstate(all="ignore"):
                warnings.simplefilter("ignore", RuntimeWarning)
                try:
                    fit = func(t, u, y, mc, **kw)
                except (np.linalg.LinAlgError, FloatingPointError, ZeroDivisionError, OverflowError) as exc:
                    raise _invalid("position", "a log the fit cannot explain",
                                   "a log of the experiment in mm, V and s",
                                   f"the fit failed: {type(exc).__name__}: {exc}") from None
        except InvalidParameter as exc:
            label = f"{name}.{exc.name}" if exc.name else name
            raise InvalidParameter(str(exc).replace(f"parameter {exc.name} ", f"parameter {label} ", 1),
                                   label, exc.value, exc.allowed) from exc
        if fit.direction != expected:
            raise _invalid(name, "a log moving " + ("forward" if fit.direction > 0 else "backward"),
                           "a log moving " + ("forward" if expected > 0 else "backward"))
        return fit

    sf = run("steps_forward", 1, step_response, steps_forward, method=method)
    sb = run("steps_backward", -1, step_response, steps_backward, method=method)
    bf = run("ramp_forward", 1, breakaway, ramp_forward)
    bb = run("ramp_backward", -1, breakaway, ramp_backward)
    pf = run("presliding_forward", 1, presliding, presliding_forward, coulomb=sf.coulomb)
    pb = run("presliding_backward", -1, presliding, presliding_backward, coulomb=sb.coulomb)
    return Identification(
        motor=mc,
        inertia=0.5 * (sf.inertia + sb.inertia),
        inertia_forward=sf.inertia,
        inertia_backward=sb.inertia,
        damping_forward=sf.damping,
        damping_backward=sb.damping,
        coulomb_forward=sf.coulomb,
        coulomb_backward=sb.coulomb,
        static_forward=bf.static_friction,
        static_backward=bb.static_friction,
        stiffness_forward=pf.stiffness,
        stiffness_backward=pb.stiffness,
        steps=(sf, sb),
        breakaways=(bf, bb),
        preslidings=(pf, pb),
    )
