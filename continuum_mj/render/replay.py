"""The video of a recording replayed in the env (``continuum-mj replay --video``): the MuJoCo robot in
every settled pose of the recording, the measured marker (motion capture) as a ball, the measured
path dotted and the simulated marker's trail (the last `WINDOW` rows of each), and the error on each frame, all in the robot frame
(the measured points carried there by the description's base).  The replay itself is
`continuum_mj.reports.replay.replay_recording`'s."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from continuum_mj.progress import progress_bar
from continuum_mj.render.scene import SceneRenderer, write_video
from continuum_mj.reports.replay import Replay, replay_recording

MARKER_RADIUS = 0.004  # m: the measured marker's ball
WINDOW = 30            # rows of the paths drawn behind the present one (the whole recording is a tangle)


def replay_video(robot, data: str | Path, path: str | Path, which: str = "val", rung: str | None = None, *,
                 every: int = 1, fps: float = 10.0, width: int = 640, height: int = 480, camera: str = "overview",
                 progress: bool = True) -> tuple[Replay, Path]:
    """Replay recording ``which`` of DIR ``data`` in the env and write its video to ``path`` (.mp4 or
    .gif), a frame every ``every`` rows; (the replay, the video's path)."""
    if not isinstance(every, int) or isinstance(every, bool) or every < 1:
        raise ValueError(f"every must be a whole number of rows >= 1, got {every!r}")
    frames: list[np.ndarray] = []
    state: dict = {}

    def on_pose(env, recording, row: int, marker: np.ndarray) -> None:
        if not state:  # the first pose: the scene, the measured path in the robot frame
            rotation, position = env.backend.robot.base
            state["measured"] = (recording.tips - position) @ rotation
            renderer = state["renderer"] = SceneRenderer(env.robot, width=width, height=height, camera=camera)
            renderer.set_tolerance(MARKER_RADIUS)
            renderer.names = {"goal": "measured marker (motion capture)", "trail": f"simulated marker, last {WINDOW} rows",
                              "path": f"measured marker, last {WINDOW} rows"}
            state["bar"] = progress_bar(total=len(recording), desc="replay", unit="pose", disable=not progress)
        renderer, measured = state["renderer"], state["measured"]
        renderer.trail = (renderer.trail + [marker.copy()])[-WINDOW:]
        state["bar"].update(1)
        if row % every:
            return
        renderer.path = measured[max(0, row + 1 - WINDOW):row + 1]
        error = np.linalg.norm(marker - measured[row]) * 1000
        label = recording.labels[row]
        text = [f"{env.backend.description.name} ({env.rung.name}) replaying {recording.name}",
                f"row {row}: {label}", f"simulated - measured marker {error:.1f} mm"]
        frames.append(renderer.draw(renderer.joint_angles_of(env.backend), measured[row], text=text))

    try:
        done = replay_recording(robot, data, which, rung, on_pose=on_pose)
    finally:
        if "renderer" in state:
            state["bar"].close()
            state["renderer"].close()
    return done, write_video(path, frames, fps)

