"""The Gymnasium environment ``ContinuumReach-v0``."""

from __future__ import annotations

from typing import Any, Mapping

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from continuum_mj.backends import Backend, make_backend
from continuum_mj.history import make_history
from continuum_mj.randomization import Randomization, draw, uniforms_per_episode
from continuum_mj.sensing import Sensor, SensingConfig, noise_seed, resolve_sensing
from continuum_mj.spec import RobotSpec
from continuum_mj.task import ReachTask

ENV_ID = "ContinuumReach-v0"
DEFAULT_MAX_EPISODE_STEPS = 200


def robot_from(robot: RobotSpec | Mapping[str, Any] | None) -> RobotSpec:
    if robot is None:
        return RobotSpec()
    if isinstance(robot, RobotSpec):
        return robot
    return RobotSpec.from_dict(robot)


# Reset options of the single env; `goal` and `goal_kappa` are two ways to give the goal.
RESET_OPTIONS = ("kappa", "goal", "goal_kappa")


def check_goal_options(options) -> None:
    if options.get("goal") is not None and options.get("goal_kappa") is not None:
        raise ValueError("reset options 'goal' and 'goal_kappa' both give the goal: pass one of them")


def make_sensor(backend: str | Backend, preset: Any, sensing: Any, num: int, n_sections: int,
                randomization: Randomization | None = None):
    """(SensingConfig, Sensor or None): the rung's sensing on the MuJoCo backend, updated by
    ``sensing``; a sensor also whenever the randomisation varies the sensing."""
    config = resolve_sensing(preset if backend == "mujoco" else None, sensing)
    if config.ideal and not (randomization and randomization.senses):
        return config, None
    extra = {} if randomization is None else {"max_latency": randomization.max_latency,
                                              "max_tip_noise": randomization.max_tip_noise}
    return config, Sensor(config, num, n_sections, **extra)


def make_randomization(backend: str | Backend, randomize: Any) -> Randomization | None:
    """The ``randomize`` block checked (`continuum_mj.randomization`): the kinematic backend only."""
    randomization = Randomization.from_fields(randomize)
    if randomization is not None and backend != "kinematic":
        raise ValueError("randomize applies to the kinematic backend; on MuJoCo the ladder's presets and "
                         "--physics set the physics")
    return randomization


def observation_layout(task: ReachTask, sensing: SensingConfig, randomization: Randomization | None,
                       history: Mapping[str, int] | None, num: int):
    """(History or None, low, high): the observation's history and bounds, for ``num`` robots.

    The tip bounds widen for the largest noise the sensor may show (the config's or the
    randomisation's); the history repeats them and appends the actions' [-1, 1]."""
    noise = max(sensing.tip_noise, randomization.max_tip_noise if randomization else 0.0)
    low, high = task.observation_bounds(noise * 1e-3)
    made = make_history(history, num, len(low), task.spec.n_sections)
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


