"""The Gymnasium environments of the task suite: one env over any task (`continuum_mj.tasks`).

``ContinuumReach-v0``, ``ContinuumPose-v0``, ``ContinuumTrack-v0``, ``ContinuumObstacles-v0``
and ``ContinuumReach3D-v0`` are all `ContinuumEnv` with its ``task`` argument set at registration; the vectorised
twin is `continuum_mj.envs.vector.ContinuumVectorEnv`.  The helpers below are the
one implementation both envs use.
"""

from __future__ import annotations

import os
from typing import Any, Mapping

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from continuum_mj.backends import Backend, make_backend
from continuum_mj.backends.randomization import (
    Randomization,
    draw,
    uniforms_per_episode,
)
from continuum_mj.defaults import HORIZON, TOLERANCE
from continuum_mj.envs.history import make_history
from continuum_mj.envs.sensing import SensingConfig, Sensor, resolve_sensing
from continuum_mj.ladder import Rung, as_rung, rung_argument
from continuum_mj.robots.backend import is_tendon_robot, tendon_backend, tendon_rung
from continuum_mj.robots.description import RobotDescription, load_robot
from continuum_mj.robots.tendon_map import kinematic_twin
from continuum_mj.seeding import noise_seed
from continuum_mj.spec import RobotSpec
from continuum_mj.tasks import TASKS, Task, make_task, task_name
from continuum_mj.validation import check_kind, given

ENV_ID = "ContinuumReach-v0"
DEFAULT_MAX_EPISODE_STEPS = HORIZON


def robot_from(robot: RobotSpec | Mapping[str, Any] | None, task: str = "reach") -> RobotSpec:
    """The robot's `RobotSpec`: a `RobotSpec`; fields that update the task's own robot (planar, or
    spatial for ``ContinuumReach3D-v0``); None for that robot; or a robot description (a shipped
    name, a .yaml path, a `RobotDescription`: its kinematic twin, `continuum_mj.robots.tendon_map`)."""
    return robot_of(robot, task)[0]


def robot_of(robot: Any, task: str = "reach") -> tuple[RobotSpec, RobotDescription | None]:
    """(the robot's `RobotSpec`, its description or None) for ``robot=`` (`robot_from`).  A described
    robot is a tendon robot, spatial: a planar task on it is one ValueError line."""
    check_kind("robot", robot, (RobotSpec, Mapping, str, os.PathLike, RobotDescription, type(None)),
               "a robot description (a shipped name, a .yaml path), a RobotSpec, a dict of its fields or None")
    default = TASKS[task_name(task)].default_robot()
    if is_tendon_robot(robot):
        description = load_robot(robot)
        if not default.spatial:
            spatial = [t.env_id for t in TASKS.values() if t.robot == "spatial"]
            raise ValueError(f"robot {description.name} is a tendon robot, which bends in 3-D: it runs the spatial "
                             f"tasks ({', '.join(spatial)}), not {task_name(task)!r}")
        return kinematic_twin(description), description
    if robot is None:
        return default, None
    if isinstance(robot, RobotSpec):
        return robot, None
    return RobotSpec.from_dict({**default.to_dict(), **dict(robot)}), None


def env_backend(backend: str | Backend, spec: RobotSpec, rung: Rung | None, description: RobotDescription | None,
                **options: Any):
    """The env's backend (`continuum_mj.backends.make_backend`); a described robot's MuJoCo model is its
    tendon robot (`continuum_mj.robots.backend.tendon_backend`), ``options`` then its description keys."""
    if description is None or backend != "mujoco":
        return make_backend(backend, spec, rung, **options)
    options.pop("plant", None)  # (refused before: randomize is the kinematic backend's)
    return tendon_backend(description, rung, spec=spec, **options)


# The env arguments that take a mapping of fields (or None), and what each is.
MAPPING_ARGUMENTS = {"task_options": "the task's own fields", "mujoco_options": "MujocoConfig fields",
                     "sensing": "SensingConfig fields", "randomize": "ranges of randomised effects",
                     "history": "history lengths"}


