"""Headless rendering speed at 640x480 on both backends, and the time for one 200-step episode video.

    python scripts/bench_render.py

Target (issue 5): >= 20 frames/s at 640x480 on this CPU.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np
from benchmarking import machine_line, print_table

from continuum_mj.control.baselines import JacobianController
from continuum_mj.evaluation.protocol import EvalProtocol
from continuum_mj.render.episodes import episode_frames
from continuum_mj.render.scene import SceneRenderer, write_video
from continuum_mj.spec import RobotSpec


def main() -> None:
    import os

    print(f"machine: {machine_line()}, MUJOCO_GL={os.environ.get('MUJOCO_GL')}")
    robot = RobotSpec()
    starts, goals = EvalProtocol(episodes=1).episodes_for(robot)
    renderer = SceneRenderer(robot, width=640, height=480)
    policy = JacobianController(robot)
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        for backend in ("kinematic", "mujoco"):
            start = time.perf_counter()
            frames = episode_frames(policy, renderer, starts[0], goals[0], backend=backend, rung="default",
                                    horizon=200, frames_per_step=4)
            rendered = time.perf_counter() - start
            start = time.perf_counter()
            write_video(Path(folder) / f"{backend}.mp4", frames, fps=40)
            encoded = time.perf_counter() - start
            rows.append([backend, len(frames), f"{len(frames) / rendered:.1f}", f"{rendered:.1f}", f"{encoded:.1f}",
                         f"{rendered + encoded:.1f}"])
        # Frame drawing alone (no simulation): the renderer's own throughput.
        angles = renderer.layout.joint_angles(np.array([5.0, 2.0, 8.0]))
        count, start = 0, time.perf_counter()
        while time.perf_counter() - start < 2.0:
            renderer.draw(angles, goals[0], ghost_kappa=np.array([5.0, 2.0, 8.0]), text=["x"])
            count += 1
        draw_fps = count / (time.perf_counter() - start)
    renderer.close()
    print("\none 200-step episode, 4 frames per control step (801 frames), 640x480")
    print_table(["backend", "frames", "frames/s (sim + render)", "render s", "mp4 encode s", "total s"], rows)
    print(f"\ndrawing only: {draw_fps:.1f} frames/s at 640x480")


if __name__ == "__main__":
    main()