class ContinuumReachEnv(gym.Env):
    """Reach a goal point with the tip of a planar multi-section continuum robot.

    ## Description
    A planar continuum robot of N constant-curvature sections (default 3 x
    0.1 m, curvature limits -4 ... 16 1/m) is fixed at the origin; the
    straight robot points along +y and positive curvature bends toward -x
    (the frame of Kargin & Kolota, "A Reinforcement Learning Approach for
    Continuum Robot Control").  The agent drives the section curvature rates
    to bring the tip within the tolerance of a goal point.  The same task
    runs on two models of the robot, chosen by ``backend``: the exact
    constant-curvature model ("kinematic") and a MuJoCo chain of hinged
    links with a curvature-tracking controller ("mujoco").

    ## Action Space
    ``Box(-1, 1, (N,), float32)``: the curvature rate of each section as a
    fraction of the rate limit (default 1 1/m/s).  The commanded curvature
    integrates rate * dt (dt = 0.1 s) and is clipped to the curvature limits.
    Finite actions outside [-1, 1] are clipped; NaN/inf or a wrong shape raise
    ``ValueError``.

    ## Observation Space
    ``observation="default"``: ``Box((6 + N,), float32)`` with tip / L,
    goal / L, 10 (goal - tip) / L (L = total length, 0.3 m) and the measured
    curvatures scaled to [-1, 1] by the limits.  ``observation="paper"``:
    the paper's 4 numbers (x, y, x_goal, y_goal) in metres (not Markov for a
    redundant robot, kept for reproduction).  With a sensor model
    (``sensing=``, or a ladder preset that has one) the tip and curvatures in
    the observation are the sensed ones (noise, latency, commanded
    curvatures; `continuum_mj.sensing`); ``info`` keeps the true values.

    ``observation="precise"``: ``Box((8 + N,), float32)``, the default
    observation plus the error on a log scale (sign(e) ln(1 + |e| / 0.5 mm) /
    ln(1 + L / 0.5 mm) per axis), so the last millimetres stay visible.

    ## Rewards
    Computed on the state after the action.  ``reward="distance"`` (default):
    -d / L with d the tip-to-goal distance.  ``reward="bonus"``: -d / L + 0.5
    inside the tolerance.  ``reward="precise"``: -ln(1 + d / 0.5 mm) /
    ln(1 + L / 0.5 mm), whose slope grows toward the goal (the last
    millimetres keep paying); ``"precise_bonus"``: that + 0.5 inside the
    tolerance.  ``reward="paper"``: -d^2 (m^2).  The terms are in ``info``
    (``reward_distance``, ``reward_success``).

    ## Starting State
    Start curvatures ~ U(limits) per section; goal = the tip of another
    shape with curvatures ~ U(limits) (as in the paper's code), so every goal
    is reachable.  ``reset(options={"kappa": [...], "goal": [x, y]})`` sets
    either exactly; curvatures outside the limits or a goal outside the
    reachable task space raise ``ValueError`` (the reachability check is a
    bound-aware search, `kinematics.inverse`).  ``"goal_kappa": [...]``
    instead of ``"goal"`` gives the goal as the tip of those curvatures (its
    own witness: checked against the limits, never searched).  The robot starts at rest.

    ## Episode End
    Truncation after ``max_episode_steps`` (200 at registration, the
    evaluation horizon; the paper used 1000: pass ``max_episode_steps=1000``).
    With ``terminate_on_success=True`` the episode terminates when the tip is
    within tolerance; the default is False, so success must be held to the
    last step (what the evaluation protocol scores).  On the MuJoCo backend a
    physics blow-up truncates the episode with ``info["physics_failure"]``
    set to the reason.

    ## Info
    Always: ``tip`` (m), ``goal`` (m), ``kappa`` (measured, 1/m),
    ``kappa_cmd`` (1/m), ``distance`` (m), ``is_success`` (distance <
    tolerance), ``reward_distance``; ``physics_failure`` on a blow-up.

    ## Arguments
    ``gym.make("ContinuumReach-v0", backend="kinematic" | "mujoco",
    preset=None | "ideal" | "default" | "gravity" | "payload" | "open_loop" | "friction" | "realistic",
    mujoco_options=None, sensing=None, robot=None, observation="default" | "precise" | "paper",
    reward="distance" | "bonus" | "precise" | "precise_bonus" | "paper", tolerance=0.01, terminate_on_success=False,
    randomize=None, history=None, render_mode=None | "rgb_array", width=640, height=480, camera="overview")``.
    ``history={"observations": k, "actions": m}`` appends the previous k observations and the
    last m actions to the observation (`continuum_mj.history`).
    ``randomize`` (kinematic backend) makes every episode's robot a different imperfect one:
    lag, rate gain, offsets, backlash, length errors, sensor noise and latency drawn from
    ranges (`continuum_mj.randomization`); ``info`` and the reward stay the true values.
    ``robot`` is a `RobotSpec` or its fields as a dict; ``preset`` (a rung of
    the gap ladder, `continuum_mj.ladder`) and ``mujoco_options`` (fields of
    `MujocoConfig`, or ``material=``) apply to the MuJoCo backend;
    ``sensing`` (fields of `SensingConfig`) applies to both and updates the
    preset's sensing.

    ## Version History
    * v0: initial release; the gap ladder's presets and ``sensing`` added without changing
      the default behaviour.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, backend: str | Backend = "kinematic", *, preset: Any = None,
                 mujoco_options: Mapping[str, Any] | None = None,
                 sensing: Mapping[str, Any] | SensingConfig | None = None,
                 robot: RobotSpec | Mapping[str, Any] | None = None,
                 observation: str = "default", reward: str = "distance", tolerance: float = 0.01,
                 terminate_on_success: bool = False, randomize: Mapping[str, Any] | None = None,
                 history: Mapping[str, int] | None = None,
                 render_mode: str | None = None, width: int = 640, height: int = 480, camera: str = "overview"):
        spec = robot_from(robot) if isinstance(backend, str) else backend.spec
        self.randomization = make_randomization(backend, randomize)
        self.backend = make_backend(backend, spec, preset, plant=self.randomization is not None,
                                    **dict(mujoco_options or {}))
        self.robot = self.backend.spec
        self.task = ReachTask(self.robot, observation=observation, reward=reward, tolerance=tolerance)
        self.terminate_on_success = bool(terminate_on_success)
        n = self.robot.n_sections
        self.sensing, self._sensor = make_sensor(self.backend.name, preset, sensing, 1, n, self.randomization)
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
        self._goal = np.zeros(2)
        # (frames, callback): called `frames` times within each control step (video recording).
        self.frame_hook = None

    # -- gymnasium API ---------------------------------------------------
    def reset(self, *, seed: int | None = None, options: Mapping[str, Any] | None = None):
        super().reset(seed=seed)
        options = dict(options or {})
        check_goal_options(options)
        unknown = set(options) - set(RESET_OPTIONS)
        if unknown:
            raise ValueError(f"unknown reset option(s) {sorted(unknown)}; known: {', '.join(map(repr, RESET_OPTIONS))}")
        # Always draw both, so the random stream does not depend on which options are given.
        kappa = self.task.sample_kappa(self.np_random)
        goal = self.task.sample_goal(self.np_random)
        sensor = self._sensor
        seed = noise_seed(self.np_random.random()) if sensor is not None and sensor.noisy else None
        params = None
        if self.randomization is not None:  # this episode's robot
            unit = self.np_random.random(uniforms_per_episode(self.robot.n_sections))
            params = draw(self.randomization, unit[None], self.robot.n_sections)
            self.backend.set_next_parameters(params)
        if options.get("kappa") is not None:
            kappa = self.robot.check_kappa(options["kappa"], "reset option 'kappa'")
        if options.get("goal") is not None:
            goal = self.task.check_goal(options["goal"])
        if options.get("goal_kappa") is not None:
            goal = self.task.goal_of(self.robot.check_kappa(options["goal_kappa"], "reset option 'goal_kappa'"))
        self._goal = np.array(goal, dtype=np.float64)  # our own copy: the caller may reuse theirs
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
        rate = action_to_rate(action, self.action_space.shape, self._rate_scale)
        if self.frame_hook is None:
            self.backend.step(rate)
        else:
            frames, on_frame = self.frame_hook
            self.backend.step(rate, frames=frames, on_frame=on_frame)
        obs, reward, info = self._readout()
        if self._history is not None:
            self._history.push([0], obs, action)
            obs = self._history.view()[0]
        truncated = False
        if self.backend.failure is not None:
            info["physics_failure"] = self.backend.failure
            truncated = True
        terminated = bool(self.terminate_on_success and info["is_success"])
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
        return self.task.readout(tip, self._goal, kappa, kappa_cmd, sensed)

    @property
    def goal(self) -> np.ndarray:
        return self._goal.copy()

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        if self._renderer is None:
            from continuum_mj.rendering import SceneRenderer

            self._renderer = SceneRenderer(self.robot, width=self._render_size[0], height=self._render_size[1],
                                           camera=self._camera)
            self._renderer.reset()
        return self._renderer.frame(self)

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        self.backend.close()
