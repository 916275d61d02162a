"""Distributions of the varied parameters of a :class:`ppr.MonteCarlo` sweep.

Each is a frozen, picklable dataclass; the Rust core draws from it (``to_core`` gives the
tuple the bindings take). Values are in the unit of the parameter they vary (``reference``
in mm, ``plant.inertia`` in N m s^2, ...). ``Grid`` is not drawn: every ``Grid`` entry of
``vary`` is one axis of a Cartesian grid that the trials walk through in order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence, Union

from ..errors import InvalidParameter

__all__ = ["Fixed", "Uniform", "SignedUniform", "Normal", "LogNormal", "Truncated", "Choice",
           "Grid", "Distribution"]


def _finite(owner: str, name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) and not hasattr(value, "__float__"):
        raise InvalidParameter(f"invalid parameter {owner}.{name} = {value!r}: must be a finite number",
                               f"{owner}.{name}", repr(value), "a finite number")
    v = float(value)
    if not math.isfinite(v):
        raise InvalidParameter(f"invalid parameter {owner}.{name} = {value!r}: must be a finite number",
                               f"{owner}.{name}", repr(value), "a finite number")
    return v


def _values(owner: str, values: Sequence[float]) -> tuple[float, ...]:
    if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
        raise InvalidParameter(f"invalid parameter {owner}.values = {values!r}: must be a sequence of numbers",
                               f"{owner}.values", repr(values), "a non-empty sequence of finite numbers")
    out = tuple(_finite(owner, "values", v) for v in values)
    if not out:
        raise InvalidParameter(f"invalid parameter {owner}.values = (): must not be empty",
                               f"{owner}.values", "()", "a non-empty sequence of finite numbers")
    return out


@dataclass(frozen=True)
class Fixed:
    """Always ``value``."""

    value: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "value", _finite("Fixed", "value", self.value))

    def to_core(self) -> tuple:
        return ("fixed", self.value)


@dataclass(frozen=True)
class Uniform:
    """Uniform on ``[low, high]``, ``low <= high``."""

    low: float
    high: float

    def __post_init__(self) -> None:
        low, high = _finite("Uniform", "low", self.low), _finite("Uniform", "high", self.high)
        if low > high:
            raise InvalidParameter(f"invalid parameter Uniform.low = {low!r}: must be <= high = {high!r}",
                                   "Uniform.low", repr(low), f"<= high ({high!r})")
        object.__setattr__(self, "low", low)
        object.__setattr__(self, "high", high)

    def to_core(self) -> tuple:
        return ("uniform", self.low, self.high)


@dataclass(frozen=True)
class SignedUniform:
    """``+-U[low, high]``: a magnitude uniform on ``[low, high]``, ``0 <= low <= high``, with a
    sign ``+`` or ``-`` of equal probability (for example steps of either direction)."""

    low: float
    high: float

    def __post_init__(self) -> None:
        low, high = _finite("SignedUniform", "low", self.low), _finite("SignedUniform", "high", self.high)
        if not 0 <= low <= high:
            raise InvalidParameter(
                f"invalid parameter SignedUniform.low = {low!r}: must be >= 0 and <= high = {high!r}",
                "SignedUniform.low", repr(low), f">= 0 and <= high ({high!r})")
        object.__setattr__(self, "low", low)
        object.__setattr__(self, "high", high)

    def to_core(self) -> tuple:
        return ("signed_uniform", self.low, self.high)


@dataclass(frozen=True)
class Normal:
    """Gaussian with ``mean`` and standard deviation ``std >= 0``."""

    mean: float
    std: float

    def __post_init__(self) -> None:
        mean, std = _finite("Normal", "mean", self.mean), _finite("Normal", "std", self.std)
        if std < 0:
            raise InvalidParameter(f"invalid parameter Normal.std = {std!r}: must be >= 0",
                                   "Normal.std", repr(std), ">= 0")
        object.__setattr__(self, "mean", mean)
        object.__setattr__(self, "std", std)

    def to_core(self) -> tuple:
        return ("normal", self.mean, self.std)


@dataclass(frozen=True)
class LogNormal:
    """``exp(X)`` with ``X ~ Normal(mu, sigma)`` (numpy's convention: the underlying normal)."""

    mu: float
    sigma: float

    def __post_init__(self) -> None:
        mu, sigma = _finite("LogNormal", "mu", self.mu), _finite("LogNormal", "sigma", self.sigma)
        if sigma < 0:
            raise InvalidParameter(f"invalid parameter LogNormal.sigma = {sigma!r}: must be >= 0",
                                   "LogNormal.sigma", repr(sigma), ">= 0")
        object.__setattr__(self, "mu", mu)
        object.__setattr__(self, "sigma", sigma)

    def to_core(self) -> tuple:
        return ("lognormal", self.mu, self.sigma)


@dataclass(frozen=True)
class Choice:
    """One of ``values``, each equally likely."""

    values: tuple[float, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "values", _values("Choice", self.values))

    def to_core(self) -> tuple:
        return ("choice", list(self.values))


@dataclass(frozen=True)
class Truncated:
    """``dist`` restricted to ``[low, high]`` by rejection.

    The core redraws (from the trial's own stream) until a value falls inside; a trial whose
    draws keep falling outside gets status 2 ("truncation gave up") instead of a value.
    """

    dist: "Fixed | Uniform | SignedUniform | Normal | LogNormal | Choice"
    low: float
    high: float

    def __post_init__(self) -> None:
        if not isinstance(self.dist, (Fixed, Uniform, SignedUniform, Normal, LogNormal, Choice)):
            raise InvalidParameter(
                f"invalid parameter Truncated.dist = {self.dist!r}: must be Fixed, Uniform, "
                "SignedUniform, Normal, LogNormal or Choice", "Truncated.dist", repr(self.dist),
                "Fixed, Uniform, SignedUniform, Normal, LogNormal or Choice")
        low, high = _finite("Truncated", "low", self.low), _finite("Truncated", "high", self.high)
        if low > high:
            raise InvalidParameter(f"invalid parameter Truncated.low = {low!r}: must be <= high = {high!r}",
                                   "Truncated.low", repr(low), f"<= high ({high!r})")
        object.__setattr__(self, "low", low)
        object.__setattr__(self, "high", high)

    def to_core(self) -> tuple:
        return ("truncated", self.dist.to_core(), self.low, self.high)


@dataclass(frozen=True)
class Grid:
    """An axis of a Cartesian grid: every value, in order.

    All ``Grid`` entries of ``vary`` together form the grid (row-major: the last entry varies
    fastest); trial ``i`` uses grid point ``i mod G``, ``G`` the product of the sizes.
    """

    values: tuple[float, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "values", _values("Grid", self.values))

    def __len__(self) -> int:
        return len(self.values)


Distribution = Union[Fixed, Uniform, SignedUniform, Normal, LogNormal, Truncated, Choice]
