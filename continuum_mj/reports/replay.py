"""A real robot's recording replayed in the env: ``continuum-mj replay --robot ROBOT --data DIR --out OUT``.

    from continuum_mj.reports.replay import replay_recording, write_replay
    done = replay_recording("ftdcr_v4", "assets/recordings/opencr_ftdcr_v4", "val")
    write_replay(done, "results/replay_v4")

The env (``ContinuumReach3D-v0`` on the tendon robot, MuJoCo backend, the rung asked for: by
default the robot's calibrated model) is driven by the recording's servo commands, row by row and in
order from the straight robot (each row a settled pose, `TendonBackend.pose_tendons`), the servos
put in the description's tendon order by its ``servos`` (which a calibration identifies).  The
simulated marker is carried into the motion-capture frame by the description's base, so it lies
over the measured one.  Nothing is fitted here: the error is the model's, on the recording chosen
(``val``, the held-out one, by default).

Written into OUT (each file whole, under the folder's lock, ``replay.json`` last):
``replay.json`` (the tip RMSE aligned and unaligned, mm, `continuum_mj.calibration.metrics`,
per pattern, the seconds per pose), ``figures/paths.png`` (the measured and the simulated paths
from above and from the side), ``paths.csv`` (both paths, mm, per row); the command's ``--video``
adds a video drawn by `continuum_mj.render.replay`.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import time
from pathlib import Path
from typing import Callable

import numpy as np

from continuum_mj.calibration.metrics import per_pattern, rmse
from continuum_mj.calibration.recordings import Recording, load_recordings
from continuum_mj.envs.env import ContinuumEnv
from continuum_mj.io import (
    atomic_write_bytes,
    atomic_write_json,
    atomic_write_text,
    folder_lock,
)
from continuum_mj.reports.calibration import tip_paths_figure

RECORDINGS = ("pull", "train", "val")


@dataclasses.dataclass(frozen=True)
class Replay:
    """A recording replayed in the env: the measured and the simulated markers (T, 3), m, capture frame."""

    robot: str
    rung: str
    recording: Recording
    simulated: np.ndarray
    seconds: float

    @property
    def report(self) -> dict:
        return {"robot": self.robot, "rung": self.rung, "recording": self.recording.name, "rows": len(self.recording),
                **rmse(self.simulated, self.recording.tips), "per_pattern_mm": per_pattern(self.recording, self.simulated),
                "seconds_per_pose": self.seconds / len(self.recording)}


def replay_recording(robot, data: str | Path, which: str = "val", rung: str | None = None,
                     on_pose: Callable[[ContinuumEnv, Recording, int, np.ndarray], None] | None = None) -> Replay:
    """Drive the env with recording ``which`` of DIR ``data`` (module docstring).  ``on_pose(env,
    recording, row, marker)`` is called after every settled row (the marker in the robot frame): a
    video's frames."""
    if which not in RECORDINGS:
        raise ValueError(f"recording must be one of {list(RECORDINGS)}, got {which!r}")
    recording = load_recordings(data)[which]
    env = ContinuumEnv("mujoco", task="reach3d", robot=robot, rung=rung)
    try:
        backend, description = env.backend, env.backend.description
        if description.servos is None:
            raise ValueError(f"robot {description.name} names no servos (which servo drives which tendon): "
                             f"calibrate it (continuum-mj calibrate) or replay its calibrated rung")
        commands = recording.reorder(description.servos)
        env.reset(options={"kappa": np.zeros(env.robot.n_curvatures)})
        backend.robot.reset()  # straight, every tendon at its straight length: where a recording starts
        markers = np.empty((len(commands), 3))
        began = time.perf_counter()
        for row, command in enumerate(commands):
            markers[row] = backend.pose_tendons(command)
            if on_pose is not None:
                on_pose(env, recording, row, markers[row])
        seconds = time.perf_counter() - began
        simulated = backend.robot.to_lab(markers)
        return Replay(robot=description.name, rung=env.rung.name, recording=recording, simulated=simulated,
                      seconds=seconds)
    finally:
        env.close()


def write_replay(done: Replay, out: str | Path) -> dict[str, Path]:
    """Write OUT (module docstring); the paths written."""
    out = Path(out)
    report = done.report
    figure = tip_paths_figure({"measured": done.recording.tips, done.rung: done.simulated},
                              f"{done.recording.name}",
                              f"{done.robot} ({done.rung}) replaying {done.recording.name}: aligned RMSE "
                              f"{report['rmse_mm']:.1f} mm, unaligned {report['rmse_unaligned_mm']:.1f} mm")
    buffer = io.StringIO()
    writer = csv.writer(buffer)
    writer.writerow(["row", "pattern_label", "measured_x_mm", "measured_y_mm", "measured_z_mm",
                     "simulated_x_mm", "simulated_y_mm", "simulated_z_mm"])
    for row, (label, measured, simulated) in enumerate(zip(done.recording.labels, done.recording.tips, done.simulated)):
        writer.writerow([row, label, *(f"{v * 1000:.3f}" for v in measured), *(f"{v * 1000:.3f}" for v in simulated)])
    paths = {"figure": out / "figures" / "paths.png", "csv": out / "paths.csv", "json": out / "replay.json"}
    with folder_lock(out):
        atomic_write_bytes(paths["figure"], figure)
        atomic_write_text(paths["csv"], buffer.getvalue())
        atomic_write_json(paths["json"], report)  # last: the rest is whole
    return paths
