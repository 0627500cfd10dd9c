"""The MuJoCo model of a robot description, driven by tendon displacements as the hardware is.

    from continuum_mj.robots.tendons import TendonRobot
    robot = TendonRobot("ftdcr_v4")
    tip = robot.pose(displacements)          # (tendons,) m pulled; the settled marker position, m
    tips = robot.replay(recording)           # (T, tendons): the poses in order, the history carried
    lab = robot.to_lab(tips)                 # in the motion-capture frame (base_rotation, base_position)

The chain is the project's own (`continuum_mj.backends.mujoco_model`, spatial, symmetric hinges):
the description's segments as sections, its backbone's EI and line density, its spacer disks
(``disks_per_segment``, evenly spaced on link boundaries, the last at the segment's end; its
``disk_mass`` each).  Each tendon is a MuJoCo spatial tendon from an entry point 5 mm below the
base, through the base plate and one site on every disk at ``tendon_offset`` from the backbone at
its angle (`RobotDescription.tendon_angles`), to its segment's last disk, where it ends.  Its servo is a
position actuator on the tendon's length: it pulls the tendon toward the length it had on the
straight robot minus the commanded displacement, with the stiffness of tendon and servo in series
(``servo_stiffness``) and at most ``max_tension``; it cannot push, so a tendon given less than its
straight length (a negative displacement, or one its neighbours' bending has shortened) goes slack.
The chain's two-moment section actuators stay idle.

What a calibration measures (`continuum_mj.robots.description`): each segment's EI
(``segment_stiffness``: its hinges' springs and dampers scaled from the backbone's), each
tendon's slack (its servo's target is that much longer: a slack tendon pulls only after its
servo has taken it up), and each tendon's play (``tendon_play``, a half width w): the
displacement the tendon follows is the servo's through a play (backlash) operator, y <- clip(y,
u - w, u + w) for the servo's displacement u, so after a reversal the servo travels 2 w before
the tendon moves again and loading and unloading part, as the tendons' friction through the
disks makes them part on the hardware (the hysteresis of a real tendon robot, seen at its
servos).  The play is state: `reset` takes it back to the straight robot's (y = 0).

Why a play and not MuJoCo's ``frictionloss`` on the tendons: measured on FTDCR v4 at 0.2 N
with the noslip post-solver that makes it hard (as on the ladder's rungs), the tendons never
stop creeping through the friction constraint: a settled pose needs 1,200 steps to within
1e-4 rad/s (181 ms a pose, against 13 ms without friction) and a looser stop moves the poses by
1.3 mm on average; the play is exact, and costs nothing.

A pose is settled as a quasi-static recording's samples are: the physics runs in chunks of
`SETTLE_CHUNK` steps until no joint moves faster than `SETTLED` rad/s, `MAX_SETTLE` steps at the
most.  The integrator is ``implicitfast`` (2.1 times the steps per second of ``discrete`` on this
model, measured; a settled pose is the same static equilibrium either way).
"""

from __future__ import annotations

import copy
import math

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

from continuum_mj.backends.mujoco_model import MujocoConfig, build_model_spec, link_name
from continuum_mj.robots.description import RobotDescription, load_robot
from continuum_mj.spec import RobotSpec

TIMESTEP = 0.005      # s
DAMPING_TIME = 0.1    # s: the backbone's bending damping, which settles a pose (0.01 mm in 150 steps)
SETTLED = 2e-3        # rad/s: the fastest joint of a settled pose (0.1 mm from 1e-4 on average)
SETTLE_CHUNK = 10     # physics steps between checks
MAX_SETTLE = 400      # physics steps (2 s) at the most for one pose
ENTRY = 0.005         # m: where the tendons enter, below the base


