"""Headless rendering on both backends: frames, colours, videos, RecordVideo."""

import gymnasium as gym
import imageio.v3 as iio
import numpy as np
import pytest

from continuum_mj.control.baselines import JacobianController
from continuum_mj.render.episodes import episode_frames
from continuum_mj.render.scene import GHOST_RGBA, GOAL_RGBA, SceneRenderer, write_video

START = np.array([2.0, 1.0, 0.0])
GOAL = np.array([-0.12, 0.22])


def colour_pixels(image, rgba, tolerance=40):
    """Pixels of ``rgba``'s colour in the scene (the legend strip at the frame's foot left out)."""
    scene = image[: int(image.shape[0] * 0.88)]
    target = np.array(rgba[:3]) * 255
    return int((np.abs(scene.astype(int) - target).max(axis=-1) < tolerance).sum())


@pytest.fixture(scope="module")
def renderer():
    r = SceneRenderer(width=320, height=240)
    yield r
    r.close()


@pytest.mark.parametrize("backend", ["kinematic", "mujoco"])
def test_episode_video_frames_size_motion_and_colours(renderer, backend, tmp_path):
    frames = episode_frames(JacobianController(), renderer, START, GOAL, backend=backend,
                            rung="default", horizon=6, frames_per_step=3)
    assert len(frames) == 1 + 6 * 3
    assert frames[0].shape == (240, 320, 3)
    assert all(not np.array_equal(a, b) for a, b in zip(frames[:-1], frames[1:]))  # the robot moves
    last = frames[-1]
    assert colour_pixels(last, GOAL_RGBA) > 5
    ghost = colour_pixels(last, GHOST_RGBA, tolerance=45)
    if backend == "mujoco":
        assert ghost > 10  # the analytic shape of the commanded curvatures, a thin line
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
    assert colour_pixels(mujoco_frame, GHOST_RGBA, 45) > colour_pixels(kinematic, GHOST_RGBA, 45) + 10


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

    from continuum_mj.learning.sb3_vec import Sb3VecEnv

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


# A machine without OSMesa (its library made unfindable, so the test cannot skip where it is
# installed) and a MUJOCO_GL that names no backend: in both, everything but rendering works and
# rendering says in one message what is wrong and what to install.
NO_OSMESA = ("import ctypes.util\n_find = ctypes.util.find_library\n"
             "ctypes.util.find_library = lambda name: None if name == 'OSMesa' else _find(name)\n")


@pytest.mark.parametrize("gl, prelude, problem", [
    ("osmesa", NO_OSMESA, "libOSMesa was not found"),
    ("nonsense", "", "MUJOCO_GL=nonsense is not one of"),
])
def test_no_gl_is_one_clear_message(gl, prelude, problem):
    import os
    import subprocess
    import sys

    code = prelude + ("import gymnasium as gym, continuum_mj\n"
                      "gym.make('ContinuumReach-v0', backend='mujoco').reset(seed=0)\n"
                      "from continuum_mj.render.scene import SceneRenderer\n"
                      "try:\n    SceneRenderer()\nexcept Exception as e:\n    print(type(e).__name__, e)\n")
    env = {**os.environ, "MUJOCO_GL": gl, "PYOPENGL_PLATFORM": gl}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("RenderingUnavailable"), out.stdout
    assert "apt-get install" in out.stdout and problem in out.stdout
    assert "Traceback" not in out.stderr


def test_every_overlay_has_its_key_and_the_ghost_is_slighter_than_the_robot(renderer):
    """The frame's key names what is drawn (goal and tolerance, trail, commanded shape) and only
    that; the commanded shape is a line, far fewer pixels than the robot's body."""
    kinematic = episode_frames(JacobianController(), renderer, START, GOAL, backend="kinematic", horizon=2,
                               frames_per_step=1)[-1]
    keys = [words for _, words in renderer.legend(ghost=False)]
    assert keys == ["goal, 1 cm tolerance disc", "tip trail"]
    assert [w for _, w in renderer.legend(ghost=True)][-1] == "commanded shape (constant curvature)"
    foot = kinematic[int(kinematic.shape[0] * 0.88):]
    assert (foot < 100).any()  # the key's words are there
    # A bent robot with the ghost of another shape: the pixels the ghost changes are far fewer
    # than those the robot's body covers.
    renderer.reset()
    angles = renderer.layout.joint_angles(np.array([8.0, 4.0, 2.0]))
    plain = renderer.draw(angles, GOAL)[:200]
    with_ghost = renderer.draw(angles, GOAL, ghost_kappa=np.array([0.0, 0.0, 0.0]))[:200]
    robot = int((plain.min(axis=-1) < 200).sum())
    ghost = int((np.abs(with_ghost.astype(int) - plain).max(axis=-1) > 30).sum())
    assert 0 < ghost < robot / 2, (ghost, robot)


def test_a_video_is_checked_after_it_is_written(tmp_path):
    from continuum_mj.render.scene import check_video

    frames = [np.full((48, 64, 3), v, np.uint8) for v in (0, 128, 255)]
    for suffix in (".mp4", ".gif"):
        path = write_video(tmp_path / f"ok{suffix}", frames, fps=10)
        assert check_video(path)[:2] == (48, 64)
    (tmp_path / "empty.mp4").write_bytes(b"")
    with pytest.raises(RuntimeError, match="is empty"):
        check_video(tmp_path / "empty.mp4")
    (tmp_path / "junk.gif").write_bytes(b"GIF89a not really")
    with pytest.raises(RuntimeError, match="does not decode"):
        check_video(tmp_path / "junk.gif")
    with pytest.raises(ValueError, match="frames must be height x width x 3"):
        write_video(tmp_path / "flat.mp4", [np.zeros((0, 64, 3), np.uint8)], fps=10)
    assert not (tmp_path / "flat.mp4").exists()


def test_cli_render_writes_the_videos_it_names(tmp_path):
    """Exit 0 means every named file is there and decodes; --episodes is the number of videos."""
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-m", "continuum_mj.cli", "render", "shipped", "--episodes", "2",
                          "--horizon", "3", "--frames-per-step", "1", "--width", "96", "--height", "64",
                          "--format", "gif", "--no-progress", "--out", str(tmp_path / "v")],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    named = [line.split("wrote ")[1] for line in out.stdout.splitlines() if "wrote " in line]
    assert [p.rsplit("/", 1)[1] for p in named] == ["episode0000_kinematic.gif", "episode0001_kinematic.gif"]
    for path in named:
        assert iio.imread(path).shape[1:3] == (64, 96)
