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
from dataclasses import dataclass, field
from typing import Literal

from ._core import validate_controller as _validate_controller
from .numeric_fields import checked
from .parameter_description import described
from .controllers import _Steppable
from .friction import LuGre

__all__ = ["AntiHuntPID", "LuGreObserverPID", "DitherPID"]


@dataclass(frozen=True)
class _PidLoop(_Steppable):
    """The PID part of the compensators: the fields of :class:`ppr.PID`, checked by the core
    with the compensator's own."""

    kp: float
    ki: float = 0.0
    kd: float = 0.0
    derivative: Literal["measurement", "error"] = "measurement"

    def __post_init__(self) -> None:
        checked(self, _validate_controller)


@described("anti_hunt_pid")
@dataclass(frozen=True)
class AntiHuntPID(_PidLoop):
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
        error of a count that the 1 um settling band does not accept (:meth:`paper_tuned`
        with a 0.5 um band settles as without; with a 1 um band it settles 3 of the six
        steps).
    integral_limit : float
        Clamp of the integral action, ``|ki I| <= integral_limit``, V, > 0; ``inf``: none.
    reset : {"never", "velocity_reversal", "error_crossing"}
        When ``I`` returns to zero: never; when the measured motion reverses (the latest
        change of the measured position has the opposite sign of the change before it); or
        when the measured error changes sign (its last non-zero sign).
    """

    integration_band: float = 0.0
    integral_limit: float = math.inf
    reset: Literal["never", "velocity_reversal", "error_crossing"] = "never"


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


@described("lugre_observer_pid")
@dataclass(frozen=True)
class LuGreObserverPID(_PidLoop):
    """Model-based friction compensation: a LuGre observer's friction estimate fed forward on
    a PD (``ki = 0``) or PID loop, from the position measurement only.

    After Canudas de Wit, Olsson, Astrom and Lischinsky, "A new model for control of systems
    with friction", IEEE TAC 40(3), 1995 (the paper's ref [11]), Sec. V: the observer
    ``dz_hat/dt = v - sigma0 |v| z_hat / g(v) - k e`` with ``e`` the position error, the
    estimate ``F_hat = sigma0 z_hat + sigma1 dz_hat/dt + sigma2 v`` added to the control. The
    paper (Sec. 1) on the approach: "The model-based methods try to estimate the friction
    load and counteract it by the opposite control [1,3-5]. [...] But it has been pointed
    out that identifying this mode in the low-velocity regime is a difficult task [13]. To
    accomplish the identification requires a very stiff low-velocity-control loop [1,2].
    Although the task is not easy, the model-based approach argues its value by removing the
    need for high-gain PI or PID controllers."

    Per sample, with ``e = r - y`` (measured, mm) and ``T`` the sample period:

    * velocity: the first difference of Eq. (6), ``(y(k) - y(k-1)) / T`` (mm/s), low-pass
      filtered ``v_f += T / (tau + T) (v - v_f)`` (``tau = velocity_time_constant``; 0: raw),
      at the motor ``omega = v_f / G_r`` (rad/s);
    * observer: ``dz_hat/dt = omega - sigma0 |omega| z_hat / g(omega) + k e / G_r`` (rad/s;
      ``+`` because ``e`` here is ``r - y``), integrated exactly over the sample with
      ``omega`` and ``e`` held, ``z_hat`` kept within ``[-T_sb / sigma0_b, T_sf / sigma0_f]``
      (the LuGre model's invariant interval); ``g`` the Stribeck curve of ``friction``;
    * estimate ``T_hat = sigma0 z_hat + sigma1 dz_hat/dt + sigma2 omega`` (N m, the rate the
      sample's mean), in volts ``u_ff = R T_hat / (K_A K_T)``: the voltage whose steady
      current ``i = K_A u / R`` makes the torque ``K_T i = T_hat`` (inductance and back-EMF
      left out);
    * ``u = kp e + ki I + kd D + u_ff``, the PID part that of :class:`ppr.PID`.

    What the 1 um sensor does to it: at 250 Hz the first difference is 0 or at least
    0.25 mm/s (0.39 rad/s at the motor, 80 times the Stribeck velocity of
    :meth:`ppr.LuGre.paper`), so the observer never sees the Stribeck region: while the
    measurement stands still ``omega = 0`` and ``z_hat`` moves by the correction term alone
    (stuck, the feed-forward is an integral of the error with gain
    ``R sigma0 k / (K_A K_T G_r)``, about 11 V/(mm s) per 1/s of ``k``, bounded by the
    static level); at each count it jumps toward ``g / sigma0``, the Coulomb level.
    ``benches/tune_pid_compensators.py observer`` shows the numbers.

    Parameters
    ----------
    kp, ki, kd, derivative
        The loop, as in :class:`AntiHuntPID` (V/mm, V/(mm s), V s/mm; ``ki = 0``: a PD).
    observer_gain : float
        ``k``, gain of the correction term, 1/s, >= 0.
    velocity_time_constant : float
        ``tau`` of the velocity low-pass, s, >= 0 (0: the raw first difference).
    friction : LuGre
        The observer's nominal model (SI at the motor shaft: ``sigma0`` N m/rad, levels N m,
        ``v_s`` rad/s, ``sigma1``, ``sigma2`` N m s/rad), without variation or dwell;
        default :meth:`ppr.LuGre.paper` (Table 1's ``K_s``, ``T_c``, ``T_s``).
    screw_ratio : float
        ``G_r``, mm/rad (Table 1: 4 / (2 pi)).
    amplifier_gain : float
        ``K_A``, - (Table 1: 19.88).
    torque_constant : float
        ``K_T``, N m/A (Table 1: 0.278).
    resistance : float
        ``R``, ohm (Table 1: 0.53).
    """

    observer_gain: float = 0.0
    velocity_time_constant: float = 0.0
    friction: LuGre = field(default_factory=LuGre.paper)
    screw_ratio: float = 4.0 / (2.0 * math.pi)
    amplifier_gain: float = 19.88
    torque_constant: float = 0.278
    resistance: float = 0.53


    @classmethod
    def paper_tuned(cls) -> "LuGreObserverPID":
        """The best of ``benches/tune_pid_compensators.py observer`` on Table 1: a PD,
        kp 1 V/mm, kd 0.01 V s/mm, ki 0, observer gain 30 1/s, velocity filter 0.02 s; the
        nominal model :meth:`ppr.LuGre.paper` and Table 1's constants.

        The search: kp (0.5, 1, 2, 3) x ki (0, 5, 10) x kd (0, 0.003, 0.01) x observer gain
        (0, 0.3, 1, 3, 10, 30) x filter (0, 0.02 s), 432 candidates on the six steps
        +-0.05/0.1/0.2 mm for 2 s, ranked as the paper's PID search (worst settling to 1 um,
        then mean, then worst overshoot). Result (2026-12-17): worst settling 0.116 s, mean
        0.077 s, worst overshoot 1.3 %; the observer gain is at the edge of the grid. This is
        the observer with the table's own friction model, which a real rig never has: with
        the table's ``T_c`` and ``T_s`` scaled by 0.8 / 0.9 / 1.1 / 1.2 and the nominal model
        kept it settles in 0.176 / 0.188 / 0.132 / 0.148 s (PPR with Table 2: 0.328 / 0.372 /
        0.364 / 0.396 s); with twice the contact stiffness, elasto-plastic or GMS friction on
        the table, 0.116 s each (PPR: 0.452 s; 4 of 6 steps settled for the other two), with
        1 um RMS sensor noise 0.184 s (PPR 1.836 s). Why it is so forgiving here: stuck,
        the correction term makes the feed-forward an integral of the error with gain
        ``R sigma0 k / (K_A K_T G_r)``, about 340 V/(mm s) at ``k = 30``, bounded by the
        static level, so the tuned observer is at rest a fast, bounded integrator, not an
        exact friction cancellation. P control (kp 1) alone stalls 16-38 um from the target, inside the
        band of Eq. (11) (-64 / +42 um); the feed-forward without correction (``k = 0``)
        leaves 0.7-9.6 um with the 1 um sensor and at most 0.05 um with a 1 nm one: the
        quantised velocity (0 or >= 0.25 mm/s) is what the correction term has to make up.
        """
        return cls(kp=1.0, kd=0.01, observer_gain=30.0, velocity_time_constant=0.02)


@described("dither_pid")
@dataclass(frozen=True)
class DitherPID(_PidLoop):
    """Dither on top of PID: a periodic voltage added to the PID output.

    Dither keeps the contact moving so that the loop never meets static friction
    (Armstrong-Helouvry, Dupont and Canudas de Wit, Automatica 30(7), 1994, Sec. 5.4). The
    paper (Sec. 1): "Using dither signals is a very popular, almost standard, technique for
    hydraulic servo actuators to reduce the impact of friction, but it is not recommended for
    electromechanical systems." It gives no reason. On the simulated table
    (``benches/tune_pid_compensators.py dither``) a dither strong enough to matter is a
    torque on the motor that shakes the table at the target: the reading jitters by counts,
    the winding carries the dither current, and the settling to 1 um is no faster than
    without it; see :meth:`paper_tuned` for the numbers.

    ``u(k) = u_PID(k) + d(k)`` at ``t_k = k T`` (``k`` counts the samples since the reset):
    square ``d = +A`` while ``frac(f t_k) < 1/2``, else ``-A``; sine ``d = A sin(2 pi f t_k)``.
    Sampled at the controller rate, so ``f <= sample_rate / 2`` (checked when the controller
    is built for a sample rate: by :func:`ppr.simulate`, :meth:`stepper`, a sweep trial); at
    ``f = sample_rate / 2`` the square wave alternates ``+A, -A`` and the sine reads 0.

    Parameters
    ----------
    kp, ki, kd, derivative
        The PID, as in :class:`AntiHuntPID` (V/mm, V/(mm s), V s/mm).
    dither_amplitude : float
        ``A``, V, >= 0.
    dither_frequency : float
        ``f``, Hz, > 0 and <= sample_rate / 2.
    dither_wave : {"square", "sine"}
        The wave.
    """

    dither_amplitude: float = 0.0
    dither_frequency: float = 50.0
    dither_wave: Literal["square", "sine"] = "square"


    @classmethod
    def paper_tuned(cls) -> "DitherPID":
        """The best dither of ``benches/tune_pid_compensators.py dither`` on Table 1: the PID
        (3, 20, 0.005) with a 0.2 V square wave at 125 Hz (= sample_rate / 2).

        The search: the paper's PID (1, 10, 0.003) and the best PID of the paper's grid on
        the simulated table (3, 20, 0.005) x amplitude (0, 0.01, 0.02, 0.05, 0.1, 0.2 V) x
        frequency (10, 25, 62.5, 125 Hz) x square / sine, 96 candidates on the six steps
        +-0.05/0.1/0.2 mm for 2 s, ranked as the paper's PID search; this is the best with a
        dither that reaches the plant (amplitude and frequency both at the edge of the grid).
        Result (2026-12-17): worst settling 0.472 s, mean 0.335 s, worst overshoot 43.6 %,
        against 0.708 s / 0.474 s / 41.9 % for the same PID without dither; on the paper's PID
        the best dither gives 1.024 s (without: 1.460 s); small dithers (0.01-0.02 V) make
        the settling slower (1.47 / 1.10 s). So dither does shorten the settling of a PID
        here, but not below the integrator reset of :meth:`AntiHuntPID.paper_tuned`
        (0.432 s), which costs nothing at rest, and at a price the paper's warning is about:
        on target, at rest, this dither keeps 5.59 A RMS in the winding (16.6 W of Joule heat
        in R = 0.53 ohm, continuously; the plain PID at rest: 0 A) and shakes the table by
        0.70 um peak to peak at 125 Hz, motion the 1 um sensor does not even see (its reading
        stays on one count) and that wears the screw and the contact. At 0.1 V: 2.79 A RMS,
        4.1 W, 0.46 um.
        """
        return cls(kp=3.0, ki=20.0, kd=0.005, dither_amplitude=0.2, dither_frequency=125.0,
                   dither_wave="square")
