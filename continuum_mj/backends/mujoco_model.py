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
  ``ideal`` rung): a stiff position servo on every hinge, target = the
  hinge's share of the commanded curvature.
* The spatial robot (``RobotSpec(spatial=True)``): every hinge above is a pair
  of orthogonal hinges at the same point, about the body's z axis (u_z, the
  planar bending) and its x axis (u_x, out of the plane), each with its share
  and spring (``spatial_joints``): "symmetric" (the default) puts three hinges
  at each point, z by half, x, z by half, a symmetric splitting of the point's
  rotation whose static shape is within 0.5 mm of the exact one at 3 x 10
  links; "alternating" (two hinges, a third fewer joints, about twice as fast,
  1.1 mm) turns the pair's order from one hinge point to the next (z then x,
  x then z), which cancels the pair's second-order twist about the tangent
  between neighbours; "fixed" keeps z then x everywhere (kept to show what the
  alternation buys; all measured in ``assets/README.md``).  Each
  curvature component has its fixed tendon and actuator, as above: the two
  bending moments of the section, which is what its pull-only tendons apply
  together (the two-moment equivalent, ``assets/README.md`` says why).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Literal, Mapping

import mujoco
import numpy as np

from continuum_mj.backends.materials import MATERIALS, expand_material
from continuum_mj.ladder import Rung, as_rung
from continuum_mj.spec import RobotSpec
from continuum_mj.validation import check_field

GRAVITY = 9.81
NOSLIP_ITERATIONS = 20

# Section colours (RGBA), cycled for N > 4; also used by the renderer.
SECTION_RGBA = (
    (0.90, 0.35, 0.20, 1.0),
    (0.20, 0.55, 0.90, 1.0),
    (0.30, 0.75, 0.35, 1.0),
    (0.85, 0.70, 0.15, 1.0),
)


OBSTACLE_RGBA = (0.45, 0.45, 0.5, 1.0)
OBSTACLE_PARKED = -1.0  # m along z: an obstacle no robot has placed, out of every link's reach


# Each field's kind, allowed range and unit: the one table the validation and its messages read
# (`continuum_mj.validation.check_field`).
_FIELDS: dict[str, tuple] = {
    "links_per_section": ("int", 1, True, 50, ""),
    "radius": ("float", 0.0, False, None, "m"),
    "line_density": ("float", 0.0, False, None, "kg/m"),
    "disks_per_section": ("int", 0, True, 50, ""),
    "disk_mass": ("float", 0.0, True, None, "kg"),
    "bending_stiffness": ("float", 0.0, False, None, "N m^2"),
    "damping_time": ("float", 0.0, True, None, "s"),
    "armature": ("float", 0.0, False, None, "kg m^2"),
    "actuation": (("section", "joint"),),
    "feedback_gain": ("float", 0.0, True, None, "x EI"),
    "feedback_damping": ("float", 0.0, True, None, "N m s per 1/m"),
    "tendon_friction": ("float", 0.0, True, None, "N m"),
    "actuator_lag": ("float", 0.0, True, None, "s"),
    "servo_stiffness": ("float", 0.0, True, None, "N m/rad"),
    "servo_damping": ("float", 0.0, True, None, "N m s/rad"),
    "timestep": ("float", 0.0, False, 1.0, "s"),
    "integrator": (tuple(sorted(name[len("mjINT_"):].lower() for name in mujoco.mjtIntegrator.__members__)),),
    "gravity": (("none", "vertical"),),
    "tip_mass": ("float", 0.0, True, None, "kg"),
    "settle_time": ("float", 0.0, True, None, "s"),
    "spatial_joints": (("alternating", "fixed", "symmetric"),),
    "obstacles": ("int", 0, True, 16, ""),
    "obstacle_radius": ("float", 0.0, True, None, "m"),
}