class TendonRobot:
    """A described robot's MuJoCo model (module docstring) with its tendons' servos."""

    def __init__(self, description: RobotDescription | str):
        self.description = d = load_robot(description)
        n = d.links_per_segment[0]
        self.spec = RobotSpec(n_sections=d.segments, lengths=d.segment_lengths, spatial=True,
                              kappa_min=-1e3, kappa_max=1e3)
        self.config = MujocoConfig(links_per_section=n, **d.backbone, disks_per_section=d.disks if d.disk_mass else 0,
                                   disk_mass=d.disk_mass, damping_time=DAMPING_TIME, timestep=TIMESTEP,
                                   feedback_gain=0.0, feedback_damping=0.0)
        spec = build_model_spec(self.spec, self.config)
        self.tendon_names = _route(spec, d, n)
        spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        self.model = spec.compile()
        self.model.opt.gravity[:] = d.gravity_vector()
        _scale_segments(self.model, [ei / d.bending_stiffness for ei in d.stiffnesses])
        self.data = mujoco.MjData(self.model)
        self._actuators = np.array([self.model.actuator(f"servo_{name}").id for name in self.tendon_names])
        self._tendons = np.array([self.model.tendon(name).id for name in self.tendon_names])
        self._tip = self.model.body("tip").id
        self._play = np.array(d.plays)
        mujoco.mj_forward(self.model, self.data)
        self.rest_lengths = self.data.ten_length[self._tendons].copy()  # on the straight robot
        self._targets = self.rest_lengths + np.array(d.slacks)        # the servo targets at no displacement
        self.base = rotation_matrix(d.base_rotation), np.array(d.base_position)
        self.reset()

    @property
    def tendons(self) -> int:
        return len(self.tendon_names)

    def twin(self) -> "TendonRobot":
        """Another robot of the same model (shared, not rebuilt) with its own state, straight at rest."""
        other = copy.copy(self)
        other.data = mujoco.MjData(self.model)
        other.reset()
        return other

    def reset(self) -> None:
        """The straight robot at rest, every tendon at its straight length (no tension)."""
        mujoco.mj_resetData(self.model, self.data)
        self.data.ctrl[self._actuators] = self.rest_lengths
        self.followed = np.zeros(self.tendons)  # the displacement each tendon follows (the play's state)
        mujoco.mj_forward(self.model, self.data)

    def tip_frame(self) -> tuple[np.ndarray, np.ndarray]:
        """(the tip's position, its axis) in the robot frame."""
        return self.data.xpos[self._tip].copy(), self.data.xmat[self._tip].reshape(3, 3)[:, 1].copy()

    def marker(self) -> np.ndarray:
        """The tip marker's position (m, robot frame): ``marker_offset`` beyond the tip on its axis."""
        position, axis = self.tip_frame()
        return position + self.description.marker_offset * axis

    def to_lab(self, points) -> np.ndarray:
        """Points (..., 3) from the robot frame into the motion-capture frame (the description's base)."""
        rotation, position = self.base
        return np.asarray(points) @ rotation.T + position

    def tensions(self) -> np.ndarray:
        """Each tendon's tension (N, >= 0)."""
        return -self.data.actuator_force[self._actuators].copy()

    def pose(self, displacements, settled: float = SETTLED, most: int = MAX_SETTLE) -> np.ndarray:
        """Command each tendon's displacement (m, pulled positive), settle (until no joint moves
        faster than ``settled`` rad/s, ``most`` physics steps at the most), return the marker."""
        displacements = np.asarray(displacements, dtype=float)
        if displacements.shape != (self.tendons,) or not np.isfinite(displacements).all():
            raise ValueError(f"displacements must be {self.tendons} finite numbers (m), got shape {displacements.shape}")
        self.command(displacements)
        self.settle(settled, most)
        return self.marker()

    def command(self, displacements: np.ndarray) -> None:
        """Set the servos to ``displacements`` (m, pulled positive) through each tendon's play; the
        physics is not stepped (`pose` and `trace` settle it, the env's backend steps it in time)."""
        self.followed = np.clip(self.followed, displacements - self._play, displacements + self._play)
        self.data.ctrl[self._actuators] = self._targets - self.followed

    def settle(self, settled: float = SETTLED, most: int = MAX_SETTLE) -> None:
        """Step the physics until no joint moves faster than ``settled`` rad/s (``most`` steps at the most)."""
        for _ in range(0, most, SETTLE_CHUNK):
            mujoco.mj_step(self.model, self.data, SETTLE_CHUNK)
            if np.abs(self.data.qvel).max() < settled:
                break

    def trace(self, displacements) -> tuple[np.ndarray, np.ndarray]:
        """(T, 3) tip positions and (T, 3) tip axes (robot frame) after each of the (T, tendons)
        commands in turn, from where the robot is: the history carried, as the hardware's."""
        displacements = np.asarray(displacements, dtype=float)
        if displacements.ndim != 2 or displacements.shape[1] != self.tendons or not np.isfinite(displacements).all():
            raise ValueError(f"displacements must be (T, {self.tendons}) finite numbers (m), got shape "
                             f"{displacements.shape}")
        positions, axes = np.empty((len(displacements), 3)), np.empty((len(displacements), 3))
        for t, row in enumerate(displacements):
            self.command(row)
            self.settle()
            positions[t], axes[t] = self.tip_frame()
        return positions, axes

    def replay(self, displacements) -> np.ndarray:
        """(T, 3) the marker (robot frame) after each of the (T, tendons) commands in turn (`trace`)."""
        positions, axes = self.trace(displacements)
        return positions + self.description.marker_offset * axes


