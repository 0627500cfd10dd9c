"""The reach task: goal sampling, observation, reward and success.

`ReachTask` reads only Backend readouts (tip, curvatures), so the same task
runs on every backend, single or batched: every method works on arrays with
any leading batch dimensions.
"""

from __future__ import annotations

import dataclasses
import functools
from typing import Literal

import numpy as np

from continuum_mj import kinematics
from continuum_mj.spec import RobotSpec

ObservationMode = Literal["default", "paper"]
RewardMode = Literal["distance", "bonus", "paper"]

# The goal-minus-tip observation is scaled by ERROR_GAIN / L: errors of a few
# millimetres, which decide success, must be visible to the policy.
ERROR_GAIN = 10.0
# Reward "bonus": added on every step the tip is within tolerance.
SUCCESS_BONUS = 0.5

# A goal whose closest reachable tip is farther than this is outside the task space.
REACHABLE_WITHIN = 1e-5  # m


@dataclasses.dataclass(frozen=True)
class ReachTask:
    """Reach a goal point with the tip.

    observation:
        "default": tip / L, goal / L, 10 (goal - tip) / L and the measured
            curvatures scaled to [-1, 1] by the limits (L = total length);
            6 + N numbers of about unit scale (the error gain of 10 makes the
            last centimetres visible).  Markov for the redundant robot.
        "paper": the paper's (x, y, x_goal, y_goal) in metres.
    reward:
        "distance": -d / L, d = tip-to-goal distance (m) after the action.
        "bonus": -d / L + 0.5 on every step with d < tolerance.
        "paper": -d^2 in m^2 (the paper's Eq. 17-18), also after the action.
    tolerance: success when d < tolerance (m); the paper-era code used 0.01.
    """

    spec: RobotSpec = dataclasses.field(default_factory=RobotSpec)
    observation: ObservationMode = "default"
    reward: RewardMode = "distance"
    tolerance: float = 0.01

    def __post_init__(self) -> None:
        if self.observation not in ("default", "paper"):
            raise ValueError(f"observation must be 'default' or 'paper', got {self.observation!r}")
        if self.reward not in ("distance", "bonus", "paper"):
            raise ValueError(f"reward must be 'distance', 'bonus' or 'paper', got {self.reward!r}")
        if not (np.isfinite(self.tolerance) and self.tolerance > 0):
            raise ValueError(f"tolerance must be a positive number of metres, got {self.tolerance!r}")

    # -- derived ---------------------------------------------------------
    @property
    def observation_size(self) -> int:
        return 4 if self.observation == "paper" else 6 + self.spec.n_sections

    def observation_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        size = self.observation_size
        if self.observation == "paper":
            reach = self.spec.total_length
            return np.full(size, -reach), np.full(size, reach)
        bound = np.concatenate([np.full(4, 1.0), np.full(2, 2.0 * ERROR_GAIN), np.full(self.spec.n_sections, 1.0)])
        return -bound, bound

    # -- episode start ---------------------------------------------------
    def sample_kappa(self, rng: np.random.Generator, batch: tuple[int, ...] = ()) -> np.ndarray:
        """Curvatures uniform within the limits, as the paper's code samples them."""
        spec = self.spec
        return rng.uniform(spec.kappa_min, spec.kappa_max, batch + (spec.n_sections,))

    def sample_goal(self, rng: np.random.Generator, batch: tuple[int, ...] = ()) -> np.ndarray:
        """A reachable goal: the tip of another uniformly sampled shape."""
        return self.goal_of(self.sample_kappa(rng, batch))

    def goal_of(self, kappa: np.ndarray) -> np.ndarray:
        """The goal point a sampled shape stands for: its tip."""
        return kinematics.forward(kappa, self.spec.lengths_array)[..., :2]

    def check_goal(self, goal) -> np.ndarray:
        """``goal`` as an (x, y) array, or a ValueError if malformed or unreachable."""
        goal = np.asarray(goal, dtype=np.float64)
        if goal.shape != (2,):
            raise ValueError(f"goal must have shape (2,) (x, y in m), got {goal.shape}")
        if not np.all(np.isfinite(goal)):
            raise ValueError(f"goal must be finite, got {goal.tolist()}")
        spec = self.spec
        if np.hypot(*goal) > spec.total_length:
            raise ValueError(f"goal {goal.tolist()} is outside the reachable task space "
                             f"(farther than the robot's length {spec.total_length} m from the base)")
        _, residual = kinematics.inverse(goal, spec.lengths_array, spec.kappa_min, spec.kappa_max)
        if residual > REACHABLE_WITHIN:
            raise ValueError(f"goal {goal.tolist()} is outside the reachable task space "
                             f"(closest reachable tip is {residual * 1000:.2f} mm away)")
        return goal

    # -- per step --------------------------------------------------------
    def observe(self, tip: np.ndarray, goal: np.ndarray, kappa: np.ndarray) -> np.ndarray:
        """The observation (float32) from readouts; batched over leading dimensions."""
        if self.observation == "paper":
            return np.concatenate((tip, goal), axis=-1).astype(np.float32)
        scale, offset = self._observation_affine
        if tip.ndim == 1:  # one robot: concatenating is the cheaper way for tiny arrays
            raw = np.concatenate((tip, goal, goal - tip, kappa))
            return (raw * scale + offset).astype(np.float32)
        # A batch: filled in place, about twice as fast as concatenating.
        raw = np.empty(tip.shape[:-1] + (len(scale),))
        raw[..., 0:2] = tip
        raw[..., 2:4] = goal
        np.subtract(goal, tip, out=raw[..., 4:6])
        raw[..., 6:] = kappa
        raw *= scale
        raw += offset
        return raw.astype(np.float32)

    @functools.cached_property
    def _observation_affine(self) -> tuple[np.ndarray, np.ndarray]:
        """obs = raw * scale + offset for raw = (tip, goal, goal - tip, kappa)."""
        spec = self.spec
        mid = 0.5 * (spec.kappa_min + spec.kappa_max)
        half = 0.5 * (spec.kappa_max - spec.kappa_min)
        n = spec.n_sections
        scale = np.concatenate([np.full(4, 1.0 / spec.total_length), np.full(2, ERROR_GAIN / spec.total_length),
                                np.full(n, 1.0 / half)])
        offset = np.concatenate([np.zeros(6), np.full(n, -mid / half)])
        return scale, offset

    def decode(self, observation) -> dict[str, np.ndarray]:
        """The readouts behind a default-mode observation: tip, goal, goal - tip (m), kappa (1/m)."""
        if self.observation != "default":
            raise ValueError("decode() reads the 'default' observation only")
        scale, offset = self._observation_affine
        raw = (np.asarray(observation, dtype=np.float64) - offset) / scale
        return {"tip": raw[..., 0:2], "goal": raw[..., 2:4], "error": raw[..., 4:6], "kappa": raw[..., 6:]}

    def readout(self, tip: np.ndarray, goal: np.ndarray, kappa: np.ndarray, kappa_cmd: np.ndarray):
        """(observation, reward, info) from a backend's readouts; batched over leading dimensions.

        The one place that defines what every env puts in ``info``.
        """
        distance = self.distance(tip, goal)
        if tip.ndim == 1:  # one robot: Python scalars, as Gymnasium envs report them (and cheaper)
            distance = float(distance)
        reward, terms = self.reward_terms(distance)
        info = {"tip": tip, "goal": goal.copy(), "kappa": kappa, "kappa_cmd": kappa_cmd, "distance": distance,
                "is_success": self.is_success(distance),
                # copies: a batched env zeroes rewards of restarting sub-envs in place
                **{key: value.copy() if isinstance(value, np.ndarray) else value for key, value in terms.items()}}
        return self.observe(tip, goal, kappa), reward, info

    def distance(self, tip: np.ndarray, goal: np.ndarray):
        delta = goal - tip
        return np.hypot(delta[..., 0], delta[..., 1])

    def reward_terms(self, distance):
        """Reward and its named terms (they add up to the reward)."""
        if self.reward == "paper":
            value = -distance * distance
            return value, {"reward_distance": value}
        value = -distance / self.spec.total_length
        if self.reward == "bonus":
            bonus = SUCCESS_BONUS * self.is_success(distance)
            return value + bonus, {"reward_distance": value, "reward_success": bonus}
        return value, {"reward_distance": value}

    def is_success(self, distance):
        return distance < self.tolerance
