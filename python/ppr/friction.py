"""Friction models of the load torque ``T_f`` (Fig. 1 and Fig. 2(b) of the paper).

Every level is direction-dependent: ``*_forward`` applies for positive speed (or bristle
deflection), ``*_backward`` for negative. Levels are magnitudes in N m, stiffness in N m/rad,
speeds in rad/s at the motor shaft.

Every model takes two optional refinements (both ``None`` by default: the model is then
exactly the uniform one): ``variation``, a :class:`FrictionVariation` of the levels and the
stiffness along the travel, and ``dwell``, a :class:`DwellStiction` raising the static level
with the time the contact has been stuck. They model the spread of identical pulse responses
(Figs. 9-11), which the paper attributes to stiction varying with position, dwell time and
lubrication.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import ClassVar, Literal, Union

from ._core import validate_friction as _validate_friction
from .parameter_description import described
from .numeric_fields import checked

__all__ = ["LuGre", "ElastoPlastic", "Coulomb", "StictionSpring", "GMS", "FrictionModel",
           "FrictionVariation", "DwellStiction"]

_PAPER_INERTIA = 2.02e-3
_PAPER_STIFFNESS = (72.0, 79.0)


def _critical_bristle_damping() -> float:
    return 2.0 * math.sqrt(0.5 * sum(_PAPER_STIFFNESS) * _PAPER_INERTIA)


_TABLE1_LEVELS = dict(coulomb_forward=0.20, coulomb_backward=0.41, static_forward=0.44,
                      static_backward=0.67)

@described("friction_variation")
@dataclass(frozen=True)
class FrictionVariation:
    """Smooth, seeded random variation of the friction along the travel.

    Three independent random fields ``f_s``, ``f_c``, ``f_k`` of the table position
    ``y = start_position + G_r theta`` (mm), each with zero mean, unit variance and
    correlation ``exp(-r**2 / (2 correlation_length**2))`` at separation ``r``, scale the
    levels and the stiffness (both directions alike)::

        T_s(y) = T_s * max(1 + static_amplitude * f_s(y), 0.1)
        T_c(y) = min(T_c * max(1 + coulomb_amplitude * f_c(y), 0.1), T_s(y))
        K_s(y) = K_s * max(1 + stiffness_amplitude * f_k(y), 0.1)

    so ``T_s >= T_c`` holds at every position and nothing falls below 10 % of its nominal
    value (the clamps act only beyond ``0.9 / amplitude`` standard deviations).

    A periodic part with the lead screw's period multiplies both levels (both directions) on
    top of the random texture, a variation of the screw's preload along its turn::

        p(y) = max(1 + periodic_amplitude * cos(2 pi y / period + periodic_phase), 0.1)
        T_s(y) = T_s * max(1 + static_amplitude * f_s(y), 0.1) * p(y)
        T_c(y) = min(T_c * max(1 + coulomb_amplitude * f_c(y), 0.1) * p(y), T_s(y))

    Its mean over a period is exactly 1 (for ``periodic_amplitude <= 0.9``); with
    ``periodic_amplitude = 0`` the levels are those without it, to the bit.

    Each field is ``sqrt(2/N) sum_j cos(2 pi (kappa_j y + phi_j))`` over ``N = modes``
    random Fourier modes: phases uniform, wavenumbers ``2 pi kappa_j`` drawn from the Gaussian
    spectrum ``N(0, 1 / correlation_length**2)`` (rad/mm), by ChaCha8 seeded with ``seed``
    (static, Coulomb, stiffness field in that order, always all three). It is smooth
    (analytic), and bit-identical for the same seed on any machine: it is computed with
    IEEE-754 arithmetic and square roots only.

    Parameters
    ----------
    static_amplitude, coulomb_amplitude, stiffness_amplitude : float
        Relative standard deviations (0.3 = +-30 %), in [0, 1). The Coulomb model has no
        stiffness and ignores ``stiffness_amplitude``.
    correlation_length : float
        ``l``, mm, in [1e-6, 1e6]: the correlation is ``exp(-1/2)`` = 0.61 at ``r = l``.
    seed : int
        Seed of the fields, in [0, 2**64).
    modes : int
        Fourier modes per field, in [1, 64].
    start_position : float
        Table position along the fields at ``t = 0``, mm (the simulated position starts at
        0): runs that differ only here start at different places on the same fields.
    periodic_amplitude : float
        Relative amplitude of the periodic part, in [0, 1).
    period : float
        Its period ``P``, mm, in [1e-3, 1e6] (default 4 mm: the screw's lead).
    periodic_phase : float
        Its phase at ``y = 0``, rad, in [0, 2 pi): the levels peak at ``y = -phase P / (2 pi)``
        (mod ``P``).
    """

    static_amplitude: float = 0.0
    coulomb_amplitude: float = 0.0
    stiffness_amplitude: float = 0.0
    correlation_length: float = 0.1
    seed: int = 0
    modes: int = 32
    start_position: float = 0.0
    periodic_amplitude: float = 0.0
    period: float = 4.0
    periodic_phase: float = 0.0


    def __post_init__(self) -> None:
        # validated by the core, as part of a friction model
        checked(self, lambda variation: _validate_friction(_Probe(variation, None)))


@described("dwell_stiction")
@dataclass(frozen=True)
class DwellStiction:
    """Static friction rising with the dwell time ``tau`` the contact has been stuck.

    ``T_s(tau) = T_s * (1 + gain * tau / (tau + time_constant))`` (applied on top of a
    position variation; the Coulomb level is unchanged). ``tau`` is a discrete state updated
    after every integrator sub-step: it starts at ``initial_dwell``; after a sub-step of length
    ``h`` it is ``tau + h`` if the contact is stuck at the sub-step's end, else 0. Stuck means
    ``|omega| <= stuck_speed`` for LuGre, ElastoPlastic and GMS (presliding counts as stuck,
    sliding resets it; GMS counts its adaptive steps) and the stepper's exact stick state for Coulomb (``stuck_speed`` is
    ignored there).

    Parameters
    ----------
    gain : float
        Relative rise of ``T_s`` after a long dwell, >= 0.
    time_constant : float
        Dwell time of half the rise, s, > 0.
    stuck_speed : float
        Motor speed at or below which a bristle contact counts as stuck, rad/s, > 0 (default
        1e-3 rad/s = 0.64 um/s at the table, a fifth of the presets' Stribeck velocity).
    initial_dwell : float
        Dwell time already accumulated at ``t = 0`` (the axis starts at rest), s, >= 0.
    """

    gain: float
    time_constant: float
    stuck_speed: float = 1e-3
    initial_dwell: float = 0.0


    def __post_init__(self) -> None:
        checked(self, lambda dwell: _validate_friction(_Probe(None, dwell)))


class _Probe:
    """A Table-1 Coulomb model carrying a variation or a dwell law, for their validation."""

    _kind: ClassVar[str] = "coulomb"

    def __init__(self, variation: FrictionVariation | None, dwell: DwellStiction | None):
        for key, value in _TABLE1_LEVELS.items():
            setattr(self, key, value)
        self.variation = variation
        self.dwell = dwell


@described("lugre")
@dataclass(frozen=True)
class LuGre:
    """LuGre friction (Canudas de Wit, Olsson, Astrom, Lischinsky 1995).

    ``sigma0 = stiffness_forward`` if ``z >= 0`` else ``stiffness_backward``;
    ``g(v) = Tc + (Ts - Tc) exp(-(v / stribeck_velocity)**2)`` with ``Tc``, ``Ts`` from the
    side of ``sign(v)``; ``dz/dt = v - sigma0 |v| z / g(v)``;
    ``T_f = sigma0 z + sigma1 dz/dt + sigma2 v`` with ``v = omega`` (rad/s).

    Parameters
    ----------
    stiffness_forward, stiffness_backward : float
        ``sigma0`` = ``K_s`` (Table 1), N m/rad, in (0, 1e5].
    coulomb_forward, coulomb_backward : float
        ``T_c`` magnitudes, N m, > 0.
    static_forward, static_backward : float
        ``T_s`` magnitudes, N m, >= the Coulomb level on the same side.
    stribeck_velocity : float
        ``v_s``, rad/s, > 0.
    bristle_damping : float
        ``sigma1``, N m s/rad, >= 0.
    viscous : float
        ``sigma2``, N m s/rad, >= 0.
    variation : FrictionVariation or None
        Variation of the levels and the stiffness along the travel (the formulas above then
        hold with the local values); ``None``: uniform. With it the stiffest contact it can
        produce, ``K_s (1 + stiffness_amplitude sqrt(2 modes))``, must stay <= 1e5 N m/rad.
    dwell : DwellStiction or None
        Static friction rising with dwell time; ``None``: constant.

    Notes
    -----
    :meth:`paper` takes stiffness 72 / 79 N m/rad (Table 1's ``K_s``), Coulomb 0.20 / 0.41 and
    static 0.44 / 0.67 N m (Table 1). The paper gives no Stribeck velocity: 5e-3 rad/s
    (3.2 um/s at the table) puts the Stribeck drop below the slowest sliding of Fig. 12's
    2 um/s ramp. ``bristle_damping = 2 sqrt(mean K_s * J) = 0.781`` N m s/rad makes the
    presliding oscillation of the inertia on the contact spring critically damped.
    ``viscous = 0`` because the plant's ``D`` already is the viscous term.
    """

    stiffness_forward: float
    stiffness_backward: float
    coulomb_forward: float
    coulomb_backward: float
    static_forward: float
    static_backward: float
    stribeck_velocity: float
    bristle_damping: float
    viscous: float = 0.0
    variation: FrictionVariation | None = None
    dwell: DwellStiction | None = None

    _kind_key: ClassVar[str] = "model"  # in a file: model = "lugre"

    def __post_init__(self) -> None:
        checked(self, _validate_friction)

    @classmethod
    def paper(cls) -> "LuGre":
        """The preset described in the class notes."""
        return cls(
            stiffness_forward=_PAPER_STIFFNESS[0],
            stiffness_backward=_PAPER_STIFFNESS[1],
            coulomb_forward=0.20,
            coulomb_backward=0.41,
            static_forward=0.44,
            static_backward=0.67,
            stribeck_velocity=5e-3,
            bristle_damping=_critical_bristle_damping(),
            viscous=0.0,
        )


@described("elastoplastic")
@dataclass(frozen=True)
class ElastoPlastic:
    """Elasto-plastic friction (Dupont, Hayward, Armstrong, Altpeter 2002): true stiction.

    Below the breakaway deflection ``z_ba = breakaway_ratio * z_ss(v)`` the contact is a linear
    spring (``dz/dt = v``: no drift under a constant force below breakaway); between ``z_ba``
    and ``z_ss(v) = g(v) / sigma0`` it yields smoothly (Dupont's sine transition); beyond, it
    slides. ``dz/dt = v (1 - alpha(z, v) z / z_ss(v))``, ``T_f = sigma0 z + sigma1 dz/dt +
    sigma2 v``; ``alpha = 0`` while unloading (``z`` and ``v`` of opposite signs).

    Parameters are those of :class:`LuGre` (same units and ranges, including the optional
    ``variation`` and ``dwell``; ``z_ss`` then follows the local levels and stiffness) plus
    ``breakaway_ratio`` = ``z_ba / z_ss`` in (0, 1). :meth:`paper` uses the LuGre preset's
    values and 0.98: the paper's contact is a linear spring up to breakaway (Eq. 22,
    Fig. 12), and a 2 % yield zone keeps Dupont's smooth transition. Under a slow torque
    ramp the axis then breaks away within 2 % of ``T_s`` after the presliding of Eq. (24),
    3.89 / 5.40 um.
    """

    stiffness_forward: float
    stiffness_backward: float
    coulomb_forward: float
    coulomb_backward: float
    static_forward: float
    static_backward: float
    stribeck_velocity: float
    bristle_damping: float
    viscous: float = 0.0
    breakaway_ratio: float = 0.98
    variation: FrictionVariation | None = None
    dwell: DwellStiction | None = None

    _kind_key: ClassVar[str] = "model"

    def __post_init__(self) -> None:
        checked(self, _validate_friction)

    @classmethod
    def paper(cls) -> "ElastoPlastic":
        """Table 1's stiffness and levels with the LuGre preset's dynamics, elastic to 98 %."""
        lugre = LuGre.paper()
        return cls(
            stiffness_forward=lugre.stiffness_forward,
            stiffness_backward=lugre.stiffness_backward,
            coulomb_forward=lugre.coulomb_forward,
            coulomb_backward=lugre.coulomb_backward,
            static_forward=lugre.static_forward,
            static_backward=lugre.static_backward,
            stribeck_velocity=lugre.stribeck_velocity,
            bristle_damping=lugre.bristle_damping,
            viscous=lugre.viscous,
            breakaway_ratio=0.98,
        )


@described("coulomb")
@dataclass(frozen=True)
class Coulomb:
    """Static + Coulomb friction, the discontinuous model of Fig. 1.

    At rest the axis sticks while the applied motor torque ``|K_T i| <= T_s`` (side of the
    torque); in slip the friction is ``T_c sign(omega)``. A zero crossing of the speed sticks
    the axis; slip resumes only when the torque exceeds ``T_s >= T_c``, so the switch has
    hysteresis and never chatters.

    Parameters
    ----------
    coulomb_forward, coulomb_backward : float
        ``T_c`` magnitudes, N m, >= 0.
    static_forward, static_backward : float
        ``T_s`` magnitudes, N m, >= the Coulomb level on the same side.
    variation : FrictionVariation or None
        Variation of both levels along the travel (``stiffness_amplitude`` is not applied:
        the model has no stiffness); ``None``: uniform.
    dwell : DwellStiction or None
        Static friction rising with the time the axis has been stuck; ``None``: constant.
    """

    coulomb_forward: float
    coulomb_backward: float
    static_forward: float
    static_backward: float
    variation: FrictionVariation | None = None
    dwell: DwellStiction | None = None

    _kind_key: ClassVar[str] = "model"

    def __post_init__(self) -> None:
        checked(self, _validate_friction)

    @classmethod
    def paper(cls) -> "Coulomb":
        """Table 1: ``T_c`` = 0.20 / 0.41 N m, ``T_s`` = 0.44 / 0.67 N m."""
        return cls(
            coulomb_forward=0.20,
            coulomb_backward=0.41,
            static_forward=0.44,
            static_backward=0.67,
        )


@described("stiction_spring")
@dataclass(frozen=True)
class StictionSpring:
    """Stiction spring: a linear presliding spring up to breakaway, Coulomb friction in slip.

    Stuck, the friction is ``T_f = K_s delta + sigma1 omega`` with ``delta = theta -
    theta_anchor`` (rad) and ``K_s`` from the side of ``delta`` (forward for ``delta >= 0``);
    the contact breaks away when ``K_s delta`` reaches ``T_s`` on that side and slips in that
    direction with ``T_f = s T_c`` (side ``s``). Slip ends when the speed reaches 0; the contact
    sticks again at ``delta = s T_c / K_s``, so the friction is continuous at the switch.

    With the voltage held over a sample the plant is then piecewise affine (four stuck modes,
    two slip modes), and ``ppr.simulate(..., stepper="exact")`` advances it exactly (matrix
    exponentials, mode switches located to round-off); the default fixed sub-step places a
    switch inside its sub-step by linear interpolation (second order in the sub-step). No
    ``variation`` or ``dwell``.

    Parameters
    ----------
    stiffness_forward, stiffness_backward : float
        ``K_s`` for ``delta >= 0`` / ``delta < 0``, N m/rad, in (0, 1e5].
    coulomb_forward, coulomb_backward : float
        ``T_c`` magnitudes, N m, >= 0.
    static_forward, static_backward : float
        ``T_s`` magnitudes, N m, >= the Coulomb level on the same side.
    bristle_damping : float
        ``sigma1``, damping of the presliding spring while stuck, N m s/rad, >= 0.

    Notes
    -----
    :meth:`paper` takes Table 1's ``K_s`` 72 / 79 N m/rad and levels (``T_c`` 0.20 / 0.41,
    ``T_s`` 0.44 / 0.67 N m) and the LuGre preset's critical ``sigma1 = 2 sqrt(mean K_s J) =
    0.781`` N m s/rad.
    """

    stiffness_forward: float
    stiffness_backward: float
    coulomb_forward: float
    coulomb_backward: float
    static_forward: float
    static_backward: float
    bristle_damping: float

    _kind_key: ClassVar[str] = "model"

    def __post_init__(self) -> None:
        checked(self, _validate_friction)

    @classmethod
    def paper(cls) -> "StictionSpring":
        """Table 1's ``K_s`` and levels, the LuGre preset's ``sigma1``."""
        lugre = LuGre.paper()
        return cls(**{f.name: getattr(lugre, f.name) for f in fields(cls)})


@described("gms")
@dataclass(frozen=True)
class GMS:
    """Generalized Maxwell-Slip friction (Lampaert, Al-Bender and Swevers 2003, "A
    generalized Maxwell-slip friction model appropriate for control purposes").

    ``N = elements`` parallel elements; element ``i`` (1-based) has stiffness ``k_i`` and
    breaks away at the deflection ``delta_i``, with force shares ``alpha_i = k_i delta_i /
    T_s`` summing to 1, so a virgin loading follows the piecewise-linear concave presliding
    curve ``F(x) = sum_i k_i min(x, delta_i)``, reaching ``T_s`` at ``delta_N``. The
    ``element_law`` says how ``K_s`` and ``T_s`` are shared:

    * ``"equal_stiffness"`` (default): ``k_i = K_s / N``, ``delta_i`` proportional to
      ``(i/N)**p``; the initial stiffness is ``K_s`` (``p = 0``: the stiction spring);
    * ``"equal_force"``: ``alpha_i = 1/N``, ``k_i = K_s / i``, ``delta_i = (i/N) T_s / K_s``:
      the last element breaks exactly at the presliding range ``T_s / K_s`` of Eq. 24, the
      initial stiffness is ``H_N K_s`` (``H_N`` the harmonic number) and the virgin curve is
      more concave, ``F(x) = m T_s / N + K_s x (H_N - H_m)`` between the ``m``-th and
      ``(m+1)``-th break-away; ``spread`` is not used.

    A stuck element follows the motor, ``F_i = k_i (theta - anchor_i)`` (``k_i`` from the side
    of its deflection), and breaks away along the motion when ``|F_i|`` reaches
    ``alpha_i m_i s(omega)``; a slipping one obeys ``dF_i/dt = sign(v) C (alpha_i - F_i /
    s(v))``, relaxing to ``alpha_i s(v)`` at the rate ``C / |s(v)|`` (friction lag), and
    sticks again, force unchanged, when the speed reaches 0 or reverses. The Stribeck curve
    is ``|s(v)| = T_c + (T_s - T_c) exp(-|v / v_s|**delta)`` with the levels of the side of
    ``v``. ``T_f = sum_i F_i + sum_stuck (k_i / sum_j k_j) sigma1 omega + sigma2 omega``.

    Asperities: ``m_i`` is redrawn uniformly in ``[1 - a, 1 + a]`` every time element ``i``
    sticks (and at ``t = 0``), from a counter-based stream of ``(seed, i, count)``
    (splitmix64): bit-identical on every machine; ``a = 0`` is the deterministic model.

    Lag law (``lag_law``): ``"lampaert"`` (default) is the rate ``C / |s(v)|`` above;
    ``"constant_rate"`` relaxes a slipping element at the constant ``relaxation_rate`` (1/s)
    whatever the level, ``F_i -> alpha_i s(v) + (F_i - alpha_i s(v)) exp(-rate t)``, the rule
    of the reference simulator (``../shared/refsim/``, 300 1/s; Lampaert's law at ``C`` relaxes
    like it at ``C / |s(v)|``, so 300 1/s is ``C`` of 60-130 N m/s forward on Table 1's levels).

    Position field (``variation``, a :class:`FrictionVariation`: random texture and the
    screw's periodic part): the local levels ``T_s(y)``, ``T_c(y)`` at the table position
    ``y`` enter every element's Stribeck curve alike, so a stuck element breaks away at
    ``alpha_i m_i s(omega; y)`` and a slipping one relaxes to ``alpha_i s(v; y)``. The elements
    are the asperity junctions of the one contact: the track varies their strength (preload,
    lubrication, texture), not their stiffness or shares, so ``K_s`` stays Table 1's and
    ``stiffness_amplitude`` must be 0. Forces never jump with the position: a stuck element
    whose level drops below its force breaks away, a slipping one follows with its lag.
    Dwell (``dwell``, a :class:`DwellStiction`, as for LuGre): the static levels rise with the
    time stuck, ``|omega| <= stuck_speed`` at the end of each step. ``None`` (the default) for
    both, or zero amplitudes, is the uniform model to the bit.

    Two steppers run it: ``stepper="adaptive"`` (what the default ``"auto"`` picks),
    error-controlled step lengths with each element transition (breakaway, stick) located
    inside its step to the ``step_tolerance``; and ``stepper="fixed"``, the fixed sub-step
    (transitions at sub-step ends, first order at the breakaways). On the paper's six steps
    under PPR the adaptive stepper's final and peak positions are closer to the fixed step at
    0.25 us than the fixed 10 us step's (BENCHMARKS.md). ``"exact"`` and ``"split"`` refuse
    it.

    Parameters
    ----------
    stiffness_forward, stiffness_backward : float
        ``K_s``, total initial stiffness (all elements stuck) for positive / negative
        deflection, N m/rad, in (0, 1e5].
    coulomb_forward, coulomb_backward : float
        ``T_c`` magnitudes, N m, >= 0.
    static_forward, static_backward : float
        ``T_s`` magnitudes, N m, > 0 and >= the Coulomb level on the same side.
    stribeck_velocity : float
        ``v_s``, rad/s, > 0.
    stribeck_shape : float
        ``delta``, the Stribeck exponent, in (0, 10] (2: Gaussian; any value is computed
        with a portable ``pow``).
    elements : int
        ``N``, in [1, 16].
    spread : float
        ``p``, exponent of the break-away deflections, in [0, 20] (equal-stiffness law).
    attraction : float
        ``C``, N m/s, > 0: the slip rate is ``C / s(v)``.
    bristle_damping : float
        ``sigma1``, N m s/rad, >= 0, shared by the stuck elements by stiffness.
    viscous : float
        ``sigma2``, N m s/rad, >= 0.
    asperity_spread : float
        ``a``, in [0, 1).
    seed : int
        Seed of the asperity stream, in [0, 2**64).
    element_law : str
        ``"equal_stiffness"`` or ``"equal_force"`` (above).
    variation : FrictionVariation or None
        Levels varied along the travel (above); ``stiffness_amplitude`` must be 0.
    dwell : DwellStiction or None
        Static levels rising with the dwell time.
    lag_law : str
        ``"lampaert"`` (rate ``C / |s(v)|``) or ``"constant_rate"`` (rate ``relaxation_rate``).
    relaxation_rate : float
        The constant rate of ``"constant_rate"``, 1/s, > 0 (default 300; unused by
        ``"lampaert"``).

    Notes
    -----
    :meth:`paper` is a starting point, not a calibration: Table 1's levels (``T_c`` 0.20 /
    0.41, ``T_s`` 0.44 / 0.67 N m) and ``K_s`` 72 / 79 N m/rad, ``N = 4``, ``p = 1``, ``C = 20``
    N m/s, ``v_s = 5e-3`` rad/s, ``delta = 2``, the LuGre preset's critical ``sigma1 = 0.781``
    N m s/rad, ``sigma2 = 0``, no asperity spread, seed 0.
    """

    stiffness_forward: float
    stiffness_backward: float
    coulomb_forward: float
    coulomb_backward: float
    static_forward: float
    static_backward: float
    stribeck_velocity: float
    attraction: float
    bristle_damping: float
    stribeck_shape: float = 2.0
    elements: int = 4
    spread: float = 1.0
    viscous: float = 0.0
    asperity_spread: float = 0.0
    seed: int = 0
    element_law: Literal["equal_stiffness", "equal_force"] = "equal_stiffness"
    variation: FrictionVariation | None = None
    dwell: DwellStiction | None = None
    lag_law: Literal["lampaert", "constant_rate"] = "lampaert"
    relaxation_rate: float = 300.0

    _kind_key: ClassVar[str] = "model"

    def __post_init__(self) -> None:
        checked(self, _validate_friction)

    @classmethod
    def paper(cls) -> "GMS":
        """A starting point, not calibrated: Table 1's levels and ``K_s``, ``N = 4``,
        equal stiffness with ``p = 1``, ``C = 20`` N m/s, ``v_s = 5e-3`` rad/s, ``delta = 2``, the LuGre preset's
        critical ``sigma1``."""
        return cls(
            stiffness_forward=_PAPER_STIFFNESS[0],
            stiffness_backward=_PAPER_STIFFNESS[1],
            **_TABLE1_LEVELS,
            stribeck_velocity=5e-3,
            attraction=20.0,
            bristle_damping=_critical_bristle_damping(),
            stribeck_shape=2.0,
            elements=4,
            spread=1.0,
            viscous=0.0,
            asperity_spread=0.0,
            seed=0,
            element_law="equal_stiffness",
        )


FrictionModel = Union[LuGre, ElastoPlastic, Coulomb, StictionSpring, GMS]
