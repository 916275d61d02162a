"""A Gymnasium environment of the pointing task: :class:`PointingEnv`, ``ppr/Pointing-v0``.

Needs the optional extra ``gym`` (``pip install 'ppr[gym]'``, PyPI ``gymnasium``); ``import
ppr`` does not. Importing this module registers ``ppr/Pointing-v0``::

    import gymnasium, ppr.gym
    env = gymnasium.make("ppr/Pointing-v0")
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

try:
    import gymnasium
    from gymnasium import spaces
except ImportError as exc:  # pragma: no cover - depends on the environment
    raise ImportError("ppr.gym needs gymnasium: pip install 'ppr[gym]'") from exc

from .axis import Axis
from .errors import InvalidParameter
from .plant import Plant

__all__ = ["PointingEnv", "ENV_ID"]

#: The registered id.
ENV_ID = "ppr/Pointing-v0"

_LEVELS = ("static_forward", "static_backward", "coulomb_forward", "coulomb_backward")


class PointingEnv(gymnasium.Env[np.ndarray, np.ndarray]):
    """Point the simulated axis at a step reference, one voltage per sample.

    Each episode starts at rest at position 0 on a fresh :class:`ppr.Axis` and asks for a
    step drawn from the episode's seed (``reset(seed=...)``): its size log-uniform in
    ``step_range`` (mm), its sign + or - with equal odds, and each of the four friction
    levels (static and Coulomb, forward and backward) scaled by its own factor uniform in
    ``1 +- friction_spread``; the sensor-noise seed is drawn too. The same seed gives the same
    episode.

    * **Action**: the voltage held over the next sample, V, a ``Box(-voltage_bound,
      voltage_bound, (1,), float32)``; values outside are clipped to it (and then to the
      plant's own ``voltage_limit``, if any).
    * **Observation**: ``[error, velocity, voltage]`` as float32: the measured error
      ``r - y_m`` (mm), the first-difference velocity estimate of the measurement (mm/s; 0 at
      the first sample) and the last voltage applied (V; 0 at the start), unbounded.
    * **Reward** per step: ``-|r - y|`` in um of the true position after the step, plus
      ``settle_bonus`` (default 1.0) when ``|r - y| <= 1 um``.
    * **Episode**: ``duration`` s (default 2 s, 500 samples at 250 Hz), then ``truncated``;
      it never ``terminates``. ``info`` holds ``time`` (s), ``reference`` and ``position``
      (mm), ``error_um``.

    Parameters
    ----------
    plant : Plant, optional
        The nominal axis (default :meth:`ppr.Plant.paper`, Table 1).
    sample_rate : float
        Hz.
    duration : float
        Episode length, s.
    voltage_bound : float
        Largest action magnitude, V (default 10).
    step_range : (float, float)
        Smallest and largest step size, mm, ``0 < low <= high`` (default 5 um to 0.5 mm).
    friction_spread : float
        Relative spread of the friction levels, in [0, 1) (default 0.1, +-10 %).
    settle_bonus : float
        Reward added per sample settled within 1 um.
    substep : float
        Integrator sub-step, s.
    stepper : {"auto", "fixed", "exact", "split", "adaptive"}
        The plant stepper.
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, plant: Plant | None = None, *, sample_rate: float = 250.0,
                 duration: float = 2.0, voltage_bound: float = 10.0,
                 step_range: tuple[float, float] = (5e-3, 0.5), friction_spread: float = 0.1,
                 settle_bonus: float = 1.0, substep: float = 10e-6, stepper: str = "auto") -> None:
        self.plant = Plant.paper() if plant is None else plant
        checks = [
            ("voltage_bound", voltage_bound, 0.0 < voltage_bound < math.inf, "finite and > 0 (V)"),
            ("step_range", step_range, 0.0 < step_range[0] <= step_range[1] < math.inf,
             "(low, high) with 0 < low <= high (mm)"),
            ("friction_spread", friction_spread, 0.0 <= friction_spread < 1.0, "in [0, 1)"),
            ("duration", duration, 0.0 < duration * sample_rate < 1e7,
             "> 0 s, at most 1e7 samples"),
        ]
        for name, value, ok, allowed in checks:
            if not ok:
                raise InvalidParameter(f"invalid parameter {name} = {value!r}: must be {allowed}",
                                       name, repr(value), allowed)
        self.sample_rate = float(sample_rate)
        self.voltage_bound = float(voltage_bound)
        self.step_range = (float(step_range[0]), float(step_range[1]))
        self.friction_spread = float(friction_spread)
        self.settle_bonus = float(settle_bonus)
        self.substep = float(substep)
        self.stepper = stepper
        self.samples = max(1, round(duration * sample_rate))
        self.action_space = spaces.Box(-self.voltage_bound, self.voltage_bound, (1,), np.float32)
        self.observation_space = spaces.Box(-np.inf, np.inf, (3,), np.float32)
        # checks the options once, on the nominal plant
        self._axis = Axis(self.plant, sample_rate=sample_rate, substep=substep, stepper=stepper)
        self.reference = 0.0
        self._previous = 0.0
        self._voltage = 0.0

    def _episode_plant(self) -> Plant:
        friction = self.plant.friction
        if friction is None or self.friction_spread == 0.0:
            return self.plant
        rng = self.np_random
        scaled = {name: getattr(friction, name)
                  * float(rng.uniform(1.0 - self.friction_spread, 1.0 + self.friction_spread))
                  for name in _LEVELS}
        return dataclasses.replace(self.plant, friction=dataclasses.replace(friction, **scaled))

    def _observation(self, measured: float) -> np.ndarray:
        velocity = (measured - self._previous) * self.sample_rate
        self._previous = measured
        return np.array([self.reference - measured, velocity, self._voltage], dtype=np.float32)

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """A new episode drawn from ``seed`` (or the environment's generator)."""
        super().reset(seed=seed)
        rng = self.np_random
        low, high = self.step_range
        size = math.exp(float(rng.uniform(math.log(low), math.log(high))))
        self.reference = size if rng.random() < 0.5 else -size
        plant = self._episode_plant()
        noise_seed = int(rng.integers(0, 2**63))
        self._axis = Axis(plant, sample_rate=self.sample_rate, substep=self.substep,
                          seed=noise_seed, stepper=self.stepper)
        self._voltage = 0.0
        measured = self._axis.measured
        self._previous = measured
        return self._observation(measured), self._info()

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Hold the action's voltage (V) over one sample."""
        u = float(np.clip(np.asarray(action, dtype=float).reshape(-1)[0],
                          -self.voltage_bound, self.voltage_bound))
        measured = self._axis.step(u)
        self._voltage = self._axis.applied
        error_um = abs(self.reference - self._axis.position) * 1e3
        reward = -error_um + (self.settle_bonus if error_um <= 1.0 else 0.0)
        truncated = self._axis.samples >= self.samples
        return self._observation(measured), float(reward), False, truncated, self._info()

    def _info(self) -> dict[str, Any]:
        return {"time": self._axis.time, "reference": self.reference,
                "position": self._axis.position,
                "error_um": (self.reference - self._axis.position) * 1e3}


if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="ppr.gym:PointingEnv")
