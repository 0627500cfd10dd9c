"""The spatial reach task (``ContinuumReach3D-v0``): bring the tip of the spatial robot to a
goal point in 3-D.

It is the reach task (`continuum_mj.tasks.reach.ReachTask`) on the spatial robot
(`RobotSpec(spatial=True)`, `continuum_mj.kinematics.spatial`): every number of that
task's manual holds with D = 3 coordinates per point and 2N curvatures (u_z of every
section, then u_x), so the "default" observation is tip / L, goal / L, 10 (goal - tip) / L
and the curvatures scaled by the limits (9 + 2N numbers), goals are the tips of shapes
drawn uniformly in the curvature box (reachable by construction), and success is d < 1 cm.
"""

from __future__ import annotations

import dataclasses
from typing import ClassVar

from continuum_mj.spec import RobotSpec
from continuum_mj.tasks.reach import ReachTask


@dataclasses.dataclass(frozen=True)
class Reach3DTask(ReachTask):
    """Reach a goal point in 3-D with the spatial robot (see the module docstring)."""

    spec: RobotSpec = dataclasses.field(default_factory=lambda: RobotSpec(spatial=True))

    name: ClassVar[str] = "reach3d"
    env_id: ClassVar[str] = "ContinuumReach3D-v0"
    robot: ClassVar[str] = "spatial"
