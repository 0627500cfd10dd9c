"""A classical baseline: a resolved-rate (damped least-squares Jacobian) controller.

It reads the env's default observation, computes the closed-form Jacobian of
the measured curvatures and commands the curvature rate that moves the tip
straight at the goal, scaled to the rate limit.  It is greedy: it does not plan
through the robot's redundancy and stalls where a curvature limit blocks the
straight path, which is what a learned policy can beat.  Has SB3's ``predict``.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from continuum_mj import kinematics
from continuum_mj.spec import RobotSpec
from continuum_mj.task import ReachTask


class JacobianController:
    def __init__(self, robot: RobotSpec | None = None, damping: float = 1e-6, gain: float = 1.0):
        self.robot = robot or RobotSpec()
        self._task = ReachTask(self.robot)  # decodes the env's default observation
        self.damping, self.gain = damping, gain
        n = self.robot.n_sections
        self.observation_space = spaces.Box(-np.inf, np.inf, (6 + n,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (n,), np.float32)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        robot = self.robot
        readouts = self._task.decode(observation)
        error, kappa = readouts["error"], readouts["kappa"]
        jac = kinematics.jacobian(kappa, robot.lengths_array)               # (..., 2, N)
        jjt = jac @ np.swapaxes(jac, -1, -2) + self.damping * np.eye(2)
        step = (np.swapaxes(jac, -1, -2) @ np.linalg.solve(jjt, error[..., None]))[..., 0]
        rate = self.gain * step / (robot.dt * robot.kappa_rate_max)       # reach the goal in one step if allowed
        largest = np.max(np.abs(rate), axis=-1, keepdims=True)
        action = rate / np.maximum(1.0, largest)                          # keep the direction, respect the limit
        return action.astype(np.float32), state
