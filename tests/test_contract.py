"""One contract over every env id on every model (dm_control suite style): the kinematic model
and each rung of the ladder.  Whatever the task and the physics, an env resets and steps inside
its spaces, reports the common info keys and finite rewards, is the same for the same seed, and
says which rung it runs."""

import gymnasium as gym
import numpy as np
import pytest

from continuum_mj import ENV_IDS
from continuum_mj.ladder import NAMES

MODELS = [("kinematic", None)] + [("mujoco", name) for name in NAMES]
COMMON_INFO = ("tip", "goal", "kappa", "kappa_cmd", "distance", "is_success", "reward_distance")


def rollout(env_id, backend, rung, seed, steps=4):
    env = gym.make(env_id, backend=backend, rung=rung)
    actions = np.random.default_rng(seed).uniform(-1, 1, (steps,) + env.action_space.shape).astype(np.float32)
    obs, info = env.reset(seed=seed)
    record = [(obs, info)]
    for action in actions:
        obs, reward, terminated, truncated, info = env.step(action)
        record.append((obs, info, reward, terminated, truncated))
        if terminated or truncated:
            break
    return env, record


@pytest.mark.parametrize("backend, rung", MODELS, ids=[rung or backend for backend, rung in MODELS])
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_every_env_keeps_the_contract_on_every_model(env_id, backend, rung):
    env, record = rollout(env_id, backend, rung, seed=3)
    unwrapped = env.unwrapped
    assert (unwrapped.rung is None) if backend == "kinematic" else (unwrapped.rung.name == rung)
    assert unwrapped.backend.name == backend
    for obs, info, *rest in record:
        assert env.observation_space.contains(obs), (env_id, rung, obs)
        for key in COMMON_INFO:
            assert key in info, key
        assert np.isfinite(info["tip"]).all() and np.isfinite(info["distance"])
        assert len(info["tip"]) == unwrapped.robot.dims and info["distance"] >= 0
        if rest:
            reward, terminated, truncated = rest
            assert isinstance(reward, float) and np.isfinite(reward)
            assert isinstance(terminated, bool) and isinstance(truncated, bool)
            assert "physics_failure" not in info
    env.close()
    # The same seed, the same episode: observations and rewards bit for bit.
    _, again = rollout(env_id, backend, rung, seed=3)
    assert len(again) == len(record)
    for a, b in zip(record, again):
        np.testing.assert_array_equal(a[0], b[0])
        if len(a) > 2:
            assert a[2] == b[2]