@dataclasses.dataclass(frozen=True)
class MujocoConfig:
    """Physics-only parameters of the MuJoCo model.  SI units.

    Geometry and mass (a backbone of uniform line density, with optional
    spacer disks; the robot's mass and its distribution do not depend on
    ``links_per_section``):
        links_per_section: capsule links per section (1 ... 50).
        radius: backbone radius (m): rotational inertia of the cross-section.
        line_density: backbone mass per length (kg/m).
        disks_per_section, disk_mass: spacer disks, point masses (kg) at equal
            arc spacing, the last at each section's end (0: none).
        tip_mass: payload at the tip (kg), 0 for none.
    Elasticity and damping (the discretised Euler-Bernoulli beam):
        bending_stiffness: EI (N m^2); each hinge is a spring EI / h.
        damping_time: material damping as a time constant (s): bending damping
            = damping_time * EI (Kelvin-Voigt), each hinge damper that / h.
        armature: rotor inertia added to each hinge (kg m^2); keeps the mass
            matrix of the coincident boundary hinges well conditioned.
    Actuation:
        actuation: "section" (one tendon actuator per section) or "joint" (a
            position servo per hinge, the ``ideal`` rung).
        feedback_gain: K_p of the section controller as a multiple of EI
            (K_p = feedback_gain * EI in N m per 1/m); 0 is open loop: the
            input is the moment EI * kappa_cmd that holds the command in the
            unloaded robot, with no shape feedback.
        feedback_damping: K_d of the section controller (N m s per 1/m).
        tendon_friction: friction on each section's bending (N m), MuJoCo
            ``frictionloss`` on the section tendon: the shape then depends on
            the direction of approach (hysteresis).
        actuator_lag: time constant (s) of a first-order lag between the
            command and the applied input (MuJoCo ``filterexact`` dynamics);
            0: the input follows the command's ramp exactly.
        servo_stiffness, servo_damping: per-hinge servo gains for "joint"
            actuation (N m/rad, N m s/rad).
    Simulation:
        timestep: physics timestep (s); substeps per control period are
            round(dt / timestep), computed.
        integrator: MuJoCo integrator name ("discrete", "implicitfast", ...).
        gravity: "none" or "vertical" (the x-y plane is vertical with +y up:
            gravity is -9.81 m/s^2 along y).
        settle_time: physics time (s) run at reset, holding the command, so the
            robot starts at rest (needed only where gravity loads it).
    Obstacles (the obstacle task's, set by the env from the task):
        obstacles: circular obstacles, mocap cylinders of ``obstacle_radius`` (m)
            across the plane whose positions each robot sets
            (`MujocoBackend.set_obstacles`); with any, contacts are on between the
            robot's links and the obstacles (never between links), so the physics
            pushes back.
    The spatial robot's hinges (ignored by the planar robot):
        spatial_joints: "symmetric" (default), "alternating" or "fixed": how each
            hinge point's bending about z and x is split into hinges (module docstring).

    ``material=`` (a name from `continuum_mj.backends.materials.MATERIALS`) is
    accepted by `config_from` / `rung_config` and fills in the material's
    fields.  Every field is checked on construction (type and range); a bad
    value raises one ValueError naming the field and its allowed range.
    """

    links_per_section: int = 10
    radius: float = MATERIALS["elastomer"]["radius"]
    line_density: float = MATERIALS["elastomer"]["line_density"]
    disks_per_section: int = 0
    disk_mass: float = 0.0
    bending_stiffness: float = MATERIALS["elastomer"]["bending_stiffness"]
    damping_time: float = MATERIALS["elastomer"]["damping_time"]
    armature: float = 1e-6
    actuation: Literal["section", "joint"] = "section"
    feedback_gain: float = 100.0
    feedback_damping: float = 0.05
    tendon_friction: float = 0.0
    actuator_lag: float = 0.0
    servo_stiffness: float = 10000.0
    servo_damping: float = 3.0
    timestep: float = 0.01
    integrator: str = "discrete"
    gravity: Literal["none", "vertical"] = "none"
    tip_mass: float = 0.0
    settle_time: float = 0.0
    spatial_joints: Literal["alternating", "fixed", "symmetric"] = "symmetric"
    obstacles: int = 0
    obstacle_radius: float = 0.0

    def __post_init__(self) -> None:
        for name, rule in _FIELDS.items():
            object.__setattr__(self, name, check_field("MujocoConfig", name, getattr(self, name), rule))

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in dataclasses.fields(cls))

    @classmethod
    def from_fields(cls, fields: Mapping[str, Any]) -> "MujocoConfig":
        """A config from a mapping of fields (``material`` expanded), unknown keys refused in one line."""
        fields = expand_material(dict(fields))
        unknown = sorted(set(fields) - set(cls.field_names()))
        if unknown:
            raise ValueError(f"unknown physics key(s) {unknown}; known: {sorted(cls.field_names()) + ['material']}")
        return cls(**fields)

    def substeps(self, robot: RobotSpec) -> int:
        """Physics steps per control period: round(dt / timestep), at least 1."""
        return max(1, round(robot.dt / self.timestep))

    @property
    def bending_damping(self) -> float:
        """Kelvin-Voigt bending damping (N m^2 s), derived: damping_time * EI."""
        return self.damping_time * self.bending_stiffness

    def total_mass(self, robot: RobotSpec) -> float:
        """Backbone + disks + payload (kg), whatever the number of links."""
        return (self.line_density * robot.total_length + self.disk_mass * self.disks_per_section * robot.n_sections
                + self.tip_mass)

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    def replace(self, **changes: Any) -> "MujocoConfig":
        return self.from_fields({**self.to_dict(), **expand_material(changes)})


