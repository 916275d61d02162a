"""Pulse compensators: PPR with a variable pulse level, and impulsive (pulse-width) control.

Both run in the Rust core like :class:`ppr.PPR` (same controller trait, sample by sample), in
:func:`ppr.simulate`, :class:`ppr.MonteCarlo` (dotted paths ``controller.<field>``) and,
through :meth:`stepper`, against a real axis::

    c = ppr.VariablePPR().stepper(sample_rate=250.0)
    u = c.step(reference_mm, measured_mm)   # volts, once per sample

Their defaults are tuned on Table 1 (``ppr.Plant.paper()``) by ``benches/tune_pulse.py``.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Literal, Sequence

import numpy as np

from ._core import simulate as _simulate
from ._core import validate_controller as _validate_controller
from .numeric_fields import checked
from .controllers import OpenLoop, _Steppable
from .parameter_description import described
from .errors import InvalidParameter
from .plant import Plant

__all__ = ["VariablePPR", "ImpulsiveControl", "PulseModel", "identify_pulse_model"]


@described("variable_ppr")
@dataclass(frozen=True)
class VariablePPR(_Steppable):
    """PPR with a pulse level that grows while the axis stays stuck.

    The paper's future-work item (Sec. 6): "Applying the variable pulse level in the pulse
    scheme to reduce the transient period further is also a future topic." Its Sec. 3.6 says
    why a fixed level is a compromise: "a lower pulse level benefits the stability of the
    pulse scheme at the cost of a longer transient period, whereas a higher one yields faster
    performance at the risk of limit cycling."

    The state machine is :class:`ppr.PPR`'s (regions 0-III, Eqs. 10, 15, 17-19, 31: the same
    Rust code, generic over the pulse-level law); only ``u_PL`` of Eq. (15) changes. At the
    ``n``-th consecutive region-I sample (``n = 0`` the first of a pulse)
    ``u_PL(n) = min(pulse_level, pulse_start + pulse_growth * n)``; any sample outside
    region I ends the pulse. A pulse so starts low, and only an axis that does not break away
    gets the full Table 2 level. With ``pulse_start == pulse_level`` (and the same
    ``ramp_on_sign_change``) it is Table 2's PPR.

    Defaults (``VariablePPR()`` = :meth:`paper_tuned`): Table 2 with ``pulse_start`` 0.04 V
    and ``pulse_growth`` 0.02 V/sample, the grid optimum of ``benches/tune_pulse.py``
    (``pulse_start`` 0.02-0.06 V x ``pulse_growth`` 0.005-0.04 V/sample, 49 points, on
    ``ppr.Plant.paper()``, 250 Hz, 2 s; objective: the largest 1 um settling time over
    the paper's six steps and twelve untested ones, 5, 10, 20, 30, 300 and 500 um in both
    directions). Against Table 2 with the ramp unwinding on a sign change (Eq. 19, the rule
    of the search; :meth:`ppr.PPR.paper` restarts it and then settles the slowest of the 18
    steps in 0.248 s, so the speed gain below is gone against it, the overshoot reduction is
    not: it still overshoots 7.38 um at +30 um) there: largest settling time 0.312 s (Table 2: 0.344 s),
    largest overshoot 2.76 um (Table 2: 7.38 um, at +30 um); the 2.76 um is at -0.5 mm where
    Table 2 overshoots 2.72 um; every other step overshoots at most 1.31 um (Table 2: 3.99,
    4.30, 6.45, 7.38 um at -10, +300, +500, +30 um). Single steps can be slower than with
    Table 2 (-10 um: 0.276 s against 0.088 s; +20 um: 0.140 s against 0.052 s). The optimum is a narrow one: its eight grid
    neighbours settle the slowest step in 0.42-0.58 s, and only one other grid point beats
    Table 2's 0.344 s (0.328 s at 0.06 V, 0.03 V/sample, overshooting 3.99 um), so the speed
    gain is specific to this plant; the overshoot reduction is not. Every grid point overshoots at
    most 4.97 um. The script prints the grid and the per-step table.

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
        The cap of the level, V (Table 2's ``u_PL``).
    ramp_slope : float
        ``S_r``, V/sample (Eq. 28).
    pulse_start : float
        ``u_PL,0``, the level of a pulse's first sample, V, in ``[0, pulse_level]``.
    pulse_growth : float
        ``S_p``, the growth per further stuck region-I sample, V/sample, >= 0.
    ramp_reset : {"pulse", "motion", "never"}
        When ``u_r`` returns to zero, as in :class:`ppr.PPR`.
    ramp_on_sign_change : {"unwind", "restart", "flip"}
        What ``u_r`` does when the error changes sign while ramping, as in :class:`ppr.PPR`.
        The default is ``"unwind"`` (Eq. 19), the rule the grid above was searched with, not
        :meth:`ppr.PPR.paper`'s ``"restart"``; under ``"restart"`` the growing level is no
        faster than Table 2 (``tests/test_pulse_compensators.py`` measures it).
    """

    kp: float = 1.0
    stick_velocity: float = 0.05
    pulse_error_limit: float = 3e-3
    target_tolerance: float = 0.5e-3
    pulse_level: float = 0.1
    ramp_slope: float = 1e-3
    pulse_start: float = 0.04
    pulse_growth: float = 0.02
    ramp_reset: Literal["pulse", "motion", "never"] = "pulse"
    ramp_on_sign_change: Literal["unwind", "restart", "flip"] = "unwind"

    def __post_init__(self) -> None:
        checked(self, _validate_controller)

    @classmethod
    def paper_tuned(cls) -> "VariablePPR":
        """Table 2 with the growing level tuned by ``benches/tune_pulse.py`` (class notes)."""
        return cls()


@dataclass(frozen=True)
class PulseModel:
    """The pulse-displacement model ``d(w) = gain * w**2 + offset`` of impulsive control.

    Attributes
    ----------
    height : float
        Pulse height it was identified at, V.
    gain : float
        ``a``, mm/sample^2.
    offset : float
        ``b``, mm.
    widths : tuple of int
        The pulse widths tried, samples.
    displacements : tuple of float
        The measured travel of each, mm.
    residual : float
        Largest ``|d(w) - measured|`` over the widths, mm.
    """

    height: float
    gain: float
    offset: float
    widths: tuple[int, ...]
    displacements: tuple[float, ...]
    residual: float

    def displacement(self, width: int) -> float:
        """``d(w)``, mm, for a pulse of ``width`` samples."""
        return self.gain * width**2 + self.offset


def identify_pulse_model(plant: Plant, height: float, widths: Sequence[int] = (1, 2, 3, 4, 5),
                         *, sample_rate: float = 250.0, settle: float = 0.3) -> PulseModel:
    """Fit ``d(w) = a w**2 + b`` to open-loop pulses on ``plant``, as on the rig.

    From rest, the axis gets ``height`` (V) for ``w`` samples and then 0 V for ``settle`` s;
    ``d(w)`` is the travel the sensor reads at the end (mm, so 1 um counts on Table 1).
    ``a`` and ``b`` are the least-squares fit over ``widths``.

    Parameters
    ----------
    plant : Plant
        The plant to identify on.
    height : float
        Pulse height, V, > 0.
    widths : sequence of int
        At least two distinct widths, samples, >= 1.
    sample_rate : float
        Hz.
    settle : float
        Time after the pulse for the axis to stop, s, > 0.

    Raises
    ------
    InvalidParameter
        Bad ``height``, ``widths`` or ``settle``; or a fit with ``a <= 0`` (naming
        ``height``: the pulses do not move the axis more the longer they are).
    """
    if not (isinstance(height, (int, float)) and np.isfinite(height) and height > 0):
        raise InvalidParameter(f"invalid parameter height = {height!r}: must be > 0 (V)",
                               "height", repr(height), "> 0 (V)")
    w = [int(x) for x in widths]
    if len(set(w)) < 2 or min(w) < 1 or any(int(x) != x for x in widths):
        raise InvalidParameter(f"invalid parameter widths = {widths!r}: must be at least two "
                               "distinct integers >= 1 (samples)", "widths", repr(widths),
                               "at least two distinct integers >= 1 (samples)")
    if not (isinstance(settle, (int, float)) and np.isfinite(settle) and settle > 0):
        raise InvalidParameter(f"invalid parameter settle = {settle!r}: must be > 0 (s)",
                               "settle", repr(settle), "> 0 (s)")
    travel = []
    for width in w:
        pulse = OpenLoop([float(height)] * width + [0.0])
        out = _simulate(plant, pulse, np.zeros(1), width / sample_rate + settle, sample_rate,
                        10e-6, 0, False)
        travel.append(float(out["measured"][-1] - out["measured"][0]))
    gain, offset = _exact_line_fit([float(width * width) for width in w], travel)
    design = np.column_stack([np.square(w), np.ones(len(w))]).astype(float)
    if not gain > 0:
        raise InvalidParameter(f"invalid parameter height = {height!r}: the pulses of widths {w} "
                               f"travel {travel} mm, no growth with the width (fit a = {gain})",
                               "height", repr(height), "a height whose pulses move the axis")
    residual = float(np.max(np.abs(design @ np.array([gain, offset]) - travel)))
    return PulseModel(float(height), float(gain), float(offset), tuple(w), tuple(travel),
                      residual)


def _exact_line_fit(x: list[float], y: list[float]) -> tuple[float, float]:
    """The least-squares line ``y = gain x + offset`` through the points, computed exactly in
    rationals and rounded once: the same bits on every machine (LAPACK's ``lstsq`` differs
    in the last bits between builds)."""
    xs, ys = [Fraction(v) for v in x], [Fraction(v) for v in y]
    x_mean, y_mean = sum(xs) / len(xs), sum(ys) / len(ys)
    gain = (sum((a - x_mean) * (b - y_mean) for a, b in zip(xs, ys))
            / sum((a - x_mean) ** 2 for a in xs))
    return float(gain), float(y_mean - gain * x_mean)


@described("impulsive")
@dataclass(frozen=True)
class ImpulsiveControl(_Steppable):
    """Impulsive (pulse-width) control after Yang and Tomizuka (1988).

    S. Yang and M. Tomizuka, "Adaptive pulse width control for precise positioning under the
    influence of stiction and Coulomb friction", ASME JDSMC 110 (1988) 221-227; the family of
    the paper's refs [6, 15-17]. The paper (Sec. 1): "impulsive control can reduce the
    sensitivity of the system to friction [3]. This scheme applies pulses to create a small
    displacement or a controlled breakaway, leading to transition to another control schemes
    [2,6,15-17]. However, except with an especially designed apparatus [18], it is not easy
    to precisely create the designed displacement [6,15-17]." And (Sec. 3.4) these methods
    "assume that identical pulses generate the same displacement. Our experiments, however,
    reveal a different situation."

    Far from the target (``|e| > switch_error``): ``u = kp e - kd v`` (``v`` the first
    difference of the measurement, mm/s). Near it: once the measurement has not changed for
    ``stop_time``, a pulse ``u = pulse_height sign(e)`` of ``w`` samples, then ``u = 0``
    until the axis has stopped again, and so on until ``|e| <= tolerance``. The width comes
    from the model ``d(w) = model_gain w**2 + model_offset`` (:func:`identify_pulse_model`):
    ``w = max(1, round(sqrt(max(0, |e| - model_offset) / model_gain)))``. The zero-order
    hold realises widths in whole samples (4 ms at 250 Hz) only, so the displacements it can
    make are the discrete ``d(1), d(2), ...``; the model is not adapted on line (Yang and
    Tomizuka's adaptation is left out). ``region``: 0 PD, 1 pulse, 2 waiting, 3 on target.

    Defaults (``ImpulsiveControl()`` = :meth:`paper_tuned`), from ``benches/tune_pulse.py``
    on ``ppr.Plant.paper()`` (250 Hz, 2 s): the model is
    ``identify_pulse_model(ppr.Plant.paper(), 0.06)`` (pulses of 1-5 samples travel 1, 3, 7,
    11, 16 um as the 1 um sensor reads them; ``a`` = 0.626 um/sample^2, ``b`` = 0.718 um,
    worst misfit 0.65 um), and ``kp`` 2 V/mm, ``kd`` 0.01 V s/mm, ``switch_error`` 40 um,
    ``stop_time`` 20 ms, ``tolerance`` 0.5 um are the grid optimum (heights 0.05-0.08 V x
    ``kp`` 1-3 x ``kd`` 0.01-0.04 x ``switch_error`` 20-70 um x ``stop_time`` 8-20 ms;
    objective: among candidates overshooting at most 1.5 um on the paper's six steps, the
    smallest largest 1 um settling time over the six). Result: the six settle within 0.312 s
    (Table 2's PPR: 0.248 s restarting its ramp on a sign change of the error, its default;
    0.344 s unwinding it, Eq. 19) with at most 1.27 um overshoot; its PD law alone stalls on every
    step (the P-control stall band). The resolution is the ZOH's: one more sample of width
    adds 2-5 um of travel at this height, so errors between the discrete ``d(w)`` are
    overshot: 3.0, 2.8 and 3.2 um on the untested +5, +10 and +20 um steps; and the PD law's
    own overshoot on long moves is not bounded by the search (13.6, 9.9 and 43.6 um at
    -0.3, +0.5, -0.5 mm). All 18 steps settle within 0.312 s. This is the paper's point
    about these schemes: the designed displacement is hard to create precisely.

    Parameters
    ----------
    kp : float
        ``K_p`` of the PD law, V/mm, >= 0.
    kd : float
        ``K_d`` of the PD law, V s/mm, >= 0.
    switch_error : float
        Error below which pulses replace the PD law, mm, > 0.
    tolerance : float
        No pulse at or below this error, mm, in ``[0, switch_error]``.
    pulse_height : float
        V, > 0.
    model_gain : float
        ``a`` of the model, mm/sample^2, > 0.
    model_offset : float
        ``b`` of the model, mm, finite.
    stop_time : float
        How long the measurement must stay unchanged before a pulse, s, >= 0.
    """

    kp: float = 2.0
    kd: float = 0.01
    switch_error: float = 0.04
    tolerance: float = 0.5e-3
    pulse_height: float = 0.06
    model_gain: float = 0.000625668449197861
    model_offset: float = 0.0007176470588235293
    stop_time: float = 0.02

    def __post_init__(self) -> None:
        checked(self, _validate_controller)

    @classmethod
    def paper_tuned(cls) -> "ImpulsiveControl":
        """The defaults, tuned on Table 1 by ``benches/tune_pulse.py`` (class notes)."""
        return cls()

    @classmethod
    def from_model(cls, model: PulseModel, **fields: float) -> "ImpulsiveControl":
        """The controller with ``model``'s height and fit, the other ``fields`` as given."""
        return cls(pulse_height=model.height, model_gain=model.gain, model_offset=model.offset,
                   **fields)
