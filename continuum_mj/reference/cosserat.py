"""The MuJoCo chain against a Cosserat-rod reference: SoRoSim's static equilibria of clamped rods.

    from continuum_mj.reference.cosserat import REFERENCE, RODS, errors, load_statics, solve
    statics = load_statics(REFERENCE / RODS["spring_steel"].file)
    found = errors(statics, solve(statics, links=50))   # per shape: tip and worst station error, m

The reference (``assets/reference/sorosim_statics/``, installed with the package as `REFERENCE`, from ContinuumRoboticsLab/opencr-mujoco,
MIT licence; ``assets/README.md`` cites it) holds 500 static shapes of each of two clamped rods
(`RODS`: spring steel and TPU), each under its own gravity vector and a force and a moment at
the rod's middle and at its tip, with the position of 14 stations (two halves of 7 stations
each).  In its frame the straight rod runs from the clamp at the origin along +x; gravity, the
forces and the moments are in that (world) frame, dead loads (checked against the data: loads
that turn with the rod miss it by 0.13 m on average).

The chain is the project's own MuJoCo model (`continuum_mj.backends.mujoco_model`) of the rod:
a spatial robot of two sections of half the rod's length (the reference's two halves), the
rod's bending stiffness EI = E pi r^4 / 4 and line density rho pi r^2 as `MujocoConfig`
fields, ``links`` links per section, ``spatial_joints`` "symmetric" (the most exact
arrangement), no actuation (open loop, nothing commanded).  The loads go on as the chain's
point loads (`continuum_mj.backends.chain`); gravity is the model's.  The static shape is
found by relaxation: the model's own implicit integrator (``discrete``: implicit in stiffness
and damping) with a time step equal to the bending damping's time constant, which removes half
of every joint's distance to equilibrium per step, run until no joint moves more than 1e-10 rad
in a step.  Stations lie on the link chords at their arc lengths.
"""

from __future__ import annotations

import csv
import dataclasses
from pathlib import Path
from typing import Callable

import mujoco
import numpy as np

from continuum_mj.assets_io import assets_dir
from continuum_mj.backends.chain import ChainFrames
from continuum_mj.backends.materials import round_rod
from continuum_mj.backends.mujoco_model import MujocoConfig, build_model
from continuum_mj.spec import RobotSpec

# The reference's frame to the model's: the rod's +x is the chain's +y (the straight robot's
# direction), y goes to -x, z stays.
TO_MODEL = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
RELAX_TIME = 0.05  # s: the damping time constant and the time step of the relaxation
SETTLED = 1e-10    # rad: the largest joint motion in a step of a settled shape
MAX_STEPS = 4000
REFERENCE = assets_dir() / "reference" / "sorosim_statics"  # the reference's files, with their LICENSE


@dataclasses.dataclass(frozen=True)
class Rod:
    """A clamped rod of the reference (SI units)."""

    name: str
    file: str
    length: float          # m
    radius: float          # m
    youngs_modulus: float  # Pa
    density: float         # kg/m^3

    @property
    def fields(self) -> dict[str, float]:
        """Its backbone's `MujocoConfig` fields (EI, line density, radius: `round_rod`)."""
        return round_rod(self.radius, self.youngs_modulus, self.density)

    @property
    def bending_stiffness(self) -> float:
        """EI (N m^2)."""
        return self.fields["bending_stiffness"]


RODS = {
    "spring_steel": Rod("spring_steel", "SpringSteelRodMuJoCo_dataStatics.csv", 0.6, 0.8e-3, 200e9, 7870.0),
    "tpu": Rod("tpu", "TPURodMuJoCo_dataStatics.csv", 0.4, 5e-3, 70e6, 1200.0),
}


@dataclasses.dataclass
class Statics:
    """The reference's shapes of one rod: loads (S, 3) in N, N m and m/s^2, stations in m."""

    rod: Rod
    arc: np.ndarray          # (14,) arc length of each station from the clamp, m
    gravity: np.ndarray      # (S, 3)
    mid_force: np.ndarray
    mid_moment: np.ndarray
    tip_force: np.ndarray
    tip_moment: np.ndarray
    positions: np.ndarray    # (S, 14, 3)

    def __len__(self) -> int:
        return len(self.positions)

    def subset(self, shapes) -> "Statics":
        index = np.asarray(shapes)
        return dataclasses.replace(self, **{f.name: getattr(self, f.name)[index] for f in dataclasses.fields(self)
                                             if f.name not in ("rod", "arc")})


