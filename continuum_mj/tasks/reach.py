"""The reach task (``ContinuumReach-v0``): bring the tip to a goal point.

`ReachTask` reads only Backend readouts (tip, curvatures), so the same task
runs on every backend, single or batched: every method works on arrays with
any leading batch dimensions.  The Task contract is `continuum_mj.tasks.base`.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from typing import ClassVar, Literal

import numpy as np

from continuum_mj import kinematics
from continuum_mj.tasks.base import (
    ERROR_GAIN,
    PRECISION_SCALE,
    SUCCESS_BONUS,
    Task,
    curvature_affine,
    log_scaled,
)
from continuum_mj.tasks.base import REWARDS as _SHARED_REWARDS
from continuum_mj.tasks.base import components_first as _components_first
from continuum_mj.tasks.base import error_columns as _error_columns

ObservationMode = Literal["default", "precise", "paper"]
RewardMode = Literal["distance", "bonus", "precise", "precise_bonus", "paper"]
OBSERVATIONS = ("default", "precise", "paper")
REWARDS = _SHARED_REWARDS + ("paper",)
__all__ = ["ERROR_GAIN", "OBSERVATIONS", "PRECISION_SCALE", "REWARDS", "SUCCESS_BONUS", "ReachTask"]

# A goal whose closest reachable tip is farther than this is outside the task space.
REACHABLE_WITHIN = 1e-5  # m
# Starting points of the reachability search: a quick pass, then the full one where it is unsure.
REACH_QUICK_STARTS, REACH_STARTS = 8, 64


@dataclasses.dataclass(frozen=True)
class ReachTask(Task):
    """Reach a goal point with the tip.

    observation:
        "default": tip / L, goal / L, 10 (goal - tip) / L and the measured
            curvatures scaled to [-1, 1] by the limits (L = total length);
            6 + N numbers of about unit scale (the error gain of 10 makes the
            last centimetres visible).  Markov for the redundant robot.
        "precise": "default" plus the error on a log scale, per axis
            sign(e) ln(1 + |e| / s) / ln(1 + L / s), s = 0.5 mm: the last
            millimetres span a quarter of its range.  8 + N numbers.
        "paper": the paper's (x, y, x_goal, y_goal) in metres.
    reward:
        "distance": -d / L, d = tip-to-goal distance (m) after the action.
        "bonus": -d / L + 0.5 on every step with d < tolerance.
        "precise": -ln(1 + d / s) / ln(1 + L / s), s = 0.5 mm: 0 on the goal,
            -1 at d = L, and a slope that grows toward the goal, so the last
            millimetres keep paying (-0.17 at 1 mm, -0.48 at 1 cm).
        "precise_bonus": "precise" + 0.5 on every step with d < tolerance
            (the bonus pays for getting there; the log term inside, unlike
            "bonus"'s -d / L, still pays for each millimetre).
        "paper": -d^2 in m^2 (the paper's Eq. 17-18), also after the action.
    tolerance: success when d < tolerance (m); the paper-era code used 0.01.
    """

    name: ClassVar[str] = "reach"
    env_id: ClassVar[str] = "ContinuumReach-v0"
    observations: ClassVar[tuple[str, ...]] = OBSERVATIONS
    rewards: ClassVar[tuple[str, ...]] = REWARDS
    goal_option_widths: ClassVar[dict[str, str]] = {"goal": "goal", "goal_kappa": "sections"}

    @property
    def goal_size(self) -> int:
        return self.spec.dims

    # -- derived ---------------------------------------------------------
    # D = spec.dims (2 planar, 3 spatial) numbers per point, n = spec.n_curvatures curvatures.
    @property
    def observation_size(self) -> int:
        d = self.spec.dims
        return {"paper": 2 * d, "default": 3 * d, "precise": 4 * d}[self.observation] + \
            (self.observation != "paper") * self.spec.n_curvatures

    def observation_bounds(self, tip_noise: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Bounds of the observation; ``tip_noise`` (m, a sensor's standard deviation) widens
        those of the measured tip by 6 sigma."""
        size = self.observation_size
        reach = self.spec.total_length
        margin = 6.0 * tip_noise
        if self.observation == "paper":
            return np.full(size, -(reach + margin)), np.full(size, reach + margin)
        tip, d = 1.0 + margin / reach, self.spec.dims
        bound = np.concatenate([np.full(d, tip), np.full(d, 1.0), np.full(d, ERROR_GAIN * (2.0 + margin / reach)),
                                np.full(self.spec.n_curvatures, 1.0)])
        if self.observation == "precise":  # |log error| <= ln(1 + (2 L + margin) / s) / ln(1 + L / s)
            bound = np.concatenate([bound, np.full(d, np.log1p((2 * reach + margin) / PRECISION_SCALE)
                                                   / np.log1p(reach / PRECISION_SCALE))])
        return -bound, bound

    # -- episode start ---------------------------------------------------
    def goals_from_unit(self, unit: np.ndarray) -> np.ndarray:
        """Reachable goals: the tips of shapes drawn uniformly within the limits."""
        return self.goal_of(self.kappa_from_unit(unit))

    def goal_of(self, kappa: np.ndarray) -> np.ndarray:
        """The goal point a sampled shape stands for: its tip."""
        return self.tip_of(kappa)

    def goals_from_option(self, name: str, values: np.ndarray) -> np.ndarray:
        """``goal``: points, checked reachable; ``goal_kappa``: the tips of those shapes."""
        if name == "goal_kappa":
            return self.goal_of(self.check_witnesses(values))
        return self.check_goals(values)

    def check_goal(self, goal) -> np.ndarray:
        """``goal`` as an (x, y) array, or a ValueError if malformed or unreachable."""
        goal = np.asarray(goal, dtype=np.float64)
        if goal.shape != (2,):
            raise ValueError(f"goal must have shape (2,) (x, y in m), got {goal.shape}")
        return self.check_goals(goal[None])[0]

    def check_goals(self, goals) -> np.ndarray:
        """A batch of goals (G, 2), checked as `check_goal` checks one, all solved at once."""
        goals = self.goal_rows(goals, "goals", "x, y in m")
        spec = self.spec
        for goal in goals[np.linalg.norm(goals, axis=1) > spec.total_length]:
            raise ValueError(f"goal {goal.tolist()} is outside the reachable task space "
                             f"(farther than the robot's length {spec.total_length:g} m from the base)")
        residual = self.closest_residual(goals)
        unreachable = residual > REACHABLE_WITHIN
        for goal, miss in zip(goals[unreachable], residual[unreachable]):
            raise ValueError(f"goal {goal.tolist()} is outside the reachable task space "
                             f"(closest reachable tip is {miss * 1000:.2f} mm away)")
        return goals

    def closest_residual(self, goals: np.ndarray) -> np.ndarray:
        """How far (m) the nearest reachable tip (point or pose: `kinematics.inverse`) is from each
        goal.  A few starting points settle almost every reachable goal; only the others get the
        full search.  Its first starts are these, so the verdict is the full search's."""
        spec = self.spec

        def search(rows, starts):
            return kinematics.inverse(rows, spec.lengths_array, spec.kappa_min, spec.kappa_max, starts=starts,
                                      model=kinematics.model_of(spec))[1]

        residual = search(goals, REACH_QUICK_STARTS)
        unsure = np.flatnonzero(residual > REACHABLE_WITHIN)
        if len(unsure):
            residual[unsure] = search(goals[unsure], REACH_STARTS)
        return residual

    # -- per step --------------------------------------------------------
    # One robot is computed on Python floats and small arrays (numpy's per-call
    # overhead dominates there); a batch column by column, components first
    # (`_components_first`), filling a component-first float32 observation that
    # is transposed once at the end.  Both evaluate the same expressions in the
    # same order.

    def observe(self, tip: np.ndarray, goal: np.ndarray, kappa: np.ndarray) -> np.ndarray:
        """The observation (float32) from readouts; batched over leading dimensions."""
        tip, goal, kappa = np.asarray(tip), np.asarray(goal), np.asarray(kappa)
        if tip.ndim == 1:
            return self._observe_one(tip, goal, goal - tip, kappa)
        tip_c, goal_c = _components_first(tip), _components_first(goal)
        return self._observe_columns(tip_c, goal_c, goal_c - tip_c, _components_first(kappa))

    def _observe_one(self, tip, goal, delta, kappa) -> np.ndarray:
        if self.observation == "paper":
            return np.concatenate((tip, goal)).astype(np.float32)
        scale, offset = self._observation_affine
        raw = np.concatenate((tip, goal, delta, kappa))
        obs = raw * scale + offset
        if self.observation == "precise":
            obs = np.concatenate((obs, self._log_error(delta)))
        return obs.astype(np.float32)

    def _observe_columns(self, tip_c, goal_c, delta_c, kappa_c) -> np.ndarray:
        """Observation of a batch from component-first readouts, returned as an ordinary
        C-ordered batch-first array.  Filled component-first (contiguous writes), then
        transposed in one copy: 20 % cheaper than writing the strided columns directly."""
        obs = np.empty((self.observation_size,) + tip_c.shape[1:], dtype=np.float32)
        d = self.spec.dims
        if self.observation == "paper":
            obs[0:d] = tip_c
            obs[d:2 * d] = goal_c
        else:
            scale, offset = self._observation_affine
            # The first 3 D rows have offset 0: raw * scale, cast to float32 on writing.
            # Their scales are 1/L (tip, goal) and ERROR_GAIN/L (goal - tip).
            np.multiply(tip_c, scale[0], out=obs[0:d])
            np.multiply(goal_c, scale[d], out=obs[d:2 * d])
            np.multiply(delta_c, scale[2 * d], out=obs[2 * d:3 * d])
            # The curvature limits are the same for every section: one scale, one offset.
            curvature = kappa_c * scale[3 * d]
            curvature += offset[3 * d]
            n = kappa_c.shape[0]
            obs[3 * d:3 * d + n] = curvature
            if self.observation == "precise":
                obs[3 * d + n:] = self._log_error(delta_c)
        return np.ascontiguousarray(obs.T if obs.ndim == 2 else np.moveaxis(obs, 0, -1))

    def _log_error(self, delta):
        """sign(e) ln(1 + |e| / s) / ln(1 + L / s) of each error component (observation "precise")."""
        return log_scaled(delta, PRECISION_SCALE, self.spec.total_length)

    @functools.cached_property
    def _observation_affine(self) -> tuple[np.ndarray, np.ndarray]:
        """obs = raw * scale + offset for raw = (tip, goal, goal - tip, kappa)."""
        spec = self.spec
        curvature_scale, curvature_offset = curvature_affine(spec)
        n, d = spec.n_curvatures, spec.dims
        scale = np.concatenate([np.full(2 * d, 1.0 / spec.total_length), np.full(d, ERROR_GAIN / spec.total_length),
                                np.full(n, curvature_scale)])
        offset = np.concatenate([np.zeros(3 * d), np.full(n, curvature_offset)])
        return scale, offset

    def decode(self, observation) -> dict[str, np.ndarray]:
        """The readouts behind a default or precise observation: tip, goal, goal - tip (m), kappa (1/m)."""
        if self.observation == "paper":
            raise ValueError("decode() reads the 'default' and 'precise' observations only")
        scale, offset = self._observation_affine
        raw = (np.asarray(observation, dtype=np.float64)[..., :len(scale)] - offset) / scale
        d = self.spec.dims
        return {"tip": raw[..., 0:d], "goal": raw[..., d:2 * d], "error": raw[..., 2 * d:3 * d],
                "kappa": raw[..., 3 * d:]}

    def servo(self, observation) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(curvatures, error, Jacobian) from a default or precise observation: what a resolved-rate
        controller drives to zero (goal - tip, m) and d(error)/d(kappa)'s negative, d(tip)/d(kappa)."""
        readouts = self.decode(observation)
        return readouts["kappa"], readouts["error"], kinematics.model_of(self.spec).jacobian(
            readouts["kappa"], self.spec.lengths_array)

    def readout(self, tip: np.ndarray, goal: np.ndarray, kappa: np.ndarray, kappa_cmd: np.ndarray,
                sensed: tuple[np.ndarray, np.ndarray] | None = None, *, angle=None, elapsed=None):
        """(observation, reward, info) from a backend's readouts; batched over leading dimensions
        (`Task.readout`; the reach task needs neither ``angle`` nor ``elapsed``).

        The one place that defines what ``info`` holds for a point target.  ``tip``,
        ``kappa`` and ``kappa_cmd`` go into ``info`` as passed (backends hand out
        arrays they never modify afterwards); ``goal``, which an env keeps for
        the whole episode, is copied (Gymnasium: infos of two calls share no data).
        ``sensed``: the (tip, curvatures) a sensor model shows the policy
        (`continuum_mj.envs.sensing`); the observation is built from them, while the
        reward and ``info`` keep the true values.
        """
        seen_tip, seen_kappa = sensed if sensed is not None else (tip, kappa)
        if tip.ndim == 1:  # one robot: Python scalars, as Gymnasium envs report them (and cheaper)
            delta = goal - tip
            distance = math.sqrt(sum(e * e for e in delta.tolist()))
            obs = self._observe_one(seen_tip, goal, delta if sensed is None else goal - seen_tip, seen_kappa)
        else:
            tip_c, goal_c = _components_first(tip), _components_first(goal)
            delta_c, distance = _error_columns(tip_c, goal_c)
            if sensed is not None:
                tip_c = _components_first(seen_tip)
                delta_c = goal_c - tip_c
            obs = self._observe_columns(tip_c, goal_c, delta_c, _components_first(seen_kappa))
        reward, terms = self.reward_terms(distance)
        info = {"tip": tip, "goal": goal.copy(order="K"), "kappa": kappa, "kappa_cmd": kappa_cmd, "distance": distance,
                "is_success": self.is_success(distance), **terms}
        return obs, reward, info

    def distance(self, tip: np.ndarray, goal: np.ndarray):
        """Tip-to-goal distance (m); the expression `readout` evaluates."""
        return _error_columns(_components_first(np.asarray(tip)), _components_first(np.asarray(goal)))[1]

    def reward_terms(self, distance, success=None):
        """Reward and its named terms (they add up to the reward); "paper" is -d^2 (m^2)."""
        if self.reward == "paper":
            value = -distance * distance
            return value, {"reward_distance": value}
        return super().reward_terms(distance, success)


def point_of(task) -> ReachTask:
    """The planar reach task with ``task``'s modes (observation, reward, tolerance): the `point`
    of the pose, tracking and obstacle tasks, whose observations and rewards build on it."""
    return ReachTask(task.spec, observation=task.observation, reward=task.reward, tolerance=task.tolerance)
