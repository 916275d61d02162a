"""`ppr.gym.PointingEnv` (`ppr/Pointing-v0`): Gymnasium's checker, seeding and the reward."""

from __future__ import annotations

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

import ppr  # noqa: E402
from ppr.gym import ENV_ID, PointingEnv  # noqa: E402


def test_check_env_passes():
    from gymnasium.utils.env_checker import check_env

    check_env(PointingEnv(duration=0.2), skip_render_check=True)


def test_registered_and_made():
    env = gymnasium.make(ENV_ID, duration=0.1)
    obs, info = env.reset(seed=1)
    assert obs.shape == (3,) and env.observation_space.contains(obs)
    assert info["time"] == 0.0


def test_episodes_are_drawn_from_the_seed():
    env = PointingEnv()
    refs = set()
    for seed in range(6):
        env.reset(seed=seed)
        a = (env.reference, env._axis.plant.friction)
        env.reset(seed=seed)
        assert (env.reference, env._axis.plant.friction) == a
        refs.add(env.reference)
        assert 5e-3 <= abs(env.reference) <= 0.5
        assert env._axis.plant.friction != ppr.Plant.paper().friction
    assert len(refs) == 6 and min(refs) < 0 < max(refs)


def test_reward_observation_and_length_as_documented():
    env = PointingEnv(duration=0.4)
    obs, _ = env.reset(seed=7)
    r = env.reference
    assert obs[0] == np.float32(r) and obs[1] == 0.0 and obs[2] == 0.0
    c = ppr.PPR.paper().stepper()
    total_steps = 0
    truncated = False
    y = env._axis.measured  # 0.0 at the start
    while not truncated:
        u = c.step(r, env._axis.measured)
        obs, reward, terminated, truncated, info = env.step(np.array([u], dtype=np.float32))
        total_steps += 1
        assert not terminated
        error_um = abs(r - info["position"]) * 1e3
        assert reward == pytest.approx(-error_um + (1.0 if error_um <= 1.0 else 0.0))
        assert obs[2] == np.float32(np.clip(np.float32(u), -10.0, 10.0))
        assert obs[1] == np.float32((env._axis.measured - y) * 250.0)
        y = env._axis.measured
    assert total_steps == 100
    # the action is clipped to the bound
    env.reset(seed=7)
    obs, *_ = env.step(np.array([1e3], dtype=np.float32))
    assert obs[2] == 10.0


def test_bad_options_are_refused_by_name():
    with pytest.raises(ppr.InvalidParameter) as info:
        PointingEnv(voltage_bound=-1.0)
    assert info.value.name == "voltage_bound"
