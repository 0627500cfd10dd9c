"""Classical controllers on the same protocol as the learned policies, and a time-optimal oracle.

Each reads the env's default observation (the task's `servo`: the error and its Jacobian, or
`ReachTask.decode`: tip, goal, curvatures) and has SB3's ``predict``, so `evaluate_policy`, the gap report and the leaderboard run it like a
trained policy; `BASELINES` names them.

* ``jacobian`` (`JacobianController`): resolved rate.  The curvature rate that moves the tip
  straight at the goal (damped least squares on the closed-form Jacobian), scaled to the rate
  limit.  On every task: toward the goal pose with the square 3 x 3 pose Jacobian (pose), toward
  where the target will be after the step (tracking).  Greedy: it does not use the robot's redundancy and stalls where a curvature limit
  blocks the straight path.
* ``dls_nullspace`` (`NullspaceController`): the same task step with sections that sit on a
  limit and push outward clamped (taken out of the Jacobian, an active set), plus motion in
  the Jacobian's null space toward the middle of the curvature range: the redundancy (N = 3
  curvatures for a 2-D tip) spent on staying away from the limits that stall the greedy one.
* ``oracle`` (`OracleController`): at an episode's first step, the inverse-kinematics solution
  nearest to the start in the max norm (`nearest_solution`), then the straight line to it in
  curvature space at the rate limit.  Each section's curvature moves at most ``rate · dt`` per
  step, so no controller reaches an exact solution in fewer steps: "steps to reach ÷ the
  oracle's" says how far a policy is from time-optimal (up to the tolerance's slack: a
  controller may stop 1 cm short of the exact solution; ``within`` > 0 plans to the tolerance
  instead).  It plans on the constant-curvature model and then follows the plan on the measured
  curvatures without looking at the tip, so on the MuJoCo rungs it is a planner that ignores
  the physics, not an oracle.
* ``hysteresis`` (`HysteresisController`): the friction band's compensator, designed for the
  `realistic` rung's robot: the shape estimated from the commands, a tip-fed bias, plans inside
  what the band leaves reachable; on every task (a pose, a moving target, routes around
  obstacles: `continuum_mj.control.routes`) and on the spatial robot.
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
from gymnasium import spaces
from scipy.optimize import minimize

from continuum_mj import kinematics
from continuum_mj.backends import gravity
from continuum_mj.backends.friction_band import (
    MOVING,
    PlayObserver,
    hold_action,
    play_step,
    reachable_box,
)
from continuum_mj.backends.mujoco_model import config_from
from continuum_mj.backends.randomization import Randomization
from continuum_mj.control.routes import RouteFollower, choose_route
from continuum_mj.defaults import TOLERANCE
from continuum_mj.ladder import REALISTIC_PLANT
from continuum_mj.spec import RobotSpec
from continuum_mj.tasks import Task, reach_task
from continuum_mj.validation import check_field

SAME_GOAL = 1e-6        # m (rad): a goal this close to where it was (or was going) is the same episode's
FOLLOW_DAMPING = 1e-6   # (m/(1/m))²: the tracking step's damping, least norm in the redundancy
ROUTE_MARGINS = (0.012, 0.006, 0.0)  # m: the robot fattened by these for routes among obstacles, in turn


class _Controller:
    """Reads the default observation of ``task`` (default: reach, in 3-D on the spatial robot);
    turns a curvature change per step into an action."""

    def __init__(self, robot: RobotSpec | None = None, task: Task | None = None):
        self.robot = robot or (task.spec if task is not None else RobotSpec())
        # decodes the env's default observation
        self._task = task or reach_task(self.robot)
        n = self.robot.n_curvatures
        self.observation_space = spaces.Box(-np.inf, np.inf, (self._task.observation_size,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (n,), np.float32)
        self._goals: np.ndarray | None = None

    def _new_episodes(self, goal: np.ndarray, motion: np.ndarray | None = None, episode_start=None) -> np.ndarray:
        """(B,) bool: the sub-envs starting an episode: those ``episode_start`` (B,) says start (SB3's
        ``predict`` argument; the protocol passes it), and those whose goal (B, d) is not where the
        previous call's was going to be: the same goal, or on a task whose target moves, the
        previous target plus its ``motion`` (B, d) over that step (within `SAME_GOAL`); all of
        them at the first call or a new batch size.  (The goal alone cannot tell: a protocol run
        again, on another model, starts every slot with the goal it ended on.)"""
        if self._goals is None or self._goals.shape != goal.shape:
            new = np.ones(len(goal), dtype=bool)
        else:
            new = np.any(np.abs(self._goals - goal) > SAME_GOAL, axis=-1)
        if episode_start is not None:
            new |= np.broadcast_to(np.asarray(episode_start, dtype=bool), new.shape)
        self._goals = goal.copy() if motion is None else goal + motion
        return new

    def _action(self, delta_kappa: np.ndarray) -> np.ndarray:
        """The action that changes the curvatures by ``delta_kappa`` this step, or in that
        direction at the rate limit (the largest section's rate at ±1)."""
        rate = delta_kappa / (self.robot.dt * self.robot.kappa_rate_max)
        largest = np.max(np.abs(rate), axis=-1, keepdims=True)
        return (rate / np.maximum(1.0, largest)).astype(np.float32)


def _task_step(jac: np.ndarray, error: np.ndarray, damping: float) -> np.ndarray:
    """Damped least squares J^T (J J^T + λ I)^-1 e, batched."""
    jt = np.swapaxes(jac, -1, -2)
    jjt = jac @ jt + damping * np.eye(jac.shape[-2])
    return (jt @ np.linalg.solve(jjt, error[..., None]))[..., 0]


def _bounded_step(jac: np.ndarray, error: np.ndarray, lo: np.ndarray, hi: np.ndarray, damping: float) -> np.ndarray:
    """argmin |J x - e|² + λ |x|² over lo ≤ x ≤ hi (lo ≤ 0 ≤ hi), batched (B, E, N): a convex
    quadratic, so its minimum is the best of the candidates where each x_i is at lo_i, at hi_i or
    free (the free ones solved exactly); all 3^N tried at once (N = 3 curvatures: 27)."""
    count, n = jac.shape[0], jac.shape[-1]
    jt = np.swapaxes(jac, -1, -2)
    gram, pull = jt @ jac + damping * np.eye(n), (jt @ error[..., None])[..., 0]
    best, best_cost = np.zeros((count, n)), np.full(count, np.inf)
    for pattern in itertools.product((0, 1, 2), repeat=n):
        free = np.array(pattern) == 1
        fixed = np.where(np.array(pattern) == 0, lo, np.where(np.array(pattern) == 2, hi, 0.0))
        system = np.where(np.outer(free, free), gram, np.diag(~free))          # the free block, 1 elsewhere
        rhs = np.where(free, pull - (gram @ fixed[..., None])[..., 0], 0.0)
        x = fixed + np.where(free, np.linalg.solve(system, rhs[..., None])[..., 0], 0.0)
        miss = (jac @ x[..., None])[..., 0] - error
        cost = np.sum(miss ** 2, axis=-1) + damping * np.sum(x ** 2, axis=-1)
        better = np.all((x >= lo - 1e-12) & (x <= hi + 1e-12), axis=-1) & (cost < best_cost)
        best[better], best_cost[better] = x[better], cost[better]
    return best


class JacobianController(_Controller):
    """Resolved rate toward the goal (see the module docstring); ``gain`` 1 asks for the whole
    error in one step, which the rate limit then scales down."""

    def __init__(self, robot: RobotSpec | None = None, damping: float = 1e-6, gain: float = 1.0,
                 task: Task | None = None):
        super().__init__(robot, task)
        self.damping, self.gain = damping, gain

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        _, error, jac = self._task.servo(observation)                                # jac (..., E, N)
        return self._action(self.gain * _task_step(jac, error, self.damping)), state


class NullspaceController(_Controller):
    """Damped least squares with clamped limits and null-space motion toward mid-range.

    Per step: sections on a limit whose task step pushes outward are held (their Jacobian
    columns zeroed, the task step solved again without them); then the null-space term
    ``-centering · (I - J⁺J)(κ - κ_mid)`` is added, which moves the curvatures toward the middle
    of their range without moving the tip (to first order).  ``centering`` is the fraction of
    the distance to mid-range asked for per step.
    """

    def __init__(self, robot: RobotSpec | None = None, damping: float = 1e-6, gain: float = 1.0,
                 centering: float = 0.1, task: Task | None = None):
        super().__init__(robot, task)
        self.damping, self.gain, self.centering = damping, gain, centering

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        robot = self.robot
        kappa, error, jac = self._task.servo(observation)
        step = _task_step(jac, error, self.damping)
        held = (((kappa <= robot.kappa_min + 1e-9) & (step < 0)) | ((kappa >= robot.kappa_max - 1e-9) & (step > 0)))
        jac = jac * ~held[..., None, :]
        step = np.where(held, 0.0, _task_step(jac, error, self.damping))
        pinv = np.swapaxes(jac, -1, -2) @ np.linalg.inv(jac @ np.swapaxes(jac, -1, -2)
                                                        + 1e-12 * np.eye(jac.shape[-2]))
        null = np.eye(robot.n_curvatures) - pinv @ jac                                  # (..., N, N)
        middle = 0.5 * (robot.kappa_min + robot.kappa_max)
        centre = -self.centering * (null @ (kappa - middle)[..., None])[..., 0]
        return self._action(self.gain * step + np.where(held, 0.0, centre)), state


def nearest_solution(kappa0: np.ndarray, goal: np.ndarray, robot: RobotSpec, within: float = 0.0,
                     starts: int = 32, seed: int = 0, bounds: tuple[np.ndarray, np.ndarray] | None = None
                     ) -> np.ndarray:
    """For each (start curvatures (N,), goal (2,) or (3,) on the spatial robot) pair of a batch (B, ...): the curvatures within
    the limits whose tip is the goal (``within`` = 0) or within ``within`` metres of it, nearest
    to the start in the max norm.  A planar goal of three numbers is a pose (x, y, theta), its
    angle counted as L theta metres (`kinematics.planar.goal_error`): a 3-section robot has
    isolated solutions for it, so "nearest" picks among them.

    Candidates: `kinematics.refine` from the start itself and ``starts`` seeded points of the
    box (the exact solutions of a 3-section planar robot form curves); the nearest converged
    one is then polished by SLSQP on (κ, t): minimise t subject to |κ_i - κ0_i| ≤ t and
    FK(κ) = goal (or |FK(κ) - goal| ≤ within).  Goals outside the task space get their
    least-squares curvatures.  ``bounds`` (lo, hi), each (N,) or one box per pair (B, N),
    narrows the box per curvature (the starts must lie inside it).  Every pair is solved on
    its own: a batch gives each pair the plan it would get alone (the seeded points are the
    same fractions of each pair's box), only at once."""
    kappa0 = np.atleast_2d(np.asarray(kappa0, dtype=np.float64))
    goal = np.atleast_2d(np.asarray(goal, dtype=np.float64))
    lengths, model, n = robot.lengths_array, kinematics.model_of(robot), robot.n_curvatures
    lo, hi = (robot.kappa_min, robot.kappa_max) if bounds is None else bounds
    lo, hi = (np.broadcast_to(np.asarray(b, np.float64), kappa0.shape)[:, None, :] for b in (lo, hi))  # (B, 1, N)
    fractions = np.random.default_rng(seed).random((starts, n))  # what rng.uniform(lo, hi) draws, per box
    points = np.concatenate([kappa0[:, None, :], lo + (hi - lo) * fractions], axis=1)
    found, cost = kinematics.refine(goal[:, None, :], points, lengths, lo, hi, model=model)
    distance = np.max(np.abs(found - kappa0[:, None, :]), axis=-1)
    converged = cost < 1e-12                                                      # within 1 µm
    distance = np.where(converged, distance, np.inf)
    best = np.where(converged.any(axis=1), np.argmin(distance, axis=1), np.argmin(cost, axis=1))
    plans = found[np.arange(len(found)), best]
    dims = goal.shape[-1]

    def error(x, g):  # goal - tip (a pose's angle as L theta)
        return model.goal_error(g, x[:n], lengths)

    def tip_jacobian(x):  # d(tip)/d(kappa) of error's components: -d(error)/d(kappa)
        return model.goal_jacobian(x[:n], lengths, dims)

    for i in np.flatnonzero(converged.any(axis=1)):
        start, target, low, high = kappa0[i], goal[i], lo[i, 0], hi[i, 0]
        x0 = np.append(plans[i], np.max(np.abs(plans[i] - start)))
        if within > 0:
            reach = {"type": "ineq", "fun": lambda x, g=target: np.array([within ** 2 - np.sum(error(x, g) ** 2)]),
                     "jac": lambda x, g=target: np.hstack([2 * error(x, g) @ tip_jacobian(x), [0.0]])[None]}
        else:
            reach = {"type": "eq", "fun": lambda x, g=target: -error(x, g),
                     "jac": lambda x: np.hstack([tip_jacobian(x), np.zeros((dims, 1))])}
        constraints = [
            reach,
            {"type": "ineq", "fun": lambda x, s=start: np.concatenate([x[n] - (x[:n] - s), x[n] + (x[:n] - s)]),
             "jac": lambda x: np.vstack([np.hstack([-np.eye(n), np.ones((n, 1))]),
                                         np.hstack([np.eye(n), np.ones((n, 1))])])}]
        result = minimize(lambda x: x[n], x0, jac=lambda x: np.eye(n + 1)[n], method="SLSQP",
                          bounds=[*zip(low, high), (0.0, None)], constraints=constraints,
                          options={"maxiter": 100, "ftol": 1e-12})
        kappa = np.clip(result.x[:n], low, high)
        residual = np.linalg.norm(model.goal_error(target, kappa, lengths))
        if residual < within + 1e-6 and np.max(np.abs(kappa - start)) < x0[n]:
            plans[i] = kappa
    return plans


class OracleController(_Controller):
    """The time-optimal straight line in curvature space (see the module docstring).

    ``within`` 0 (the default): to the nearest exact inverse-kinematics solution.  ``within`` δ'
    > 0: to the nearest curvatures whose tip is within δ' of the goal; with δ' just inside the
    success tolerance (`ORACLE_MARGIN`) its steps to first reach are the fewest any controller
    can take to get inside the tolerance, the reference of the leaderboard's "steps ÷ oracle".
    A plan is made for a sub-env whenever its goal differs from the one it had at the previous
    call (a new episode in that slot of the batch), from the curvatures it shows then."""

    def __init__(self, robot: RobotSpec | None = None, within: float = 0.0, starts: int = 32, seed: int = 0,
                 task: Task | None = None):
        super().__init__(robot, task)
        length = self.robot.total_length
        if not (isinstance(within, (int, float)) and 0 <= within < length):
            raise ValueError(f"OracleController.within must be a distance in [0, {length:g}) m, got {within!r}")
        self.within, self.starts, self.seed = float(within), starts, seed
        self._plans: np.ndarray | None = None

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        readouts = self._task.point.decode(observation)  # (the reach layout leads every point task's)
        goal, kappa = np.atleast_2d(readouts["goal"]), np.atleast_2d(readouts["kappa"])
        new = self._new_episodes(goal, episode_start=episode_start)
        if self._plans is None or self._plans.shape != kappa.shape:
            self._plans = np.zeros_like(kappa)
        if new.any():
            self._plans[new] = nearest_solution(kappa[new], goal[new], self.robot, self.within, self.starts,
                                                self.seed)
        action = self._action(self._plans - kappa)
        return (action if np.ndim(readouts["goal"]) > 1 else action[0]), state


class HysteresisController(_Controller):
    """Hysteresis compensation: the oracle's plan for a robot with tendon friction, closed on the tip.

    Planar or spatial, a point or (the pose task) a tip pose: every curvature (a section's, or on
    the spatial robot each of its two bending axes') has its band, its lag and its reachable
    box; the bias step is the damped least-squares step of the tip's position error through the
    2 x N or 3 x 2N Jacobian (the tip angle is not sensed: a pose's angle is planned, not fed back).

    Designed for the robot a ``plant`` describes: a ``randomize:`` block
    (`continuum_mj.backends.randomization`), each effect at the middle of its range; by default the
    `realistic` rung's (`ladder.REALISTIC_PLANT`: a 3 1/m half-band, a 0.1 s lag, the tip one
    step late, curvatures known only as commanded; `realistic_plant` adds the rung's weight, the
    `hysteresis_gravity` baseline).  A plant with weight (``weight``, ``payload``) moves every
    section's band by gravity's sag of the shape (`continuum_mj.backends.gravity`: the estimate,
    the box, the drive's edge, the routes' legs).  It knows that robot's model, as
    an engineer who identified it would, and nothing of the episode's.  Per step:

    1. the shape: the measured curvatures, or on a robot that knows only its commands
       (``commanded_curvature`` ≥ 0.5) the play operator run on them
       (`friction_band.PlayObserver`);
    2. a curvature bias δ, what the model leaves out (gravity's and a payload's bending, a
       band that is not quite the model's), from the tip: the sensed tip against the tip of
       the shape estimate of ``latency`` steps before plus δ, a damped least-squares step of
       ``bias_gain`` times the difference every step (δ = 0 at an episode's start);
    3. the plan: at an episode's start the curvatures nearest the estimate in the max norm
       (`nearest_solution`, the oracle's time-optimal line) whose tip is the goal, inside what
       the band leaves reachable (`friction_band.reachable_box`, moved by δ); then every
       ``replan_every`` steps while the sensed tip is farther than ``replan_at`` (m; default
       0.3 of the task's tolerance) from the goal, again from the estimate, first in the box
       where every section keeps its direction (a reversal costs the band's width of dead
       time), else in the whole box;
    4. the drive: `friction_band.hold_action` toward the plan less δ.

    Two tasks change steps 3 and 4 (`_drive_to_plan`, `_follow`):

    * among obstacles (a task whose observation shows them, `Task.observed_obstacles`) the plan
      at an episode's start is a route around them (`routes.choose_route`: straight or through
      one via, collision-free on the robot fattened by `ROUTE_MARGINS`, the quickest counted
      with the band's preloads), driven first so that the shape stays on each straight leg
      (`routes.RouteFollower`, its commands shifted by δ's change); then steps 3 and 4 as
      above, a replan taken only where its segment is free;
    * a moving target (`Task.observed_motion`: tracking) has no plan: every step the shape
      step toward where the target will be, within what the band lets each section move this
      step, and the sections that stay preloaded toward where they are wanted next.

    On the kinematic plant pinned to its ``plant`` (no noise) the estimate is the true shape
    and δ stays 0, so it reaches every goal the band leaves reachable in time (tested); on
    the frictionless models the bias absorbs the band it expects and does not find.
    """

    def __init__(self, robot: RobotSpec | None = None, plant=None, bias_gain: float = 0.3,
                 replan_every: int = 10, replan_at: float | None = None, starts: int = 32, task: Task | None = None):
        super().__init__(robot, task)
        plant = Randomization.from_fields(REALISTIC_PLANT if plant is None else plant) or Randomization()
        mid = {name: 0.5 * (r[0] + r[1]) for name in ("actuator_lag", "rate_gain", "kappa_offset", "backlash",
                                                       "length_error", "latency", "weight", "payload")
               for r in [getattr(plant, name)] if r is not None}
        self.band, self.offset = mid.get("backlash", 0.0), mid.get("kappa_offset", 0.0)
        self.gain, self.latency = mid.get("rate_gain", 1.0), int(round(mid.get("latency", 0)))
        self.commanded = plant.commanded_curvature >= 0.5
        self.robot = dataclasses.replace(self.robot, lengths=tuple(self.robot.lengths_array
                                                                   * (1.0 + mid.get("length_error", 0.0))))
        self.bias_gain = check_field("HysteresisController", "bias_gain", bias_gain, ("float", 0.0, True, 1.0, ""))
        self.replan_every = check_field("HysteresisController", "replan_every", replan_every,
                                        ("int", 1, True, None, "control steps"))
        tolerance = getattr(self._task, "tolerance", TOLERANCE)
        self.replan_at = check_field("HysteresisController", "replan_at",
                                     0.3 * tolerance if replan_at is None else replan_at, ("float", 0.0, True, None, "m"))
        self.starts = starts
        load = {name: mid.get(name, 0.0) for name in ("weight", "payload")}
        lengths = self.robot.lengths_array
        self._sag = (lambda shape: gravity.sag(shape, lengths, **load)) if plant.weighs else None
        self._observer = PlayObserver(self.robot, self.band, mid.get("actuator_lag", 0.0), self.offset, self._sag)
        self._model = kinematics.model_of(self.robot)
        self._state: dict[str, np.ndarray] = {}
        self._rate = self.gain * self.robot.kappa_rate_max * self.robot.dt  # the command's largest step (1/m)
        self._routes = RouteFollower(self.robot, self.band, self.offset, self._rate, self._sag)
        self._fattened = None  # the obstacle task on robots fattened by ROUTE_MARGINS, at the first route

    def _sag_of(self, shape: np.ndarray) -> np.ndarray:
        """Gravity's sag of the (B, N) shapes on the robot this controller is designed for (zeros
        where it has no weight)."""
        return np.zeros_like(shape) if self._sag is None else self._sag(shape)

    def _plan(self, rows: np.ndarray, goals: np.ndarray, keep_direction: bool, centres: np.ndarray | None = None
              ) -> None:
        """New plans for the robots ``rows``, all at once: with ``keep_direction`` first in the
        box where every section keeps its direction, and for those whose goal is not in it,
        in the whole box the band leaves reachable.  With obstacles (``centres``), a robot keeps
        its plan where the straight segment to the new one is not free."""
        st, robot = self._state, self.robot
        start = st["shape"][rows] + st["bias"][rows]
        lo, hi = reachable_box(st["shape"][rows], self.band, robot, st["sag"][rows])
        lo, hi = lo + st["bias"][rows], hi + st["bias"][rows]
        boxes = [(lo, hi)]
        if keep_direction:
            side = st["side"][rows]
            boxes.insert(0, (np.where(side > 0, start, lo), np.where(side < 0, start, hi)))
        plans, todo = np.empty_like(start), np.ones(len(rows), bool)
        for k, (low, high) in enumerate(boxes):
            plans[todo] = nearest_solution(start[todo], goals[todo], robot, starts=self.starts,
                                           bounds=(low[todo], high[todo]))
            if k < len(boxes) - 1:  # those that reach their goal in this box keep its plan
                miss = self._model.goal_error(goals[todo], plans[todo], robot.lengths_array)
                reached = np.linalg.norm(miss, axis=-1) < 1e-6
                todo[np.flatnonzero(todo)[reached]] = False
                if not todo.any():
                    break
        if centres is not None:
            free = self._fattened[-1].segment_free(start, plans, centres)
            plans = np.where(free[:, None], plans, st["plan"][rows])
        st["plan"][rows] = plans

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        readouts = self._task.point.decode(observation)  # (the reach layout leads every point task's)
        kappa, tip = (np.atleast_2d(readouts[key]) for key in ("kappa", "tip"))
        goal = np.atleast_2d(self._task.observed_goal(observation))  # (a pose's with its angle)
        motion = self._task.observed_motion(observation)             # (a moving target's next step)
        motion = None if motion is None else np.atleast_2d(motion)
        new, st, robot = self._new_episodes(goal, motion, episode_start), self._state, self.robot
        if st.get("plan") is None or st["plan"].shape != kappa.shape:
            st.update(plan=kappa.copy(), side=np.zeros_like(kappa), bias=np.zeros_like(kappa),
                      age=np.zeros(len(kappa), int), past=[kappa.copy()] * (self.latency + 1))
        shape = self._observer.update(kappa, new) if self.commanded else kappa
        st["shape"], st["sag"] = shape, self._sag_of(shape)
        st["past"] = [np.where(new[:, None], shape, past) for past in st["past"][1:]] + [shape.copy()]
        seen = st["past"][0] + st["bias"]            # what the sensed tip shows: the shape `latency` steps ago
        jac = self._model.jacobian(seen, robot.lengths_array)
        residual = tip - self._model.tip(seen, robot.lengths_array)
        step = _task_step(jac, residual, 1e-4)
        st["bias"] = np.where(new[:, None], 0.0, st["bias"] + self.bias_gain * step)
        if motion is not None:
            action = self._follow(kappa, goal + motion)
        else:
            action = self._drive_to_plan(kappa, tip, goal, new, self._task.observed_obstacles(observation))
        action = action.astype(np.float32)
        return (action if np.ndim(readouts["goal"]) > 1 else action[0]), state

    def _drive_to_plan(self, kappa: np.ndarray, tip: np.ndarray, goal: np.ndarray, new: np.ndarray,
                       centres: np.ndarray | None) -> np.ndarray:
        """Steps 3 and 4 for a goal that stands still: plan (at an episode's start, and again while
        the tip is not there), then hold the plan.  Among obstacles (``centres`` (B, K, 2)) the plan
        at the start is a route (`routes.choose_route`) that `routes.RouteFollower` drives first; a
        replan is taken only where its straight segment is free."""
        st = self._state
        st["side"][new], st["age"] = 0.0, np.where(new, 0, st["age"] + 1)
        if new.any() and centres is None:
            self._plan(np.flatnonzero(new), goal[new], keep_direction=False)
        elif new.any():
            self._route(np.flatnonzero(new), goal[new], centres[new])
        routed = np.zeros(len(kappa), bool)                       # the robots driving a route
        if centres is not None:
            routed = np.array([route is not None for route in self._routes.routes])
        again = ~routed & (st["age"] > 0) & (st["age"] % self.replan_every == 0) & (
            np.linalg.norm(goal[:, :tip.shape[-1]] - tip, axis=-1) > self.replan_at)
        if again.any():
            self._plan(np.flatnonzero(again), goal[again], keep_direction=True,
                       centres=None if centres is None else centres[again])
        aim = st["plan"] - st["bias"]
        action, side = hold_action(aim, st["shape"], st["side"], self.band, kappa,
                                   self.robot, self.offset + self._sag_of(aim), self.gain)
        st["side"] = np.where(routed[:, None], st["side"], side)
        if routed.any():
            lagged = self._observer.lagged if self.commanded else st["shape"]
            moves, _ = self._routes.act(kappa, st["shape"], lagged, st["bias"])
            action = np.where(routed[:, None], moves, action)
            st["age"][routed] = 0                     # replanning counts from the route's end
        return action

    def _route(self, rows: np.ndarray, goals: np.ndarray, centres: np.ndarray) -> None:
        """Routes for the robots ``rows`` among their obstacles (`routes.choose_route`, on the robot
        fattened by each of `ROUTE_MARGINS`), from the shape estimate inside what the band leaves
        reachable.  The plan is the route's end, approached from its last leg's side."""
        st, robot = self._state, self.robot
        if self._fattened is None:
            self._fattened = [dataclasses.replace(self._task, robot_radius=self._task.robot_radius + margin)
                              for margin in ROUTE_MARGINS]
        routes = []
        boxes = zip(*reachable_box(st["shape"][rows], self.band, robot, st["sag"][rows]))
        for row, goal, obstacles, (lo, hi) in zip(rows, goals, centres, boxes):
            start = st["shape"][row]
            route = choose_route(start, goal[:2], obstacles, self._fattened, self.band, self._rate, lo, hi,
                                 self._task.horizon)
            last = route[-1] - route[-2]
            st["plan"][row], st["side"][row] = route[-1], np.where(np.abs(last) > MOVING, np.sign(last), 0.0)
            routes.append(route)
        self._routes.start(len(st["shape"]), rows, routes)

    def _follow(self, command: np.ndarray, ahead: np.ndarray) -> np.ndarray:
        """Steps 3 and 4 for a moving target (tracking): the action that brings the tip to
        ``ahead``, where the target will be after this step.

        The shape step is the bounded least-squares step toward it (`_bounded_step`) within what
        the band lets each curvature move this step: from the drive (the observer's lagged
        command) the play model says how far one step of the rate limit moves the shape up and
        down (nothing until the drive reaches the band's edge), and the reachable box caps it.
        The sections that move get the command that puts the drive at their band's edge past the
        new shape; a section that stays is preloaded: its drive crosses the band toward the side
        the frictionless step (the same step with only the rate limit) wants it to move to, so
        that the reversal it will need has begun.  On a robot whose curvatures are measured (no
        drive to model), the frictionless step itself."""
        st, robot, lengths = self._state, self.robot, self.robot.lengths_array
        shape, band = st["shape"], self.band
        now = shape + st["bias"]
        error, jac = ahead - self._model.tip(now, lengths), self._model.jacobian(now, lengths)
        rate = self._rate
        low, high = (edge - shape for edge in reachable_box(shape, band, robot, st["sag"]))
        free = _bounded_step(jac, error, np.minimum(np.maximum(-rate, low), 0.0),
                             np.maximum(np.minimum(rate, high), 0.0), FOLLOW_DAMPING)
        if not self.commanded:
            return np.clip(free / rate, -1.0, 1.0)
        lagged, alpha, (lo, hi) = self._observer.lagged, self._observer.alpha, (robot.kappa_min, robot.kappa_max)
        up, down = (play_step(np.clip(command + sign * rate + self.offset, lo, hi), lagged, shape, alpha, band, robot)[0]
                    for sign in (1.0, -1.0))                           # the drive after a full step up, down
        held = shape - st["sag"]                                      # the drive's centre that holds the shape
        reach_up, reach_down = up - (held + band), (held - band) - down
        step = _bounded_step(jac, error, np.minimum(np.maximum(-np.maximum(reach_down, 0.0), low), 0.0),
                             np.maximum(np.minimum(np.maximum(reach_up, 0.0), high), 0.0), FOLLOW_DAMPING)
        moving, wanted = np.abs(step) > MOVING, np.where(np.abs(free) > MOVING, np.sign(free), 0.0)
        drive = np.where(moving, held + step + np.sign(step) * band,
                         np.where(wanted != 0, held + wanted * band, lagged))
        target = lagged + (drive - lagged) / alpha - self.offset   # the command whose drive gets there next step
        return np.clip((target - command) / rate, -1.0, 1.0)


ORACLE_MARGIN = 0.99  # the tolerance oracle aims 1 % inside the success radius, so it ends a success


def realistic_plant(robot: RobotSpec | None = None) -> dict:
    """The `realistic` rung's plant (`ladder.REALISTIC_PLANT`) with its weight too: gravity's sag of
    the rung's rod, disks and payload on ``robot``'s sections (`gravity.load`)."""
    robot = robot or RobotSpec()
    load = gravity.load(config_from("realistic"), robot.lengths_array)
    return {**REALISTIC_PLANT, **{name: [value, value] for name, value in load.items()}}


def weighted_hysteresis(robot: RobotSpec | None = None, task: Task | None = None, **options) -> HysteresisController:
    """The `hysteresis_gravity` baseline: the compensator designed for the `realistic` rung with the
    robot's weight (`realistic_plant`), where `hysteresis` models the band, the lag and the sensing."""
    robot = robot or (task.spec if task is not None else None)
    return HysteresisController(robot, plant=realistic_plant(robot), task=task, **options)


BASELINES = {"jacobian": JacobianController, "dls_nullspace": NullspaceController, "oracle": OracleController,
             "hysteresis": HysteresisController, "hysteresis_gravity": weighted_hysteresis}
