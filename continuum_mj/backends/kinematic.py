"""The exact constant-curvature model: the shape is whatever was commanded."""

from __future__ import annotations

import numpy as np

from continuum_mj import kinematics
from continuum_mj.backends.base import CommandIntegrator, check_kappa_rate, planar_only
from continuum_mj.backends.batched import KinematicBatch
from continuum_mj.backends.randomization import (
    Randomization,
    draw,
    uniforms_per_episode,
)
from continuum_mj.spec import RobotSpec


class KinematicBackend:
    """Constant-curvature robot that takes the commanded curvature exactly.

    Each step integrates the command (`CommandIntegrator`) and recomputes the
    exact shape from it with the robot's forward kinematics (`kinematics.model_of`:
    planar or spatial); nothing is Euler-integrated in task space, so the tip never
    drifts from FK(kappa) (the reference code's tip did).
    """

    name = "kinematic"

    def __init__(self, spec: RobotSpec | None = None):
        self.spec = spec or RobotSpec()
        self._integrator = CommandIntegrator(self.spec)
        self._lengths = list(self.spec.lengths)
        self._model = kinematics.model_of(self.spec)
        self.reset(np.zeros(self.spec.n_curvatures))

    def reset(self, kappa) -> None:
        self._set(self.spec.check_kappa(kappa))
        self._time = 0.0

    def step(self, kappa_rate, *, frames: int = 1, on_frame=None) -> None:
        """One control period.  With ``on_frame``, it is called ``frames`` times along the
        curvature ramp of the period (the shape the model passes through), the last at its end."""
        rate = check_kappa_rate(self.spec, kappa_rate)
        target = self._integrator.advance(self._kappa, rate)
        if on_frame is not None:
            start, t0 = self._kappa, self._time
            for j in range(1, max(1, frames)):
                self._set(start + (target - start) * (j / frames))
                self._time = t0 + self.spec.dt * j / frames
                on_frame()
            self._time = t0
        self._set(target)
        self._time += self.spec.dt
        if on_frame is not None:
            on_frame()

    def _set(self, kappa: np.ndarray) -> None:
        self._kappa = kappa
        self._pose = self._model.forward_one(kappa.tolist(), self._lengths)

    @property
    def kappa(self) -> np.ndarray:
        return self._kappa.copy()

    kappa_cmd = kappa  # the model takes the command exactly

    @property
    def tip_position(self) -> np.ndarray:
        return np.array(self._pose[:self.spec.dims])

    @property
    def tip_angle(self) -> float:
        planar_only(self.spec, "the tip angle")
        return self._pose[2]

    @property
    def time(self) -> float:
        return self._time

    @property
    def failure(self) -> str | None:
        return None

    def backbone(self, points_per_section: int = 20) -> np.ndarray:
        return self._model.backbone(self._kappa, self._lengths, points_per_section)

    def set_obstacles(self, centres) -> None:
        """Nothing to place: on the exact model the task checks collisions analytically."""

    def close(self) -> None:
        pass


class RandomizedKinematic(KinematicBackend):
    """The single env's randomised robot (`continuum_mj.backends.randomization`): a `KinematicBatch` of
    one with a plant behind the one-robot contract, so the single and the vectorised env share
    one plant.  ``kappa`` is the shape the plant took, ``kappa_cmd`` the policy's command."""

    def __init__(self, spec: RobotSpec | None = None):
        spec = spec or RobotSpec()
        self.batch = KinematicBatch(spec, 1, plant=True)
        # Until the env gives a robot its parameters: the nominal robot.
        sizes = (spec.n_sections, spec.n_curvatures)
        self._next_params = draw(Randomization(), np.zeros((1, uniforms_per_episode(*sizes))), *sizes)
        super().__init__(spec)

    def set_next_parameters(self, params: dict[str, np.ndarray]) -> None:
        """The parameters (`randomization.draw`, a batch of one) the next `reset` gives the robot."""
        self._next_params = params

    def reset(self, kappa) -> None:
        if self._next_params is None:
            raise ValueError("a randomised robot needs its parameters before reset (set_next_parameters)")
        self.batch.reset(np.array([0]), self.spec.check_kappa(kappa)[None], self._next_params)
        self._next_params = None
        self._sync()
        self._time = 0.0

    def step(self, kappa_rate, *, frames: int = 1, on_frame=None) -> None:
        self.batch.step(check_kappa_rate(self.spec, kappa_rate)[None])
        self._sync()
        self._time += self.spec.dt
        for _ in range(max(1, frames) if on_frame is not None else 0):  # the plant moves once per period
            on_frame()

    def _sync(self) -> None:
        """The readouts of `KinematicBackend` from the batch's robot."""
        self._kappa = self.batch.kappa[0].copy()
        self._lengths = self.batch.robot_lengths(0).tolist()
        tip = tuple(self.batch.tip_position[0].tolist())
        # the planar tip angle: the sum of the bending angles, with this robot's own lengths
        self._pose = tip if self.spec.spatial else tip + (float(np.dot(self._kappa, self._lengths)),)

    @property
    def kappa_cmd(self) -> np.ndarray:
        return self.batch.kappa_cmd[0].copy()