def rung_config(rung: Rung | str | None = None, **overrides: Any) -> MujocoConfig:
    """The physics of a rung of the gap ladder (`continuum_mj.ladder`: a name, a `Rung`, None for
    ``default``), with any field overridden (``material=`` expands first)."""
    base = expand_material(dict(as_rung(rung).physics))
    return MujocoConfig.from_fields({**base, **expand_material(overrides)})


@dataclasses.dataclass(frozen=True)
class JointLayout:
    """How hinge angles relate to section curvatures.

    ``share`` (n_joints, n_curvatures): hinge angle = share @ kappa for a
    constant-curvature shape (entries ds or ds/2, one nonzero per row).
    ``section`` (n_joints,): the curvature entry each hinge belongs to (its section's,
    planar; on the spatial robot section k's u_z is entry k, its u_x entry N + k).
    ``names``: hinge names in qpos order; ``axes``: each hinge's axis in its body;
    ``fractions``: the part of its hinge point's bending about that axis each hinge carries
    (1, or 1/2 for the two z hinges of a "symmetric" point: springs in series).
    """

    share: np.ndarray
    section: np.ndarray
    names: tuple[str, ...]
    axes: tuple[tuple[float, float, float], ...] = ()
    fractions: tuple[float, ...] = ()

    @classmethod
    def build(cls, robot: RobotSpec, links_per_section: int, spatial_joints: str = "symmetric") -> "JointLayout":
        rows, sections, names, axes, fractions = [], [], [], [], []
        n_sections = robot.n_sections
        point = 0  # hinge points so far: the alternating pair's order turns with it
        for k, length in enumerate(robot.lengths):
            ds = length / links_per_section
            for i in range(links_per_section + 1):
                z, x = (k, "", (0.0, 0.0, 1.0), 1.0), (n_sections + k, "_x", (1.0, 0.0, 0.0), 1.0)
                if not robot.spatial:
                    hinges = [z]
                elif spatial_joints == "symmetric":
                    hinges = [(k, "", z[2], 0.5), x, (k, "_z2", z[2], 0.5)]
                else:
                    hinges = [z, x] if spatial_joints == "fixed" or point % 2 == 0 else [x, z]
                point += 1
                for entry, suffix, axis, fraction in hinges:
                    row = np.zeros(robot.n_curvatures)
                    row[entry] = fraction * (ds / 2 if i in (0, links_per_section) else ds)
                    rows.append(row)
                    sections.append(entry)
                    names.append(joint_name(k, i, links_per_section) + suffix)
                    axes.append(axis)
                    fractions.append(fraction)
        # qpos order follows the body tree: in each body the previous section's
        # end hinge comes before the next section's start hinge, which is the
        # order above already.
        return cls(np.array(rows), np.array(sections), tuple(names), tuple(axes), tuple(fractions))

    def joint_angles(self, kappa: np.ndarray) -> np.ndarray:
        return self.share @ kappa

    def section_curvature(self, qpos: np.ndarray, lengths: np.ndarray) -> np.ndarray:
        """Bending angle of each curvature entry (sum of its hinge angles) over its section's
        length (``lengths``: `RobotSpec.curvature_lengths`)."""
        return np.bincount(self.section, weights=qpos, minlength=len(lengths)) / lengths

    def hinges_of(self, section: int, index: int, links_per_section: int) -> list[int]:
        """Rows of the hinges at hinge point ``index`` of ``section`` (one planar, two or three spatial)."""
        name = joint_name(section, index, links_per_section)
        return [j for j, joint in enumerate(self.names) if joint in (name, name + "_x", name + "_z2")]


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
    spec.modelname = f"continuum_{'spatial' if robot.spatial else 'planar'}_{robot.n_sections}x{n}"
    spec.compiler.degree = False
    # Every body's mass and inertia are written explicitly from the line density
    # (`_body_inertials`); the geoms are only drawn, so capsule end caps add no mass.
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    opt = spec.option
    opt.timestep = config.timestep
    opt.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{config.integrator.upper()}")
    opt.gravity = [0.0, -GRAVITY if config.gravity == "vertical" else 0.0, 0.0]
    # Links of a tightly bent section overlap: they never touch each other.  Without
    # obstacles nothing else is in the scene: no contacts at all.
    if config.obstacles == 0:
        opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    # With obstacles, links (contype 1, conaffinity 0) touch obstacles (0, 1) and nothing else.
    touch = 1 if config.obstacles else 0
    if config.tendon_friction > 0:
        # MuJoCo's frictionloss is a soft constraint: on these light links it lets the
        # tendon creep through the friction (measured: a 2 1/m dead band came out 0.07 1/m).
        # The noslip post-solver makes it hard Coulomb friction (2.06 1/m; a stuck section
        # stays put, 1.000 after 3 s at 20 iterations against 0.992 at 5).
        opt.noslip_iterations = NOSLIP_ITERATIONS

    reach = robot.total_length
    # Drawn sizes: at least 2 mm, so thin rods stay visible; they carry no mass.
    drawn = max(config.radius, 0.002)
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 960
    spec.stat.extent = 2 * reach
    spec.stat.center = [0.0, 0.3 * reach, 0.0]

    world = spec.worldbody
    if robot.spatial:
        # The 3-D scene: y up, a floor below the task space, a light sky, an oblique perspective camera.
        spec.add_texture(name="sky", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX, builtin=mujoco.mjtBuiltin.mjBUILTIN_FLAT,
                         rgb1=[0.9, 0.92, 0.95], rgb2=[0.9, 0.92, 0.95], width=8, height=8)
        world.add_light(name="key", pos=[reach, 3 * reach, 2 * reach], dir=[-0.3, -1, -0.6],
                        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL, castshadow=0)
        world.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[2 * reach, 2 * reach, 0.01],
                       pos=[0, -0.5 * reach, 0], quat=[math.sqrt(0.5), -math.sqrt(0.5), 0, 0],
                       rgba=[0.97, 0.97, 0.97, 1], contype=0, conaffinity=0)
    else:
        world.add_light(name="key", pos=[0.0, 0.3 * reach, 3 * reach], dir=[0, 0, -1],
                        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL, castshadow=0)
        world.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[2 * reach, 2 * reach, 0.01],
                       pos=[0, 0, -2 * drawn], rgba=[0.97, 0.97, 0.97, 1], contype=0, conaffinity=0)
    world.add_geom(name="base", type=mujoco.mjtGeom.mjGEOM_BOX, size=[3 * drawn, drawn, 3 * drawn if robot.spatial else drawn],
                   pos=[0, -drawn, 0], rgba=[0.2, 0.2, 0.2, 1], contype=0, conaffinity=0)
    # A fixed camera on the whole task space; the renderer adds a tracking camera on the tip body below.
    if robot.spatial:
        # Perspective, from the side the robot bends away from (+x, +z), on the task space of the
        # default limits: x in about [-L, 0.35 L], y in [-0.4 L, L], z in [-0.35 L, L].
        world.add_camera(name="overview", **_looking_at([0.9 * reach, 0.9 * reach, 2.0 * reach],
                                                        [-0.3 * reach, 0.25 * reach, 0.3 * reach]), fovy=45)
    else:
        # Looking down -z: x in about [-L, 0.35 L], y in [-0.4 L, L].
        world.add_camera(name="overview", pos=[-0.25 * reach, 0.33 * reach, 1.9 * reach], quat=[1, 0, 0, 0], fovy=45)

    inertials = _body_inertials(robot, config)
    layout = JointLayout.build(robot, n, config.spatial_joints)
    parent = world
    for k, length in enumerate(robot.lengths):
        ds = length / n
        rgba = list(SECTION_RGBA[k % len(SECTION_RGBA)])
        for i in range(n):
            offset = 0.0 if parent is world else robot.lengths[k - (i == 0)] / n
            body = parent.add_body(name=link_name(k, i), pos=[0.0, offset, 0.0], **inertials[(k, i)])
            if i == 0 and k > 0:
                _add_hinges(body, layout, robot, config, k - 1, n, n)
            _add_hinges(body, layout, robot, config, k, i, n)
            body.add_geom(name=f"s{k}_geom{i}", type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                          fromto=[0, 0, 0, 0, ds, 0], size=[drawn, 0, 0],
                          rgba=rgba, contype=touch, conaffinity=0, group=1)
            parent = body
    last = robot.n_sections - 1
    tip = parent.add_body(name="tip", pos=[0.0, robot.lengths[last] / n, 0.0], **inertials["tip"])
    _add_hinges(tip, layout, robot, config, last, n, n)
    tip.add_geom(name="tip_cap", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[drawn, 0, 0],
                 rgba=[0.15, 0.15, 0.15, 1], contype=touch, conaffinity=0, group=1)
    for j in range(config.obstacles):  # parked out of the plane until a robot places them
        obstacle = world.add_body(name=f"obstacle{j}", mocap=True, pos=[0.0, 0.0, OBSTACLE_PARKED])
        obstacle.add_geom(name=f"obstacle{j}", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                          size=[config.obstacle_radius, 4 * drawn, 0], rgba=list(OBSTACLE_RGBA),
                          contype=0, conaffinity=1, group=1)
    if config.tip_mass > 0:
        tip.add_geom(name="payload", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[2 * drawn, 0, 0],
                     rgba=[0.3, 0.3, 0.3, 1], contype=0, conaffinity=0, group=1)
    tip.add_site(name="tip", size=[0.5 * drawn, 0, 0], rgba=[0, 0, 0, 0])
    tip.add_camera(name="tip_follow", mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM,
                   pos=[0.0, 0.0, 1.2 * reach], quat=[1, 0, 0, 0], fovy=45)

    lag = config.actuator_lag
    # With a lag the control is the command itself (held over the period) and the
    # activation follows it with time constant `lag`; without, the activation is the
    # command, integrated from the control (the curvature rate).
    if lag > 0:
        dynamics = dict(dyntype=mujoco.mjtDyn.mjDYN_FILTEREXACT, dynprm=[lag] + [0.0] * 9)
    else:
        dynamics = dict(dyntype=mujoco.mjtDyn.mjDYN_INTEGRATOR)

    def ranges(scale: float) -> dict[str, Any]:
        command = [scale * robot.kappa_min, scale * robot.kappa_max]
        if lag > 0:
            return dict(ctrllimited=True, ctrlrange=command)
        return dict(ctrllimited=True, ctrlrange=[-scale * robot.kappa_rate_max, scale * robot.kappa_rate_max],
                    actlimited=True, actrange=command)

    if config.actuation == "section":
        # One tendon and actuator per curvature entry: section k's u_z (entry k, the planar
        # bending), then on the spatial robot its u_x (entry N + k, names ending in "_x").
        for entry, length in enumerate(robot.curvature_lengths):
            k, suffix = entry % robot.n_sections, "_x" if entry >= robot.n_sections else ""
            tendon = spec.add_tendon(name=f"s{k}_bend{suffix}")
            tendon.frictionloss = config.tendon_friction
            for name, section in zip(layout.names, layout.section):
                if section == entry:
                    tendon.wrap_joint(name, 1.0)
            kp = config.feedback_gain * ei
            spec.add_actuator(
                name=f"s{k}_curvature{suffix}", trntype=mujoco.mjtTrn.mjTRN_TENDON, target=f"s{k}_bend{suffix}",
                gaintype=mujoco.mjtGain.mjGAIN_FIXED, gainprm=[ei + kp] + [0.0] * 9,
                biastype=mujoco.mjtBias.mjBIAS_AFFINE,
                biasprm=[0.0, -kp / length, -config.feedback_damping / length] + [0.0] * 7,
                **dynamics, **ranges(1.0))
    else:
        for name, row in zip(layout.names, layout.share):
            share = float(row.max())
            spec.add_actuator(
                name=f"{name}_servo", trntype=mujoco.mjtTrn.mjTRN_JOINT, target=name,
                gaintype=mujoco.mjtGain.mjGAIN_FIXED, gainprm=[config.servo_stiffness] + [0.0] * 9,
                biastype=mujoco.mjtBias.mjBIAS_AFFINE,
                biasprm=[0.0, -config.servo_stiffness, -config.servo_damping] + [0.0] * 7,
                **dynamics, **ranges(share))
    spec.add_sensor(name="tip_pos", type=mujoco.mjtSensor.mjSENS_FRAMEPOS,
                    objtype=mujoco.mjtObj.mjOBJ_SITE, objname="tip")
    return spec


