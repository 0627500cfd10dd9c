"""A controller run in worker processes (`continuum_mj.control.pool`): the same actions as the
controller alone, and what goes wrong said in one line."""

from __future__ import annotations

import functools

import numpy as np
import pytest

from continuum_mj.control.baselines import HysteresisController
from continuum_mj.control.pool import ControllerPool
from continuum_mj.envs.vector import ContinuumVectorEnv
from continuum_mj.ladder import REALISTIC_PLANT
from continuum_mj.spec import RobotSpec
from continuum_mj.tasks import make_task


def _actions(controller, task: str, robot: RobotSpec, count: int, steps: int) -> np.ndarray:
    """(steps, count, N): ``controller``'s actions on ``count`` episodes of ``task`` on the
    kinematic plant of `realistic`, every third action jittered (states off its own path)."""
    env = ContinuumVectorEnv(count, "kinematic", task=task, robot=robot, autoreset_mode="disabled",
                             randomize=REALISTIC_PLANT)
    obs, _ = env.reset(seed=5)
    rng, out = np.random.default_rng(0), []
    for t in range(steps):
        action = controller.predict(obs)[0]
        out.append(action)
        if t % 3 == 0:
            action = np.clip(action + 0.3 * rng.standard_normal(action.shape), -1.0, 1.0)
        obs, *_ = env.step(action.astype(np.float32))
    env.close()
    return np.stack(out)


@pytest.mark.parametrize("task, robot", [("reach3d", RobotSpec(spatial=True)), ("obstacles", RobotSpec())])
def test_a_pool_of_workers_acts_as_the_controller_alone(task, robot):
    """The rows split between two processes give the actions of one controller on the whole batch,
    bit for bit: plans (the spatial robot's) and routes (among obstacles) are each robot's own."""
    make = functools.partial(HysteresisController, plant=REALISTIC_PLANT, task=make_task(task, robot))
    alone = _actions(make(), task, robot, count=5, steps=30)
    with ControllerPool(make, workers=2) as pool:
        pooled = _actions(pool, task, robot, count=5, steps=30)
        pool.renew()  # fresh controllers: the same episodes again give the same actions
        again = _actions(pool, task, robot, count=5, steps=30)
    assert np.array_equal(alone, pooled) and np.array_equal(pooled, again)


def _failing():
    return _Broken()


class _Broken:
    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        raise ValueError("no plan")


def test_a_worker_s_error_and_a_bad_pool_are_one_line():
    with ControllerPool(_failing, workers=2) as pool:
        with pytest.raises(RuntimeError, match="a controller worker failed: ValueError: no plan"):
            pool.predict(np.zeros((4, 3)))
    with pytest.raises(ValueError, match="ControllerPool.workers must be"):
        ControllerPool(_failing, workers=0)
