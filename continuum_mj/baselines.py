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
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from continuum_mj import kinematics
from continuum_mj.spec import RobotSpec
from continuum_mj.tasks import Task, reach_task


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
    to the start in the max norm.

    Candidates: `kinematics.refine` from the start itself and ``starts`` seeded points of the
    box (the exact solutions of a 3-section planar robot form curves); the nearest converged
    one is then polished by SLSQP on (κ, t): minimise t subject to |κ_i - κ0_i| ≤ t and
    FK(κ) = goal (or |FK(κ) - goal| ≤ within).  Goals outside the task space get their
    least-squares curvatures.  ``bounds`` (lo, hi), each (N,), narrows the box per curvature
    (the starts must lie inside it)."""
    from scipy.optimize import minimize

    kappa0 = np.atleast_2d(np.asarray(kappa0, dtype=np.float64))
    goal = np.atleast_2d(np.asarray(goal, dtype=np.float64))
    lengths, model, n = robot.lengths_array, kinematics.model_of(robot), robot.n_curvatures
    lo, hi = (robot.kappa_min, robot.kappa_max) if bounds is None else (np.asarray(b, np.float64) for b in bounds)
    rng = np.random.default_rng(seed)
    box = rng.uniform(lo, hi, (starts, n))
    points = np.concatenate([kappa0[:, None, :], np.broadcast_to(box, (len(kappa0),) + box.shape)], axis=1)
    found, cost = kinematics.refine(goal[:, None, :], points, lengths, lo, hi, model=model)
    distance = np.max(np.abs(found - kappa0[:, None, :]), axis=-1)
    converged = cost < 1e-12                                                      # within 1 µm
    distance = np.where(converged, distance, np.inf)
    best = np.where(converged.any(axis=1), np.argmin(distance, axis=1), np.argmin(cost, axis=1))
    plans = found[np.arange(len(found)), best]
    dims = robot.dims
    for i in np.flatnonzero(converged.any(axis=1)):
        start, target = kappa0[i], goal[i]
        x0 = np.append(plans[i], np.max(np.abs(plans[i] - start)))
        if within > 0:
            reach = {"type": "ineq", "fun": lambda x, g=target: np.array(
                         [within ** 2 - np.sum((model.tip(x[:n], lengths) - g) ** 2)]),
                     "jac": lambda x, g=target: np.hstack([-2 * (model.tip(x[:n], lengths) - g)
                                                           @ model.jacobian(x[:n], lengths), [0.0]])[None]}
        else:
            reach = {"type": "eq", "fun": lambda x, g=target: model.tip(x[:n], lengths) - g,
                     "jac": lambda x: np.hstack([model.jacobian(x[:n], lengths), np.zeros((dims, 1))])}
        constraints = [
            reach,
            {"type": "ineq", "fun": lambda x, s=start: np.concatenate([x[n] - (x[:n] - s), x[n] + (x[:n] - s)]),
             "jac": lambda x: np.vstack([np.hstack([-np.eye(n), np.ones((n, 1))]),
                                         np.hstack([np.eye(n), np.ones((n, 1))])])}]
        result = minimize(lambda x: x[n], x0, jac=lambda x: np.eye(n + 1)[n], method="SLSQP",
                          bounds=[*zip(np.broadcast_to(lo, n), np.broadcast_to(hi, n)), (0.0, None)],
                          constraints=constraints,
                          options={"maxiter": 100, "ftol": 1e-12})
        kappa = np.clip(result.x[:n], lo, hi)
        residual = np.linalg.norm(model.tip(kappa, lengths) - target)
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
        self._goals: np.ndarray | None = None
        self._plans: np.ndarray | None = None

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        readouts = self._task.point.decode(observation)  # (the reach layout leads every point task's)
        goal, kappa = np.atleast_2d(readouts["goal"]), np.atleast_2d(readouts["kappa"])
        if self._goals is None or self._goals.shape != goal.shape:
            new = np.ones(len(goal), dtype=bool)
            self._plans = np.zeros_like(kappa)
        else:
            new = np.any(self._goals != goal, axis=-1)
        if new.any():
            self._plans[new] = nearest_solution(kappa[new], goal[new], self.robot, self.within, self.starts,
                                                self.seed)
        self._goals = goal.copy()
        action = self._action(self._plans - kappa)
        return (action if np.ndim(readouts["goal"]) > 1 else action[0]), state


ORACLE_MARGIN = 0.99  # the tolerance oracle aims 1 % inside the success radius, so it ends a success


BASELINES = {"jacobian": JacobianController, "dls_nullspace": NullspaceController, "oracle": OracleController}