def check_arguments(**arguments: Any) -> None:
    """The env arguments' types, checked before anything is built (both envs): each wrong one
    is one ValueError line naming the argument, what it takes and the value given.  Their
    values are checked where they are used (the task, the backend, the sensor)."""

    for name, value in arguments.items():
        if name in MAPPING_ARGUMENTS:
            kinds = (Mapping, type(None), SensingConfig) if name == "sensing" else (Mapping, type(None))
            check_kind(name, value, kinds, f"a dict of {MAPPING_ARGUMENTS[name]} or None")
        elif name in ("observation", "reward", "camera", "task"):
            check_kind(name, value, str, "a string")
        elif name == "rung":
            check_kind(name, value, (str, Rung, type(None)), "the name of a rung of the ladder, a Rung or None")
        elif name == "terminate_on_success":
            check_kind(name, value, (bool, np.bool_), "True or False")
        elif name in ("width", "height"):
            if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < 1:
                raise ValueError(f"{name} must be a whole number of pixels >= 1, got {given(value)}")
        elif name == "tolerance":
            check_kind(name, value, (int, float, np.integer, np.floating), "a number of metres (1 cm is 0.01)")


def check_reset_options(options: Mapping[str, Any], task: Task, extra: tuple[str, ...] = ()) -> str | None:
    """Unknown reset options, or two that both give the goal, are one ValueError line; returns the
    name of the goal option given (None: the goal is drawn).  ``kappa`` sets the start shape;
    the task's ``goal_options`` give the goal (reach: ``goal`` or ``goal_kappa``)."""
    known = ("kappa",) + tuple(task.goal_options) + extra
    unknown = set(options) - set(known)
    if unknown:
        raise ValueError(f"unknown reset option(s) {sorted(unknown)}; known: {', '.join(map(repr, known))}")
    given = [name for name in task.goal_options if options.get(name) is not None]
    if len(given) > 1:
        raise ValueError(f"reset options {' and '.join(map(repr, given))} both give the goal: pass one of them")
    return given[0] if given else None


def model_options(task: Task, backend: str | Backend, mujoco_options: Mapping[str, Any] | None) -> dict[str, Any]:
    """The MuJoCo options of the model: the task's needs (its obstacles) under the caller's."""
    options = dict(mujoco_options or {})
    if backend == "mujoco":
        options = {**task.mujoco_options(), **options}
    return options


def task_readouts(task: Task, backend) -> dict[str, Any]:
    """The readouts beyond tip and curvatures that the task asks for: the tip angle, the backbone."""
    extra = {"angle": backend.tip_angle if task.needs_angle else None}
    if task.needs_backbone:
        extra["backbone"] = backend.backbone(task.backbone_points)
    return extra


def option_rows(name: str, value: Any, width: int, num: int, indices: np.ndarray | None = None) -> np.ndarray:
    """A reset option as rows (len(indices), width): one row for every robot, or one per robot of
    ``num`` (then those of ``indices``); a wrong shape is one ValueError line."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"reset option {name!r} must be numbers, got {given(value)}") from None
    indices = np.arange(num) if indices is None else indices
    if arr.shape == (width,):
        return np.broadcast_to(arr, (len(indices), width))
    if arr.shape == (num, width):
        return arr[indices]
    shapes = f"({width},)" if num == 1 else f"({width},) or ({num}, {width})"
    raise ValueError(f"reset option {name!r} must have shape {shapes}, got {arr.shape}")


def drawn_episode(task: Task, unit: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(start shapes, goal rows) the task makes from episodes' draws ``unit`` (..., N + goal_uniforms)."""
    n = task.spec.n_curvatures
    return task.episode(unit[..., :n], unit[..., n:n + task.goal_uniforms])


def given_episode(task: Task, options: Mapping[str, Any], goal_option: str | None, num: int,
                  indices: np.ndarray) -> tuple[np.ndarray | None, np.ndarray | None]:
    """(start shapes, goal rows) of the robots ``indices`` that the reset options give (None
    where they give none), checked: a bad option is one ValueError line.  They take no random
    draws, so the envs check them before their state changes (a refused reset leaves the env
    as it was)."""
    n = task.spec.n_curvatures
    kappa = goal = None
    if options.get("kappa") is not None:
        rows = option_rows("kappa", options["kappa"], n, num, indices)
        kappa = np.array([task.spec.check_kappa(k, "reset option 'kappa'") for k in rows])
    if goal_option is not None:
        rows = option_rows(goal_option, options[goal_option], task.goal_options[goal_option], num, indices)
        goal = np.asarray(task.goals_from_option(goal_option, np.array(rows)))
    return kappa, goal


