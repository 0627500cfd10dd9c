"""Headless rendering on both backends: frames, colours, videos, RecordVideo."""

import gymnasium as gym
import imageio.v3 as iio
import numpy as np
import pytest

from continuum_mj.baselines import JacobianController
from continuum_mj.rendering import GHOST_RGBA, GOAL_RGBA, SceneRenderer, episode_frames, write_video

START = np.array([2.0, 1.0, 0.0])
GOAL = np.array([-0.12, 0.22])


def colour_pixels(image, rgba, tolerance=40):
    target = np.array(rgba[:3]) * 255
    return int((np.abs(image.astype(int) - target).max(axis=-1) < tolerance).sum())


@pytest.fixture(scope="module")
def renderer():
    r = SceneRenderer(width=320, height=240)
    yield r
    r.close()


@pytest.mark.parametrize("backend", ["kinematic", "mujoco"])
def test_episode_video_frames_size_motion_and_colours(renderer, backend, tmp_path):
    frames = episode_frames(JacobianController(), renderer, START, GOAL, backend=backend,
                            preset="default", horizon=6, frames_per_step=3)
    assert len(frames) == 1 + 6 * 3
    assert frames[0].shape == (240, 320, 3)
    assert all(not np.array_equal(a, b) for a, b in zip(frames[:-1], frames[1:]))  # the robot moves
    last = frames[-1]
    assert colour_pixels(last, GOAL_RGBA) > 5
    ghost = colour_pixels(last, GHOST_RGBA, tolerance=45)
    if backend == "mujoco":
        assert ghost > 20  # the analytic shape of the commanded curvatures
    path = write_video(tmp_path / f"{backend}.mp4", frames, fps=30)
    video = iio.imread(path)
    assert video.shape[0] == len(frames) and video.shape[1:3] == (240, 320)
    gif = write_video(tmp_path / f"{backend}.gif", frames, fps=30)
    assert iio.imread(gif).shape[0] == len(frames)


def test_ghost_only_on_mujoco(renderer):
    kinematic = episode_frames(JacobianController(), renderer, START, GOAL, backend="kinematic", horizon=1,
                               frames_per_step=1)[-1]
    mujoco_frame = episode_frames(JacobianController(), renderer, START, GOAL, backend="mujoco", horizon=1,
                                  frames_per_step=1)[-1]
    assert colour_pixels(mujoco_frame, GHOST_RGBA, 45) > colour_pixels(kinematic, GHOST_RGBA, 45) + 20


@pytest.mark.parametrize("backend", ["kinematic", "mujoco"])
def test_env_rgb_array_and_record_video(backend, tmp_path):
    env = gym.make("ContinuumReach-v0", backend=backend, render_mode="rgb_array", width=160, height=120,
                   max_episode_steps=5)
    assert env.metadata["render_fps"] == 10
    env = gym.wrappers.RecordVideo(env, str(tmp_path), episode_trigger=lambda e: True, disable_logger=True)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (120, 160, 3)
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        done = terminated or truncated
    env.close()
    videos = list(tmp_path.glob("*.mp4"))
    assert len(videos) == 1 and iio.imread(videos[0]).shape[0] >= 5


def test_bad_video_format(tmp_path):
    with pytest.raises(ValueError, match="mp4 or .gif"):
        write_video(tmp_path / "x.avi", [np.zeros((8, 8, 3), np.uint8)], 10)


def test_cli_render_side_by_side(tmp_path):
    import subprocess
    import sys

    from stable_baselines3 import DDPG

    from continuum_mj.sb3_vec import Sb3VecEnv

    DDPG("MlpPolicy", Sb3VecEnv(1), policy_kwargs={"net_arch": [8]}).save(tmp_path / "p.zip")
    out = subprocess.run([sys.executable, "-m", "continuum_mj.cli", "render", str(tmp_path / "p.zip"),
                          "--side-by-side", "--horizon", "3", "--frames-per-step", "2", "--width", "160",
                          "--height", "120", "--out", str(tmp_path / "v"), "--no-progress", "--format", "gif",
                          "--trust-pickle"],  # a bare zip this test wrote itself
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    (video,) = (tmp_path / "v").glob("episode0000_side_by_side_default.gif")
    frames = iio.imread(video)
    assert frames.shape[0] == 1 + 3 * 2 and frames.shape[1:3] == (120, 320)


def test_no_gl_is_one_clear_message():
    import subprocess
    import sys

    # Everything but rendering still works; rendering says what to install.
    code = ("import gymnasium as gym, continuum_mj\n"
            "gym.make('ContinuumReach-v0', backend='mujoco').reset(seed=0)\n"
            "from continuum_mj.rendering import SceneRenderer\n"
            "try:\n    SceneRenderer()\nexcept Exception as e:\n    print(type(e).__name__, e)\n")
    env = {**__import__("os").environ, "MUJOCO_GL": "osmesa", "PYOPENGL_PLATFORM": "osmesa"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    if "RenderingUnavailable" not in out.stdout:
        pytest.skip("this machine has OSMesa, so there is no failure to report")
    assert "apt-get install" in out.stdout and "libOSMesa was not found" in out.stdout
    assert "Traceback" not in out.stderr