def load_statics(path: str | Path, rod: Rod | None = None) -> Statics:
    """One rod's reference file (its rod from the file name unless given); a file that is not
    one is refused in one line naming what is wrong."""
    path = Path(path)
    if rod is None:
        rod = next((r for r in RODS.values() if r.file == path.name), None)
        if rod is None:
            raise ValueError(f"{path.name}: not one of the reference's rods ({', '.join(r.file for r in RODS.values())}); "
                             "pass rod=")
    if not path.is_file():
        raise FileNotFoundError(f"no Cosserat reference at {path}")
    with path.open(newline="") as handle:
        rows = list(csv.reader(handle))
    header = rows[0] if rows else []
    if header[:4] != ["rowLabel", "gravity", "mid_wrench", "tip_wrench"] or len(header) != 18:
        raise ValueError(f"{path}: expected the columns rowLabel, gravity, mid_wrench, tip_wrench and 14 stations")
    body = rows[2:]
    if len(body) < 6 or len(body) % 6:
        raise ValueError(f"{path}: expected 6 rows per shape after the arc-length row, got {len(body)} rows")
    try:
        normalised = np.array(rows[1][4:], dtype=float)
        values = np.array([row[1:] for row in body], dtype=float).reshape(-1, 6, 17)
    except ValueError as error:
        raise ValueError(f"{path}: a value is not a number ({error})") from None
    if not np.isfinite(values).all():
        raise ValueError(f"{path}: NaN or infinite values")
    labels = [row[0].split("_")[0] for row in body[:6]]
    if labels != ["EulX", "EulY", "EulZ", "Px", "Py", "Pz"]:
        raise ValueError(f"{path}: each shape's rows must be EulX, EulY, EulZ, Px, Py, Pz, got {labels}")
    half = rod.length / 2
    arc = np.concatenate([normalised[:7] * half, half + normalised[7:] * half])
    position = values[:, 3:6]  # (S, 3 components, 17 columns)
    moment = values[:, 0:3]
    return Statics(rod, arc, gravity=position[:, :, 0], mid_force=position[:, :, 1], mid_moment=moment[:, :, 1],
                   tip_force=position[:, :, 2], tip_moment=moment[:, :, 2],
                   positions=np.transpose(position[:, :, 3:], (0, 2, 1)))


def rod_chain(rod: Rod, links: int, spatial_joints: str = "symmetric") -> tuple[RobotSpec, MujocoConfig]:
    """The project's MuJoCo model of ``rod``: two sections of half its length, ``links`` each."""
    robot = RobotSpec(n_sections=2, lengths=rod.length / 2, spatial=True, kappa_min=-1e3, kappa_max=1e3)
    config = MujocoConfig(links_per_section=links, **rod.fields, damping_time=RELAX_TIME, timestep=RELAX_TIME,
                          armature=1e-9, feedback_gain=0.0, feedback_damping=0.0, spatial_joints=spatial_joints)
    return robot, config


def solve(statics: Statics, links: int, *, stiffness_scale: float = 1.0, spatial_joints: str = "symmetric",
          progress: Callable[[int], None] | None = None) -> np.ndarray:
    """(S, 14, 3) station positions of the chain's static shape under each reference shape's
    loads, in the reference's frame.  ``stiffness_scale`` scales EI (a deliberately wrong chain,
    for the tests); ``progress(done)`` is told after each shape.  A shape that does not settle
    within MAX_STEPS is one RuntimeError naming it."""
    rod = statics.rod
    robot, config = rod_chain(rod, links, spatial_joints)
    if stiffness_scale != 1.0:
        config = config.replace(bending_stiffness=config.bending_stiffness * stiffness_scale)
    model = build_model(robot, config)
    frames = ChainFrames(model, robot, links)
    data = mujoco.MjData(model)
    out = np.zeros(statics.positions.shape)
    loads = [(rod.length / 2, statics.mid_force, statics.mid_moment), (rod.length, statics.tip_force, statics.tip_moment)]
    for shape in range(len(statics)):
        mujoco.mj_resetData(model, data)
        model.opt.gravity[:] = TO_MODEL @ statics.gravity[shape]
        for step in range(MAX_STEPS):
            mujoco.mj_kinematics(model, data)
            mujoco.mj_comPos(model, data)
            data.qfrc_applied[:] = 0.0
            for s, force, moment in loads:
                frames.apply_wrench(model, data, s, TO_MODEL @ force[shape], TO_MODEL @ moment[shape],
                                    data.qfrc_applied)
            mujoco.mj_step(model, data)
            if np.abs(data.qvel).max() * model.opt.timestep < SETTLED:
                break
        else:
            raise RuntimeError(f"{rod.name} shape {shape}: the chain did not settle in {MAX_STEPS} steps")
        mujoco.mj_kinematics(model, data)
        out[shape] = frames.points(data, statics.arc) @ TO_MODEL  # back to the reference's frame (TO_MODEL.T p)
        if progress is not None:
            progress(shape + 1)
    return out


def errors(statics: Statics, positions: np.ndarray) -> dict[str, np.ndarray]:
    """Per shape: ``tip`` (the last station's distance) and ``worst`` (the largest over stations), m."""
    distance = np.linalg.norm(positions - statics.positions, axis=-1)
    return {"tip": distance[:, -1], "worst": distance.max(axis=1)}