def episode_from(task: Task, unit: np.ndarray, given: tuple[np.ndarray | None, np.ndarray | None]
                 ) -> tuple[np.ndarray, np.ndarray]:
    """(start shapes, goal rows) from the episodes' draws ``unit`` (rows of N + goal_uniforms
    uniforms, start first) where `given_episode` gave none."""
    kappa, goal = given
    if kappa is not None and goal is not None:
        # Both given (the evaluation protocol's episodes): the draws, already taken, stay unused
        # rather than made into episodes that are thrown away (an obstacle layout costs ~30 ms).
        return kappa.reshape(unit.shape[:-1] + kappa.shape[-1:]), goal.reshape(unit.shape[:-1] + goal.shape[-1:])
    drawn_kappa, drawn_goal = drawn_episode(task, unit)
    kappa = drawn_kappa if kappa is None else kappa.reshape(drawn_kappa.shape)
    goal = drawn_goal if goal is None else goal.reshape(drawn_goal.shape)
    return kappa, goal


def env_rung(backend: str | Backend, rung: Rung | str | None, description: RobotDescription | None = None
             ) -> Rung | None:
    """The env's rung, resolved once (`continuum_mj.ladder.as_rung`) for its backend and its
    sensor: None on the kinematic model (which takes none), ``default`` on MuJoCo unless given;
    on a described robot a rung of its own ladder (`continuum_mj.robots.backend.tendon_rung`)."""
    if backend == "kinematic":
        if rung is not None:
            raise ValueError(f"rung={rung!r} is a rung of the MuJoCo model; the kinematic backend takes none")
        return None
    if description is not None and isinstance(backend, str):
        return tendon_rung(description, rung)
    if isinstance(backend, str):
        return as_rung(rung)
    return None if rung is None else as_rung(rung)  # a Backend object brings its own physics


def make_sensor(rung: Rung | None, sensing: Any, num: int, robot: RobotSpec,
                randomization: Randomization | None = None):
    """(SensingConfig, Sensor or None): the rung's sensing (none on the kinematic model), updated
    by ``sensing``; a sensor also whenever the randomisation varies the sensing."""
    config = resolve_sensing(rung, sensing)
    if config.ideal and not (randomization and randomization.senses):
        return config, None
    extra = {} if randomization is None else {"max_latency": randomization.max_latency,
                                              "max_tip_noise": randomization.max_tip_noise}
    return config, Sensor(config, num, robot.n_curvatures, dims=robot.dims, **extra)


def make_randomization(backend: str | Backend, randomize: Any) -> Randomization | None:
    """The ``randomize`` block checked (`continuum_mj.backends.randomization`): the kinematic backend only."""
    randomization = Randomization.from_fields(randomize)
    if randomization is not None and backend != "kinematic":
        raise ValueError("randomize applies to the kinematic backend; on MuJoCo the ladder's rungs and "
                         "--physics set the physics")
    return randomization


def observation_layout(task: Task, sensing: SensingConfig, randomization: Randomization | None,
                       history: Mapping[str, int] | None, num: int):
    """(History or None, low, high): the observation's history and bounds, for ``num`` robots.

    The tip bounds widen for the largest noise the sensor may show (the config's or the
    randomisation's); the history repeats them and appends the actions' [-1, 1]."""
    noise = max(sensing.tip_noise, randomization.max_tip_noise if randomization else 0.0)
    low, high = task.observation_bounds(noise * 1e-3)
    made = make_history(history, num, len(low), task.spec.n_curvatures)
    return (made, low, high) if made is None else (made, *made.bounds(low, high))


