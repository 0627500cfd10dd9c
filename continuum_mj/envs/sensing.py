"""The sensor model: what the policy is shown of the robot, on every backend.

It sits between a backend's true readouts and the task's observation, so the
single and the vectorised env, on the kinematic and the MuJoCo model, get it
from this one place.  ``info["tip"]``, ``info["distance"]``,
``info["is_success"]`` and the reward stay the true values: success is always
judged on the real tip.

    SensingConfig(tip_noise=1.0, latency=1, curvature="commanded")

* ``tip_noise``: the tip is measured with Gaussian noise of this standard
  deviation (mm) on each axis, drawn afresh every control step;
* ``latency``: the tip (and measured curvatures) reach the policy this many
  control steps late; at reset the sensor has seen the robot at rest;
* ``curvature``: ``"measured"`` (a robot with shape sensing) or
  ``"commanded"`` (one without: it knows only its own command, at once).

Noise is reproducible: each episode's noise comes from its own generator,
seeded by a number the env draws from its ``np_random`` at reset, so a
vectorised sub-env sees exactly the noise of a single env seeded alike.
"""

from __future__ import annotations

import dataclasses
import warnings
from typing import Any, Literal, Mapping

import numpy as np

from continuum_mj.io import generator_from_state, generator_state
from continuum_mj.ladder import Rung
from continuum_mj.validation import check_field, unit_warnings

_FIELDS = {
    "tip_noise": ("float", 0.0, True, 1000.0, "mm, standard deviation per axis"),
    "latency": ("int", 0, True, 100, "control steps"),
    "curvature": (("measured", "commanded"),),
}
# Noise rows drawn per generator call: one call per robot every this many steps.
NOISE_BLOCK = 64


@dataclasses.dataclass(frozen=True)
class SensingConfig:
    """What the policy is shown (see the module docstring); the defaults are a perfect sensor."""

    tip_noise: float = 0.0
    latency: int = 0
    curvature: Literal["measured", "commanded"] = "measured"

    def __post_init__(self) -> None:
        for name, rule in _FIELDS.items():
            object.__setattr__(self, name, check_field("SensingConfig", name, getattr(self, name), rule))
        for line in unit_warnings(tip_noise=self.tip_noise):
            warnings.warn(line, stacklevel=3)

    @classmethod
    def from_fields(cls, fields: Mapping[str, Any] | "SensingConfig" | None) -> "SensingConfig":
        if isinstance(fields, SensingConfig):
            return fields
        fields = dict(fields or {})
        unknown = sorted(set(fields) - set(_FIELDS))
        if unknown:
            raise ValueError(f"unknown sensing key(s) {unknown}; known: {sorted(_FIELDS)}")
        return cls(**fields)

    @property
    def ideal(self) -> bool:
        """The true readouts, unchanged: no sensor model needed."""
        return self.tip_noise == 0 and self.latency == 0 and self.curvature == "measured"

    @property
    def noisy(self) -> bool:
        return self.tip_noise > 0

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


def resolve_sensing(rung: Rung | None, sensing: Mapping[str, Any] | SensingConfig | None) -> SensingConfig:
    """A rung's sensing (None: ideal sensing, the kinematic model's) updated by the caller's fields."""

    if isinstance(sensing, SensingConfig):
        return sensing
    base = dict(rung.sensing) if rung is not None else {}
    return SensingConfig.from_fields({**base, **dict(sensing or {})})


