"""Compensators built on the PID that the paper discusses and argues against, in the Rust core.

Each runs sample by sample with the same controller trait as :class:`ppr.PID` and
:class:`ppr.PPR`, in :func:`ppr.simulate`, :class:`ppr.MonteCarlo` (dotted paths
``controller.<field>``) and against a real axis through :meth:`stepper`::

    c = ppr.AntiHuntPID.paper_tuned().stepper(sample_rate=250.0)
    u = c.step(reference_mm, measured_mm)   # volts

Every default is tuned on Table 1 (``ppr.Plant.paper()``, the six steps +-0.05/0.1/0.2 mm,
2 s, 250 Hz) by ``benches/tune_pid_compensators.py``, which prints its search.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, Literal

from ._core import validate_controller as _validate_controller
from .controllers import _Steppable

__all__ = ["AntiHuntPID"]


@dataclass(frozen=True)
class AntiHuntPID(_Steppable):
    """PID with the usual remedies for hunting: conditional integration, integrator clamping
    and an integrator reset at reversal.

    Hunting is the limit cycle of integral control under static friction: stuck near the
    target the integral winds up until the table breaks away, overshoots, sticks on the other
    side, and the integral winds the other way (Armstrong-Helouvry, Dupont and Canudas de Wit,
    "A survey of models, analysis tools and compensation methods for the control of machines
    with friction", Automatica 30(7), 1994, Sec. 5, where these remedies are listed). The
    paper (Sec. 1): "In some systems, however, integral control suffers the hunting problem
    [11,15] and derivative control has to handle the noise in measurement."

    The law is :class:`ppr.PID`'s (``u = kp e + ki I + kd D``, ``e = r - y`` measured, the
    derivative on the measurement by default) with the integration replaced:
    ``I(k) = clamp(I'(k-1) + T e(k) [|e(k)| > integration_band], +-integral_limit / ki)``,
    where ``I'(k-1)`` is 0 at a reset and ``I(k-1)`` otherwise. With ``integration_band=0``,
    ``integral_limit=inf`` and ``reset="never"`` it is :class:`ppr.PID` bit for bit.

    Parameters
    ----------
    kp, ki, kd : float
        The gains of :class:`ppr.PID`: ``K_p`` V/mm, ``K_i`` V/(mm s), ``K_d`` V s/mm, >= 0.
    derivative : {"measurement", "error"}
        What the derivative differentiates, as in :class:`ppr.PID`.
    integration_band : float
        Conditional integration: ``I`` integrates only while ``|e| > integration_band``, mm,
        >= 0. The measured error moves in counts of the 1 um sensor, so any band below one
        count holds the integral only at ``e = 0``, and a band of a count or more leaves an
        error of a count that the 1 um settling band does not accept.
    integral_limit : float
        Clamp of the integral action, ``|ki I| <= integral_limit``, V, > 0; ``inf``: none.
    reset : {"never", "velocity_reversal", "error_crossing"}
        When ``I`` returns to zero: never; when the measured motion reverses (the latest
        change of the measured position has the opposite sign of the change before it); or
        when the measured error changes sign (its last non-zero sign).
    """

    kp: float
    ki: float = 0.0
    kd: float = 0.0
    derivative: Literal["measurement", "error"] = "measurement"
    integration_band: float = 0.0
    integral_limit: float = math.inf
    reset: Literal["never", "velocity_reversal", "error_crossing"] = "never"

    _kind: ClassVar[str] = "anti_hunt_pid"

    def __post_init__(self) -> None:
        _validate_controller(self)

    @classmethod
    def paper_tuned(cls) -> "AntiHuntPID":
        """The best of ``benches/tune_pid_compensators.py anti_hunt`` on Table 1: kp 1 V/mm,
        ki 20 V/(mm s), kd 0.005 V s/mm, reset at error crossing, integral clamp 0.1 V.

        The search runs the paper's 80 PID gains (Sec. 4) x the three resets x the clamps
        (inf, 0.1, 0.05 V), 720 candidates, on the six steps +-0.05/0.1/0.2 mm for 2 s, ranked
        as the paper's PID search (``ppr.experiments.pid_search.CRITERION``: worst settling to
        1 um, then mean settling, then worst overshoot). Result (2026-12-17): worst settling
        0.432 s, mean 0.249 s, worst overshoot 15.0 %, against 1.156 s / 0.906 s / 35.4 % for
        the plain PID with these gains, 0.708 s / 0.474 s / 41.9 % for the best plain PID of
        the grid (3, 20, 0.005) and 1.460 s / 0.668 s / 18.3 % for the paper's (1, 10, 0.003).
        Hunting on 4 s runs after t = 1 s (reversals of the measured position, six steps in
        all): 0 for this one, 168 for the plain PID with its gains, 12 for the paper's PID
        (a 0.93 um limit cycle after the +0.05 mm step, which the paper's gains with
        ``reset="velocity_reversal"`` remove as well).
        """
        return cls(kp=1.0, ki=20.0, kd=0.005, integral_limit=0.1, reset="error_crossing")
