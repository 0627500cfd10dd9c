"""The MuJoCo model and the reach task as a dm_control environment (dm_env API).

    from continuum_mj.envs.dm_env import load
    env = load(rung="default", seed=0)          # dm_control.rl.control.Environment
    timestep = env.reset()

`ContinuumPhysics` is a `dm_control.mujoco.Physics` whose readouts (tip,
curvatures, ...) come from a `MujocoBackend` sharing its model and data;
`ReachDmTask` owns goal, reward and observation through the same `ReachTask`
as the Gymnasium env, so nothing about the task is written twice.  Works with
dm_control's viewer: ``from dm_control import viewer; viewer.launch(load)``.
"""

from __future__ import annotations

import collections
from typing import Any

import numpy as np

# dm_control picks its GL backend at import time: the package's __init__, which runs first,
# has already settled MUJOCO_GL (continuum_mj.gl).
from dm_control import mujoco as dm_mujoco
from dm_control.rl import control
from dm_control.suite import base
from dm_env import specs

from continuum_mj.backends.mujoco_backend import MujocoBackend
from continuum_mj.backends.mujoco_model import build_model_spec, config_from
from continuum_mj.defaults import HORIZON, TOLERANCE
from continuum_mj.ladder import Rung, rung_argument
from continuum_mj.spec import RobotSpec
from continuum_mj.tasks import ReachTask


class ContinuumPhysics(dm_mujoco.Physics):
    """dm_control Physics of the continuum robot; readouts named as on every backend."""

    backend: MujocoBackend

    def attach(self, spec: RobotSpec, config) -> "ContinuumPhysics":
        self.backend = MujocoBackend(spec, config, model=self.model.ptr, data=self.data.ptr)
        return self

    def tip_position(self) -> np.ndarray:
        return self.backend.tip_position

    def kappa(self) -> np.ndarray:
        return self.backend.kappa

    def kappa_cmd(self) -> np.ndarray:
        return self.backend.kappa_cmd


class ReachDmTask(base.Task):
    """Reach task on `ContinuumPhysics`: reward and observations from `ReachTask`."""

    def __init__(self, task: ReachTask, random: Any = None):
        super().__init__(random=random)  # base.Task seeds self.random
        self.task = task
        self.goal = np.zeros(2)

    def initialize_episode(self, physics: ContinuumPhysics) -> None:
        self.goal = self.task.sample_goal(self.random)
        physics.backend.reset(self.task.sample_kappa(self.random))

    def before_step(self, action, physics: ContinuumPhysics) -> None:
        action = np.asarray(action, dtype=np.float64)
        physics.backend.begin_step(np.clip(action, -1.0, 1.0) * self.task.spec.kappa_rate_max)

    def after_step(self, physics: ContinuumPhysics) -> None:
        physics.backend.end_step()

    def action_spec(self, physics: ContinuumPhysics):
        n = self.task.spec.n_sections
        return specs.BoundedArray((n,), np.float64, -np.ones(n), np.ones(n), name="kappa_rate")

    def get_observation(self, physics: ContinuumPhysics):
        tip, kappa = physics.tip_position(), physics.kappa()
        return collections.OrderedDict(
            observation=self.task.observe(tip, self.goal, kappa).astype(np.float64),
            tip=tip, goal=self.goal.copy(), kappa=kappa)

    def get_reward(self, physics: ContinuumPhysics) -> float:
        reward, _ = self.task.reward_terms(self.task.distance(physics.tip_position(), self.goal))
        return float(reward)


def load(rung: Rung | str | None = "default", *, robot: RobotSpec | None = None, seed: int | None = None,
         time_limit: float | None = None, observation: str = "default", reward: str = "distance",
         tolerance: float = TOLERANCE, preset: Any = None) -> control.Environment:
    """The reach task on a rung's physics (`continuum_mj.ladder`) as a
    `dm_control.rl.control.Environment` (HORIZON control steps by default).  ``preset=`` is the
    old name of ``rung=`` (deprecated)."""
    robot = robot or RobotSpec()
    config = config_from(rung_argument(rung, preset))
    physics = ContinuumPhysics.from_xml_string(build_model_spec(robot, config).to_xml()).attach(robot, config)
    task = ReachDmTask(ReachTask(robot, observation=observation, reward=reward, tolerance=tolerance),
                       random=np.random.RandomState(seed))
    # One agent step is one control period: n_sub_steps physics steps.
    return control.Environment(physics, task, time_limit=time_limit or HORIZON * robot.dt,
                               n_sub_steps=config.substeps(robot))
