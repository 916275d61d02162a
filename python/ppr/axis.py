"""The plant stepped sample by sample from the user's own loop: :class:`Axis`."""

from __future__ import annotations

from dataclasses import dataclass
import numpy as np

from ._core import DEFAULT_STEP_TOLERANCE
from ._core import Axis as _CoreAxis
from .errors import InvalidParameter
from .plant import Plant

__all__ = ["Axis", "AxisState"]


@dataclass(frozen=True)
class AxisState:
    """The plant state of an :class:`Axis` at its current sample.

    Attributes
    ----------
    current : float
        Armature current, A.
    angle : float
        Motor angle, rad (the table position is ``screw_ratio * angle``, mm).
    speed : float
        Motor speed, rad/s.
    friction_torque : float
        Friction torque ``T_f``, N m.
    bristle : float
        Friction state: the bristle (or spring) deflection ``z``, rad; 0 for friction models
        without one (Coulomb, none). GMS elements are not shown.
    """

    current: float
    angle: float
    speed: float
    friction_torque: float
    bristle: float


class Axis:
    """A simulated axis stepped one sample at a time: voltage in (V), measurement out (mm).

    The plant of :func:`ppr.simulate` without the controller, so that the controller can be
    the user's own code: the same plant stepper, zero-order hold, voltage limit,
    computation delay and seeded sensor. It is also how a controller meant for the real rig
    is tried on the simulated one with the same code: write the loop once against an object
    with ``step(volts) -> measured_mm`` and ``measured``, and pass it the rig's driver or an
    ``Axis``.

    The axis starts at ``t = 0`` at rest at position 0 with the first measurement taken
    (``axis.measured``). ``step(u)`` holds ``u`` over ``[t, t + T)``, ``T = 1 / sample_rate``
    (clipped to ``plant.voltage_limit``; with ``computation_delay`` the voltage of the
    previous step is held instead, 0 V on the first), then reads the sensor at ``t + T`` and
    returns that reading. With ``c = ppr.PPR.paper().stepper()`` the loop ::

        y = axis.measured                # sample 0, t = 0
        for k in range(N):
            u = c.step(r, y)             # u(k) from y(k)
            y = axis.step(u)             # y(k + 1), t = (k + 1) T

    gives ``ppr.simulate(plant, ppr.PPR.paper(), reference=r, duration=N * T)``'s
    ``position``, ``measured`` and ``control`` bit for bit (samples ``0..N``; ``simulate``
    also records ``u(N)``, which one more ``c.step(r, y)`` gives).

    Parameters
    ----------
    plant : Plant
        The axis, its friction and its sensor.
    sample_rate : float
        ``F_s``, Hz (paper: 250).
    substep : float
        Integrator sub-step, s, as in :func:`ppr.simulate`.
    seed : int
        Seed of the sensor noise (ChaCha8), >= 0; the same stream as ``simulate``'s.
    computation_delay : bool
        Hold each step's voltage one sample late.
    stepper : {"auto", "fixed", "exact", "split", "adaptive"}
        The plant stepper, as in :func:`ppr.simulate`.
    step_tolerance : float
        The local error ``stepper="adaptive"`` allows per step, mm, as in
        :func:`ppr.simulate`.

    Raises
    ------
    InvalidParameter
        Any input outside its range, naming it; from :meth:`step`, a voltage that is not a
        finite number (naming ``voltage``).
    SimulationDiverged
        From :meth:`step`: the state ran away (not finite, or beyond 1e12) or the sub-step
        refinement passed the budget of a ``simulate`` run of the samples so far, at the
        sample where it shows. The axis then raises the same error on every step until
        :meth:`reset`.

    Examples
    --------
    A controller written for the rig, run on the simulated axis:

    >>> import ppr
    >>> def point(axis, target_mm, samples):
    ...     c = ppr.PPR.paper().stepper()
    ...     y = axis.measured
    ...     for _ in range(samples):
    ...         y = axis.step(c.step(target_mm, y))
    ...     return y
    >>> axis = ppr.Axis(ppr.Plant.paper())
    >>> abs(point(axis, 0.1, 500) - 0.1) <= 1e-3
    True
    >>> axis.time
    2.0
    """

    def __init__(self, plant: Plant, *, sample_rate: float = 250.0, substep: float = 10e-6,
                 seed: int = 0, computation_delay: bool = False, stepper: str = "auto",
                 step_tolerance: float = DEFAULT_STEP_TOLERANCE) -> None:
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**64:
            raise InvalidParameter(
                f"invalid parameter seed = {seed!r}: must be an integer in [0, 2**64)",
                "seed", repr(seed), "an integer in [0, 2**64)",
            )
        if not isinstance(plant, Plant):
            raise InvalidParameter(
                f"invalid parameter plant = {plant!r}: must be a ppr.Plant",
                "plant", repr(plant), "a ppr.Plant",
            )
        self._axis = _CoreAxis(plant, sample_rate, substep, int(seed), bool(computation_delay),
                               str(stepper), step_tolerance)
        self.plant = plant
        self.sample_rate = float(sample_rate)
        self.substep = float(substep)
        self.seed = int(seed)
        self.computation_delay = bool(computation_delay)
        self.stepper = str(stepper)
        self.step_tolerance = float(step_tolerance)

    def step(self, voltage: float) -> float:
        """Hold ``voltage`` (V) over one sample period; the measurement after it, mm."""
        return self._axis.step(voltage)

    def reset(self) -> None:
        """Back to ``t = 0`` at rest, the sensor noise restarted from the seed and the first
        measurement taken again."""
        self._axis.reset()

    @property
    def time(self) -> float:
        """The time of the current sample, ``k T``, s."""
        return self._axis.time

    @property
    def samples(self) -> int:
        """Steps since the start or the last reset."""
        return self._axis.samples

    @property
    def position(self) -> float:
        """The true table position, mm."""
        return self._axis.position

    @property
    def measured(self) -> float:
        """The sensor's reading at the current sample, mm."""
        return self._axis.measured

    @property
    def applied(self) -> float:
        """The voltage held over the last step (after D/A resolution, limit and delay), V; 0 at
        the start."""
        return self._axis.applied

    @property
    def state(self) -> AxisState:
        """The plant state at the current sample (A, rad, rad/s, N m, rad)."""
        return AxisState(*self._axis.state)

    @property
    def refinements(self) -> int:
        """Sub-steps split by the refinement test so far (as ``SimulationResult.refinements``)."""
        return self._axis.refinements

    @property
    def capped_samples(self) -> int:
        """Samples where ``stepper="exact"`` hit its cap of mode switches so far."""
        return self._axis.capped_samples

    @property
    def steps(self) -> int:
        """Steps ``stepper="adaptive"`` accepted so far (0 for the other steppers)."""
        return self._axis.steps

    def __repr__(self) -> str:
        return (f"Axis(t={self.time:g} s, position={self.position:.6g} mm, "
                f"measured={self.measured:.6g} mm, sample_rate={self.sample_rate:g} Hz)")
