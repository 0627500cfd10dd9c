"""A tendon robot behind the Backend contract: the env's MuJoCo model of a described robot.

    from continuum_mj.robots.backend import tendon_backend
    backend = tendon_backend("ftdcr_v4", rung="calibrated")        # one robot; batch=B for B of them
    backend.reset(kappa); backend.step(kappa_rate)                    # as every backend

The policy's action stays a curvature rate and the command integrates it as on every backend
(`continuum_mj.backends.base.CommandIntegrator`, within the kinematic twin's limits,
`continuum_mj.robots.tendon_map`).  What differs is what the command drives: as on the hardware,
the commanded curvatures become servo displacements by the constant-curvature tendon map (that of
the rung's description: the geometry the controller knows), set at the start of each control
period and held through it, and the MuJoCo model (`continuum_mj.robots.tendons.TendonRobot`) does
what its physics does with them in the period's physics steps: the tendons' chords through the
disks, the servos' compliance and force limit, the calibrated slack, pretension and play.  No
shape feedback: the tendon robot's servos hold tendon lengths, not curvatures.

The readouts are the chain's (`continuum_mj.backends.mujoco_backend.MujocoBackend`, whose
control half this class replaces): the measured curvatures from the hinges, the tip at the
backbone's end (the motion-capture marker's offset is the recording's, not the task's), the
backbone through the link frames.  `reset(kappa)` puts the robot at rest in the shape the servos
hold for ``kappa`` (the chain started in the constant-curvature shape, the servos at the map's
displacements, each tendon's play centred on its servo, then settled).

The rung (`continuum_mj.ladder.TENDON_LADDER`) picks the description: ``calibrated`` its
calibrated one (the description's ``calibrated`` key), otherwise the description as given; any
other physics key changes a description key.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from continuum_mj.backends.base import check_kappa_rate
from continuum_mj.backends.batched import MujocoBatch
from continuum_mj.backends.mujoco_backend import MujocoBackend
from continuum_mj.ladder import TENDON_LADDER, Rung, as_rung
from continuum_mj.robots.description import RobotDescription, calibration_of, load_robot
from continuum_mj.robots.tendon_map import TendonMap
from continuum_mj.robots.tendons import TendonRobot
from continuum_mj.spec import RobotSpec
from continuum_mj.validation import check_kind


class TendonBackend(MujocoBackend):
    """One described tendon robot driven by curvature rates (module docstring).

    ``robot``: its MuJoCo model and state; ``spec``: the kinematic twin whose limits bound the
    command (default the twin of the robot's own description)."""

    def __init__(self, robot: TendonRobot, spec: RobotSpec | None = None):
        self.robot = robot
        self.description = robot.description
        self.tendon_map = TendonMap(robot.description)
        super().__init__(spec or self.tendon_map.twin, robot.config, model=robot.model, data=robot.data)

    @property
    def built_from(self) -> RobotDescription:
        """The description the model was built from (`MujocoBackend.built_from`)."""
        return self.description

    def _drive(self, kappa: np.ndarray) -> None:
        self.robot.command(self.tendon_map.displacements(kappa))

    def reset(self, kappa) -> None:
        kappa = self.spec.check_kappa(kappa)
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        d.qpos[:] = self.layout.joint_angles(kappa)
        self.robot.followed = self.tendon_map.displacements(kappa)  # each play centred on its servo
        self._drive(kappa)
        self._kappa_cmd = kappa
        self._failure = None
        mujoco.mj_forward(m, d)
        self.robot.settle()
        d.qvel[:] = 0.0
        self._check_health()
        d.time = 0.0
        mujoco.mj_forward(m, d)

    def hold(self, kappa) -> None:
        """Command ``kappa`` at once (the servos jump to its displacements), keeping the present shape."""
        kappa = self.spec.check_kappa(kappa)
        self._kappa_cmd = kappa
        self._drive(kappa)

    def begin_step(self, kappa_rate) -> None:
        rate = check_kappa_rate(self.spec, kappa_rate)
        self._kappa_cmd_next = self._integrator.advance(self._kappa_cmd, rate)
        self._drive(self._kappa_cmd_next)

    def end_step(self, problems=()) -> None:
        self._kappa_cmd = self._kappa_cmd_next
        mujoco.mj_kinematics(self.model, self.data)
        self._check_health(problems)

    def pose_tendons(self, displacements) -> np.ndarray:
        """Give the servos ``displacements`` (m, pulled positive, in the description's tendon order)
        directly, past the curvature command, and settle, as a quasi-static recording's sample is
        (`TendonRobot.pose`; the history carried); the marker (m, robot frame).  How a recording's
        servo commands drive the env (``continuum-mj replay``)."""
        marker = self.robot.pose(displacements)
        mujoco.mj_kinematics(self.model, self.data)
        return marker

    def get_state(self) -> dict[str, Any]:
        return {**super().get_state(), "followed": self.robot.followed.copy()}

    def set_state(self, state: dict[str, Any]) -> None:
        super().set_state(state)
        self.robot.followed = np.array(state["followed"], dtype=np.float64)


def is_tendon_robot(robot: Any) -> bool:
    """Whether ``robot`` (an env's ``robot=``) names a robot description: a shipped name, a .yaml
    path or a `RobotDescription` (a `RobotSpec` or a dict of its fields is the chain's robot)."""
    return isinstance(robot, (str, RobotDescription)) or hasattr(robot, "__fspath__")


def rung_description(description: RobotDescription | str, rung: Rung | str | None = None,
                     **overrides: Any) -> RobotDescription:
    """The description a tendon robot's rung builds (module docstring), ``overrides`` (description
    keys) on top; a rung asking for a calibration the robot has none of is one ValueError line."""
    description = load_robot(description)
    physics = {**tendon_rung(description, rung).physics, **overrides}
    calibrated = physics.pop("calibrated", False)
    check_kind("the rung's 'calibrated'", calibrated, (bool, np.bool_), "true or false")
    if calibrated:
        found = calibration_of(description)
        if found is None:
            raise ValueError(f"robot {description.name} has no calibrated description (its 'calibrated' key): "
                             f"use rung 'nominal', or calibrate it (continuum-mj calibrate) and name the result there")
        description = found
    return description.replace(**physics) if physics else description


def tendon_rung(description: RobotDescription, rung: Rung | str | None) -> Rung:
    """The tendon ladder's rung (`continuum_mj.ladder.as_rung`): None is ``calibrated`` when the robot
    names a calibrated description, else ``nominal``."""
    return as_rung(rung, TENDON_LADDER, default="calibrated" if description.calibrated else "nominal")


def tendon_backend(description: RobotDescription | str, rung: Rung | str | None = None, *,
                   spec: RobotSpec | None = None, batch: int | None = None, threads: int | None = None,
                   **overrides: Any):
    """The MuJoCo backend of a described robot on a rung of its ladder: one `TendonBackend`, or
    with ``batch=B`` a `MujocoBatch` of B (one model, stepped together by ``mujoco.rollout``).
    ``spec``: the kinematic twin that bounds the command (default the description's own)."""
    description = load_robot(description)
    spec = spec or TendonMap(description).twin
    robot = TendonRobot(rung_description(description, rung, **overrides))
    if batch is None:
        return TendonBackend(robot, spec)
    robots = [TendonBackend(robot if i == 0 else robot.twin(), spec) for i in range(int(batch))]
    return MujocoBatch(spec, len(robots), robot.config, threads=threads, robots=robots)
