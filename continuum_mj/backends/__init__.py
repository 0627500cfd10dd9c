"""Models of the robot behind one contract (`Backend`)."""

from __future__ import annotations

import warnings
from typing import Any

from continuum_mj.backends.base import Backend, CommandIntegrator, check_kappa_rate
from continuum_mj.backends.batched import KinematicBatch, MujocoBatch
from continuum_mj.backends.kinematic import KinematicBackend, RandomizedKinematic
from continuum_mj.backends.mujoco_backend import MujocoBackend
from continuum_mj.backends.mujoco_model import config_from
from continuum_mj.ladder import rung_argument
from continuum_mj.spec import RobotSpec
from continuum_mj.validation import unit_warnings

BACKENDS = ("kinematic", "mujoco")


def make_backend(name: str | Backend, spec: RobotSpec | None = None, rung: Any = None, *,
                 batch: int | None = None, threads: int | None = None, plant: bool = False,
                 preset: Any = None, **mujoco_overrides: Any):
    """A backend by name: "kinematic", or "mujoco" with a rung (name / `Rung` / None for
    ``default``), a MujocoConfig or a mapping of its fields, and ``mujoco_overrides`` on top.

    With ``batch=B`` it is a batch of B robots (`KinematicBatch` / `MujocoBatch`,
    MuJoCo stepped on ``threads`` threads).  ``plant=True`` (kinematic only) makes the
    robots randomised ones (`continuum_mj.backends.plant`).  An object that already
    satisfies the Backend contract is returned as is.
    """
    if not isinstance(name, str):
        if isinstance(name, Backend) and batch is None:
            return name
        raise ValueError(f"backend must be one of {BACKENDS} or a Backend, got {name!r}")
    rung = rung_argument(rung, preset)
    spec = spec or RobotSpec()
    if name == "kinematic":
        if rung is not None or mujoco_overrides:
            raise ValueError("the kinematic backend takes no rung and no MuJoCo options")
        if batch is None and not plant:
            return KinematicBackend(spec)
        if batch is None:
            return RandomizedKinematic(spec)
        return KinematicBatch(spec, batch, plant=plant)
    if plant:
        raise ValueError("only the kinematic backend is randomised (plant=True)")
    if name == "mujoco":
        config = config_from(rung, **mujoco_overrides)
        for line in unit_warnings(spec, tip_mass=config.tip_mass,
                                  robot_mass=config.total_mass(spec) - config.tip_mass):
            warnings.warn(line, stacklevel=2)
        if batch is None:
            return MujocoBackend(spec, config)
        return MujocoBatch(spec, batch, config, threads=threads)
    raise ValueError(f"unknown backend {name!r}; choose one of {BACKENDS}")


__all__ = ["Backend", "BACKENDS", "CommandIntegrator", "KinematicBackend", "check_kappa_rate", "make_backend"]
