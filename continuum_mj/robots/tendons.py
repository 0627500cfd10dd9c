"""The MuJoCo model of a robot description, driven by tendon displacements as the hardware is.

    from continuum_mj.robots.tendons import TendonRobot
    robot = TendonRobot("ftdcr_v4")
    tip = robot.pose(displacements)          # (tendons,) m pulled; the settled marker position, m
    tips = robot.replay(recording)           # (T, tendons): the poses in order, the history carried

The chain is the project's own (`continuum_mj.backends.mujoco_model`, spatial, symmetric hinges):
the description's segments as sections, its backbone's EI and line density, a spacer disk at every
link boundary (its ``disk_mass`` each).  Each tendon is a MuJoCo spatial tendon through one site on
every disk at ``tendon_offset`` from the backbone at its angle (`RobotDescription.tendon_angles`),
from an entry point 5 mm below the base to its segment's last disk, where it ends.  Its servo is a
position actuator on the tendon's length: it pulls the tendon toward the length it had on the
straight robot minus the commanded displacement, with the stiffness of tendon and servo in series
(``servo_stiffness``) and at most ``max_tension``; it cannot push, so a tendon given less than its
straight length (a negative displacement, or one its neighbours' bending has shortened) goes slack.
The chain's two-moment section actuators stay idle.  A pose is settled by running the physics until
no joint moves faster than `SETTLED` rad/s, as a quasi-static recording's samples are.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from continuum_mj.backends.mujoco_model import MujocoConfig, build_model_spec, link_name
from continuum_mj.robots.description import RobotDescription, load_robot
from continuum_mj.spec import RobotSpec

TIMESTEP = 0.005      # s
DAMPING_TIME = 0.02   # s: the backbone's bending damping, which settles a pose
SETTLED = 1e-6        # rad/s: the fastest joint of a settled pose
MAX_SETTLE = 4000     # physics steps (20 s) at the most for one pose
ENTRY = 0.005         # m: where the tendons enter, below the base


class TendonRobot:
    """A described robot's MuJoCo model (module docstring) with its tendons' servos."""

    def __init__(self, description: RobotDescription | str):
        self.description = d = load_robot(description)
        n = d.links_per_segment[0]
        self.spec = RobotSpec(n_sections=d.segments, lengths=d.segment_lengths, spatial=True,
                              kappa_min=-1e3, kappa_max=1e3)
        self.config = MujocoConfig(links_per_section=n, **d.backbone, disks_per_section=n if d.disk_mass else 0,
                                   disk_mass=d.disk_mass, damping_time=DAMPING_TIME, timestep=TIMESTEP,
                                   feedback_gain=0.0, feedback_damping=0.0)
        spec = build_model_spec(self.spec, self.config)
        self.tendon_names = _route(spec, d, n)
        self.model = spec.compile()
        self.model.opt.gravity[:] = d.gravity_vector()
        self.data = mujoco.MjData(self.model)
        self._actuators = np.array([self.model.actuator(f"servo_{name}").id for name in self.tendon_names])
        self._tendons = np.array([self.model.tendon(name).id for name in self.tendon_names])
        self._tip = self.model.body("tip").id
        mujoco.mj_forward(self.model, self.data)
        self.rest_lengths = self.data.ten_length[self._tendons].copy()  # on the straight robot
        self.reset()

    @property
    def tendons(self) -> int:
        return len(self.tendon_names)

    def reset(self) -> None:
        """The straight robot at rest, every tendon at its straight length (no tension)."""
        mujoco.mj_resetData(self.model, self.data)
        self.data.ctrl[self._actuators] = self.rest_lengths
        mujoco.mj_forward(self.model, self.data)

    def marker(self) -> np.ndarray:
        """The tip marker's position (m, robot frame): ``marker_offset`` beyond the tip on its axis."""
        rotation = self.data.xmat[self._tip].reshape(3, 3)
        return self.data.xpos[self._tip] + rotation @ np.array([0.0, self.description.marker_offset, 0.0])

    def tensions(self) -> np.ndarray:
        """Each tendon's tension (N, >= 0)."""
        return -self.data.actuator_force[self._actuators].copy()

    def pose(self, displacements) -> np.ndarray:
        """Command each tendon's displacement (m, pulled positive), settle, return the marker."""
        displacements = np.asarray(displacements, dtype=float)
        if displacements.shape != (self.tendons,) or not np.isfinite(displacements).all():
            raise ValueError(f"displacements must be {self.tendons} finite numbers (m), got shape {displacements.shape}")
        self.data.ctrl[self._actuators] = self.rest_lengths - displacements
        for _ in range(0, MAX_SETTLE, 10):
            mujoco.mj_step(self.model, self.data, 10)
            if np.abs(self.data.qvel).max() < SETTLED:
                break
        return self.marker()

    def replay(self, displacements) -> np.ndarray:
        """(T, 3) the marker after each of the (T, tendons) commands in turn, from where the robot is."""
        return np.array([self.pose(row) for row in np.asarray(displacements, dtype=float)])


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
    # The disks: the base (a site on the world just below it) and every link frame after it.
    bodies = [link_name(k, i) for k in range(d.segments) for i in range(n)][1:] + ["tip"]
    names = []
    for number, (segment, angle) in enumerate(d.tendon_angles()):
        name = f"t{number}_s{segment}"
        offset = [d.tendon_offset * math.cos(angle), 0.0, d.tendon_offset * math.sin(angle)]
        spec.worldbody.add_site(name=f"{name}_entry", pos=[offset[0], -ENTRY, offset[2]], size=[0.0005, 0, 0])
        tendon = spec.add_tendon(name=name)
        tendon.wrap_site(f"{name}_entry")
        for body in bodies[:n * (segment + 1)]:  # every disk up to the segment's last
            spec.body(body).add_site(name=f"{name}_{body}", pos=offset, size=[0.0005, 0, 0])
            tendon.wrap_site(f"{name}_{body}")
        kp = d.servo_stiffness
        spec.add_actuator(name=f"servo_{name}", trntype=mujoco.mjtTrn.mjTRN_TENDON, target=name,
                          gaintype=mujoco.mjtGain.mjGAIN_FIXED, gainprm=[kp] + [0.0] * 9,
                          biastype=mujoco.mjtBias.mjBIAS_AFFINE, biasprm=[0.0, -kp] + [0.0] * 8,
                          forcelimited=True, forcerange=[-d.max_tension, 0.0])  # it pulls, it cannot push
        names.append(name)
    return names
