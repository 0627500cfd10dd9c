"""Many robots at once, behind one batched contract.

`KinematicBatch` advances B constant-curvature robots in one numpy call per
step (no per-robot Python loop).  `MujocoBatch` holds B `MujocoBackend`s and
steps them on a thread pool (MuJoCo releases the GIL inside ``mj_step``), which
is how evaluation runs many MuJoCo episodes together.

Both offer: ``reset(indices, kappa)``, ``step(kappa_rate)`` for all robots, and
the readouts ``tip_position`` (B, 2), ``kappa`` (B, N), ``kappa_cmd`` (B, N),
``failed`` (B,) bool and ``failures`` (B,) (None or the reason).
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import mujoco
import numpy as np

from continuum_mj import kinematics
from continuum_mj.backends.base import CommandIntegrator
from continuum_mj.spec import RobotSpec


def _check_batch(name: str, values: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    values = np.asarray(values, dtype=np.float64)
    if values.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {values.shape}")
    if not np.isfinite(values).all():
        raise ValueError(f"{name} must be finite")
    return values


class KinematicBatch:
    """B exact constant-curvature robots advanced together."""

    name = "kinematic"

    def __init__(self, spec: RobotSpec, num_robots: int):
        self.spec = spec
        self.num_robots = int(num_robots)
        self._integrator = CommandIntegrator(spec)
        self._lengths = spec.lengths_array
        self._kappa = np.zeros((self.num_robots, spec.n_sections))
        self._tip = kinematics.forward(self._kappa, self._lengths)[:, :2]
        self.failures = np.full(self.num_robots, None, dtype=object)
        self.failed = np.zeros(self.num_robots, dtype=bool)  # the exact model never fails
        self.failed.flags.writeable = False

    def reset(self, indices: np.ndarray, kappa: np.ndarray) -> None:
        self._kappa[indices] = kappa
        self._tip[indices] = kinematics.forward(np.asarray(kappa), self._lengths)[..., :2]

    def step(self, kappa_rate: np.ndarray) -> None:
        rate = _check_batch("kappa_rate", kappa_rate, self._kappa.shape)
        self._kappa = self._integrator.advance(self._kappa, rate)
        self._tip = kinematics.forward(self._kappa, self._lengths)[:, :2]

    @property
    def tip_position(self) -> np.ndarray:
        return self._tip.copy()

    @property
    def kappa(self) -> np.ndarray:
        return self._kappa.copy()

    kappa_cmd = kappa

    def close(self) -> None:
        pass


class MujocoBatch:
    """B MuJoCo robots (one model, B MjData), stepped on a thread pool."""

    name = "mujoco"

    def __init__(self, spec: RobotSpec, num_robots: int, config: Any = None, threads: int | None = None):
        from continuum_mj.backends.mujoco_backend import MujocoBackend
        from continuum_mj.backends.mujoco_model import build_model, config_from

        self.spec = spec
        self.num_robots = int(num_robots)
        self.config = config_from(config)
        model = build_model(spec, self.config)
        self.robots = [MujocoBackend(spec, self.config, model=model, data=mujoco.MjData(model))
                       for _ in range(self.num_robots)]
        self.threads = threads or min(self.num_robots, os.cpu_count() or 1)
        self._pool = ThreadPoolExecutor(self.threads) if self.threads > 1 else None
        self.failures = np.full(self.num_robots, None, dtype=object)

    def _map(self, fn, items) -> None:
        if self._pool is None:
            for item in items:
                fn(item)
            return
        chunks = np.array_split(np.asarray(items), self.threads)
        for job in [self._pool.submit(lambda c: [fn(i) for i in c], chunk) for chunk in chunks if len(chunk)]:
            job.result()

    def reset(self, indices: np.ndarray, kappa: np.ndarray) -> None:
        indices = np.asarray(indices).reshape(-1)
        kappa = np.asarray(kappa).reshape(len(indices), self.spec.n_sections)
        lookup = dict(zip(indices.tolist(), kappa))

        def reset_one(i):
            self.robots[i].reset(lookup[int(i)])
            self.failures[i] = self.robots[i].failure

        self._map(reset_one, indices)

    def step(self, kappa_rate: np.ndarray) -> None:
        rate = _check_batch("kappa_rate", kappa_rate, (self.num_robots, self.spec.n_sections))

        def step_one(i):
            robot = self.robots[i]
            if robot.failure is None:  # a diverged robot stays frozen until reset
                robot.step(rate[i])
            self.failures[i] = robot.failure

        self._map(step_one, range(self.num_robots))

    @property
    def failed(self) -> np.ndarray:
        return np.not_equal(self.failures, None)

    @property
    def tip_position(self) -> np.ndarray:
        return np.array([robot.tip_position for robot in self.robots])

    @property
    def kappa(self) -> np.ndarray:
        return np.array([robot.kappa for robot in self.robots])

    @property
    def kappa_cmd(self) -> np.ndarray:
        return np.array([robot.kappa_cmd for robot in self.robots])

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None
