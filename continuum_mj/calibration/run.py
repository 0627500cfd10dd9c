"""A calibration: a robot description and its three recordings in, the nominal and the calibrated robot
scored on them out (``continuum-mj calibrate`` runs it and writes its report:
`continuum_mj.reports.calibration`).

    from continuum_mj.calibration.run import run_calibration
    done = run_calibration("ftdcr_v4", "assets/recordings/opencr_ftdcr_v4")
    done.report["calibrated"]["val"]["rmse_mm"]       # the held-out tip RMSE, mm, aligned
    done.calibrated                                   # a RobotDescription

1. Load and check the recordings (`recordings`) and that their servos are the description's
   tendons in number.
2. The geometric step on the pulls (`geometry.identify`): which servo drives which tendon, the
   twist, the base's rotation.  The *nominal* robot is the description with these (its physics as
   given), its frame and marker offset fitted on the training recording.
3. The physical fit on the training recording (`fit.fit_physics`): the *calibrated* robot.
4. Both robots replay the training and the held-out recordings from straight, in order; each
   is scored (`metrics`: tip RMSE aligned and unaligned, per pattern, the pulls' loop widths
   against the measured ones) in the frame fitted on the training recording.

Nothing is written here: `continuum_mj.reports.calibration.write_calibration` writes it.
"""

from __future__ import annotations

import dataclasses
import math
import os
import platform
import sys
import time
from pathlib import Path

from continuum_mj.calibration import fit as physics
from continuum_mj.calibration.geometry import identify, pulls
from continuum_mj.calibration.metrics import loop_widths, per_pattern, rmse
from continuum_mj.calibration.recordings import Recording, load_recordings
from continuum_mj.robots.description import RobotDescription, load_robot


def _log(message: str) -> None:
    print(f"calibrate: {message}", file=sys.stderr, flush=True)


def score(description: RobotDescription, recordings: dict, found_pulls) -> tuple[dict, dict]:
    """(scores, markers): the description's replays of train and val, scored (module docstring)."""
    scores, markers = {}, {}
    for part in ("train", "val"):
        replayed = physics.replay(description, recordings[part])
        markers[part] = replayed.markers
        scores[part] = {**rmse(replayed.markers, recordings[part].tips),
                        "per_pattern_mm": per_pattern(recordings[part], replayed.markers),
                        "seconds_per_pose": replayed.seconds / len(recordings[part])}
    pull = recordings["pull"]
    pulled = physics.replay(description, pull)
    markers["pull"] = pulled.markers
    scores["loop_width_mm"] = loop_widths(pull, found_pulls, pulled.markers)
    return scores, markers


@dataclasses.dataclass(frozen=True)
class Calibration:
    """What `run_calibration` found: the report (JSON-ready), both robots, the recordings and each
    robot's replayed markers ({"nominal" | "calibrated": {"pull" | "train" | "val": (T, 3) m}})."""

    report: dict
    nominal: RobotDescription
    calibrated: RobotDescription
    recordings: dict[str, Recording]
    markers: dict[str, dict[str, "object"]]


def run_calibration(robot: str | Path | RobotDescription, data: str | Path, workers: int | None = None,
                    progress: bool = True) -> Calibration:
    """Calibrate ``robot`` on the recordings in the folder ``data`` (module docstring)."""
    began = time.perf_counter()
    say = _log if progress else (lambda message: None)
    description = load_robot(robot)
    recordings = load_recordings(data)
    servos = recordings["train"].servos
    if len(servos) != description.tendons:
        raise ValueError(f"recordings {data}: {len(servos)} servos {list(servos)} for robot {description.name}'s "
                         f"{description.tendons} tendons ({description.segments} segments x "
                         f"{description.tendons_per_segment})")
    say(f"{description.name}: {len(recordings['pull'])} pull, {len(recordings['train'])} train, "
        f"{len(recordings['val'])} held-out rows")
    geometry = identify(description, recordings["pull"])
    say(f"geometric step: tendons' servos {list(geometry.servos)}, twist {math.degrees(geometry.twist):.1f} deg "
        f"(mismatch {geometry.mismatch:.3f}, the next best assignment {geometry.runner_up:.3f})")
    nominal, _ = physics.framed(description.replace(servos=list(geometry.servos), segment_twist=geometry.twist),
                                recordings["train"])
    fitted = physics.fit_physics(nominal, recordings["train"], workers=workers, progress=say)
    calibrated = fitted.description.replace(name=f"{description.name}_calibrated", calibrated=None)
    found_pulls = pulls(recordings["pull"])
    results, markers = {}, {}
    for name, model in (("nominal", nominal), ("calibrated", calibrated)):
        results[name], markers[name] = score(model, recordings, found_pulls)
        say(f"{name}: train RMSE {results[name]['train']['rmse_mm']:.2f} mm, held-out "
            f"{results[name]['val']['rmse_mm']:.2f} mm (aligned); unaligned "
            f"{results[name]['train']['rmse_unaligned_mm']:.2f} / {results[name]['val']['rmse_unaligned_mm']:.2f} mm")
    report = {
        "robot": description.name, "data": str(data),
        "rows": {part: len(r) for part, r in recordings.items()},
        "geometry": {"servos": list(geometry.servos), "twist_deg": math.degrees(geometry.twist),
                     "mismatch": geometry.mismatch, "runner_up": geometry.runner_up,
                     "axis": [float(v) for v in geometry.axis]},
        "nominal": results["nominal"], "calibrated": results["calibrated"],
        "measured_loop_width_mm": loop_widths(recordings["pull"], found_pulls, recordings["pull"].tips),
        "parameters": {"start": fitted.start, "fitted": fitted.values},
        "fit": {"replays": fitted.evaluations, "seconds": fitted.seconds, "disks_tried": fitted.disks,
                "disks_per_segment": calibrated.disks},
        "wall_s": time.perf_counter() - began, "cores": os.cpu_count(), "python": platform.python_version(),
    }
    return Calibration(report=report, nominal=nominal, calibrated=calibrated, recordings=recordings,
                       markers=markers)
