"""Exceptions of ppr.

Every error ppr raises on purpose derives from :class:`PprError` (defined in the bottom layer,
:mod:`ppr.ppr_error`, and re-exported here), each also from the builtin exception of its kind:

* :class:`InvalidParameter` (also a ``ValueError``): an input outside its allowed range,
  found before anything runs;
* :class:`SimulationDiverged` (also an ``ArithmeticError``): valid inputs whose run ran away
  (its state or voltage became non-finite or absurd, or its sub-step refinement ran out of
  budget). It is not an ``InvalidParameter``: the parameters are each allowed, their
  combination is what fails, so code that screens inputs with ``except InvalidParameter``
  does not silently swallow a runaway;
* :class:`SweepChunkFailed` (also a ``RuntimeError``): a chunk of a sweep run on an executor
  failed (its worker was lost more often than the executor retries, or the job raised);
  the sweep returns and writes nothing;
* :class:`ppr.files.WriteError` (also an ``OSError``): an output path that cannot be written;
* :class:`ppr.monte_carlo.config.ConfigError` (also a ``ValueError``): a bad TOML sweep
  configuration, naming its key;

and one warning, :class:`RangeWarning` (a ``UserWarning``): a result that ran, but whose
command left the range a real amplifier can give, so it describes no real table.

``tests/test_errors.py`` checks that every exception class defined in ppr derives from
:class:`PprError`.
"""

from __future__ import annotations

from .ppr_error import PprError

__all__ = ["InvalidParameter", "PprError", "RangeWarning", "SimulationDiverged", "SweepChunkFailed"]


class InvalidParameter(PprError, ValueError):
    """A parameter outside its allowed range.

    Raised by the Rust core (mapped by the bindings) and by the Python layer.

    Attributes
    ----------
    name : str
        Public name of the parameter, e.g. ``"plant.inertia"``.
    value : str
        The offending value, as text.
    allowed : str
        The allowed range, with units.
    """

    def __init__(
        self,
        message: str,
        name: str | None = None,
        value: str | None = None,
        allowed: str | None = None,
    ) -> None:
        super().__init__(message)
        self.name = name
        self.value = value
        self.allowed = allowed


class SimulationDiverged(PprError, ArithmeticError):
    """A run that ran away: raised at the first sample where its state (or voltage) is not
    finite or beyond 1e12 in magnitude (mm, rad/s, A, N m, V), or when its sub-step
    refinement exceeds its budget (32 refinements per sub-step on average, plus 100 000).

    The cure is one of: a voltage limit (``Plant.voltage_limit``, which bounds what the
    controller can apply), smaller controller gains, or a shorter sub-step.

    Attributes
    ----------
    time : float
        Time where it showed, s.
    reason : str
        What ran away, in words.
    position : float
        Table position there, mm.
    speed : float
        Motor speed there, rad/s.
    current : float
        Armature current there, A.
    control : float
        The controller output there (before the voltage limit), V.
    """

    def __init__(
        self,
        message: str,
        time: float = float("nan"),
        reason: str = "",
        position: float = float("nan"),
        speed: float = float("nan"),
        current: float = float("nan"),
        control: float = float("nan"),
    ) -> None:
        super().__init__(message)
        self.time = time
        self.reason = reason
        self.position = position
        self.speed = speed
        self.current = current
        self.control = control


class SweepChunkFailed(PprError, RuntimeError):
    """A chunk of a sweep run on an executor that did not come back: its job raised, or its
    worker died more often than the executor reruns a job (dask.distributed reruns a chunk
    whose worker was lost, up to ``distributed.scheduler.allowed-failures`` times, default
    3, and then fails it with ``KilledWorker``). The other chunks are cancelled; the sweep
    returns nothing, so nothing partial is saved. The original error is ``__cause__``.

    Attributes
    ----------
    start, stop : int
        The chunk: trials ``start .. stop - 1``.
    index : int
        Its position among the sweep's chunks, from 0.
    chunks : int
        The number of chunks of the sweep.
    """

    def __init__(self, message: str, start: int = -1, stop: int = -1, index: int = -1,
                 chunks: int = 0) -> None:
        super().__init__(message)
        self.start = start
        self.stop = stop
        self.index = index
        self.chunks = chunks


class RangeWarning(UserWarning):
    """A result whose voltage command left a real amplifier's range.

    :func:`ppr.simulate` warns with it when the plant has no ``voltage_limit`` and the
    controller's command exceeds :data:`ppr.simulation.AMPLIFIER_RANGE` (10 V) in magnitude:
    the plant then followed a voltage no amplifier gives, and the result (a settling time
    of a step of metres, say) holds for no real table. ``SimulationResult.peak_voltage``
    and ``.leaves_voltage_range`` say the same on the result. The cure is a
    ``Plant.voltage_limit`` (the amplifier's): the plant then sees the command clipped, as
    a real one does, and the result is physical.
    """
