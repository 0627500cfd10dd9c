"""The obstacle task (``ContinuumObstacles-v0``): reach a goal point among circular obstacles.

A goal row is the goal point and K obstacle centres: (x, y, o1x, o1y, ..., oKx, oKy),
every obstacle a disc of ``obstacle_radius``.  A **collision** is any point of the
backbone closer than the robot's radius to an obstacle, judged on the polyline
through the backbone's points (`clearance`): on the kinematic model the exact arcs,
on MuJoCo the chain itself, whose links also touch the obstacles as MuJoCo
geoms (contacts on), so the physics pushes back.  A collision ends the episode
with a penalty (``reward_collision``, ``info["collision"]``); success is the goal
reached at the final step without a collision.

Episodes are drawn so that the obstacles matter and the task stays solvable *within the
episode*, around a witness *path* (as the tracking task's paths have witness curvatures):

* the start is a uniform random shape, the goal the tip of another (its witness), and a
  third uniform shape is a via: the witness path runs straight in curvature space from
  the start to the via and on to the witness; a via is kept only if the robot can drive the
  whole path at its rate limit in `WITNESS_SHARE` of the horizon (its two legs' max-norm
  lengths over kappa_rate_max dt), so every episode leaves time to spare;
* obstacle candidates are placed on the way the oracle would go: near a random point
  of the distal half of the backbone of a shape on the straight line from the start to
  the witness, moved by a random offset (standard deviation `OFFSET`);
* the first K candidates that clear the whole witness path are the obstacles: every
  shape along it, checked at most `PLAN_STEP` apart in the max norm, keeps `PLAN_CLEARANCE`
  beyond the bound on how far the backbone moves between two checks (and between two of
  its checked points), so the witness
  path is collision-free by construction (`segment_free` checks it independently);
  with fewer than K, the next via is tried, and when none is left the witness and the vias
  are drawn again.  (A quick check on every `COARSE`-th shape and every other backbone point
  rejects most vias first: those points are among the full check's, so it only ever rejects
  what the full check would.)

Each episode's layout comes from one uniform draw (its generator's seed), so the
env's draws per episode stay fixed and a layout is the same in any batch.
"""

from __future__ import annotations

import dataclasses
import functools
from typing import ClassVar

import numpy as np
from scipy.spatial import cKDTree

from continuum_mj import kinematics
from continuum_mj.backends.mujoco_model import MujocoConfig
from continuum_mj.defaults import HORIZON
from continuum_mj.seeding import noise_seed
from continuum_mj.tasks.base import ERROR_GAIN, Task
from continuum_mj.tasks.reach import point_of

OFFSET = 0.01            # m: the standard deviation of an obstacle's offset from the path's backbone
PLAN_STEP = 0.1          # 1/m: the planner's check spacing along a segment (max norm)
PLAN_CLEARANCE = 0.003   # m: the clearance a planned shape keeps beyond the bound of the motion between checks
CANDIDATES = 1024        # candidate obstacle centres per drawn witness
VIAS = 32                # via draws per witness (those within the time budget are tried in turn)
WITNESS_SHARE = 0.75     # the witness path takes at most this share of the horizon at the rate limit
COARSE = 4               # the quick via check: every COARSE-th checked shape, every other backbone point
POINTS_PER_SECTION = 10  # backbone points per section for the collision check (1 cm apart on the default robot)
COLLISION_PENALTY = 20.0  # subtracted on the step that collides (then the episode ends), beyond
# what the rest of the episode would have cost frozen there: (horizon - elapsed) x the step's
# distance term, so that ending the episode by a collision never pays as an escape.
PROXIMITY_RANGE = 0.02   # m: clearances below this cost reward_proximity, growing toward contact
PROXIMITY_WEIGHT = 0.5   # reward_proximity at contact, per obstacle


def default_robot_radius() -> float:
    """The default MuJoCo model's backbone radius (the elastomer rod's, m): the robot's radius."""

    return MujocoConfig().radius


