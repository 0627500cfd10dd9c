"""The kinematic model made imperfect: the plant of domain randomisation.

`Plant` keeps, for B robots and N sections (sections-first, (N, B), the layout of
`KinematicBatch`; on the spatial robot one row per curvature component, 2N), what lies between the command the policy integrates and the shape the
robot takes (`continuum_mj.backends.randomization` lists the effects and their ranges):

    plant command  p <- clip(p + rate_gain * rate * dt, limits)       (the rate limit still holds)
    target         t  = clip(p + kappa_offset, limits)
    lagged         a <- a + (1 - exp(-dt / actuator_lag)) (t - a)     (a = t without lag)
    shape          y <- clip(y, a + g(y) - backlash, a + g(y) + backlash)   (the play operator)

with g gravity's sag of the shape where the robots weigh (``weight``, ``payload``:
`continuum_mj.backends.gravity`), 0 otherwise.

The play operator is the quasi-static behaviour of Coulomb friction in the tendons: the
shape stays put until the drive has crossed the band, then follows it at the band's
edge, which is the hysteresis the `friction` rung's MuJoCo model shows
(``scripts/hysteresis.py``).  At reset the robot is at rest in the commanded shape plus
its offset, the band centred.
"""

from __future__ import annotations

import numpy as np

from continuum_mj.backends import gravity
from continuum_mj.backends.base import CommandIntegrator
from continuum_mj.backends.friction_band import lag_factor, play_step
from continuum_mj.spec import RobotSpec


class Plant:
    """Per-robot imperfections and the state they carry (see the module docstring)."""

    def __init__(self, spec: RobotSpec, num_robots: int):
        self.spec = spec
        n, b = spec.n_curvatures, int(num_robots)
        self._integrator = CommandIntegrator(spec)
        self.gain = np.ones((n, b))
        self.offset = np.zeros((n, b))
        self.alpha = np.ones((n, b))  # the lag's step factor, 1 - exp(-dt / tau)
        self.band = np.zeros((n, b))
        self.lengths = np.repeat(spec.lengths_array[:, None], b, axis=1)
        self.weight, self.payload = np.zeros(b), np.zeros(b)  # gravity's sag (1/m^3, 1/m^2)
        self.command = np.zeros((n, b))  # p
        self.lagged = np.zeros((n, b))   # a
        self.shape = np.zeros((n, b))    # y

    def reset(self, indices: np.ndarray, kappa_cols: np.ndarray, params: dict[str, np.ndarray]) -> None:
        """Robots ``indices`` get the drawn ``params`` (`randomization.draw`) and rest in ``kappa_cols``
        (n_curvatures, k); the section lengths are per section, (N, B)."""
        spec, dt = self.spec, self.spec.dt
        self.gain[:, indices] = params["rate_gain"].T
        self.offset[:, indices] = params["kappa_offset"].T
        self.alpha[:, indices] = lag_factor(params["actuator_lag"], dt)[None, :]
        self.band[:, indices] = params["backlash"].T
        self.lengths[:, indices] = spec.lengths_array[:, None] * (1.0 + params["length_error"].T)
        self.weight[indices], self.payload[indices] = params["weight"], params["payload"]
        self.command[:, indices] = kappa_cols
        rest = np.clip(kappa_cols + self.offset[:, indices], spec.kappa_min, spec.kappa_max)
        self.lagged[:, indices] = rest
        self.shape[:, indices] = rest

    def step(self, rate_cols: np.ndarray) -> np.ndarray:
        """One control period under curvature rates ``rate_cols`` (N, B); returns the new shapes (N, B)."""
        spec = self.spec
        self.command = self._integrator.advance(self.command, self.gain * rate_cols)
        target = np.clip(self.command + self.offset, spec.kappa_min, spec.kappa_max)
        self.lagged, self.shape = play_step(target, self.lagged, self.shape, self.alpha, self.band, spec,
                                            self._sag if (self.weight.any() or self.payload.any()) else None)
        return self.shape.copy()

    def _sag(self, shape_cols: np.ndarray) -> np.ndarray:
        """Gravity's sag (N, B) of the shapes ``shape_cols`` (N, B) of these robots."""
        return gravity.sag(shape_cols.T, self.lengths.T, self.weight, self.payload).T

    def get_state(self) -> dict[str, np.ndarray]:
        return {name: getattr(self, name).copy() for name in _STATE}

    def set_state(self, state: dict[str, np.ndarray]) -> None:
        for name in _STATE:  # (a state saved before the robots had weight has none)
            getattr(self, name)[...] = state.get(name, 0.0) if name in ("weight", "payload") else state[name]


_STATE = ("gain", "offset", "alpha", "band", "lengths", "weight", "payload", "command", "lagged", "shape")
