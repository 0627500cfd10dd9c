"""The pose task (``ContinuumPose-v0``): bring the tip to a goal position *and* tip angle.

The planar robot of three sections has exactly three degrees of freedom for the
tip's (x, y, theta), so a pose goal has isolated solutions (no redundancy left):
the goals are the tip poses of shapes drawn uniformly within the limits, so every
goal is reachable by construction, its witness shape being the solution.

Angles: theta is the tip tangent's angle from +y, counter-clockwise, the sum of
the sections' bending angles l_k kappa_k.  With the default limits it spans
[-1.2, 4.8] rad, less than a full turn, so an orientation has one angle and the
angle error is the plain difference (no wrapping: the robot must turn that way).

5 degrees weighs as much as 1 cm everywhere (derived, not tuned): the angle error
enters the observation and the reward as the equivalent distance
|delta theta| * tolerance / angle_tolerance.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from typing import ClassVar

import numpy as np

from continuum_mj.tasks.base import ERROR_GAIN, PRECISION_SCALE, Task, log_scaled
from continuum_mj.tasks.reach import REACHABLE_WITHIN, point_of

OBSERVATIONS = ("default", "precise")


@dataclasses.dataclass(frozen=True)
class PoseTask(Task):
    """Reach a goal tip pose (x, y, theta).

    observation:
        "default": the reach task's (tip / L, goal / L, 10 (goal - tip) / L, the measured
            curvatures scaled to [-1, 1]) followed by the tip angle and the goal angle scaled
            to [-1, 1] by the angle range, and the angle error times 10 tolerance / (L
            angle_tolerance) (the position error's gain for the equivalent distance): 9 + N.
        "precise": the reach task's "precise" (adds the position error on a log scale) and
            the angle error on the same log scale (as its equivalent distance): 11 + N.
    reward: the reach task's modes on the position error plus the same term on the
        angle's equivalent distance ("distance": -(d + d_theta) / L; "precise": the two log
        terms; "bonus" variants: + 0.5 on every step that is a success).  Terms in ``info``:
        ``reward_distance``, ``reward_angle``, ``reward_success``.
    tolerance (m), angle_tolerance (rad, default 5 degrees): success when both hold.
    """

    point = functools.cached_property(point_of)  # the reach task with this task's modes

    observation: str = "default"
    angle_tolerance: float = math.radians(5.0)

    name: ClassVar[str] = "pose"
    env_id: ClassVar[str] = "ContinuumPose-v0"
    observations: ClassVar[tuple[str, ...]] = OBSERVATIONS
    goal_option_widths: ClassVar[dict[str, str]] = {"goal": "goal", "goal_kappa": "sections"}
    record: ClassVar[tuple[str, ...]] = ("angle_error",)
    needs_angle: ClassVar[bool] = True
    success_rule: ClassVar[str] = "final distance < {cm:g} cm and final angle error < 5° (by default)"

    def __post_init__(self) -> None:
        super().__post_init__()
        if not (np.isfinite(self.angle_tolerance) and self.angle_tolerance > 0):
            raise ValueError(f"angle_tolerance must be a positive number of radians, got {self.angle_tolerance!r}")

    @property
    def goal_size(self) -> int:
        return 3

    @property
    def angle_range(self) -> tuple[float, float]:
        """The tip angles the curvature limits allow (rad)."""
        total = self.spec.total_length
        return self.spec.kappa_min * total, self.spec.kappa_max * total

    @property
    def metres_per_radian(self) -> float:
        """An angle error's equivalent distance per radian: tolerance / angle_tolerance."""
        return self.tolerance / self.angle_tolerance

    # -- the episode -----------------------------------------------------
    def goals_from_unit(self, unit: np.ndarray) -> np.ndarray:
        """Reachable poses: the tip poses of shapes drawn uniformly within the limits."""
        return self.tip_of(self.kappa_from_unit(unit), angle=True)

    def goals_from_option(self, name: str, values: np.ndarray) -> np.ndarray:
        """``goal``: poses (x, y, theta), checked reachable; ``goal_kappa``: those shapes' tip poses."""
        if name == "goal_kappa":
            return self.tip_of(self.check_witnesses(values), angle=True)
        return self.check_goals(values)

    def check_goals(self, goals) -> np.ndarray:
        """Pose goals (G, 3), each reachable within the limits (the bound-aware search on the pose,
        `kinematics.inverse`; the angle error counts as L theta), or a ValueError naming the first
        that is not."""
        goals = self.goal_rows(goals, "pose goals", "x, y in m, theta in rad")
        spec = self.spec
        low, high = self.angle_range
        for goal in goals[(goals[:, 2] < low) | (goals[:, 2] > high)]:
            raise ValueError(f"goal angle {goal[2]:.4f} rad is outside the tip angles the curvature limits allow "
                             f"([{low:.3f}, {high:.3f}] rad)")
        residual = self.point.closest_residual(goals)
        for goal, miss in zip(goals[residual > REACHABLE_WITHIN], residual[residual > REACHABLE_WITHIN]):
            raise ValueError(f"pose goal {goal.tolist()} is not reachable (closest tip pose is {miss * 1000:.2f} mm "
                             f"away, angle counted as {spec.total_length} m per rad)")
        return goals

    # -- per step --------------------------------------------------------
    @property
    def observation_size(self) -> int:
        return self.point.observation_size + 3 + (self.observation == "precise")

    def observation_bounds(self, tip_noise: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        low, high = self.point.observation_bounds(tip_noise)
        span = self.angle_range[1] - self.angle_range[0]
        extra = [1.0, 1.0, self._angle_gain * span]
        if self.observation == "precise":  # the log scale of an equivalent distance up to span * m/rad
            extra.append(math.log1p(span * self.metres_per_radian / PRECISION_SCALE)
                         / math.log1p(self.spec.total_length / PRECISION_SCALE))
        extra = np.array(extra)
        return np.concatenate([low, -extra]), np.concatenate([high, extra])

    @functools.cached_property
    def _angle_gain(self) -> float:
        return ERROR_GAIN * self.metres_per_radian / self.spec.total_length

    def _angle_features(self, angle, goal_angle):
        """[angle, goal angle] scaled to [-1, 1], the scaled error (and its log form), last axis."""
        low, high = self.angle_range
        mid, half = 0.5 * (low + high), 0.5 * (high - low)
        error = goal_angle - angle
        columns = [(angle - mid) / half, (goal_angle - mid) / half, self._angle_gain * error]
        if self.observation == "precise":
            columns.append(log_scaled(error * self.metres_per_radian, PRECISION_SCALE, self.spec.total_length))
        return np.stack(np.broadcast_arrays(*columns), axis=-1)

    def observed_goal(self, observation) -> np.ndarray:
        """(x, y, theta): the point's goal and the goal angle (its column unscaled)."""
        observation = np.asarray(observation, dtype=np.float64)
        low, high = self.angle_range
        scaled = observation[..., self.point.observation_size + 1]
        angle = 0.5 * (low + high) + 0.5 * (high - low) * scaled
        return np.concatenate([self.point.observed_goal(observation), angle[..., None]], axis=-1)

    def servo(self, observation):
        """`ReachTask.servo` for the pose: the error (goal - tip, the angle error as its equivalent
        distance) and the square pose Jacobian (the position rows, then m/rad times l_1 ... l_N)."""
        observation = np.asarray(observation, dtype=np.float64)
        kappa, error, jac = self.point.servo(observation)
        angle_error = observation[..., self.point.observation_size + 2] / self._angle_gain
        weight = self.metres_per_radian
        angle_row = np.broadcast_to(weight * self.spec.lengths_array, kappa.shape)[..., None, :]
        return (kappa, np.concatenate([error, (weight * angle_error)[..., None]], axis=-1),
                np.concatenate([jac, angle_row], axis=-2))

    def readout(self, tip, goal, kappa, kappa_cmd, sensed=None, *, angle=None, elapsed=None):
        """`Task.readout`; ``angle`` is the true tip angle, the observation's is the sensed
        curvatures' sum of bending angles (what a curvature sensor implies)."""
        goal = np.asarray(goal)
        position, goal_angle = goal[..., :2], goal[..., 2]
        obs, _, info = self.point.readout(tip, np.ascontiguousarray(position), kappa, kappa_cmd, sensed)
        seen_angle = angle if sensed is None else sensed[1] @ self.spec.lengths_array
        features = self._angle_features(seen_angle, goal_angle).astype(np.float32)
        obs = np.concatenate([obs, features], axis=-1)
        angle_error = goal_angle - angle
        if np.ndim(angle_error) == 0:
            angle_error = float(angle_error)
        success = self.success_of(info["distance"], angle_error)
        reward, terms = self.reward_terms(info["distance"], success, angle_error)
        info.update(goal=goal.copy(order="K"), tip_angle=angle, angle_error=angle_error, is_success=success, **terms)
        return obs, reward, info

    def success_of(self, distance, angle_error):
        success = (distance < self.tolerance) & (np.abs(angle_error) < self.angle_tolerance)
        return bool(success) if np.ndim(success) == 0 else success

    def reward_terms(self, distance, success=None, angle_error=0.0):
        """The position term, the angle term (its equivalent distance's), the bonus on success."""
        reward, terms = super().reward_terms(distance, success)
        angle_term = self.shaped_error(np.abs(angle_error) * self.metres_per_radian, self.spec.total_length)
        terms = {"reward_distance": terms["reward_distance"], "reward_angle": angle_term,
                 **{k: v for k, v in terms.items() if k == "reward_success"}}
        return reward + angle_term, terms

    def step_success(self, record):
        return self.success_of(record["distance"], record["angle_error"])

    def summary_extras(self, record, failures):
        degrees = np.degrees(np.abs(record["angle_error"][:, -1]))
        return {"final_angle_error_deg": {"mean": float(degrees.mean()), "median": float(np.median(degrees)),
                                          "p95": float(np.percentile(degrees, 95))},
                "angle_tolerance_deg": math.degrees(self.angle_tolerance)}

    def judge(self, tip, angle, goal, elapsed):
        distance = float(np.linalg.norm(np.asarray(goal)[:2] - tip))
        error = float(goal[2] - angle)
        return bool(self.success_of(distance, error)), [f"distance {distance * 1000:.1f} mm",
                                                         f"angle error {math.degrees(error):+.1f} deg"]

    def to_kwargs(self):
        return {**super().to_kwargs(), "angle_tolerance": self.angle_tolerance}