def nearest_on_polyline(points: np.ndarray, centres: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For each centre (..., K, 2), the nearest point of the polyline through ``points`` (..., M, 2):
    (distance (..., K), the nearest point (..., K, 2), its position along the polyline as a fraction
    of the points, 0 at the first and 1 at the last (..., K))."""
    a, b = points[..., :-1, None, :], points[..., 1:, None, :]          # (..., M-1, 1, 2)
    c = centres[..., None, :, :]                                           # (..., 1, K, 2)
    ab = b - a
    t = np.clip(np.sum((c - a) * ab, -1) / np.maximum(np.sum(ab * ab, -1), 1e-300), 0.0, 1.0)
    nearest = a + t[..., None] * ab                                        # (..., M-1, K, 2)
    distance = np.sqrt(np.sum((c - nearest) ** 2, -1))                     # (..., M-1, K)
    segment = distance.argmin(axis=-2)                                     # (..., K)
    take = segment[..., None, :]
    best = np.take_along_axis(distance, take, -2)[..., 0, :]
    point = np.take_along_axis(nearest, take[..., None], -3)[..., 0, :, :]
    along = (segment + np.take_along_axis(t, take, -2)[..., 0, :]) / (points.shape[-2] - 1)
    return best, point, along


def segment_distance(points: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """Distance (m) from each centre (..., K, 2) to the polyline through ``points`` (..., M, 2): (..., K)."""
    return nearest_on_polyline(points, centres)[0]


@dataclasses.dataclass(frozen=True)
class ObstaclesTask(Task):
    """Reach a goal point without touching the obstacles.

    observation "default": the reach task's (tip / L, goal / L, 10 (goal - tip) / L, the
        measured curvatures scaled to [-1, 1]), then per obstacle, from the sensed curvatures'
        backbone: its centre / L, the vector from the backbone's nearest point to the centre
        times 10 / L, where that point is along the robot (0 base ... 1 tip) and the clearance
        times 10 / L (each clipped to its bound: an obstacle beyond 2 L looks the same):
        6 + N + 6K numbers.
    reward: the reach task's point modes, plus ``reward_proximity`` (-0.5 per obstacle at
        contact, rising linearly to 0 at 2 cm of clearance) and ``reward_collision`` on the step
        that collides: -20 and what the rest of the episode would cost frozen there (the
        remaining steps of ``horizon`` times the step's distance term), so that a collision,
        which ends the episode, never pays as an escape from the distance terms.
    horizon: the episode length: the collision penalty counts its remaining steps, and every
        layout's witness path can be driven in `WITNESS_SHARE` of it at the rate limit.
    obstacles: K, the number of discs; obstacle_radius (m); robot_radius (m, default the
        MuJoCo model's backbone radius, 5 mm).
    """

    point = functools.cached_property(point_of)  # the reach task with this task's modes

    obstacles: int = 3
    obstacle_radius: float = 0.015
    robot_radius: float = dataclasses.field(default_factory=default_robot_radius)
    horizon: int = HORIZON

    name: ClassVar[str] = "obstacles"
    env_id: ClassVar[str] = "ContinuumObstacles-v0"
    goal_option_widths: ClassVar[dict[str, str]] = {"goal": "goal"}
    record: ClassVar[tuple[str, ...]] = ("collision", "clearance")
    needs_backbone: ClassVar[bool] = True
    costly_episodes: ClassVar[bool] = True  # a layout costs ~30 ms
    success_rule: ClassVar[str] = "final distance < {cm:g} cm and no collision on any step"
    static_reach_note: ClassVar[str] = "the obstacles ignored"

    def __post_init__(self) -> None:
        super().__post_init__()
        if isinstance(self.obstacles, bool) or int(self.obstacles) != self.obstacles or not 1 <= self.obstacles <= 16:
            raise ValueError(f"obstacles must be a whole number from 1 to 16, got {self.obstacles!r}")
        if isinstance(self.horizon, bool) or int(self.horizon) != self.horizon or self.horizon < 1:
            raise ValueError(f"horizon must be a positive number of control steps, got {self.horizon!r}")
        for name in ("obstacle_radius", "robot_radius"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive number of metres, got {value!r}")

    @property
    def goal_size(self) -> int:
        return 2 + 2 * self.obstacles

    @property
    def goal_uniforms(self) -> int:
        return 1  # the seed of the episode's layout generator

    @property
    def contact_distance(self) -> float:
        """Centre-to-backbone distance below which the robot touches an obstacle (m)."""
        return self.obstacle_radius + self.robot_radius

    def mujoco_options(self) -> dict[str, float]:
        """The MuJoCo model's obstacle fields (`MujocoConfig.obstacles`)."""
        return {"obstacles": self.obstacles, "obstacle_radius": self.obstacle_radius}

    backbone_points: ClassVar[int] = POINTS_PER_SECTION

    def centres(self, goal: np.ndarray) -> np.ndarray:
        """The obstacle centres (..., K, 2) of goal rows."""
        goal = np.asarray(goal)
        return goal[..., 2:].reshape(goal.shape[:-1] + (self.obstacles, 2))

    # -- geometry --------------------------------------------------------
    def clearance(self, backbone: np.ndarray, centres: np.ndarray) -> np.ndarray:
        """(..., K) m: how far the backbone (..., M, 2) stays from touching each obstacle (< 0: a collision)."""
        return segment_distance(backbone, centres) - self.contact_distance

    def shape_clearance(self, kappa: np.ndarray, centres: np.ndarray) -> np.ndarray:
        """`clearance` of constant-curvature shapes (..., N) among ``centres`` (..., K, 2)."""
        return self.clearance(kinematics.backbone(kappa, self.spec.lengths_array, POINTS_PER_SECTION), centres)

    @property
    def _motion_bound(self) -> float:
        """How far (m) any backbone point can move while every curvature changes by at most 1 1/m:
        section k's own bending moves its points by at most l_k^2 / 2, and its rotation moves
        everything beyond it by at most l_k times the distance beyond (< the remaining length)."""
        lengths = self.spec.lengths_array
        beyond = np.cumsum(lengths[::-1])[::-1] - lengths
        return float(np.sum(0.5 * lengths ** 2 + lengths * beyond))

    def segment_free(self, start: np.ndarray, end: np.ndarray, centres: np.ndarray) -> np.ndarray:
        """Whether the straight curvature-space segments start -> end (B, N) are collision-free among
        ``centres`` (B, K, 2), checked every `PLAN_STEP` (max norm): (B,) bool.  Between two checks
        a backbone point moves at most motion_bound * step / 2 from the nearer one, so each check
        must clear that plus `PLAN_CLEARANCE`."""
        span = np.abs(end - start).max(axis=-1)
        count = int(max(1, np.ceil(span.max() / PLAN_STEP)))
        fractions = np.linspace(0.0, 1.0, count + 1)
        shapes = start[:, None, :] + fractions[None, :, None] * (end - start)[:, None, :]      # (B, S, N)
        clear = self.shape_clearance(shapes, np.broadcast_to(centres[:, None], shapes.shape[:2] + centres.shape[1:]))
        needed = self._motion_bound * 0.5 * (span / count)[:, None, None] + PLAN_CLEARANCE
        return (clear >= needed).all(axis=(1, 2))

    def path_shapes(self, corners: np.ndarray) -> np.ndarray:
        """Shapes every `PLAN_STEP` (max norm) along the straight segments between ``corners`` (P, N)."""
        pieces = []
        for start, end in zip(corners[:-1], corners[1:]):
            count = int(max(1, np.ceil(np.abs(end - start).max() / PLAN_STEP)))
            pieces.append(start + np.linspace(0.0, 1.0, count + 1)[:, None] * (end - start))
        return np.concatenate(pieces)

    @property
    def witness_travel(self) -> float:
        """The longest witness path (1/m, the sum of its legs' max-norm lengths): what the rate
        limit covers in `WITNESS_SHARE` of the horizon."""
        return WITNESS_SHARE * self.horizon * self.spec.kappa_rate_max * self.spec.dt

    def layout(self, start: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """(goal row, witness path (3, N): start, via, witness) for the start shape ``start`` (N,)
        from ``rng`` (the module docstring)."""
        spec, k = self.spec, self.obstacles
        lengths = spec.lengths_array
        # A centre this far from every checked backbone point of the witness path stays clear of
        # the path: the motion between checks (`segment_free`'s bound) and, since points are
        # compared rather than the segments between them, half the longest segment.
        keep = (self.contact_distance + self._motion_bound * 0.5 * PLAN_STEP + PLAN_CLEARANCE
                + 0.5 * float(lengths.max()) / POINTS_PER_SECTION)
        budget = self.witness_travel
        checks = int(np.ceil(budget / PLAN_STEP))       # per leg: at most PLAN_STEP apart on any leg
        fractions = np.linspace(0.0, 1.0, checks + 1)[:, None]

        def clear(points, centres):
            """Which centres keep `keep` from every one of the points (M, 2)."""
            return cKDTree(points).query(centres, distance_upper_bound=keep)[0] >= keep

        while True:
            witness = self.kappa_from_unit(rng.random(spec.n_sections))
            vias = self.kappa_from_unit(rng.random((VIAS, spec.n_sections)))
            travel = np.abs(vias - start).max(axis=-1) + np.abs(witness - vias).max(axis=-1)
            vias = vias[travel <= budget]
            if not len(vias):
                continue
            on_line = start + rng.uniform(0.25, 0.75, (CANDIDATES, 1)) * (witness - start)
            points = kinematics.backbone(on_line, lengths, POINTS_PER_SECTION)                     # (C, M, 2)
            pick = rng.integers(points.shape[1] // 2, points.shape[1], CANDIDATES)
            candidates = points[np.arange(CANDIDATES), pick] + rng.normal(0.0, OFFSET, (CANDIDATES, 2))
            paths = np.concatenate([start + fractions * (vias[:, None] - start),                  # (V, S, N)
                                    vias[:, None] + fractions[1:] * (witness - vias[:, None])], axis=1)
            quick = kinematics.backbone(paths[:, ::COARSE], lengths, POINTS_PER_SECTION // 2)
            for via, path, coarse in zip(vias, paths, quick):
                usable = np.flatnonzero(clear(coarse.reshape(-1, 2), candidates))
                if len(usable) < k:
                    continue
                fine = kinematics.backbone(path, lengths, POINTS_PER_SECTION).reshape(-1, 2)
                usable = usable[clear(fine, candidates[usable])]
                if len(usable) >= k:
                    centres = candidates[usable[:k]]
                    return np.concatenate([self.tip_of(witness), centres.ravel()]), np.stack([start, via, witness])

    # -- the episode -----------------------------------------------------
    def episode(self, start_unit, goal_unit):
        """A uniform start shape; the goal and the obstacles from the goal draw (its generator's seed)."""

        start_unit, goal_unit = np.asarray(start_unit), np.asarray(goal_unit)
        starts = self.kappa_from_unit(start_unit)
        flat = starts.reshape(-1, self.spec.n_sections)
        seeds = noise_seed(goal_unit[..., 0]).reshape(-1)
        rows = np.array([self.layout(s, np.random.default_rng(int(seed)))[0] for s, seed in zip(flat, seeds)])
        return starts, rows.reshape(start_unit.shape[:-1] + (self.goal_size,))

    def goals_from_unit(self, unit):
        raise ValueError("an obstacle layout is drawn for its start shape: use episode(start_unit, goal_unit)")

    def sample_goal(self, rng, batch=()):
        raise ValueError("an obstacle layout is drawn for its start shape: use episode(start_unit, goal_unit)")

    def goals_from_option(self, name, values):
        """``goal``: rows (goal point, K centres), the point checked reachable and every number finite.
        A given layout is not searched for a free path (the env's own layouts have one)."""
        rows = np.asarray(values, dtype=np.float64)
        if not np.isfinite(rows).all():
            raise ValueError("goal rows (goal point and obstacle centres) must be finite")
        self.point.check_goals(rows[:, :2])
        return rows

    def protocol_options(self, goal_unit, goals):
        """The protocol's layouts, given whole (drawn for its start shapes)."""
        return {"goal": goals}

    def static_goals(self, goals, options):
        """The goal points, each from the kinematic shape nearest it (`kinematics.inverse`): whether
        the physical robot can hold its tip there at all, the obstacles left out (their bodies too:
        `reachability.static_config`), an upper bound on the goals it can reach without touching one."""
        spec, points = self.spec, np.asarray(goals)[:, :2]
        witnesses, _ = kinematics.inverse(points, spec.lengths_array, spec.kappa_min, spec.kappa_max,
                                          model=kinematics.model_of(spec))
        return points, witnesses

    def servo(self, observation):
        """The reach task's error and Jacobian (the obstacles are not in it: a controller that
        reads only this goes straight at the goal)."""
        return self.point.servo(observation)

    def obstacle_centres(self, goal):
        return self.centres(goal)

    def observed_obstacles(self, observation):
        """The centres from the observation's obstacle columns (each centre / L; exact within 2 L,
        clipped beyond, where an obstacle cannot be touched); an observation with a history
        (`continuum_mj.envs.history`) leads with the present one."""
        first = self.point.observation_size
        columns = np.asarray(observation, dtype=np.float64)[..., first:first + 6 * self.obstacles]
        columns = columns.reshape(columns.shape[:-1] + (self.obstacles, 6))
        return columns[..., :2] * self.spec.total_length

    # -- per step --------------------------------------------------------
    @property
    def observation_size(self) -> int:
        return self.point.observation_size + 6 * self.obstacles

    @functools.cached_property
    def _feature_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Per obstacle: centre / L, gain (centre - nearest) / L, along, gain clearance / L."""
        low = np.array([-2.0, -2.0, -2.0 * ERROR_GAIN, -2.0 * ERROR_GAIN, 0.0,
                        -ERROR_GAIN * self.contact_distance / self.spec.total_length])
        high = np.array([2.0, 2.0, 2.0 * ERROR_GAIN, 2.0 * ERROR_GAIN, 1.0, 2.0 * ERROR_GAIN])
        return low, high

    def observation_bounds(self, tip_noise: float = 0.0):
        low, high = self.point.observation_bounds(tip_noise)
        feature_low, feature_high = self._feature_bounds
        return (np.concatenate([low, np.tile(feature_low, self.obstacles)]),
                np.concatenate([high, np.tile(feature_high, self.obstacles)]))

    def _features(self, near: tuple[np.ndarray, np.ndarray, np.ndarray], centres: np.ndarray) -> np.ndarray:
        """The observation's obstacle numbers (..., 6K) from a backbone's `nearest_on_polyline` to ``centres``."""
        reach = self.spec.total_length
        distance, nearest, along = near
        columns = np.concatenate([centres / reach, ERROR_GAIN / reach * (centres - nearest), along[..., None],
                                  ERROR_GAIN / reach * (distance - self.contact_distance)[..., None]], axis=-1)
        low, high = self._feature_bounds
        return np.clip(columns, low, high).reshape(columns.shape[:-2] + (-1,))

    def readout(self, tip, goal, kappa, kappa_cmd, sensed=None, *, angle=None, elapsed=None, backbone=None):
        """`Task.readout`; ``backbone`` (..., M, 2) the true backbone's points (the collision); the
        observation's clearances are those of the sensed curvatures' constant-curvature shape."""
        goal = np.asarray(goal)
        centres = self.centres(goal)
        obs, _, info = self.point.readout(tip, np.ascontiguousarray(goal[..., :2]), kappa, kappa_cmd, sensed)
        true = nearest_on_polyline(backbone, centres)
        clearance = true[0] - self.contact_distance                                     # (..., K)
        seen = true if sensed is None else nearest_on_polyline(
            kinematics.backbone(sensed[1], self.spec.lengths_array, POINTS_PER_SECTION), centres)
        obs = np.concatenate([obs, self._features(seen, centres).astype(np.float32)], axis=-1)
        closest = clearance.min(axis=-1)
        collision = closest < 0.0
        success = (info["distance"] < self.tolerance) & ~collision
        if np.ndim(closest) == 0:
            closest, collision, success = float(closest), bool(collision), bool(success)
        reward, terms = self.reward_terms(info["distance"], success, clearance, collision, elapsed)
        info.update(goal=goal.copy(order="K"), clearance=closest, collision=collision, is_success=success, **terms)
        return obs, reward, info

    def reward_terms(self, distance, success=None, clearance=None, collision=False, elapsed=0):
        reward, terms = super().reward_terms(distance, success)
        if clearance is None:
            return reward, terms
        near = np.clip(1.0 - np.asarray(clearance) / PROXIMITY_RANGE, 0.0, 1.0)
        proximity = -PROXIMITY_WEIGHT * near.sum(axis=-1)
        remaining = np.maximum(self.horizon - np.asarray(elapsed, dtype=np.float64), 0.0)
        frozen = remaining * np.minimum(terms["reward_distance"], 0.0)
        hit = np.where(collision, frozen - COLLISION_PENALTY, 0.0)
        if np.ndim(proximity) == 0:
            proximity, hit = float(proximity), float(hit)
        return reward + proximity + hit, {**terms, "reward_proximity": proximity, "reward_collision": hit}

    def terminal(self, info):
        return info["collision"]

    def step_success(self, record):
        """Within tolerance and no collision on this or any earlier step."""
        collided = np.logical_or.accumulate(np.asarray(record["collision"], dtype=bool), axis=-1)
        return (record["distance"] < self.tolerance) & ~collided

    def summary_extras(self, record, failures):
        collided = np.asarray(record["collision"], dtype=bool)[:, 1:].any(axis=1)
        clearance = np.asarray(record["clearance"])[:, 1:].min(axis=1) * 1000
        return {"collisions": {"value": float(collided.mean()), "episodes": int(collided.sum())},
                "min_clearance_mm": {"median": float(np.median(clearance)), "p5": float(np.percentile(clearance, 5))}}

    # -- for videos ------------------------------------------------------
    def scene_discs(self, goal) -> np.ndarray:
        centres = self.centres(goal)
        return np.concatenate([centres, np.full(centres.shape[:-1] + (1,), self.obstacle_radius)], axis=-1)

    def judge(self, tip, angle, goal, elapsed):
        success, lines = super().judge(tip, angle, goal, elapsed)
        return success, lines + [f"{self.obstacles} obstacles"]

    def to_kwargs(self):
        return {**super().to_kwargs(), "obstacles": self.obstacles, "obstacle_radius": self.obstacle_radius,
                "robot_radius": self.robot_radius, "horizon": self.horizon}

