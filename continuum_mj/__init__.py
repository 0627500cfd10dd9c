"""continuum_mj: planar multi-section continuum robots, an exact constant-curvature
model and a MuJoCo model behind one Gymnasium interface."""

from __future__ import annotations

from continuum_mj.gl import configure_headless_gl

configure_headless_gl()  # before anything imports mujoco, which reads MUJOCO_GL once

import gymnasium as gym  # noqa: E402

from continuum_mj.spec import RobotSpec  # noqa: E402

__version__ = "0.1.0"

ENV_IDS = ("ContinuumReach-v0",)


def _register() -> None:
    if "ContinuumReach-v0" in gym.registry:
        return
    gym.register(
        id="ContinuumReach-v0",
        entry_point="continuum_mj.envs:ContinuumReachEnv",
        vector_entry_point="continuum_mj.vector_env:ContinuumReachVectorEnv",
        max_episode_steps=200,
    )


_register()

__all__ = ["ENV_IDS", "RobotSpec", "__version__"]
