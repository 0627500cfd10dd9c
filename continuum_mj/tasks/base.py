"""The Task contract: what a task owns, so that one env runs every task on every backend.

A task is the dm_control half of an environment that is not the robot: it draws
an episode (start shape and goal), turns a backend's readouts into the
observation, the reward and ``info``, and says when the episode succeeded or
must end.  It never looks inside a backend: it reads only the readouts of the
Backend contract (tip, tip angle, curvatures), so the same task runs on the
kinematic and the MuJoCo model, one robot or a batch (every method works on
arrays with any leading batch dimensions).

An episode's goal is a row of ``goal_size`` numbers, the task's own encoding
(reach: x, y; pose: x, y, theta; track: the path's parameters).  The envs keep
one row per robot and hand it back to the task at every step with the robot's
elapsed steps; they know nothing else about it.

What a task defines (see `Task` for the signatures):

* ``goal_size``, ``goal_uniforms``: the goal row's length and how many uniform
  draws make one (the envs draw them from the episode's ``np_random``);
* ``episode(start_unit, goal_unit)``: (start curvatures, goal rows) from draws;
* ``goal_options``: the reset options that give a goal (name -> width) and
  ``goals_from_option``, which checks one and returns goal rows;
* ``protocol_options(goal_unit)``: the reset options the evaluation protocol
  passes for its held-out episodes (goals that need no search), and ``static_goals``:
  what the static search for the goals a physical robot can reach looks for in them;
* ``observation_size``, ``observation_bounds``, ``readout`` (observation,
  reward and ``info`` from readouts), ``reward_terms``;
* ``record``: the ``info`` keys the evaluation keeps per step, beyond the
  common ones, and ``step_success`` to judge a step from them;
* ``servo``: the error and Jacobian a resolved-rate controller works on (the
  baselines); ``target_point``, ``path_points``, ``judge``: what a video draws.

New tasks live beside this module and are registered in `continuum_mj.tasks`.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from typing import Any, ClassVar

import numpy as np

from continuum_mj import kinematics
from continuum_mj.defaults import TOLERANCE
from continuum_mj.spec import RobotSpec
from continuum_mj.validation import check_tolerance, unit_warnings

# Reward modes every point-target task shares ("paper" is the reach task's alone).
REWARDS = ("distance", "bonus", "precise", "precise_bonus")
# Reward "bonus": added on every step the task's success holds.
SUCCESS_BONUS = 0.5
# Reward "precise" and log-scaled errors: ln(1 + d / PRECISION_SCALE), a slope of
# 1 / PRECISION_SCALE at the goal where -d / L has only 1 / L.
PRECISION_SCALE = 5e-4  # m
# Position errors in observations are scaled by ERROR_GAIN / L: errors of a few millimetres,
# which decide success, must be visible to the policy.
ERROR_GAIN = 10.0


def components_first(values: np.ndarray) -> np.ndarray:
    """(..., C) as a (C, ...) view (``.T`` for the common 2-D case: np.moveaxis costs more than the math)."""
    return values.T if values.ndim == 2 else np.moveaxis(values, -1, 0)


def error_columns(tip_c: np.ndarray, goal_c: np.ndarray):
    """goal - tip (D, ...) and the distance, from component-first arrays."""
    delta_c = goal_c - tip_c
    squares = delta_c * delta_c
    total = squares[0] + squares[1]
    for row in squares[2:]:
        total += row
    return delta_c, np.sqrt(total)


def log_scaled(error, scale: float, reach: float):
    """sign(e) ln(1 + |e| / scale) / ln(1 + reach / scale): 0 at 0, +-1 at +-reach, steep near 0."""
    return np.sign(error) * np.log1p(np.abs(error) / scale) / math.log1p(reach / scale)


def curvature_affine(spec: RobotSpec) -> tuple[float, float]:
    """(scale, offset) that map the curvature limits onto [-1, 1]."""
    mid = 0.5 * (spec.kappa_min + spec.kappa_max)
    half = 0.5 * (spec.kappa_max - spec.kappa_min)
    return 1.0 / half, -mid / half


@dataclasses.dataclass(frozen=True)
class Task:
    """Base of the tasks: the robot, the observation and reward modes, the tolerance, and what
    every task with a point to bring the tip to shares (curvature draws, the distance rewards).

    Subclasses set ``name`` (the short name, ``task=`` of the envs), ``env_id``, and the
    contract's methods that differ; see the module docstring.
    """

    spec: RobotSpec = dataclasses.field(default_factory=RobotSpec)
    observation: str = "default"
    reward: str = "distance"
    tolerance: float = TOLERANCE

    name: ClassVar[str] = ""
    env_id: ClassVar[str] = ""
    observations: ClassVar[tuple[str, ...]] = ("default",)
    rewards: ClassVar[tuple[str, ...]] = REWARDS
    # Reset options that give the goal, name -> width (a row of that many numbers per robot).
    goal_option_widths: ClassVar[dict[str, str]] = {}
    # Info keys the evaluation records at every step beyond distance, tip, kappa and kappa_cmd.
    record: ClassVar[tuple[str, ...]] = ()
    # The success rule in words (reports), with the tolerance in cm for {cm}.
    success_rule: ClassVar[str] = "final distance < {cm:g} cm"
    # True when the readout needs the tip angle (the envs then read it from the backend).
    needs_angle: ClassVar[bool] = False
    # True when the readout needs the backbone's points (``backbone=``, `backbone_points` per section).
    needs_backbone: ClassVar[bool] = False
    backbone_points: ClassVar[int] = 10
    # True when making an episode from its draws is costly (the obstacle layouts): the vectorised
    # env then makes each sub-env's next episode ahead, in a worker thread.
    costly_episodes: ClassVar[bool] = False
    # The robot the task is for: "planar" or "spatial" (`RobotSpec.spatial`).
    robot: ClassVar[str] = "planar"
    # What the static search for the goals a physical robot can reach (`static_goals`) leaves out, in words.
    static_reach_note: ClassVar[str] = ""

    @classmethod
    def default_robot(cls) -> RobotSpec:
        """The robot of the task's env id when none is given."""
        return RobotSpec(spatial=cls.robot == "spatial")

    def __post_init__(self) -> None:
        if self.spec.spatial != (self.robot == "spatial"):
            raise ValueError(f"the {self.name} task ({self.env_id}) is for the {self.robot} robot; this robot is "
                             f"{'spatial' if self.spec.spatial else 'planar'}")
        if self.observation not in self.observations:
            raise ValueError(f"observation must be one of {list(self.observations)}, got {self.observation!r}")
        if self.reward not in self.rewards:
            raise ValueError(f"reward must be one of {list(self.rewards)}, got {self.reward!r}")
        check_tolerance(self.tolerance, self.spec)
        for line in unit_warnings(self.spec, tolerance=self.tolerance):
            warnings.warn(line, stacklevel=2)

    @property
    def point(self):
        """The reach task with this task's modes: the observation of (tip, a target point,
        curvatures) and the point rewards that tasks with a point to reach build on.  A reach
        task is its own; the other point tasks set theirs to `continuum_mj.tasks.reach.point_of`."""
        return self

    # -- the episode -----------------------------------------------------
    @property
    def goal_size(self) -> int:
        raise NotImplementedError

    @property
    def goal_uniforms(self) -> int:
        """Uniform draws per episode for the goal: by default one shape (its witness)."""
        return self.spec.n_curvatures

    @property
    def goal_options(self) -> dict[str, int]:
        """Reset options that give the goal: name -> the width of one robot's row."""
        widths = {"sections": self.spec.n_curvatures, "goal": self.goal_size}
        return {name: widths[width] for name, width in self.goal_option_widths.items()}

    def sample_kappa(self, rng: np.random.Generator, batch: tuple[int, ...] = ()) -> np.ndarray:
        """Curvatures uniform within the limits, as the paper's code samples them."""
        return self.kappa_from_unit(rng.random(batch + (self.spec.n_curvatures,)))

    def kappa_from_unit(self, unit: np.ndarray) -> np.ndarray:
        """Curvatures from uniform [0, 1) draws: the same numbers as ``rng.uniform(kappa_min, kappa_max)``
        on those draws, so a batch of envs can draw for each sub-env and scale all at once."""
        spec = self.spec
        return spec.kappa_min + (spec.kappa_max - spec.kappa_min) * unit

    def episode(self, start_unit: np.ndarray, goal_unit: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(start curvatures (B, N), goal rows (B, goal_size)) from uniform draws (B, N) and
        (B, goal_uniforms): by default a uniform start shape and `goals_from_unit`."""
        return self.kappa_from_unit(start_unit), self.goals_from_unit(goal_unit)

    def goals_from_unit(self, unit: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def sample_goal(self, rng: np.random.Generator, batch: tuple[int, ...] = ()) -> np.ndarray:
        """Goal rows drawn from ``rng`` (as the envs draw them)."""
        return self.goals_from_unit(rng.random(batch + (self.goal_uniforms,)))

    def goals_from_option(self, name: str, values: np.ndarray) -> np.ndarray:
        """Goal rows (B, goal_size) from a reset option's rows (B, width), checked (ValueError)."""
        raise NotImplementedError

    def goal_rows(self, goals, name: str, units: str) -> np.ndarray:
        """``goals`` as a float array (G, goal_size) of finite rows, or a ValueError naming the
        first bad one (``name`` and ``units`` word the message)."""
        goals = np.asarray(goals, dtype=np.float64)
        if goals.ndim != 2 or goals.shape[1] != self.goal_size:
            raise ValueError(f"{name} must have shape (G, {self.goal_size}) ({units}), got {goals.shape}")
        for goal in goals[~np.isfinite(goals).all(axis=1)]:
            raise ValueError(f"goal must be finite, got {goal.tolist()}")
        return goals

    def protocol_options(self, goal_unit: np.ndarray, goals: np.ndarray) -> dict[str, np.ndarray]:
        """The reset options that set the evaluation protocol's goals (drawn from ``goal_unit`` as
        ``goals``) without a search: by default the witness shapes (``goal_kappa``)."""
        return {"goal_kappa": self.kappa_from_unit(goal_unit)}

    def static_goals(self, goals: np.ndarray, options: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray] | None:
        """What the static search for the goals a physical robot can reach at all
        (`continuum_mj.control.reachability`) looks for in the protocol's episodes (``goals`` and
        ``options`` as `protocol_options` gives them): (targets (G, D), start shapes (G, N)), a target
        the tip's point or, on the pose, (x, y, theta).  By default the goal rows and their witness
        shapes; None where the protocol gives no witnesses (a moving target's paths: no goal to hold)."""
        return (goals, options["goal_kappa"]) if "goal_kappa" in options else None

    def check_witnesses(self, values: np.ndarray) -> np.ndarray:
        """Curvature rows (B, N), each checked against the limits (reset option ``goal_kappa``)."""
        return np.array([self.spec.check_kappa(k, "reset option 'goal_kappa'") for k in values])

    def tip_of(self, kappa: np.ndarray, angle: bool = False) -> np.ndarray:
        """The tip (x, y[, theta]) of shapes ``kappa`` (..., N), or (x, y, z) on the spatial robot."""
        if angle:
            return kinematics.forward(kappa, self.spec.lengths_array)[..., :3]
        return kinematics.model_of(self.spec).tip(kappa, self.spec.lengths_array)

    # -- per step --------------------------------------------------------
    @property
    def observation_size(self) -> int:
        raise NotImplementedError

    def observation_bounds(self, tip_noise: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError

    def readout(self, tip, goal, kappa, kappa_cmd, sensed=None, *, angle=None, elapsed=None):
        """(observation, reward, info) from a backend's readouts; batched over leading dimensions.

        ``tip`` (..., 2) m, ``goal`` the goal rows, ``kappa`` / ``kappa_cmd`` (..., N) 1/m;
        ``angle`` (...) rad the tip angle (passed when ``needs_angle``); ``elapsed`` (...) the
        control steps since the episode began; ``sensed`` the (tip, curvatures) a sensor model
        shows the policy (`continuum_mj.envs.sensing`): the observation is built from them, while the
        reward and ``info`` keep the true values.
        """
        raise NotImplementedError

    def servo(self, observation) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(curvatures (..., N), error (..., E), Jacobian (..., E, N)) from an observation: the
        error a resolved-rate controller drives to zero and d(tip)/d(kappa) of its components
        (the classical baselines, `continuum_mj.control.baselines`, read the observation through this)."""
        raise NotImplementedError(f"the {self.name} task has no resolved-rate error")

    def observed_goal(self, observation) -> np.ndarray:
        """The goal row (..., goal_size) a default or precise observation shows (the planners of
        `continuum_mj.control.baselines` read it): the point the reach layout leads with (every
        task's), the pose task's with its angle."""
        return self.point.decode(observation)["goal"]

    def observed_motion(self, observation) -> np.ndarray | None:
        """How far the observed goal point moves over the coming control step (..., dims) m, as a
        default or precise observation shows it; None: the goal stands still (every task whose
        target does not move)."""
        return None

    def observed_obstacles(self, observation) -> np.ndarray | None:
        """The obstacle centres (..., K, 2) m a default or precise observation shows; None: no obstacles."""
        return None

    def shaped_error(self, distance, scale: float):
        """An error's reward term: -distance / scale ("distance", "bonus") or its log form
        -ln(1 + d / s) / ln(1 + scale / s), s = PRECISION_SCALE scale / L ("precise*"): 0 on the
        goal, -1 at d = scale either way."""
        if self.reward in ("precise", "precise_bonus"):
            s = PRECISION_SCALE * (scale / self.spec.total_length)  # exactly PRECISION_SCALE at scale = L
            return -np.log1p(distance / s) / math.log1p(scale / s)
        return -distance / scale

    def reward_terms(self, distance, success=None):
        """Reward and its named terms (they add up to the reward), from the tip-to-target
        distance (m) and, for the bonus, the step's success (default: distance < tolerance)."""
        value = self.shaped_error(distance, self.spec.total_length)
        if self.reward in ("bonus", "precise_bonus"):
            bonus = SUCCESS_BONUS * (self.is_success(distance) if success is None else success)
            return value + bonus, {"reward_distance": value, "reward_success": bonus}
        return value, {"reward_distance": value}

    def is_success(self, distance):
        return distance < self.tolerance

    def step_success(self, record: dict[str, np.ndarray]) -> np.ndarray:
        """Success of recorded steps, from the evaluation's arrays (``distance`` and ``record``'s keys)."""
        return record["distance"] < self.tolerance

    def terminal(self, info: dict[str, Any]):
        """Whether the episode must end on this step (beyond ``terminate_on_success``): never, here."""
        return False

    def summary_extras(self, record: dict[str, np.ndarray], failures: np.ndarray) -> dict[str, Any]:
        """Task-specific metrics for the evaluation summary (none by default)."""
        return {}

    # -- what the models must hold ----------------------------------------
    def mujoco_options(self) -> dict[str, Any]:
        """`MujocoConfig` fields the task needs in the MuJoCo model (the obstacle task's obstacles)."""
        return {}

    def obstacle_centres(self, goal: np.ndarray) -> np.ndarray | None:
        """Obstacle centres (..., K, 2) of goal rows, for the backends to place; None: no obstacles."""
        return None

    # -- for videos ------------------------------------------------------
    def scene_discs(self, goal: np.ndarray) -> np.ndarray:
        """(K, 3) discs (x, y, radius) a video draws: the obstacles (none here)."""
        return np.zeros((0, 3))

    def target_point(self, goal: np.ndarray, elapsed) -> np.ndarray:
        """The point the tip is to be at after ``elapsed`` steps: the goal's (x, y[, z]) here."""
        return np.asarray(goal)[..., :self.spec.dims]

    def path_points(self, goal: np.ndarray, steps: int) -> np.ndarray | None:
        """The target's path over ``steps`` steps, (steps + 1, 2), for tasks whose target moves."""
        return None

    def judge(self, tip: np.ndarray, angle: float, goal: np.ndarray, elapsed: int) -> tuple[bool, list[str]]:
        """(success, caption lines) of one robot now: what a video shows under the step count."""
        distance = float(np.linalg.norm(self.target_point(goal, elapsed) - tip))
        return distance < self.tolerance, [f"distance {distance * 1000:.1f} mm"]

    def to_kwargs(self) -> dict[str, Any]:
        """The env arguments that rebuild this task (beyond the robot)."""
        return {"task": self.name, "observation": self.observation, "reward": self.reward,
                "tolerance": self.tolerance}
