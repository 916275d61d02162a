"""The sweep :class:`MonteCarlo`: its specification (:class:`~ppr.monte_carlo.spec.SweepSpec`)
and the verb that runs it."""

from __future__ import annotations

from typing import Any

from ..errors import InvalidParameter

from .dataset_result import SweepDataset
from .result import SweepResult
from .run import run
from .spec import SweepSpec
from .streaming import run_streamed

__all__ = ["MonteCarlo"]


class MonteCarlo(SweepSpec):
    """A Monte Carlo / parameter sweep: a base run and the parameters it varies.

    Trial ``i`` takes grid point ``i mod G`` (``G`` the product of the ``Grid`` sizes,
    row-major: the last ``Grid`` entry of ``vary`` varies fastest) and draws the other varied
    values from its own counter-based random stream keyed by ``(seed, i)``: a trial depends
    only on the spec and ``i``, never on threads, chunks or machines.

    Parameters
    ----------
    plant : Plant
        The base plant.
    controller : PID, PPR, a compensator, or a controller written in Python
        The base controller (also one of :mod:`ppr.pulse_compensators` or
        :mod:`ppr.pid_compensators`); or an object with ``step`` or a function
        ``f(time, reference, measured)``, as :func:`ppr.simulate` takes. A Python controller
        has no parameter paths (``vary`` takes ``plant.*`` and ``reference``) and runs in
        worker processes, which get it by value (cloudpickle): a function defined in a
        script without an ``if __name__ == "__main__":`` guard, in ``python -c``, the REPL
        or a notebook runs as it is; one that cannot be pickled at all (holding a lock, say)
        is refused naming ``controller``, or runs in this process with ``threads=1`` (see
        :func:`ppr.monte_carlo.run.run`).
    vary : mapping of str to distribution
        Dotted path (``"plant.inertia"``, ``"plant.friction.static_forward"``,
        ``"controller.kp"``, ``"reference"``; see :meth:`paths`) to ``Fixed``, ``Uniform``,
        ``Normal``, ``LogNormal``, ``Truncated``, ``Choice`` or ``Grid``, in the unit of
        the field.
    reference : float
        The base step from rest at 0, mm.
    duration : float
        Length of each trial, s.
    sample_rate : float
        Controller sample rate, Hz.
    substep : float
        Integrator sub-step, s (unused by ``stepper="exact"``).
    seed : int
        Seed of the sweep, in [0, 2**64).
    tolerance : float
        Settling band of the metrics, mm.
    stuck_band : (float, float)
        ``(low, high)``, mm, ``0 <= low <= high``: the measured error band of the metric
        ``longest_stuck`` (default 1.5-4 um, the paper's long-lasting 2-3 um PID errors).
    stepper : {"auto", "fixed", "exact", "split", "adaptive"}
        How every trial's plant is advanced, as in :func:`ppr.simulate`: ``"auto"`` (the
        default), ``"adaptive"`` for LuGre, elasto-plastic or no friction and ``"fixed"``
        for the others; ``"fixed"``, the fixed sub-step ``substep``, every friction model; ``"exact"``, matrix
        exponentials with located mode switches, only for a base plant with
        :class:`~ppr.StictionSpring` friction or none (the sweep paths change numbers, never
        the model); ``"split"``, the split step of :func:`ppr.simulate`, LuGre or none, its
        stability bounds checked for every trial's parameters. Each trial runs alone but
        with ``"fixed"`` (the batched lanes serve the fixed-step
        bristle models) and with ``"adaptive"`` on uniform LuGre (8 trials share each
        attempt on SIMD lanes, each with its own steps), and its row does not depend on
        threads, chunks or executor. Its
        rows' ``capped_samples`` count the samples that hit the exact stepper's cap of
        mode switches (:data:`ppr.monte_carlo.DIAGNOSTICS`). ``"adaptive"``, the
        error-controlled RODAS3 of :func:`ppr.simulate`, LuGre, elasto-plastic or none
        (uniform LuGre with an inductive motor on the adaptive lanes, the others each trial
        alone).
    step_tolerance : float
        The local error ``stepper="adaptive"`` allows per step, mm (as in
        :func:`ppr.simulate`; not the settling ``tolerance``).
    computation_delay : bool
        Apply every trial's ``u(k)`` one sample late, over ``[(k+1) T, (k+2) T)`` (0 V over
        the first interval), as :func:`ppr.simulate` does with ``computation_delay=True``;
        a trial's row is that run's, on every stepper, lane, thread count, chunking and
        executor (default False, no delay). Anything but a bool is refused naming
        ``computation_delay``.

    Raises
    ------
    InvalidParameter
        Any bad part of the spec (unknown path, listing the valid ones; ``Uniform`` with
        ``low > high``; ``Normal`` with ``std < 0``; a ``stepper`` other than "auto", "fixed",
        "exact", "split" or "adaptive", or one with a friction model it cannot run, naming ``stepper``; ...),
        before any trial runs.
    """

    def run(self, trials: int | None = None, *, threads: int | None = None, executor: Any = None,
            chunk_size: int | None = None, progress: Any = None,
            keep_trajectories: int = 0, out: Any = None, resume: bool = False) -> SweepResult | SweepDataset:
        """Run trials ``0 .. trials - 1``; see :func:`ppr.monte_carlo.run.run`.

        With ``out`` (a path ending in ``.parquet``) the rows are streamed, chunk by chunk,
        into a Parquet dataset folder there, one file per chunk, memory bounded by a few chunks
        whatever ``trials`` is; the result is that dataset opened lazily
        (:meth:`SweepResult.open`). ``resume=True`` continues such a run after a crash, a
        SIGKILL or Ctrl-C, refusing a different spec; see
        :func:`ppr.monte_carlo.streaming.run_streamed`.
        """
        if out is None:
            if resume:
                raise InvalidParameter("invalid parameter resume = True: needs out (the dataset to resume)",
                                       "resume", "True", "False without out")
            return run(self, trials, threads=threads, executor=executor, chunk_size=chunk_size,
                       progress=progress, keep_trajectories=keep_trajectories)
        return run_streamed(self, trials, out, resume=bool(resume), threads=threads, executor=executor,
                            chunk_size=chunk_size, progress=progress, keep_trajectories=keep_trajectories)
