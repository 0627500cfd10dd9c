"""The MuJoCo model of the robot: an MJCF chain of short hinged links.

`build_model_spec(robot, config)` writes the model with `mujoco.MjSpec`.
Every modelling choice is recorded in ``assets/README.md``; in short:

* Each section of length l is ``links_per_section`` capsule links of length
  ds = l / n, hinged about z, in the x-y plane of the kinematic model.
* Joint layout.  Section k owns n + 1 hinges: a half joint at its start, n - 1
  full joints between its links, and a half joint at its end.  A constant
  curvature kappa puts kappa*ds/2 on the half joints and kappa*ds on the full
  ones, so the link endpoints lie on the analytic arc (static tip error
  O(ds^2)).  At a boundary the end half of section k and the start half of
  section k+1 are two coincident hinges in one body, together the
  (kappa_k + kappa_{k+1}) ds/2 of the design sketch, but each belongs to one
  section only.  The joint angles of a section therefore add up to its bending
  angle kappa_k l_k exactly, which is what a fixed tendon measures.
* Elasticity.  Each hinge is a torsion spring k_j = EI / h_j, h_j the arc
  length it stands for (ds, or ds/2 for a half joint), i.e. the discretised
  Euler-Bernoulli beam.
* Actuation.  ``section`` actuation: one fixed tendon per section (coefficient
  1 on each of its hinges) and one actuator on it, so a single input applies
  the same moment to every hinge of the section, as a tendon-driven section
  does.  Its activation is the commanded curvature (``dyntype=integrator``,
  the control is the curvature rate), and its force is the curvature-tracking
  controller
      u = EI kappa_cmd + K_p (kappa_cmd - kappa_meas) - K_d d(kappa_meas)/dt,
  with kappa_meas = tendon length / l (feed-forward of the elastic moment plus
  PD feedback on the measured section curvature).  Unloaded, the equilibrium
  is exactly the commanded constant-curvature shape.  ``joint`` actuation (the
  ``ideal`` preset): a stiff position servo on every hinge, target = the
  hinge's share of the commanded curvature.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Literal, Mapping

import mujoco
import numpy as np

from continuum_mj.spec import RobotSpec

GRAVITY = 9.81

# Section colours (RGBA), cycled for N > 4; also used by the renderer.
SECTION_RGBA = (
    (0.90, 0.35, 0.20, 1.0),
    (0.20, 0.55, 0.90, 1.0),
    (0.30, 0.75, 0.35, 1.0),
    (0.85, 0.70, 0.15, 1.0),
)


@dataclasses.dataclass(frozen=True)
class MujocoConfig:
    """Physics-only parameters of the MuJoCo model.  SI units.

    links_per_section: capsule links per section (1 ... 50).
    radius: link radius (m).  density: link density (kg/m^3).
    bending_stiffness: EI of the backbone (N m^2).
    joint_damping: viscous damping of each hinge (N m s/rad).
    armature: rotor inertia added to each hinge (kg m^2); keeps the mass
        matrix of the coincident boundary hinges well conditioned.
    actuation: "section" (one tendon actuator per section with the
        curvature-tracking controller) or "joint" (a position servo per hinge).
    feedback_gain: K_p of the section controller as a multiple of EI
        (dimensionless; K_p = feedback_gain * EI in N m per 1/m).
    feedback_damping: K_d of the section controller (N m s per 1/m).
    servo_stiffness, servo_damping: per-hinge servo gains for "joint"
        actuation (N m/rad, N m s/rad).
    timestep: physics timestep (s); substeps per control period are
        round(dt / timestep), computed.  10 ms: the tip stays within 0.26 mm
        (default) of a 1 ms reference over random episodes (4 ms: 0.10 mm)
        at 2.5x less cost; see assets/README.md.
    integrator: MuJoCo integrator name ("discrete", "implicitfast", ...).
    gravity: "none" or "vertical" (the x-y plane is vertical with +y up:
        gravity is -9.81 m/s^2 along y).
    tip_mass: payload at the tip (kg), 0 for none.
    settle_time: physics time (s) run at reset, holding the command, so the
        robot starts at rest (needed only where gravity loads it).
    """

    links_per_section: int = 10
    radius: float = 0.005
    density: float = 1250.0
    bending_stiffness: float = 0.02
    joint_damping: float = 2e-4
    armature: float = 1e-6
    actuation: Literal["section", "joint"] = "section"
    feedback_gain: float = 100.0
    feedback_damping: float = 0.05
    servo_stiffness: float = 10000.0
    servo_damping: float = 3.0
    timestep: float = 0.01
    integrator: str = "discrete"
    gravity: Literal["none", "vertical"] = "none"
    tip_mass: float = 0.0
    settle_time: float = 0.0

    def __post_init__(self) -> None:
        n = self.links_per_section
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 1 <= n <= 50:
            raise ValueError(f"MujocoConfig.links_per_section must be an integer in 1 ... 50, got {n!r}")
        positive = ("radius", "density", "bending_stiffness", "timestep", "armature")
        non_negative = ("joint_damping", "feedback_gain", "feedback_damping", "servo_stiffness",
                        "servo_damping", "tip_mass", "settle_time")
        for name in positive + non_negative:
            value = getattr(self, name)
            try:
                ok = math.isfinite(float(value))
            except (TypeError, ValueError):
                ok = False
            if not ok:
                raise ValueError(f"MujocoConfig.{name} must be a finite number, got {value!r}")
            if name in positive and value <= 0:
                raise ValueError(f"MujocoConfig.{name} must be positive, got {value}")
            if name in non_negative and value < 0:
                raise ValueError(f"MujocoConfig.{name} must be >= 0, got {value}")
        if self.actuation not in ("section", "joint"):
            raise ValueError(f"MujocoConfig.actuation must be 'section' or 'joint', got {self.actuation!r}")
        if self.gravity not in ("none", "vertical"):
            raise ValueError(f"MujocoConfig.gravity must be 'none' or 'vertical', got {self.gravity!r}")
        integrators = {name[len("mjINT_"):].lower() for name in mujoco.mjtIntegrator.__members__}
        if self.integrator not in integrators:
            raise ValueError(f"MujocoConfig.integrator must be one of {sorted(integrators)}, "
                             f"got {self.integrator!r}")

    def substeps(self, robot: RobotSpec) -> int:
        """Physics steps per control period: round(dt / timestep), at least 1."""
        return max(1, round(robot.dt / self.timestep))

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    def replace(self, **changes: Any) -> "MujocoConfig":
        return dataclasses.replace(self, **changes)


PRESETS: dict[str, dict[str, Any]] = {
    # Per-hinge position servos, no gravity: the static shape is the analytic one
    # and tracking is fast; the reference point of the gap.
    "ideal": dict(actuation="joint"),
    # Elastic backbone, one actuator per section with the curvature tracker, no load.
    "default": dict(),
    # As default, in a vertical plane: gravity loads the shape away from constant curvature.
    "gravity": dict(gravity="vertical", settle_time=1.0),
    # As gravity, with a 10 g payload at the tip.
    "payload": dict(gravity="vertical", tip_mass=0.010, settle_time=1.0),
}

PRESET_DOCS = {
    "ideal": "per-hinge position servos, no gravity: analytic static shape, stiff tracking",
    "default": "elastic hinges, one tendon actuator per section with curvature tracking, no gravity",
    "gravity": "default, in a vertical plane (gravity -9.81 m/s^2 along y)",
    "payload": "gravity, plus a 10 g tip mass",
}


def preset_config(name: str = "default", **overrides: Any) -> MujocoConfig:
    """The named fidelity preset, with any field overridden."""
    if name not in PRESETS:
        raise ValueError(f"unknown MuJoCo preset {name!r}; choose one of {sorted(PRESETS)}")
    return MujocoConfig(**{**PRESETS[name], **overrides})


@dataclasses.dataclass(frozen=True)
class JointLayout:
    """How hinge angles relate to section curvatures.

    ``share`` (n_joints, n_sections): hinge angle = share @ kappa for a
    constant-curvature shape (entries ds or ds/2, one nonzero per row).
    ``section`` (n_joints,): the section each hinge belongs to.
    ``names``: hinge names in qpos order.
    """

    share: np.ndarray
    section: np.ndarray
    names: tuple[str, ...]

    @classmethod
    def build(cls, robot: RobotSpec, links_per_section: int) -> "JointLayout":
        rows, sections, names = [], [], []
        for k, length in enumerate(robot.lengths):
            ds = length / links_per_section
            for i in range(links_per_section + 1):
                row = np.zeros(robot.n_sections)
                row[k] = ds / 2 if i in (0, links_per_section) else ds
                rows.append(row)
                sections.append(k)
                names.append(joint_name(k, i, links_per_section))
        # qpos order follows the body tree: in each body the previous section's
        # end hinge comes before the next section's start hinge, which is the
        # order above already.
        return cls(np.array(rows), np.array(sections), tuple(names))

    def joint_angles(self, kappa: np.ndarray) -> np.ndarray:
        return self.share @ kappa

    def section_curvature(self, qpos: np.ndarray, lengths: np.ndarray) -> np.ndarray:
        """Bending angle of each section (sum of its hinge angles) over its length."""
        return np.bincount(self.section, weights=qpos, minlength=len(lengths)) / lengths


def joint_name(section: int, index: int, links_per_section: int) -> str:
    if index == 0:
        return f"s{section}_start"
    if index == links_per_section:
        return f"s{section}_end"
    return f"s{section}_hinge{index}"


def link_name(section: int, index: int) -> str:
    return f"s{section}_link{index}"


def build_model_spec(robot: RobotSpec | None = None, config: MujocoConfig | None = None) -> mujoco.MjSpec:
    """The MuJoCo model of ``robot`` with the physics of ``config``, as an MjSpec."""
    robot = robot or RobotSpec()
    config = config or MujocoConfig()
    n = config.links_per_section
    ei = config.bending_stiffness
    spec = mujoco.MjSpec()
    spec.modelname = f"continuum_planar_{robot.n_sections}x{n}"
    spec.compiler.degree = False
    opt = spec.option
    opt.timestep = config.timestep
    opt.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{config.integrator.upper()}")
    opt.gravity = [0.0, -GRAVITY if config.gravity == "vertical" else 0.0, 0.0]
    # Links of a tightly bent section overlap, and nothing else is in the
    # scene: no contacts at all.
    opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT

    reach = robot.total_length
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 960
    spec.stat.extent = 2 * reach
    spec.stat.center = [0.0, 0.3 * reach, 0.0]

    world = spec.worldbody
    world.add_light(name="key", pos=[0.0, 0.3 * reach, 3 * reach], dir=[0, 0, -1], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL, castshadow=0)
    world.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[2 * reach, 2 * reach, 0.01],
                   pos=[0, 0, -2 * config.radius], rgba=[0.97, 0.97, 0.97, 1], contype=0, conaffinity=0)
    world.add_geom(name="base", type=mujoco.mjtGeom.mjGEOM_BOX, size=[3 * config.radius, config.radius, config.radius],
                   pos=[0, -config.radius, 0], rgba=[0.2, 0.2, 0.2, 1], contype=0, conaffinity=0)
    # A fixed camera looking down -z at the whole task space; the renderer adds a
    # tracking camera on the tip body below.
    # Framed on the task space of the default limits: x in about [-L, 0.35 L], y in [-0.4 L, L].
    world.add_camera(name="overview", pos=[-0.25 * reach, 0.33 * reach, 1.9 * reach], quat=[1, 0, 0, 0], fovy=45)

    parent = world
    for k, length in enumerate(robot.lengths):
        ds = length / n
        rgba = list(SECTION_RGBA[k % len(SECTION_RGBA)])
        for i in range(n):
            offset = 0.0 if parent is world else robot.lengths[k - (i == 0)] / n
            body = parent.add_body(name=link_name(k, i), pos=[0.0, offset, 0.0])
            if i == 0 and k > 0:
                _add_hinge(body, robot, config, k - 1, n, n)
            _add_hinge(body, robot, config, k, i, n)
            body.add_geom(name=f"s{k}_geom{i}", type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                          fromto=[0, 0, 0, 0, ds, 0], size=[config.radius, 0, 0],
                          density=config.density, rgba=rgba, contype=0, conaffinity=0, group=1)
            parent = body
    last = robot.n_sections - 1
    tip = parent.add_body(name="tip", pos=[0.0, robot.lengths[last] / n, 0.0])
    _add_hinge(tip, robot, config, last, n, n)
    # A small cap gives the tip body (which carries the last hinge) mass and inertia.
    tip.add_geom(name="tip_cap", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[config.radius, 0, 0],
                 density=config.density, rgba=[0.15, 0.15, 0.15, 1], contype=0, conaffinity=0, group=1)
    if config.tip_mass > 0:
        tip.add_geom(name="payload", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[2 * config.radius, 0, 0],
                     mass=config.tip_mass, rgba=[0.3, 0.3, 0.3, 1], contype=0, conaffinity=0, group=1)
    tip.add_site(name="tip", size=[0.5 * config.radius, 0, 0], rgba=[0, 0, 0, 0])
    tip.add_camera(name="tip_follow", mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM,
                   pos=[0.0, 0.0, 1.2 * reach], quat=[1, 0, 0, 0], fovy=45)

    layout = JointLayout.build(robot, n)
    if config.actuation == "section":
        for k, length in enumerate(robot.lengths):
            tendon = spec.add_tendon(name=f"s{k}_bend")
            for name, section in zip(layout.names, layout.section):
                if section == k:
                    tendon.wrap_joint(name, 1.0)
            kp = config.feedback_gain * ei
            spec.add_actuator(
                name=f"s{k}_curvature", trntype=mujoco.mjtTrn.mjTRN_TENDON, target=f"s{k}_bend",
                dyntype=mujoco.mjtDyn.mjDYN_INTEGRATOR,
                gaintype=mujoco.mjtGain.mjGAIN_FIXED, gainprm=[ei + kp] + [0.0] * 9,
                biastype=mujoco.mjtBias.mjBIAS_AFFINE,
                biasprm=[0.0, -kp / length, -config.feedback_damping / length] + [0.0] * 7,
                ctrllimited=True, ctrlrange=[-robot.kappa_rate_max, robot.kappa_rate_max],
                actlimited=True, actrange=[robot.kappa_min, robot.kappa_max],
            )
    else:
        for name, row in zip(layout.names, layout.share):
            share = float(row.max())
            spec.add_actuator(
                name=f"{name}_servo", trntype=mujoco.mjtTrn.mjTRN_JOINT, target=name,
                dyntype=mujoco.mjtDyn.mjDYN_INTEGRATOR,
                gaintype=mujoco.mjtGain.mjGAIN_FIXED, gainprm=[config.servo_stiffness] + [0.0] * 9,
                biastype=mujoco.mjtBias.mjBIAS_AFFINE,
                biasprm=[0.0, -config.servo_stiffness, -config.servo_damping] + [0.0] * 7,
                ctrllimited=True, ctrlrange=[-share * robot.kappa_rate_max, share * robot.kappa_rate_max],
                actlimited=True, actrange=[share * robot.kappa_min, share * robot.kappa_max],
            )
    spec.add_sensor(name="tip_pos", type=mujoco.mjtSensor.mjSENS_FRAMEPOS,
                    objtype=mujoco.mjtObj.mjOBJ_SITE, objname="tip")
    return spec


def _add_hinge(body, robot: RobotSpec, config: MujocoConfig, section: int, index: int, n: int) -> None:
    ds = robot.lengths[section] / n
    represented = ds / 2 if index in (0, n) else ds
    # With joint servos the servo supplies the stiffness; the backbone is still elastic
    # but its springs are then part of what the servo overrides, so leave them out.
    stiffness = config.bending_stiffness / represented if config.actuation == "section" else 0.0
    body.add_joint(name=joint_name(section, index, n), type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1],
                   stiffness=stiffness, springref=0.0, damping=config.joint_damping,
                   armature=config.armature)


def build_model(robot: RobotSpec | None = None, config: MujocoConfig | None = None) -> mujoco.MjModel:
    return build_model_spec(robot, config).compile()


def config_from(preset: str | MujocoConfig | Mapping[str, Any] | None, **overrides: Any) -> MujocoConfig:
    """A MujocoConfig from a preset name, a mapping of fields, or a config."""
    if preset is None:
        return preset_config("default", **overrides)
    if isinstance(preset, MujocoConfig):
        return preset.replace(**overrides) if overrides else preset
    if isinstance(preset, str):
        return preset_config(preset, **overrides)
    return MujocoConfig(**{**dict(preset), **overrides})