def sensor_parameters(randomization: Randomization, params: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The sensing effects the randomisation varies, from its draw (the others stay the config's)."""
    varied = {"tip_noise": randomization.tip_noise is not None, "latency": randomization.latency is not None,
              "commanded_curvature": randomization.commanded_curvature > 0}
    return {key: params[key] for key, on in varied.items() if on}


def action_to_rate(action, shape: tuple[int, ...], rate_max: float, name: str = "action") -> np.ndarray:
    """Curvature rates (1/m/s) from actions in [-1, 1]: checked (shape, finite), clipped, scaled."""
    action = np.asarray(action, dtype=np.float64)
    if action.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {action.shape}")
    if not np.isfinite(action).all():
        raise ValueError(f"{name} must be finite, got {action.tolist() if action.size <= 16 else 'NaN/inf values'}")
    rate = np.maximum(action, -1.0)
    np.minimum(rate, 1.0, out=rate)
    rate *= rate_max
    return rate


class ContinuumEnv(gym.Env):
    """A multi-section continuum robot (planar, or spatial for ``ContinuumReach3D-v0``) and one
    task of the suite.

    ## Description
    A planar continuum robot of N constant-curvature sections (default 3 x
    0.1 m, curvature limits -4 ... 16 1/m) is fixed at the origin; the
    straight robot points along +y and positive curvature bends toward -x
    (the frame of Kargin & Kolota, "A Reinforcement Learning Approach for
    Continuum Robot Control").  The agent drives the section curvature rates.
    The same task runs on two models of the robot, chosen by ``backend``: the
    exact constant-curvature model ("kinematic") and a MuJoCo chain of hinged
    links with a curvature-tracking controller ("mujoco").  The task, chosen by
    ``task`` (set by the env id), says what the tip must do:

    * ``ContinuumReach-v0`` (``task="reach"``): bring the tip within the
      tolerance of a goal point (`continuum_mj.tasks.reach`);
    * ``ContinuumPose-v0`` (``task="pose"``): a goal point and a goal tip angle,
      success within 1 cm and 5 degrees (`continuum_mj.tasks.pose`);
    * ``ContinuumTrack-v0`` (``task="track"``): keep the tip on a target moving
      along a feasible circle, figure-eight or smooth curve (`continuum_mj.tasks.track`);
    * ``ContinuumObstacles-v0`` (``task="obstacles"``): reach a goal point without the
      backbone touching three discs; a collision ends the episode (`continuum_mj.tasks.obstacles`);
    * ``ContinuumReach3D-v0`` (``task="reach3d"``): the reach task on the spatial robot
      (``RobotSpec(spatial=True)``: each section also bends out of the plane, 2N curvatures,
      u_z of every section then u_x; the tip and goal have three coordinates;
      `continuum_mj.tasks.reach3d`).

    ## Action Space
    ``Box(-1, 1, (N,), float32)`` (``(2N,)`` on the spatial robot): the curvature rate of each
    section (each component) as a fraction of the rate limit (default 1 1/m/s).  The commanded curvature
    integrates rate * dt (dt = 0.1 s) and is clipped to the curvature limits.
    Finite actions outside [-1, 1] are clipped; NaN/inf or a wrong shape raise
    ``ValueError``.

    ## Observation Space
    The task's (its class docstring gives every number).  Reach,
    ``observation="default"``: ``Box((6 + N,), float32)`` with tip / L,
    goal / L, 10 (goal - tip) / L (L = total length, 0.3 m) and the measured
    curvatures scaled to [-1, 1] by the limits; ``"precise"`` adds the error
    on a log scale (``Box((8 + N,))``); ``"paper"`` is the paper's 4 numbers
    (x, y, x_goal, y_goal) in metres (not Markov for a redundant robot, kept
    for reproduction).  Pose adds the tip angle, the goal angle and their
    error (``Box((9 + N,))``); tracking adds the target's coming displacement
    (``Box((8 + N,))``); obstacles add six numbers per obstacle (``Box((6 + N + 6K,))``); the
    spatial reach task has three coordinates per point (``Box((9 + 2N,))``).  With a sensor model (``sensing=``, or a rung of the ladder
    that has one) the tip and curvatures in the observation are the sensed
    ones (noise, latency, commanded curvatures; `continuum_mj.envs.sensing`);
    ``info`` keeps the true values.

    ## Rewards
    Computed on the state after the action.  ``reward="distance"`` (default):
    -d / L with d the tip-to-target distance.  ``reward="bonus"``: -d / L + 0.5
    on every step that is a success.  ``reward="precise"``: -ln(1 + d / 0.5 mm) /
    ln(1 + L / 0.5 mm), whose slope grows toward the goal (the last
    millimetres keep paying); ``"precise_bonus"``: that + 0.5 on success.
    Reach only: ``reward="paper"``: -d^2 (m^2).  Pose adds the same term on
    the angle error's equivalent distance (5 degrees weigh as 1 cm).  The terms
    are in ``info`` (``reward_distance``, ``reward_angle``, ``reward_success``).

    ## Starting State
    Start curvatures ~ U(limits) per section; the goal is the tip (pose) of
    another shape with curvatures ~ U(limits) (as in the paper's code), so
    every goal is reachable.  Tracking starts near its path (the path's witness
    shape moved by up to 1 1/m per section).  ``reset(options={"kappa": [...]})``
    sets the start shape; the goal options are the task's: reach ``"goal": [x, y]``
    or ``"goal_kappa": [...]`` (the goal as the tip of those curvatures, its own
    witness: checked against the limits, never searched); pose ``"goal": [x, y,
    theta]`` or ``"goal_kappa"``; tracking ``"goal"``: a path row
    (`continuum_mj.tasks.track.PATH_FIELDS`); obstacles ``"goal"``: the goal point and
    the K obstacle centres.  Curvatures outside the limits or
    an unreachable goal (a bound-aware search, `kinematics.inverse`) or an
    infeasible path raise ``ValueError``.  The robot starts at rest.

    ## Episode End
    Truncation after ``max_episode_steps`` (200 at registration, the
    evaluation horizon; the paper used 1000: pass ``max_episode_steps=1000``).
    With ``terminate_on_success=True`` the episode terminates when the step is
    a success (the obstacle task always terminates on a collision); the default is False, so success must be held to the last step
    (what the evaluation protocol scores).  On the MuJoCo backend a physics
    blow-up truncates the episode with ``info["physics_failure"]`` set to the
    reason.

    ## Info
    Always: ``tip`` (m), ``goal`` (the goal row: m, or the pose, or the path),
    ``kappa`` (measured, 1/m), ``kappa_cmd`` (1/m), ``distance`` (m, to the
    goal point or the moving target), ``is_success``, ``reward_distance``;
    pose: ``tip_angle``, ``angle_error`` (rad, goal - tip), ``reward_angle``;
    tracking: ``target`` (m); obstacles: ``collision``, ``clearance`` (m),
    ``reward_proximity``, ``reward_collision``; ``physics_failure`` on a blow-up.

    ## Arguments
    ``gym.make(ENV_ID, backend="kinematic" | "mujoco",
    rung=None | "ideal" | "default" | "gravity" | "payload" | "open_loop" | "friction" | "realistic" | Rung,
    mujoco_options=None, sensing=None, robot=None, observation="default" | "precise" | "paper",
    reward="distance" | "bonus" | "precise" | "precise_bonus" | "paper", tolerance=0.01, terminate_on_success=False,
    task_options=None, randomize=None, history=None, render_mode=None | "rgb_array", width=640, height=480,
    camera="overview")``.
    ``task_options``: the task's own fields (pose: ``angle_tolerance`` in rad; tracking:
    ``paths``, a subset of ["circle", "figure8", "curve"], and ``horizon``, the steps over
    which a path's feasibility is checked; obstacles: ``obstacles``, ``obstacle_radius``,
    ``robot_radius``, ``horizon``).
    ``history={"observations": k, "actions": m, "travel": c, "first": f}`` appends the previous k
    observations, the episode's first one (f = 1), the last m actions and each curvature's
    command travel since its last reversal (the memory of tendon friction) to the observation
    (`continuum_mj.envs.history`).
    ``randomize`` (kinematic backend) makes every episode's robot a different imperfect one:
    lag, rate gain, offsets, backlash, length errors, sensor noise and latency drawn from
    ranges (`continuum_mj.backends.randomization`); ``info`` and the reward stay the true values.
    ``robot`` is a `RobotSpec` or its fields as a dict (they update the task's own robot: the
    planar one, or the spatial one for ``ContinuumReach3D-v0``), or a tendon robot's description
    (a shipped name such as ``"ftdcr_v4"``, a .yaml path or a `RobotDescription`,
    `continuum_mj.robots.description`; the spatial tasks only): the kinematic backend is then its
    kinematic twin (its segment lengths, the curvature box its servos' travel allows,
    `continuum_mj.robots.tendon_map`) and the MuJoCo backend its model with routed tendons, the
    commanded curvatures turned into servo displacements by the constant-curvature tendon map, as
    its hardware is driven (`continuum_mj.robots.backend`); its rungs are its own
    (`continuum_mj.ladder.TENDON_LADDER`: ``nominal``, ``calibrated``, the default when its
    description names a calibration, ``sensed``) and ``mujoco_options`` change description keys; ``rung`` (a rung of
    the gap ladder by name, or your own `continuum_mj.ladder.Rung`; None is ``default``) and
    ``mujoco_options`` (fields of `MujocoConfig`, or ``material=``, on top of the rung's) apply
    to the MuJoCo backend; ``sensing`` (fields of `SensingConfig`) applies to both and updates the
    rung's sensing.  ``env.rung`` is the rung in use (None on the kinematic model).
    ``preset=`` is the old name of ``rung=`` (a DeprecationWarning; it goes in the next version).

    ## Version History
    * v0: initial release; the gap ladder's rungs and ``sensing`` added without changing
      the default behaviour; ContinuumPose-v0, ContinuumTrack-v0 and ContinuumObstacles-v0
      added on the same env; ContinuumReach3D-v0 (the spatial robot) added on the same env;
      ``robot=`` takes a tendon robot's description.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, backend: str | Backend = "kinematic", *, task: str = "reach",
                 task_options: Mapping[str, Any] | None = None, rung: Rung | str | None = None,
                 mujoco_options: Mapping[str, Any] | None = None,
                 sensing: Mapping[str, Any] | SensingConfig | None = None,
                 robot: RobotSpec | Mapping[str, Any] | None = None,
                 observation: str = "default", reward: str = "distance", tolerance: float = TOLERANCE,
                 terminate_on_success: bool = False, randomize: Mapping[str, Any] | None = None,
                 history: Mapping[str, int] | None = None,
                 render_mode: str | None = None, width: int = 640, height: int = 480, camera: str = "overview",
                 preset: Any = None):
        rung = rung_argument(rung, preset)
        check_arguments(task=task, task_options=task_options, rung=rung, mujoco_options=mujoco_options,
                        sensing=sensing, observation=observation, reward=reward, tolerance=tolerance,
                        terminate_on_success=terminate_on_success, randomize=randomize, history=history,
                        width=width, height=height, camera=camera)
        spec, self.description = robot_of(robot, task) if isinstance(backend, str) else (backend.spec, None)
        self.task = make_task(task, spec, task_options=task_options, observation=observation, reward=reward,
                              tolerance=tolerance)
        self.randomization = make_randomization(backend, randomize)
        self.rung = env_rung(backend, rung, self.description)
        self.backend = env_backend(backend, spec, self.rung, self.description, plant=self.randomization is not None,
                                   **model_options(self.task, backend, mujoco_options))
        self.robot = self.backend.spec
        self.terminate_on_success = bool(terminate_on_success)
        n = self.robot.n_curvatures
        self.sensing, self._sensor = make_sensor(self.rung, sensing, 1, self.robot, self.randomization)
        self.action_space = spaces.Box(-1.0, 1.0, (n,), np.float32)
        self._history, low, high = observation_layout(self.task, self.sensing, self.randomization, history, 1)
        self.observation_space = spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, "
                             f"got {render_mode!r}")
        self.render_mode = render_mode
        # One frame per control step; the renderer adds in-between frames where it can.
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.robot.dt)}
        self._render_size = (int(width), int(height))
        self._camera = camera
        self._renderer = None
        self._rate_scale = self.robot.kappa_rate_max
        self._goal = np.zeros(self.task.goal_size)
        self._elapsed = 0
        self._started = False  # a step before the first reset is refused
        # (frames, callback): called `frames` times within each control step (video recording).
        self.frame_hook = None

    # -- gymnasium API ---------------------------------------------------
    def reset(self, *, seed: int | None = None, options: Mapping[str, Any] | None = None):
        options = dict(options or {})
        goal_option = check_reset_options(options, self.task)
        given = given_episode(self.task, options, goal_option, 1, np.arange(1))  # checked before any change
        super().reset(seed=seed)
        # Always draw both, so the random stream does not depend on which options are given.
        n = self.robot.n_curvatures
        unit = np.concatenate([self.np_random.random(n), self.np_random.random(self.task.goal_uniforms)])
        sensor = self._sensor
        seed = noise_seed(self.np_random.random()) if sensor is not None and sensor.noisy else None
        params = None
        if self.randomization is not None:  # this episode's robot
            sizes = (self.robot.n_sections, self.robot.n_curvatures)
            draws = self.np_random.random(uniforms_per_episode(*sizes, self.randomization))
            params = draw(self.randomization, draws[None], *sizes)
            self.backend.set_next_parameters(params)
        kappa, goal = episode_from(self.task, unit, given)
        self._goal = np.array(goal, dtype=np.float64)  # our own copy: the caller may reuse theirs
        self._elapsed = 0
        self._started = True
        centres = self.task.obstacle_centres(self._goal)
        if centres is not None:
            self.backend.set_obstacles(centres)
        self.backend.reset(kappa)
        if sensor is not None:
            sensor.reset([0], self.backend.tip_position, self.backend.kappa, [seed],
                         None if params is None else sensor_parameters(self.randomization, params))
        if self._renderer is not None:
            self._renderer.reset()
        obs, _, info = self._readout()
        if self._history is not None:
            self._history.reset([0], obs[None])
            obs = self._history.view()[0]
        return obs, info

    def step(self, action):
        if not self._started:
            raise gym.error.ResetNeeded("call reset() before step(): the env has no episode yet")
        rate = action_to_rate(action, self.action_space.shape, self._rate_scale)
        if self.frame_hook is None:
            self.backend.step(rate)
        else:
            frames, on_frame = self.frame_hook
            self.backend.step(rate, frames=frames, on_frame=on_frame)
        self._elapsed += 1
        obs, reward, info = self._readout()
        if self._history is not None:
            self._history.push([0], obs, action)
            obs = self._history.view()[0]
        truncated = False
        if self.backend.failure is not None:
            info["physics_failure"] = self.backend.failure
            truncated = True
        terminated = bool((self.terminate_on_success and info["is_success"]) or self.task.terminal(info))
        if self._renderer is not None:
            self._renderer.record_step(self)
        return obs, reward, terminated, truncated, info

    def _readout(self):
        backend = self.backend
        tip, kappa, kappa_cmd = backend.tip_position, backend.kappa, backend.kappa_cmd
        sensed = None
        if self._sensor is not None:
            seen_tip, seen_kappa = self._sensor.sense(tip[None], kappa[None], kappa_cmd[None])
            sensed = (seen_tip[0], seen_kappa[0])
        return self.task.readout(tip, self._goal, kappa, kappa_cmd, sensed, elapsed=self._elapsed,
                                 **task_readouts(self.task, backend))

    @property
    def goal(self) -> np.ndarray:
        """This episode's goal row (reach: x, y; pose: x, y, theta; tracking: the path)."""
        return self._goal.copy()

    @property
    def target(self) -> np.ndarray:
        """The point the tip is to be at now (the goal point, or the tracking task's target)."""
        return self.task.target_point(self._goal, self._elapsed)

    @property
    def elapsed(self) -> int:
        """Control steps since the episode began."""
        return self._elapsed

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        if self._renderer is None:
            # Imported here: the renderer needs GL, and only a frame does.
            from continuum_mj.render.scene import SceneRenderer

            self._renderer = SceneRenderer(self.robot, width=self._render_size[0], height=self._render_size[1],
                                           camera=self._camera)
            self._renderer.reset()
        return self._renderer.frame(self)

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        self.backend.close()


ContinuumReachEnv = ContinuumEnv  # the name of the first round, when reach was the only task