def _looking_at(position, target, up=(0.0, 1.0, 0.0)) -> dict[str, list[float]]:
    """A camera's pos and quat at ``position`` looking at ``target`` with ``up`` up in the image
    (a MuJoCo camera looks along its -z, its +y up)."""
    position, target = np.asarray(position, float), np.asarray(target, float)
    back = (position - target) / np.linalg.norm(position - target)
    right = np.cross(up, back)
    right /= np.linalg.norm(right)
    frame = np.stack([right, np.cross(back, right), back], axis=1)  # columns: the camera's x, y, z
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, frame.ravel())
    return {"pos": position.tolist(), "quat": quat.tolist()}


def _body_inertials(robot: RobotSpec, config: MujocoConfig) -> dict[Any, dict[str, Any]]:
    """Mass, centre of mass and principal inertia of every body, from the line density.

    Link (k, i) carries the backbone between its hinges: mass line_density * ds at
    the link's midpoint, the inertia of a rod of radius r (about the bending axis
    m (ds^2/12 + r^2/4), about the rod axis m r^2/2).  Spacer disks are point
    masses at their arc positions (the last one of a section at its end: the
    next body's origin); the payload is a point mass at the tip with the inertia
    of its drawn sphere.  So the total mass and its distribution along the
    straight robot are the same for any number of links.
    """
    n = config.links_per_section
    masses: dict[Any, list[tuple[float, float, np.ndarray]]] = {}  # body -> [(mass, y, inertia diag)]
    r2 = config.radius ** 2
    for k, length in enumerate(robot.lengths):
        ds = length / n
        m = config.line_density * ds
        for i in range(n):
            masses[(k, i)] = [(m, ds / 2, m * np.array([ds * ds / 12 + r2 / 4, r2 / 2, ds * ds / 12 + r2 / 4]))]
    masses["tip"] = []
    for k, length in enumerate(robot.lengths):
        ds = length / n
        for j in range(1, config.disks_per_section + 1):
            position = j * n / config.disks_per_section  # in links from the section's start
            i = int(math.floor(position + 1e-9))
            offset = max(0.0, position - i) * ds
            if i == n:  # at the section's end: the next body's origin
                body = (k + 1, 0) if k + 1 < robot.n_sections else "tip"
                offset = 0.0
            else:
                body = (k, i)
            masses[body].append((config.disk_mass, offset, np.zeros(3)))
    if config.tip_mass > 0:
        sphere = 0.4 * config.tip_mass * (2 * max(config.radius, 0.002)) ** 2
        masses["tip"].append((config.tip_mass, 0.0, np.full(3, sphere)))
    out = {}
    for body, parts in masses.items():
        total = sum(m for m, _, _ in parts)
        if total <= 0:
            # A massless tip (no disk, no payload): a nominal 1 ug keeps MuJoCo's
            # moving-body check satisfied; 1e-9 of the lightest robot's mass.
            out[body] = dict(explicitinertial=True, mass=1e-9, ipos=[0, 0, 0], inertia=[1e-15] * 3)
            continue
        centre = sum(m * y for m, y, _ in parts) / total
        inertia = sum(diag + m * (y - centre) ** 2 * np.array([1.0, 0.0, 1.0]) for m, y, diag in parts)
        inertia = np.maximum(inertia, 1e-15)  # point masses on the axis have no inertia about it
        out[body] = dict(explicitinertial=True, mass=total, ipos=[0.0, centre, 0.0], inertia=inertia.tolist())
    return out


