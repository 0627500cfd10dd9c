"""Which goals can the physical robot reach at all?  A static search on MuJoCo.

Goals are tips of random curvatures on the kinematic model.  A loaded or
open-loop physical robot does not take the commanded shape, so some goals
might be out of its reach, and then no controller could succeed there: the
gap would measure reach, not control.  `physical_reach` answers, for each
goal, whether some curvature command within the limits puts the *settled*
tip of the MuJoCo model within ``within`` of it:

* the physics is the rung's, made static: tendon friction and actuator lag
  off (every frictionless equilibrium is an equilibrium with friction too,
  so this is a lower bound on what the rung can reach) and no time limit; on
  a tendon robot (`continuum_mj.robots`) its description's, the tendons' play
  off (the same argument: a tendon with no play holds the servo's displacement,
  one of those the play allows);
* from the goal's kinematic witness (the curvatures it was sampled from),
  each iteration commands the curvatures, lets all robots settle together
  (`MujocoBatch`, one `mujoco.rollout` call per control period), and takes a
  damped least-squares step on the tip error with a Broyden estimate of the
  physical Jacobian (starting from the closed-form kinematic one), projected
  onto the curvature limits (curvatures at a limit that the step would push
  out are frozen for that step).  The planar robot and the spatial one alike
  (2 or 3 tip coordinates, N or 2N curvatures); a pose goal (x, y, theta) is searched
  as (x, y, L theta), L the robot's length, so ``within`` bounds the position's and the
  angle's errors together (1 mm is 0.19 degrees on the 0.3 m robot).

Each task says what it looks for in its protocol's episodes (`Task.static_goals`): the
reach tasks' and the pose's goals from their witness shapes, the obstacle task's goal points
with the obstacles left out (an upper bound), and nothing for tracking (a moving target has
no goal to hold).

The verdict is a measurement of the model, reported beside success on every
rung (`continuum_mj.reports.gap`); it never changes which episodes are run.
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

from continuum_mj import kinematics
from continuum_mj.backends.batched import MujocoBatch
from continuum_mj.robots.backend import tendon_backend
from continuum_mj.robots.description import RobotDescription
from continuum_mj.spec import RobotSpec

REACH_WITHIN = 1e-3  # m: a tenth of the success tolerance
SETTLE_PERIODS = 10  # control periods (1 s) of settling per iteration
FINAL_SETTLE_PERIODS = 30
MAX_ITERATIONS = 25
MAX_STEP = 4.0  # 1/m: largest change of a section's command per iteration


@dataclasses.dataclass(frozen=True)
class ReachResult:
    reachable: np.ndarray   # (G,) bool
    residual: np.ndarray    # (G,) m, settled tip to goal
    kappa: np.ndarray       # (G, N) the commands found

    @property
    def fraction(self) -> float:
        return float(self.reachable.mean()) if len(self.reachable) else float("nan")


def static_config(physics):
    """The rung's physics for the static search: a chain's `MujocoConfig` with friction and lag off,
    no settling at reset and no obstacle bodies (the search places none: parked, they still
    switch the links' contacts on, and the frictionless `default` chain then does not hold still
    at a constant command: a tip moved 4 mm between 1 and 3 s of settling), or a tendon robot's
    `RobotDescription` with no play."""
    if isinstance(physics, RobotDescription):
        return physics.replace(tendon_play=None)
    return physics.replace(tendon_friction=0.0, actuator_lag=0.0, settle_time=0.0, obstacles=0)


def physical_reach(robot: RobotSpec, physics, goals: np.ndarray, witnesses: np.ndarray, *,
                   within: float = REACH_WITHIN, threads: int | None = None) -> ReachResult:
    """The static search described in the module docstring, for all goals at once: tip points
    (G, dims) or, on the planar robot, poses (G, 3: x, y, theta); ``physics`` a chain's
    `MujocoConfig` or a tendon robot's `RobotDescription` (its rung's)."""
    goals = np.asarray(goals, dtype=np.float64)
    width = goals.shape[-1] if goals.ndim == 2 else robot.dims
    if width not in (robot.dims, robot.dims + (not robot.spatial)):
        raise ValueError(f"static-search goals must have {robot.dims} numbers (the tip)"
                         + ("" if robot.spatial else " or 3 (x, y, theta)") + f" per row, got shape {goals.shape}")
    goals = goals.reshape(-1, width)
    kappa = np.asarray(witnesses, dtype=np.float64).reshape(len(goals), robot.n_curvatures).copy()
    if len(goals) == 0:
        return ReachResult(np.zeros(0, bool), np.zeros(0), kappa)
    return _search(robot, static_config(physics), goals, kappa, within, threads)


def _batch(robot: RobotSpec, physics, size: int, threads: int | None):
    if isinstance(physics, RobotDescription):
        return tendon_backend(physics, "nominal", spec=robot, batch=size, threads=threads)  # (nominal: as given)
    return MujocoBatch(robot, size, physics, threads=threads)


def _search(robot, physics, goals, kappa, within, threads) -> ReachResult:
    lengths = robot.lengths_array
    low, high = robot.kappa_min, robot.kappa_max
    pose = goals.shape[1] > robot.dims           # (x, y, theta): the angle counted as L theta, as the IK counts it
    if pose:
        goals = goals * np.r_[1.0, 1.0, robot.total_length]
    batch = _batch(robot, physics, len(goals), threads)
    try:
        batch.reset(np.arange(len(goals)), kappa)
        zero = np.zeros_like(kappa)

        def settle(periods: int) -> np.ndarray:
            for _ in range(periods):
                batch.step(zero)
            if pose:
                return np.concatenate([batch.tip_position, robot.total_length * batch.tip_angle[:, None]], axis=1)
            return batch.tip_position

        tip = settle(SETTLE_PERIODS)
        jac = kinematics.model_of(robot).goal_jacobian(kappa, lengths, goals.shape[1])   # (G, D, N)
        active = np.ones(len(goals), dtype=bool)
        for _ in range(MAX_ITERATIONS):
            error = goals - tip
            active &= np.linalg.norm(error, axis=1) >= 0.5 * within
            if not active.any():
                break
            step = _box_step(jac, error, kappa, low, high)
            step[~active] = 0.0
            new = np.clip(kappa + step, low, high)
            batch.hold(new)
            new_tip = settle(SETTLE_PERIODS)
            moved = new - kappa
            norm2 = np.einsum("gi,gi->g", moved, moved)
            ok = norm2 > 1e-18
            # Broyden's update: the Jacobian estimate now maps this step onto the tip's move.
            surprise = (new_tip - tip) - np.einsum("gij,gj->gi", jac, moved)
            jac[ok] += surprise[ok, :, None] * moved[ok, None, :] / norm2[ok, None, None]
            kappa, tip = new, new_tip
        tip = settle(FINAL_SETTLE_PERIODS)  # the verdict on a robot at rest
        residual = np.linalg.norm(goals - tip, axis=1)
        failed = batch.failed
    finally:
        batch.close()
    return ReachResult(reachable=(residual < within) & ~failed, residual=residual, kappa=kappa)


def _box_step(jac: np.ndarray, error: np.ndarray, kappa: np.ndarray, low: float, high: float,
              damping: float = 1e-3) -> np.ndarray:
    """Least-norm curvature step with J step = error, damped, with blocked sections frozen."""
    free = np.ones(kappa.shape, dtype=bool)
    step = np.zeros_like(kappa)
    for _ in range(2):  # solve, freeze the sections the step pushes through a limit, solve again
        j = jac * free[:, None, :]
        jjt = j @ np.swapaxes(j, 1, 2) + damping**2 * np.eye(jac.shape[1])
        step = np.einsum("gji,gj->gi", j, np.linalg.solve(jjt, error[..., None])[..., 0])
        blocked = ((kappa <= low) & (step < 0)) | ((kappa >= high) & (step > 0))
        if not (blocked & free).any():
            break
        free &= ~blocked
    biggest = np.abs(step).max(axis=1, keepdims=True)
    return step * np.minimum(1.0, MAX_STEP / np.maximum(biggest, 1e-300))


@functools.lru_cache(maxsize=32)
def _cached(robot: RobotSpec, physics, goals: bytes, width: int, witnesses: bytes, within: float) -> ReachResult:
    g = np.frombuffer(goals).reshape(-1, width)
    w = np.frombuffer(witnesses).reshape(len(g), robot.n_curvatures)
    return _search(robot, physics, g, w.copy(), within, None)


def protocol_reach(task, physics, protocol, within: float = REACH_WITHIN) -> ReachResult | None:
    """`physical_reach` for the episodes of an evaluation protocol on ``task`` (a `Task`: what
    it looks for, `Task.static_goals`; None for a task with nothing to hold), cached per static
    physics (rungs that differ only in friction, lag or sensing share one search)."""
    _, goals, options = protocol.draw(task)
    found = task.static_goals(goals, options)
    if found is None:
        return None
    targets, witnesses = (np.ascontiguousarray(a, dtype=np.float64) for a in found)
    return _cached(task.spec, static_config(physics), targets.tobytes(), targets.shape[1], witnesses.tobytes(),
                   within)
