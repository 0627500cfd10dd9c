"""Every task's env natively vectorised: N robots per call.

    envs = gym.make_vec("ContinuumReach-v0", num_envs=4096, vectorization_mode="vector_entry_point")

(any env id of the suite).  Same observation, reward, ``info`` keys and reset
options as the single env (`continuum_mj.envs.env.ContinuumEnv`), with Gymnasium 1.x autoreset
semantics (``next_step`` by default; ``same_step`` and ``disabled`` too) and
per-sub-env seeding: ``reset(seed=s)`` seeds sub-env i with s + i, so sub-env
i replays what a single env reset with seed s + i does (the same draws; the
batched kinematics agree with the single env's to 1 ulp, see
`continuum_mj.fastmath`).

On the kinematic backend every step is a few dozen numpy calls over all N
robots, on state kept sections-first.  On the MuJoCo backend one
`mujoco.rollout` call per step runs all N robots' physics on native threads;
evaluation uses this to run many MuJoCo episodes together.
"""

from __future__ import annotations

import concurrent.futures
import weakref
from typing import Any, Mapping

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from continuum_mj.backends.randomization import draw, uniforms_per_episode
from continuum_mj.defaults import TOLERANCE
from continuum_mj.envs.env import (
    DEFAULT_MAX_EPISODE_STEPS,
    action_to_rate,
    check_arguments,
    check_reset_options,
    drawn_episode,
    env_backend,
    env_rung,
    episode_from,
    given_episode,
    make_randomization,
    make_sensor,
    model_options,
    observation_layout,
    robot_of,
    sensor_parameters,
    task_readouts,
)
from continuum_mj.io import generator_from_state, generator_state
from continuum_mj.ladder import rung_argument
from continuum_mj.seeding import noise_seed
from continuum_mj.tasks import make_task

_AUTORESET_NAMES = {"next_step": AutoresetMode.NEXT_STEP, "same_step": AutoresetMode.SAME_STEP,
                    "disabled": AutoresetMode.DISABLED}


def _autoreset_mode(mode: str | AutoresetMode) -> AutoresetMode:
    if isinstance(mode, AutoresetMode):
        return mode
    if mode in _AUTORESET_NAMES:
        return _AUTORESET_NAMES[mode]
    try:
        return AutoresetMode(mode)
    except ValueError:
        raise ValueError(f"autoreset_mode must be one of {sorted(_AUTORESET_NAMES)}, got {mode!r}") from None


class _EpisodeDraws:
    """Each sub-env's uniform draws for its coming episodes, drawn ``ahead`` episodes at a time.

    A sub-env's generator serves nothing else, so drawing ahead yields exactly the
    numbers a single env draws one reset at a time, at one Generator call per
    sub-env every ``ahead`` episodes instead of every episode (the calls, not the
    numbers, were most of the cost of resetting thousands of sub-envs).
    """

    def __init__(self, num_envs: int, per_episode: int, ahead: int = 16):
        self.ahead = ahead
        self._rngs = [np.random.default_rng() for _ in range(num_envs)]
        self._buffer = np.empty((num_envs, ahead, per_episode))
        self._next = np.full(num_envs, ahead)  # == ahead: nothing left, draw on next take
        # Which episode a sub-env's next draws are for: (its stream, changed by seeding; how
        # many episodes it has taken on that stream).
        self.stream = np.zeros(num_envs, dtype=np.int64)
        self.taken = np.zeros(num_envs, dtype=np.int64)

    def seed(self, index: int, seed: int) -> None:
        self._rngs[index], _ = seeding.np_random(int(seed))
        self._next[index] = self.ahead
        self.stream[index] += 1

    def peek(self, index: int) -> np.ndarray:
        """Sub-env ``index``'s next episode's draws, not taken (drawing its next block early if
        needed: the same numbers as when drawn at the take)."""
        if self._next[index] >= self.ahead:
            self._buffer[index] = self._rngs[index].random(self._buffer.shape[1:])
            self._next[index] = 0
        return self._buffer[index, self._next[index]].copy()

    def take(self, indices: np.ndarray) -> np.ndarray:
        """The next episode's draws of each sub-env in ``indices``: shape (len(indices), per_episode)."""
        indices = np.asarray(indices, dtype=np.intp)
        shape = self._buffer.shape[1:]
        for i in indices[self._next[indices] >= self.ahead].tolist():
            self._buffer[i] = self._rngs[i].random(shape)
            self._next[i] = 0
        draws = self._buffer[indices, self._next[indices]]
        self._next[indices] += 1
        self.taken[indices] += 1
        return draws

    def get_state(self) -> dict[str, Any]:
        return {"rngs": [generator_state(r) for r in self._rngs], "buffer": self._buffer.copy(),
                "next": self._next.copy()}

    def set_state(self, state: Mapping[str, Any]) -> None:
        self._rngs = [generator_from_state(r) for r in state["rngs"]]
        self._buffer[...] = state["buffer"]
        self._next[...] = state["next"]
        self.stream += 1  # new streams: what was made ahead from the old draws is not theirs