class Sensor:
    """The sensor of ``num`` robots: a latency line and per-episode noise streams.

    `reset` (robots starting an episode) fills their latency line with the
    current readout and seeds their noise; `sense` (after every reset and step)
    pushes the current readouts and returns what the policy sees.

    Every robot has its own noise, latency and curvature mode, from ``config`` unless
    `reset` is given others (domain randomisation, `continuum_mj.backends.randomization`): the
    line is deep enough for ``max_latency`` and the noise streams are seeded whenever
    ``max_tip_noise`` (mm) can make any robot noisy.
    """

    def __init__(self, config: SensingConfig, num: int, n_curvatures: int, *, dims: int = 2, max_latency: int = 0,
                 max_tip_noise: float = 0.0):
        self.config = config
        self.num = int(num)
        self._depth = max(config.latency, int(max_latency)) + 1
        self._dims = int(dims)  # the tip's coordinates: 2 planar, 3 spatial
        self._tips = np.zeros((self._depth, self.num, self._dims))
        self._kappas = np.zeros((self._depth, self.num, n_curvatures))
        self.noisy = config.noisy or max_tip_noise > 0
        self._sigma = np.full(self.num, config.tip_noise * 1e-3)  # m
        self._latency = np.full(self.num, config.latency, dtype=np.int64)
        self._commanded = np.full(self.num, config.curvature == "commanded")
        self._rngs: list[np.random.Generator | None] = [None] * self.num
        self._noise = np.zeros((self.num, NOISE_BLOCK, self._dims))
        self._next = np.full(self.num, NOISE_BLOCK)

    def reset(self, indices, tip: np.ndarray, kappa: np.ndarray, noise_seeds=None,
              params: Mapping[str, np.ndarray] | None = None) -> None:
        """Robots ``indices`` start an episode; ``params`` (``tip_noise`` mm, ``latency``,
        ``commanded_curvature``, each per robot, any subset) replace the config's for it."""
        indices = np.asarray(indices, dtype=np.intp).reshape(-1)
        self._tips[:, indices] = tip
        self._kappas[:, indices] = kappa
        params = params or {}
        if "tip_noise" in params:
            self._sigma[indices] = np.asarray(params["tip_noise"]) * 1e-3
        if "latency" in params:
            self._latency[indices] = params["latency"]
        if "commanded_curvature" in params:
            self._commanded[indices] = params["commanded_curvature"]
        if self.noisy:
            for i, seed in zip(indices.tolist(), np.asarray(noise_seeds).reshape(-1).tolist()):
                self._rngs[i] = np.random.default_rng(int(seed))
                self._next[i] = NOISE_BLOCK

    def sense(self, tip: np.ndarray, kappa: np.ndarray, kappa_cmd: np.ndarray,
              rows: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(tip, curvatures) as the policy sees them, for ``rows`` (default: every robot)."""
        rows = np.arange(self.num) if rows is None else np.asarray(rows, dtype=np.intp)
        if self._depth > 1:
            self._tips[:-1, rows] = self._tips[1:, rows]
            self._kappas[:-1, rows] = self._kappas[1:, rows]
        self._tips[-1, rows] = tip
        self._kappas[-1, rows] = kappa
        age = self._depth - 1 - self._latency[rows]
        seen_tip = self._tips[age, rows]
        if self.noisy:
            seen_tip = seen_tip + self._sigma[rows, None] * self._draw(rows)
        seen_kappa = np.where(self._commanded[rows, None], kappa_cmd, self._kappas[age, rows])
        return seen_tip, seen_kappa

    def get_state(self) -> dict[str, Any]:
        return {**{name: getattr(self, f"_{name}").copy() for name in _SENSOR_ARRAYS},
                "rngs": [generator_state(r) for r in self._rngs]}

    def set_state(self, state: Mapping[str, Any]) -> None:
        for name in _SENSOR_ARRAYS:
            getattr(self, f"_{name}")[...] = state[name]
        self._rngs = [generator_from_state(r) for r in state["rngs"]]

    def _draw(self, rows: np.ndarray) -> np.ndarray:
        """The next standard-normal (x, y) pair of each robot in ``rows``."""
        for i in rows[self._next[rows] >= NOISE_BLOCK].tolist():
            if self._rngs[i] is None:
                raise RuntimeError("Sensor.sense() before reset(): the noise streams are not seeded")
            self._noise[i] = self._rngs[i].standard_normal((NOISE_BLOCK, self._dims))
            self._next[i] = 0
        out = self._noise[rows, self._next[rows]]
        self._next[rows] += 1
        return out


_SENSOR_ARRAYS = ("tips", "kappas", "noise", "next", "sigma", "latency", "commanded")


