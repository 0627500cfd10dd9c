"""The tracking task (``ContinuumTrack-v0``): keep the tip on a target moving along a path.

Paths (a goal row of 7 + 4 N numbers, `PATH_FIELDS`):

* ``circle``: c + a (sin u, cos u), u = omega t + phi;
* ``figure8``: c + (a_x sin u, a_y sin 2u) (a lemniscate of Gerono);
* ``curve``: a random smooth curve, the tip of the curvatures
  kappa_k(t) = kappa0_k + A_k sin(Omega_k t + Phi_k).

Every path is feasible by construction, with a witness: a curve path *is* its
witness (within the limits, every |A_k Omega_k| within `RATE_MARGIN` of the rate
limit).  A circle or figure-eight is drawn around the tip of a random shape and
kept only if a witness walk succeeds: starting from the inverse kinematics of
its first point, the curvatures follow the path step by step (least-norm
Gauss-Newton steps from the previous step's solution) for the task's ``horizon`` and must
stay on it (within `WITNESS_WITHIN`) while no curvature moves faster than
`RATE_MARGIN` of the rate limit; a path that fails is redrawn.  The robot
starts near the path: the witness's first shape, each curvature moved by up
to `START_SPREAD`.

Each episode's path comes from one uniform draw (the seed of its own generator),
so the rejection loop draws as many numbers as it needs while the env's stream
of draws per episode stays fixed, and a path is the same whichever batch it is
drawn in.

Metrics: the distance to the moving target; after a warm-up of `WARMUP_STEPS`
its mean and p95 and the fraction of steps within each tolerance.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from typing import ClassVar

import numpy as np

from continuum_mj import kinematics
from continuum_mj.defaults import HORIZON
from continuum_mj.seeding import noise_seed
from continuum_mj.tasks.base import Task
from continuum_mj.tasks.reach import point_of

PATHS = ("circle", "figure8", "curve")
# A goal row: kind, centre (2), amplitudes (2), omega, phi, then kappa0, A, Omega, Phi (N each).
PATH_FIELDS = ("kind", "cx", "cy", "ax", "ay", "omega", "phi", "kappa0", "amplitude", "frequency", "phase")
RATE_MARGIN = 0.8          # a witness moves each curvature at most this fraction of the rate limit
WITNESS_WITHIN = 1e-4      # m: the witness walk stays this close to the path
START_SPREAD = 1.0         # 1/m: the start shape is the witness's first, each curvature moved by up to this
WARMUP_STEPS = 20          # control steps before the tracking error counts
AMPLITUDE = (0.01, 0.03)   # m: circle radius and figure-eight half-width
SPEED = (0.002, 0.008)     # m/s: the target's peak speed on circles and figure-eights
CURVE_AMPLITUDE = 4.0      # 1/m: the largest A_k of a curve path
CURVE_FREQUENCY = (0.1, 0.6)  # rad/s: Omega_k of a curve path (before the rate margin caps it)
REDRAWS = 12               # rounds of redrawing infeasible circles and figure-eights, then a curve
WALK_ITERATIONS = 2        # Gauss-Newton iterations per step of the witness walk


@dataclasses.dataclass(frozen=True)
class TrackTask(Task):
    """Follow a target moving along a feasible path.

    observation "default": the reach task's observation with the target as its goal (tip / L,
        target / L, 10 (target - tip) / L, curvatures scaled to [-1, 1]) and the target's
        displacement over the coming control step divided by (top speed x dt): 8 + N numbers.
    reward: the reach task's point modes on the distance to the target after the action.
    tolerance: a step is within tolerance (and "successful") when the distance is below it.
    paths: the kinds drawn, uniformly (a subset of `PATHS`).
    horizon: control steps over which a drawn path's witness is checked (the episode length).
    """

    point = functools.cached_property(point_of)  # the reach task with this task's modes

    paths: tuple[str, ...] = PATHS
    horizon: int = HORIZON

    name: ClassVar[str] = "track"
    env_id: ClassVar[str] = "ContinuumTrack-v0"
    goal_option_widths: ClassVar[dict[str, str]] = {"goal": "goal"}
    record: ClassVar[tuple[str, ...]] = ("target",)
    success_rule: ClassVar[str] = "the moving target within {cm:g} cm at the final step"

    def __post_init__(self) -> None:
        super().__post_init__()
        paths = tuple(self.paths) if not isinstance(self.paths, str) else (self.paths,)
        object.__setattr__(self, "paths", paths)
        unknown = sorted(set(paths) - set(PATHS))
        if not paths or unknown:
            raise ValueError(f"paths must be a non-empty subset of {list(PATHS)}, got {list(paths)}")
        if isinstance(self.horizon, bool) or int(self.horizon) != self.horizon or self.horizon < 1:
            raise ValueError(f"horizon must be a positive number of control steps, got {self.horizon!r}")

    @property
    def goal_size(self) -> int:
        return 7 + 4 * self.spec.n_sections

    @property
    def goal_uniforms(self) -> int:
        return 1  # the seed of the episode's path generator

    @property
    def top_speed(self) -> float:
        """The largest target speed of circles and figure-eights (m/s), the velocity's unit."""
        return SPEED[1]

    # -- paths -----------------------------------------------------------
    def target(self, paths: np.ndarray, time) -> np.ndarray:
        """The target point (..., 2) of path rows (..., 7 + 4N) at ``time`` (s, broadcast)."""
        paths = np.asarray(paths, dtype=np.float64)
        time = np.asarray(time, dtype=np.float64)
        kind = paths[..., 0]
        u = paths[..., 5] * time + paths[..., 6]
        sin_u, cos_u = np.sin(u), np.cos(u)
        second = np.where(kind == 0, cos_u, np.sin(2.0 * u))
        curve = self.tip_of(self.curve_shape(paths, time))
        drawn = paths[..., 1:3] + np.stack([paths[..., 3] * sin_u, paths[..., 4] * second], axis=-1)
        return np.where((kind == 2)[..., None], curve, drawn)

    def curve_shape(self, paths: np.ndarray, time) -> np.ndarray:
        """A curve path's witness curvatures at ``time``."""
        n = self.spec.n_sections
        return paths[..., 7:7 + n] + paths[..., 7 + n:7 + 2 * n] * np.sin(
            paths[..., 7 + 2 * n:7 + 3 * n] * np.asarray(time)[..., None] + paths[..., 7 + 3 * n:])

    def _draw(self, rng: np.random.Generator, kind: str) -> np.ndarray:
        """One candidate path of ``kind`` from ``rng``."""
        spec, n = self.spec, self.spec.n_sections
        row = np.zeros(self.goal_size)
        row[0] = PATHS.index(kind)
        if kind == "curve":
            amplitude = rng.uniform(0.0, min(CURVE_AMPLITUDE, 0.5 * (spec.kappa_max - spec.kappa_min)), n)
            row[7:7 + n] = rng.uniform(spec.kappa_min + amplitude, spec.kappa_max - amplitude)
            row[7 + n:7 + 2 * n] = amplitude
            top = RATE_MARGIN * spec.kappa_rate_max / np.maximum(amplitude, 1e-12)
            row[7 + 2 * n:7 + 3 * n] = rng.uniform(CURVE_FREQUENCY[0], 1.0, n) * np.minimum(CURVE_FREQUENCY[1], top)
            row[7 + 3 * n:] = rng.uniform(0.0, 2 * math.pi, n)
            return row
        centre = self.tip_of(self.kappa_from_unit(rng.random(n)))
        a = rng.uniform(*AMPLITUDE)
        speed = rng.uniform(*SPEED)
        if kind == "circle":
            ax = ay = a
            omega = speed / a
        else:
            ax, ay = a, a * rng.uniform(0.3, 0.6)
            omega = speed / math.hypot(ax, 2 * ay)  # the peak speed, at u = 0
        row[1:7] = [centre[0], centre[1], ax, ay, omega, rng.uniform(0.0, 2 * math.pi)]
        return row

    def witness(self, paths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(feasible (B,), first shapes (B, N)) of path rows (B, 7 + 4N): `witness_shapes`' verdict
        and the shapes the robot starts near."""
        feasible, shapes = self.witness_shapes(paths)
        return feasible, shapes[:, 0]

    def witness_shapes(self, paths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(feasible (B,), shapes (B, horizon + 1, N)): the witness curvatures of each path at every
        control step (the walk of the module docstring for circles and figure-eights; a curve's own
        shapes), and whether they stay on the path within the limits and the rate margin."""
        spec = self.spec
        paths = np.asarray(paths, dtype=np.float64)
        count, n = len(paths), spec.n_sections
        times = np.arange(self.horizon + 1) * spec.dt
        shapes = self.curve_shape(paths[:, None, :], np.broadcast_to(times, (count, len(times))))
        feasible = np.ones(count, dtype=bool)
        curves = paths[:, 0] == 2
        if curves.any():
            c = paths[curves]
            low, high = c[:, 7:7 + n] - np.abs(c[:, 7 + n:7 + 2 * n]), c[:, 7:7 + n] + np.abs(c[:, 7 + n:7 + 2 * n])
            rate = np.abs(c[:, 7 + n:7 + 2 * n] * c[:, 7 + 2 * n:7 + 3 * n])
            feasible[curves] = ((low >= spec.kappa_min - 1e-12) & (high <= spec.kappa_max + 1e-12)
                                & (rate <= spec.kappa_rate_max * RATE_MARGIN * (1 + 1e-9))).all(axis=1)
        drawn = np.flatnonzero(~curves)
        if len(drawn):
            feasible[drawn], shapes[drawn] = self._walk(paths[drawn])
        return feasible, shapes

    def _walk(self, paths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        spec, lengths = self.spec, self.spec.lengths_array
        step_limit = RATE_MARGIN * spec.kappa_rate_max * spec.dt * (1 + 1e-9)
        count = len(paths)
        # The first shape: the inverse kinematics of the path's first point, from a few starts.
        kappa, residual = kinematics.inverse(self.target(paths, np.zeros(count)), lengths, spec.kappa_min,
                                             spec.kappa_max, starts=8)
        ok = residual < WITNESS_WITHIN
        shapes = [kappa]
        for k in range(1, self.horizon + 1):
            goal = self.target(paths, np.full(count, k * spec.dt))
            previous = kappa
            for _ in range(WALK_ITERATIONS):  # Gauss-Newton, least-norm steps (the redundancy rests)
                jac = kinematics.jacobian(kappa, lengths)
                error = goal - kinematics.forward(kappa, lengths)[:, :2]
                gram = jac @ np.swapaxes(jac, 1, 2) + 1e-12 * np.eye(2)
                kappa = kappa + (np.swapaxes(jac, 1, 2) @ np.linalg.solve(gram, error[..., None]))[..., 0]
            inside = ((kappa >= spec.kappa_min) & (kappa <= spec.kappa_max)).all(axis=1)
            kappa = np.clip(kappa, spec.kappa_min, spec.kappa_max)
            residual = np.linalg.norm(goal - kinematics.forward(kappa, lengths)[:, :2], axis=1)
            ok &= inside & (residual < WITNESS_WITHIN) & (np.abs(kappa - previous).max(axis=1) <= step_limit)
            shapes.append(kappa)
        return ok, np.stack(shapes, axis=1)

    def sample_paths(self, seeds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(paths (B, 7 + 4N), witness first shapes (B, N)) from per-episode generator seeds."""
        rngs = [np.random.default_rng(int(seed)) for seed in np.asarray(seeds).reshape(-1)]
        kinds = [self.paths[int(rng.integers(len(self.paths)))] for rng in rngs]
        paths = np.array([self._draw(rng, kind) for rng, kind in zip(rngs, kinds)]).reshape(len(rngs), -1)
        feasible, first = self.witness(paths)
        for _ in range(REDRAWS):
            redo = np.flatnonzero(~feasible)
            if not len(redo):
                break
            paths[redo] = [self._draw(rngs[i], kinds[i]) for i in redo]
            feasible[redo], first[redo] = self.witness(paths[redo])
        for i in np.flatnonzero(~feasible):  # a curve is feasible by construction
            paths[i] = self._draw(rngs[i], "curve")
            first[i] = self.curve_shape(paths[i], 0.0)
        return paths, first

    # -- the episode -----------------------------------------------------
    def episode(self, start_unit, goal_unit):
        """The path from the goal draw (its generator's seed); the start shape near the path's
        first witness shape (each curvature moved by up to `START_SPREAD`, by the start draws)."""
        start_unit, goal_unit = np.asarray(start_unit), np.asarray(goal_unit)
        paths, first = self._paths(goal_unit)
        spread = START_SPREAD * (2.0 * start_unit - 1.0)
        return np.clip(first + spread, self.spec.kappa_min, self.spec.kappa_max), paths

    def goals_from_unit(self, unit):
        return self._paths(np.asarray(unit))[0]

    def _paths(self, unit: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        paths, first = self.sample_paths(noise_seed(unit[..., 0]).reshape(-1))
        batch = unit.shape[:-1]
        return paths.reshape(batch + (self.goal_size,)), first.reshape(batch + (self.spec.n_sections,))

    def goals_from_option(self, name, values):
        """``goal``: path rows, checked well-formed and feasible (their witness walk)."""
        paths = np.asarray(values, dtype=np.float64)
        if not np.isfinite(paths).all():
            raise ValueError("path rows must be finite")
        bad = ~np.isin(paths[:, 0], (0, 1, 2))
        for row in paths[bad]:
            raise ValueError(f"path kind must be 0 (circle), 1 (figure8) or 2 (curve), got {row[0]!r}")
        feasible, _ = self.witness(paths)
        for i in np.flatnonzero(~feasible):
            raise ValueError(f"path {i} is not feasible: no curvatures within the limits follow it within "
                             f"{RATE_MARGIN:.0%} of the rate limit for {self.horizon} steps")
        return paths

    def protocol_options(self, goal_unit, goals):
        """The protocol's paths, given whole (they are checked again: the witness walk)."""
        return {"goal": goals}

    # -- per step --------------------------------------------------------
    @property
    def observation_size(self) -> int:
        return self.point.observation_size + 2

    def observation_bounds(self, tip_noise: float = 0.0):
        low, high = self.point.observation_bounds(tip_noise)
        # |dp/dt| <= sum_k |d p / d kappa_k| |kappa_k'| <= L^2 * rate limit, in units of top speed.
        bound = self.spec.total_length ** 2 * self.spec.kappa_rate_max / self.top_speed
        return np.concatenate([low, np.full(2, -bound)]), np.concatenate([high, np.full(2, bound)])

    def servo(self, observation):
        """`ReachTask.servo` toward where the target will be after this step (the observation's
        coming displacement added to the error: a feed-forward)."""
        kappa, error, jac = self.point.servo(observation)
        return kappa, error + self.observed_motion(observation), jac

    def observed_motion(self, observation):
        """The target's displacement over the coming step (m): the observation's last two numbers."""
        k = self.point.observation_size
        return np.asarray(observation, dtype=np.float64)[..., k:k + 2] * (self.top_speed * self.spec.dt)

    def readout(self, tip, goal, kappa, kappa_cmd, sensed=None, *, angle=None, elapsed=None):
        """`Task.readout` with the target at ``elapsed`` steps as the point to reach."""
        goal = np.asarray(goal)
        time = np.asarray(elapsed, dtype=np.float64) * self.spec.dt
        target = self.target(goal, time)
        ahead = self.target(goal, time + self.spec.dt)
        obs, reward, info = self.point.readout(tip, target, kappa, kappa_cmd, sensed)
        velocity = ((ahead - target) / (self.top_speed * self.spec.dt)).astype(np.float32)
        obs = np.concatenate([obs, velocity], axis=-1)
        info.update(goal=goal.copy(order="K"), target=info["goal"])
        return obs, reward, info

    def target_point(self, goal, elapsed):
        return self.target(goal, np.asarray(elapsed, dtype=np.float64) * self.spec.dt)

    def path_points(self, goal, steps):
        return self.target(np.asarray(goal)[None], np.arange(steps + 1) * self.spec.dt)

    def summary_extras(self, record, failures):
        warmup = min(WARMUP_STEPS, record["distance"].shape[1] - 2)  # (episodes shorter than the warm-up)
        distance = record["distance"][:, 1 + warmup:] * 1000
        within = {f"{t * 1000:g} mm": float((distance < t * 1000).mean())
                  for t in sorted({self.tolerance, 0.01, 0.005, 0.002, 0.001}, reverse=True)}
        return {"warmup_steps": warmup, "tracking_within": within,
                "tracking_error_mm": {"mean": float(distance.mean()), "median": float(np.median(distance)),
                                      "p95": float(np.percentile(distance, 95)),
                                      "episode_mean_p95": float(np.percentile(distance.mean(axis=1), 95))}}

    def to_kwargs(self):
        return {**super().to_kwargs(), "paths": list(self.paths), "horizon": self.horizon}
