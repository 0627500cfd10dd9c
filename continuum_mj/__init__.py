"""continuum_mj: multi-section continuum robots, planar and spatial, as an exact
constant-curvature model and a MuJoCo model behind one Gymnasium interface, a suite of tasks on
them (`continuum_mj.tasks`) and a ladder of physical fidelity (`continuum_mj.ladder`).

Importing the package registers the env ids (`ENV_IDS`); the layout of its folders, lowest
layer first, is in docs/pages/architecture.md and kept by ``tests/test_architecture.py``."""

from __future__ import annotations

from continuum_mj.defaults import HORIZON
from continuum_mj.gl import configure_headless_gl

configure_headless_gl()  # before anything imports mujoco, which reads MUJOCO_GL once

import gymnasium as gym  # noqa: E402

from continuum_mj.spec import RobotSpec  # noqa: E402

__version__ = "0.1.0"

from continuum_mj.tasks import ENV_IDS as _TASK_OF_ENV  # noqa: E402

ENV_IDS = tuple(_TASK_OF_ENV)  # ContinuumReach-v0, ContinuumPose-v0, ContinuumTrack-v0


def _register() -> None:
    """One generic env (and its vectorised twin) per task, the task set by the id."""
    for env_id, task in _TASK_OF_ENV.items():
        if env_id in gym.registry:
            continue
        gym.register(
            id=env_id,
            entry_point="continuum_mj.envs.env:ContinuumEnv",
            vector_entry_point="continuum_mj.envs.vector:ContinuumVectorEnv",
            max_episode_steps=HORIZON,
            kwargs={"task": task},
            # Gymnasium's passive checker marks the first reset as checked before it runs, so a
            # refused first reset (a bad option) left every later step failing inside it; the
            # envs pass Gymnasium's and SB3's full check_env instead (tests/test_env.py, test_tasks.py).
            disable_env_checker=True,
        )


_register()

__all__ = ["ENV_IDS", "RobotSpec", "__version__"]
