"""The exact constant-curvature model: the shape is whatever was commanded."""

from __future__ import annotations

import numpy as np

from continuum_mj import kinematics
from continuum_mj.backends.base import CommandIntegrator, check_kappa_rate
from continuum_mj.spec import RobotSpec


class KinematicBackend:
    """Constant-curvature robot that takes the commanded curvature exactly.

    Each step integrates the command (`CommandIntegrator`) and recomputes the
    exact shape from it with `kinematics.forward`; nothing is Euler-integrated
    in task space, so the tip never drifts from FK(kappa) (the reference
    code's tip did).
    """

    name = "kinematic"

    def __init__(self, spec: RobotSpec | None = None):
        self.spec = spec or RobotSpec()
        self._integrator = CommandIntegrator(self.spec)
        self._lengths = list(self.spec.lengths)
        self.reset(np.zeros(self.spec.n_sections))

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
        self._pose = kinematics.forward_one(kappa.tolist(), self._lengths)

    @property
    def kappa(self) -> np.ndarray:
        return self._kappa.copy()

    kappa_cmd = kappa  # the model takes the command exactly

    @property
    def tip_position(self) -> np.ndarray:
        return np.array(self._pose[:2])

    @property
    def tip_angle(self) -> float:
        return self._pose[2]

    @property
    def time(self) -> float:
        return self._time

    @property
    def failure(self) -> str | None:
        return None

    def backbone(self, points_per_section: int = 20) -> np.ndarray:
        return kinematics.backbone(self._kappa, self._lengths, points_per_section)

    def close(self) -> None:
        pass