def rotation_matrix(vector) -> np.ndarray:
    """The rotation (3, 3) of a rotation vector (rad): about its direction by its length."""
    return Rotation.from_rotvec(np.asarray(vector, dtype=float)).as_matrix()


def rotation_vector(matrix) -> np.ndarray:
    """The rotation vector (rad) of a rotation matrix (`rotation_matrix`'s inverse)."""
    return Rotation.from_matrix(np.asarray(matrix, dtype=float)).as_rotvec()


def _scale_segments(model: mujoco.MjModel, scales) -> None:
    """Each segment's hinges' springs and dampers times its EI over the backbone's (joints ``s<k>_*``)."""
    for joint in range(model.njnt):
        section = int(model.joint(joint).name.split("_")[0][1:])
        model.jnt_stiffness[joint] *= scales[section]
        model.dof_damping[model.jnt_dofadr[joint]] *= scales[section]


def _route(spec: mujoco.MjSpec, d: RobotDescription, n: int) -> list[str]:
    """Add the tendons' sites, tendons and servos to the chain's spec; their names, in order.

    A tendon ends on the body after its segment's last disk (the next segment's first link, or
    the tip), so its length sees the whole rotation at that disk.  Not split across the hinge
    point there, unlike a point moment (`continuum_mj.backends.chain`): a servo holds a tendon's
    length, so the shape follows the length's kinematics far more than the moment's compliance,
    and a split (two pulley branches ending either side of the hinge point) halves what the
    length sees of that rotation.  Measured against the closed form of one tendon pulled with
    the others slack (the segment's bending kp d r / (EI / l + kp r^2), FTDCR v4 at 10 links per
    segment): 1.006 of it ending after the disk, 1.024 split (tests/test_robots.py)."""
    # The disks: the base plate (a site on the world, after an entry point below it), then every
    # (n / disks)-th link frame after it.
    every = n // d.disks
    bodies = ([link_name(k, i) for k in range(d.segments) for i in range(n)][1:] + ["tip"])[every - 1::every]
    names = []
    for number, (segment, angle) in enumerate(d.tendon_angles()):
        name = f"t{number}_s{segment}"
        offset = [d.tendon_offset * math.cos(angle), 0.0, d.tendon_offset * math.sin(angle)]
        spec.worldbody.add_site(name=f"{name}_entry", pos=[offset[0], -ENTRY, offset[2]], size=[0.0005, 0, 0])
        spec.worldbody.add_site(name=f"{name}_base", pos=offset, size=[0.0005, 0, 0])  # through the base plate
        tendon = spec.add_tendon(name=name)
        tendon.wrap_site(f"{name}_entry")
        tendon.wrap_site(f"{name}_base")
        for body in bodies[:d.disks * (segment + 1)]:  # every disk up to the segment's last
            spec.body(body).add_site(name=f"{name}_{body}", pos=offset, size=[0.0005, 0, 0])
            tendon.wrap_site(f"{name}_{body}")
        kp = d.servo_stiffness
        spec.add_actuator(name=f"servo_{name}", trntype=mujoco.mjtTrn.mjTRN_TENDON, target=name,
                          gaintype=mujoco.mjtGain.mjGAIN_FIXED, gainprm=[kp] + [0.0] * 9,
                          biastype=mujoco.mjtBias.mjBIAS_AFFINE, biasprm=[0.0, -kp] + [0.0] * 8,
                          forcelimited=True, forcerange=[-d.max_tension, 0.0])  # it pulls, it cannot push
        names.append(name)
    return names