def _add_hinges(body, layout: JointLayout, robot: RobotSpec, config: MujocoConfig, section: int, index: int,
                n: int) -> None:
    """The hinge(s) of hinge point ``index`` of ``section``: about z, and on the spatial robot
    also about x, in the layout's order; each a spring EI / h about its own axis (EI / (f h) for
    a hinge carrying a fraction f of the point's bending: springs in series)."""
    ds = robot.lengths[section] / n
    represented = ds / 2 if index in (0, n) else ds
    # With joint servos the servo supplies the stiffness; the backbone is still elastic
    # but its springs are then part of what the servo overrides, so leave them out.
    stiffness = config.bending_stiffness / represented if config.actuation == "section" else 0.0
    for j in layout.hinges_of(section, index, n):
        f = layout.fractions[j]
        body.add_joint(name=layout.names[j], type=mujoco.mjtJoint.mjJNT_HINGE, axis=list(layout.axes[j]),
                       stiffness=stiffness / f, springref=0.0, damping=config.bending_damping / (represented * f),
                       armature=config.armature)


def build_model(robot: RobotSpec | None = None, config: MujocoConfig | None = None) -> mujoco.MjModel:
    return build_model_spec(robot, config).compile()


def config_from(rung: Rung | str | MujocoConfig | Mapping[str, Any] | None, **overrides: Any) -> MujocoConfig:
    """A MujocoConfig from a rung (its name, a `Rung`, None for ``default``), a mapping of fields,
    or a config, with ``overrides`` on top."""
    if isinstance(rung, MujocoConfig):
        return rung.replace(**overrides) if overrides else rung
    return rung_config(rung, **overrides)
