"""Frames and videos of whole episodes: a policy driving either model of the robot, drawn by the
scene (`continuum_mj.render.scene.SceneRenderer`) at every control step and between them;
`render_videos` makes the videos of held-out episodes that ``continuum-mj render`` and the main
job write."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from continuum_mj.defaults import HORIZON, TOLERANCE
from continuum_mj.envs.env import ContinuumEnv, env_rung, robot_of
from continuum_mj.evaluation.protocol import protocol_task, with_overrides
from continuum_mj.policies.actions import EpisodeActions
from continuum_mj.progress import progress_bar
from continuum_mj.render.scene import SceneRenderer, write_video


def episode_frames(policy, renderer: SceneRenderer, start: np.ndarray, goal: np.ndarray, *,
                   backend: str = "kinematic", rung: str | None = None, horizon: int = HORIZON,
                   frames_per_step: int = 4, tolerance: float = TOLERANCE, env_kwargs: dict | None = None,
                   label: str | None = None, seed: int | None = None) -> list[np.ndarray]:
    """Frames of one deterministic episode from (start, goal): ``frames_per_step`` per control step.

    ``seed`` seeds the env (its sensor noise): the evaluation protocol seeds episode e with
    protocol.seed + e, so a video shows exactly that evaluated episode."""

    kwargs = {"robot": renderer.robot, **dict(env_kwargs or {})}  # (a tendon robot's description, when given)
    env = ContinuumEnv(backend, rung=rung if backend == "mujoco" else None, tolerance=tolerance, **kwargs)
    try:
        obs, _ = env.reset(seed=seed, options={"kappa": start, "goal": goal})
        renderer.reset()
        renderer.set_tolerance(tolerance)
        frames = [renderer.frame(env, record_trail=True, label=label)]

        def grab() -> None:
            frames.append(renderer.frame(env, record_trail=True, label=label))

        env.frame_hook = (frames_per_step, grab)
        actions = EpisodeActions(policy)
        for _ in range(horizon):
            obs, _, terminated, truncated, _ = env.step(actions(obs))
            if terminated or truncated:
                break
        return frames
    finally:
        env.close()


def render_videos(policy, backend, rung, protocol, count, out_dir: Path, fmt="mp4", side_by_side=False,
                  frames_per_step=4, width=640, height=480, progress=True, camera="overview",
                  physics=None, sensing=None) -> list[Path]:
    """One video per held-out episode (episode i of the evaluation protocol = row i of its CSV,
    with the same sensor noise), written to ``out_dir`` as ``fmt`` (mp4 or gif): ``backend`` on
    ``rung`` (MuJoCo; None: ``default``), or kinematic beside MuJoCo with ``side_by_side``.
    ``physics`` applies to the MuJoCo side, ``sensing`` to both."""
    robot, description = robot_of(policy.env_kwargs.get("robot"), policy.env_kwargs.get("task", "reach"))
    task, task_kwargs = protocol_task(protocol, policy.env_kwargs, robot)
    starts, goals = protocol.episodes_for(robot, task)
    count = min(count, protocol.episodes)
    renderer = SceneRenderer(robot, width=width, height=height, camera=camera)
    if rung is None and (backend == "mujoco" or side_by_side):
        rung = env_rung("mujoco", None, description).name
    written = []
    try:
        kinematic_env = with_overrides(task_kwargs, "kinematic", physics, sensing)
        mujoco_env = with_overrides(task_kwargs, "mujoco", physics, sensing)
        for episode in progress_bar(range(count), desc="render", unit="episode", disable=not progress):
            common = dict(horizon=protocol.horizon, frames_per_step=frames_per_step, tolerance=protocol.tolerance,
                          seed=protocol.seed + episode)
            if side_by_side:
                left = episode_frames(policy.model, renderer, starts[episode], goals[episode], backend="kinematic",
                                      label="kinematic", env_kwargs=kinematic_env, **common)
                right = episode_frames(policy.model, renderer, starts[episode], goals[episode], backend="mujoco",
                                       rung=rung, label=f"mujoco:{rung}", env_kwargs=mujoco_env, **common)
                n = max(len(left), len(right))
                left += [left[-1]] * (n - len(left))
                right += [right[-1]] * (n - len(right))
                frames = [np.concatenate([a, b], axis=1) for a, b in zip(left, right)]
                name = f"episode{episode:04d}_side_by_side_{rung}"
            else:
                frames = episode_frames(policy.model, renderer, starts[episode], goals[episode], backend=backend,
                                        rung=rung if backend == "mujoco" else None,
                                        label=f"mujoco:{rung}" if backend == "mujoco" else None,
                                        env_kwargs=mujoco_env if backend == "mujoco" else kinematic_env, **common)
                name = f"episode{episode:04d}_{backend}" + (f"_{rung}" if backend == "mujoco" else "")
            fps = frames_per_step / robot.dt
            written.append(write_video(out_dir / f"{name}.{fmt}", frames, fps))
    finally:
        renderer.close()
    return written
