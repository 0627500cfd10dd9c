"""The task suite: one module per task, each a `Task` (`continuum_mj.tasks.base`).

=========================  =========  ==============================================
env id                     task       what the tip must do
=========================  =========  ==============================================
``ContinuumReach-v0``      reach      reach a goal point (the paper's task)
``ContinuumPose-v0``       pose       reach a goal point with a goal tip angle
``ContinuumTrack-v0``      track      follow a target moving along a feasible path
``ContinuumObstacles-v0``  obstacles  reach a goal point without touching obstacles
``ContinuumReach3D-v0``    reach3d    reach a goal point in 3-D (the spatial robot)
=========================  =========  ==============================================

Every env id is the one generic env (`continuum_mj.envs.env.ContinuumEnv`) and its
vectorised twin over its task; a new task is a new module here and a line in
`TASKS`, nothing else (training, evaluation, the gap ladder, rendering and the
benchmark read everything from the task).
"""

from __future__ import annotations

import dataclasses
from typing import Any, Mapping

from continuum_mj.spec import RobotSpec
from continuum_mj.tasks.base import Task
from continuum_mj.tasks.obstacles import ObstaclesTask
from continuum_mj.tasks.pose import PoseTask
from continuum_mj.tasks.reach import ReachTask
from continuum_mj.tasks.reach3d import Reach3DTask
from continuum_mj.tasks.track import TrackTask

TASKS: dict[str, type[Task]] = {cls.name: cls for cls in (ReachTask, PoseTask, TrackTask, ObstaclesTask, Reach3DTask)}
ENV_IDS: dict[str, str] = {cls.env_id: name for name, cls in TASKS.items()}


def task_name(task_or_env_id: str) -> str:
    """The task's short name from itself or its env id, or a ValueError listing both."""
    if task_or_env_id in TASKS:
        return task_or_env_id
    if task_or_env_id in ENV_IDS:
        return ENV_IDS[task_or_env_id]
    raise ValueError(f"unknown task {task_or_env_id!r}; choose one of {sorted(TASKS)} (env ids {sorted(ENV_IDS)})")


def reach_task(spec: RobotSpec | None = None, **fields: Any) -> Task:
    """The reach task of robot ``spec`` (reach, or reach3d on the spatial robot): the point task
    whose observation layout every point task leads with."""
    return make_task("reach3d" if spec is not None and spec.spatial else "reach", spec, **fields)


def own_fields(task: str) -> set[str]:
    """The task's own fields (its ``task_options``), beyond the shared ones."""
    cls = TASKS[task_name(task)]
    return {f.name for f in dataclasses.fields(cls)} - {f.name for f in dataclasses.fields(Task)}


def make_task(task: str = "reach", spec: RobotSpec | None = None, *, task_options: Mapping[str, Any] | None = None,
              **fields: Any) -> Task:
    """The task ``task`` (a name or env id) for robot ``spec``: ``fields`` are the shared ones
    (observation, reward, tolerance), ``task_options`` the task's own (e.g. the pose task's
    ``angle_tolerance``, the tracking task's ``paths``); unknown ones are one ValueError line."""
    cls = TASKS[task_name(task)]
    own = own_fields(task)
    options = dict(task_options or {})
    unknown = sorted(set(options) - own)
    if unknown:
        raise ValueError(f"unknown task option(s) {unknown} for {cls.env_id}; known: {sorted(own) or 'none'}")
    return cls(spec or cls.default_robot(), **fields, **options)


__all__ = ["ENV_IDS", "TASKS", "ObstaclesTask", "PoseTask", "Reach3DTask", "ReachTask", "Task", "TrackTask", "make_task", "own_fields", "reach_task", "task_name"]