class _EpisodesAhead:
    """The coming episodes of a task whose episodes are costly to make (`Task.costly_episodes`:
    the obstacle layouts, ~30 ms each), made in a worker thread while the policy steps.  The
    thread gains where the main thread releases the interpreter: during the gradient steps of
    training (1.22x PPO's training on the obstacle task, ``scripts/bench_training.py
    --episodes-ahead``); a process would need the main-module guard in every user's script.

    After each reset, every sub-env's next episode is submitted from its draws, already known
    (`_EpisodeDraws.peek`).  An episode is a pure function of its draws, so the worker's are
    exactly the episodes made in place; one not ready when needed is made in place (and the
    worker's copy dropped), so the worker only ever saves time.
    """

    def __init__(self, task, draws: _EpisodeDraws):
        self._task, self._draws = task, draws
        self._pool = None
        self._pending: dict[tuple[int, int, int], Any] = {}
        self.made_ahead = 0  # episodes the worker supplied

    def _key(self, index: int, back: int = 0) -> tuple[int, int, int]:
        """Sub-env ``index``'s next episode (``back`` = 1: the one just taken)."""
        return index, int(self._draws.stream[index]), int(self._draws.taken[index]) - back

    def episodes(self, indices: np.ndarray, unit: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(start shapes, goal rows) of the sub-envs ``indices``, whose draws ``unit`` were just taken."""
        kappa = np.empty((len(indices), self._task.spec.n_curvatures))
        goal = np.empty((len(indices), self._task.goal_size))
        in_place = []
        for row, index in enumerate(indices.tolist()):
            future = self._pending.pop(self._key(index, back=1), None)
            try:
                ready = future is not None and (future.done() or not future.cancel())
                if ready:
                    (kappa[row],), (goal[row],) = future.result()
                    self.made_ahead += 1
            except Exception:  # a worker that failed: make it here
                ready = False
            if not ready:
                in_place.append(row)
        if in_place:
            kappa[in_place], goal[in_place] = drawn_episode(self._task, unit[in_place])
        self._submit(indices)
        return kappa, goal

    def _submit(self, indices: np.ndarray) -> None:
        if self._pool is None:
            self._pool = concurrent.futures.ThreadPoolExecutor(1, thread_name_prefix="continuum-episodes")
            weakref.finalize(self, self._pool.shutdown, wait=False, cancel_futures=True)
        for index in indices.tolist():
            self._pending[self._key(index)] = self._pool.submit(drawn_episode, self._task,
                                                                self._draws.peek(index)[None])

    def discard(self, indices: np.ndarray) -> None:
        """Forget the coming episodes of ``indices`` (reset with given episodes, or reseeded)."""
        chosen = set(np.asarray(indices).tolist())
        for key in [k for k in self._pending if k[0] in chosen]:
            self._pending.pop(key).cancel()

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool = None
        self._pending.clear()


class ContinuumVectorEnv(gym.vector.VectorEnv):
    """N robots of one task stepped together.  Arguments as `ContinuumEnv`, plus:

    num_envs: number of sub-envs.
    max_episode_steps: truncation horizon (200, as at registration).
    autoreset_mode: "next_step" (Gymnasium's default), "same_step" or "disabled".
    threads: native threads of the MuJoCo rollout (default: the CPU count).

    Reset options: ``kappa`` of shape (N_sections,) or (num_envs, N_sections),
    and the task's goal options (reach: ``goal`` of shape (2,) or (num_envs, 2),
    or ``goal_kappa``, the goals as tips of curvatures, shaped like ``kappa``),
    checked as in the single env;
    ``reset_mask`` (num_envs,) bool resets only those sub-envs (Gymnasium's
    convention for the disabled autoreset mode).
    """

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 1, backend: str = "kinematic", *, task: str = "reach",
                 task_options: Mapping[str, Any] | None = None, max_episode_steps: int = DEFAULT_MAX_EPISODE_STEPS, rung: Any = None,
                 mujoco_options: Mapping[str, Any] | None = None, sensing: Any = None, robot: Any = None,
                 observation: str = "default", reward: str = "distance", tolerance: float = TOLERANCE,
                 terminate_on_success: bool = False, randomize: Mapping[str, Any] | None = None,
                 history: Mapping[str, int] | None = None, autoreset_mode: str | AutoresetMode = "next_step",
                 threads: int | None = None, render_mode: str | None = None, preset: Any = None):
        rung = rung_argument(rung, preset)
        if render_mode is not None:
            raise ValueError("the vectorised env does not render; use the single env with render_mode='rgb_array'")
        check_arguments(task=task, task_options=task_options, rung=rung, mujoco_options=mujoco_options,
                        sensing=sensing, observation=observation, reward=reward, tolerance=tolerance,
                        terminate_on_success=terminate_on_success, randomize=randomize, history=history)
        if int(num_envs) < 1:
            raise ValueError(f"num_envs must be >= 1, got {num_envs}")
        if int(max_episode_steps) < 1:
            raise ValueError(f"max_episode_steps must be >= 1, got {max_episode_steps}")
        self.num_envs = int(num_envs)
        self.robot, self.description = robot_of(robot, task)
        self.task = make_task(task, self.robot, task_options=task_options, observation=observation, reward=reward,
                              tolerance=tolerance)
        self.randomization = make_randomization(backend, randomize)
        self.rung = env_rung(backend, rung, self.description)
        self.backend = env_backend(backend, self.robot, self.rung, self.description, batch=self.num_envs,
                                   threads=threads, plant=self.randomization is not None,
                                   **model_options(self.task, backend, mujoco_options))
        self.terminate_on_success = bool(terminate_on_success)
        self.max_episode_steps = int(max_episode_steps)
        self.autoreset_mode = _autoreset_mode(autoreset_mode)
        self.metadata = {**self.metadata, "autoreset_mode": self.autoreset_mode,
                         "render_fps": round(1.0 / self.robot.dt)}
        n = self.robot.n_curvatures
        self.sensing, self._sensor = make_sensor(self.rung, sensing, self.num_envs, self.robot, self.randomization)
        self.single_action_space = spaces.Box(-1.0, 1.0, (n,), np.float32)
        self._history, low, high = observation_layout(self.task, self.sensing, self.randomization, history,
                                                      self.num_envs)
        self.single_observation_space = spaces.Box(low.astype(np.float32), high.astype(np.float32),
                                                   dtype=np.float32)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        # Per reset: the start shape's and the goal's uniforms (then the noise seed's, with a
        # noisy sensor, then the randomised robot's), as the single env draws them.
        self._noisy = self._sensor is not None and self._sensor.noisy
        self._sizes = (self.robot.n_sections, self.robot.n_curvatures)
        self._n_random = uniforms_per_episode(*self._sizes, self.randomization) if self.randomization is not None else 0
        self._n_episode = n + self.task.goal_uniforms
        self._draws = _EpisodeDraws(self.num_envs, self._n_episode + self._noisy + self._n_random)
        costly = self.task.costly_episodes and self.autoreset_mode != AutoresetMode.DISABLED
        self._ahead = _EpisodesAhead(self.task, self._draws) if costly else None
        # Goal rows stored component-first (reach: an x row and a y row): the layout the readout works in.
        self._goal_cols = np.zeros((self.task.goal_size, self.num_envs))
        self._elapsed = np.zeros(self.num_envs, dtype=np.int64)
        self._ended = np.zeros(self.num_envs, dtype=bool)
        self._started = False  # a step before the first reset is refused
        self._everyone = np.ones(self.num_envs, dtype=bool)  # the info masks: every sub-env has every key
        self._everyone.flags.writeable = False

    # -- reset -----------------------------------------------------------
    def _seed(self, seed) -> None:
        if seed is None:
            return
        seeds = [seed + i for i in range(self.num_envs)] if isinstance(seed, (int, np.integer)) else list(seed)
        if len(seeds) != self.num_envs:
            raise ValueError(f"seed must be an int or {self.num_envs} seeds, got {len(seeds)}")
        for i, s in enumerate(seeds):
            if s is not None:
                self._draws.seed(i, s)
        if self._ahead is not None:
            self._ahead.discard(np.flatnonzero([s is not None for s in seeds]))

    def _reset_envs(self, indices: np.ndarray, given=(None, None)) -> None:
        # The same draws, in the same order, as ContinuumEnv.reset (start shape, then the goal),
        # the task's episodes made for all sub-envs at once; ``given``: what the reset options
        # set (`given_episode`, checked).
        first = self._n_episode
        draws = self._draws.take(indices)
        if self._ahead is not None and given[0] is None and given[1] is None:
            kappa, goal = self._ahead.episodes(indices, draws[:, :first])
        else:
            if self._ahead is not None:
                self._ahead.discard(indices)
            kappa, goal = episode_from(self.task, draws[:, :first], given)
        self._goal_cols[:, indices] = np.asarray(goal).T
        centres = self.task.obstacle_centres(np.asarray(goal))
        if centres is not None:
            self.backend.set_obstacles(indices, centres)
        self._elapsed[indices] = 0
        self._ended[indices] = False
        params = sensed = None
        if self.randomization is not None:
            params = draw(self.randomization, draws[:, first + self._noisy:], *self._sizes)
            sensed = sensor_parameters(self.randomization, params)
            self.backend.reset(indices, kappa, params)
        else:
            self.backend.reset(indices, kappa)
        if self._sensor is not None:
            self._sensor.reset(indices, self.backend.tip_position[indices], self.backend.kappa[indices],
                               noise_seed(draws[:, first]) if self._noisy else None, sensed)

    def reset(self, *, seed=None, options: Mapping[str, Any] | None = None):
        options = dict(options or {})
        goal_option = check_reset_options(options, self.task, ("reset_mask",))
        mask = options.get("reset_mask")
        indices = np.arange(self.num_envs) if mask is None else np.flatnonzero(np.asarray(mask, dtype=bool))
        given = given_episode(self.task, options, goal_option, self.num_envs, indices)  # before any change
        self._seed(seed)  # (a wrong number of seeds is refused before any is set)
        self._reset_envs(indices, given)
        self._started = True
        obs, _, info = self._readout()
        if self._history is not None:
            self._history.reset(indices, obs[indices])
            obs = self._history.view()
        return obs, info

    # -- step ------------------------------------------------------------
    def step(self, actions):
        if not self._started:
            raise gym.error.ResetNeeded("call reset() before step(): the vectorised env has no episodes yet")
        rate = action_to_rate(actions, self.action_space.shape, self.robot.kappa_rate_max, "actions")
        restarting = np.flatnonzero(self._ended) if self.autoreset_mode == AutoresetMode.NEXT_STEP else ()
        if len(restarting):
            rate[restarting] = 0.0
        self.backend.step(rate)
        self._elapsed += 1
        if len(restarting):
            self._reset_envs(restarting)
        obs, reward, info = self._readout()
        if self._history is not None:
            going_on = np.ones(self.num_envs, dtype=bool)
            if len(restarting):  # (next-step autoreset) these started an episode this step
                going_on[restarting] = False
                self._history.reset(restarting, obs[restarting])
            self._history.push(going_on, obs[going_on], np.asarray(actions, np.float32)[going_on])
            obs = self._history.view()
        failed = self.backend.failed
        terminated = (info["is_success"] & self.terminate_on_success) | self.task.terminal(info)
        truncated = (self._elapsed >= self.max_episode_steps) | failed
        if failed.any():
            info["physics_failure"] = np.where(failed, self.backend.failures, "")
            info["_physics_failure"] = failed
        if len(restarting):
            reward = reward.copy()  # info's reward terms may be the same array
            reward[restarting] = 0.0
            terminated[restarting] = False
            truncated[restarting] = False
        ended = terminated | truncated
        if self.autoreset_mode == AutoresetMode.SAME_STEP and ended.any():
            done = np.flatnonzero(ended)
            info["final_obs"] = np.where(ended[:, None], obs, 0.0).astype(np.float32)
            info["_final_obs"] = ended.copy()
            info["final_info"] = {k: v for k, v in info.items() if not k.startswith("final")}
            self._reset_envs(done)
            fresh, _, _ = self._readout(sense_rows=done)
            if self._history is not None:
                self._history.reset(done, fresh[done])
                fresh = self._history.view()
            obs[done] = fresh[done]
        self._ended = ended if self.autoreset_mode == AutoresetMode.NEXT_STEP else np.zeros_like(ended)
        return obs, reward, terminated, truncated, info

    def _readout(self, sense_rows: np.ndarray | None = None):
        """The readout of every sub-env; with a sensor, ``sense_rows`` (default: all) are the
        sub-envs whose sensors take this reading (the others' observation rows are then not used)."""
        backend = self.backend
        tip, kappa, kappa_cmd = backend.tip_position, backend.kappa, backend.kappa_cmd
        sensed = None
        if self._sensor is not None:
            if sense_rows is None:
                sensed = self._sensor.sense(tip, kappa, kappa_cmd)
            else:
                seen_tip, seen_kappa = np.array(tip), np.array(kappa)
                seen_tip[sense_rows], seen_kappa[sense_rows] = self._sensor.sense(
                    tip[sense_rows], kappa[sense_rows], kappa_cmd[sense_rows], rows=sense_rows)
                sensed = (seen_tip, seen_kappa)
        obs, reward, info = self.task.readout(tip, self._goal_cols.T, kappa, kappa_cmd, sensed,
                                              elapsed=self._elapsed, **task_readouts(self.task, backend))
        info.update({f"_{key}": self._everyone for key in list(info)})
        return obs, reward, info

    @property
    def goal(self) -> np.ndarray:
        return self._goal_cols.T.copy()

    # -- checkpoints -----------------------------------------------------
    def get_state(self) -> dict[str, Any]:
        """Everything the coming steps depend on (robots, goals, clocks, generators, sensor):
        `set_state` on an env built with the same arguments continues bit for bit."""
        return {"goal": self._goal_cols.copy(), "elapsed": self._elapsed.copy(), "ended": self._ended.copy(),
                "draws": self._draws.get_state(), "backend": self.backend.get_state(),
                "sensor": None if self._sensor is None else self._sensor.get_state(),
                "history": None if self._history is None else self._history.get_state()}

    def set_state(self, state: Mapping[str, Any]) -> None:
        if np.shape(state["goal"]) != self._goal_cols.shape or (state["sensor"] is None) != (self._sensor is None):
            raise ValueError("this env state is from an env with other arguments (number of envs, sections or "
                             "sensing)")
        self._goal_cols[...] = state["goal"]
        self._started = True
        self._elapsed[...] = state["elapsed"]
        self._ended[...] = state["ended"]
        self._draws.set_state(state["draws"])
        self.backend.set_state(state["backend"])
        if self._sensor is not None:
            self._sensor.set_state(state["sensor"])
        if self._history is not None:
            self._history.set_state(state["history"])

    def close_extras(self, **kwargs) -> None:
        self.backend.close()
        if self._ahead is not None:
            self._ahead.close()


ContinuumReachVectorEnv = ContinuumVectorEnv  # the name of the first round, when reach was the only task
