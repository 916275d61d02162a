"""All of Table 1 from the six logs, and the :class:`Identification` that holds it."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from ..errors import InvalidParameter
from ..plant import Plant
from ._common import _invalid
from .breakaway import BreakawayFit, breakaway
from .constants import MotorConstants, _motor
from .log import Log, _log
from .presliding import PreslidingFit, presliding
from .step_response import Method, StepResponseFit, step_response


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
            fit = func(t, u, y, mc, **kw)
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
