"""How far a simulated tip path is from a measured one.

- `rmse`: the tip RMSE (Euclidean per sample, root of the mean square), unaligned and after
  subtracting the mean offset between the two paths (OpenCR-MuJoCo's metric: it forgives a
  constant shift, such as a base position mis-measured or a rest shape the hardware keeps).
- `per_pattern`: the aligned error's RMSE for each pattern of a recording.
- `loop_widths`: for each single-tendon pull, the widest gap between its loading and its unloading
  branch at the same command (the hysteresis loop's width), interpolated at `LOOP_LEVELS` command
  levels strictly inside the range both branches cover.
"""

from __future__ import annotations

import numpy as np

from continuum_mj.calibration.geometry import Pull
from continuum_mj.calibration.recordings import Recording

LOOP_LEVELS = 12
MM = 1000.0


def rmse(simulated: np.ndarray, measured: np.ndarray) -> dict[str, float]:
    """{"rmse_mm": aligned, "rmse_unaligned_mm", "offset_mm": the mean offset removed}."""
    error = simulated - measured
    offset = error.mean(axis=0)
    return {"rmse_mm": float(np.sqrt(((error - offset) ** 2).sum(axis=1).mean()) * MM),
            "rmse_unaligned_mm": float(np.sqrt((error ** 2).sum(axis=1).mean()) * MM),
            "offset_mm": [float(v * MM) for v in offset]}


def per_pattern(recording: Recording, simulated: np.ndarray) -> dict[str, float]:
    """Aligned RMSE (mm) per pattern, the direction suffix (``_dir<deg>``) dropped, in order of appearance."""
    error = simulated - recording.tips
    error = error - error.mean(axis=0)
    groups: dict[str, list[float]] = {}
    for pattern, e in zip(recording.patterns, (error ** 2).sum(axis=1)):
        groups.setdefault(pattern.split("_dir")[0], []).append(float(e))
    return {name: float(np.sqrt(np.mean(values)) * MM) for name, values in groups.items()}


def loop_width(commands: np.ndarray, tips: np.ndarray) -> float:
    """The widest loading-unloading gap (mm) of one pull: commands (rows,) of the pulled servo."""
    top = int(np.argmax(commands))
    up, down = slice(0, top + 1), slice(top, len(commands))
    low = max(commands[up].min(), commands[down].min())
    widest = 0.0
    for level in np.linspace(low, commands[top], LOOP_LEVELS)[1:-1]:
        branches = []
        for branch in (up, down):
            c, p = commands[branch], tips[branch]
            order = np.argsort(c, kind="stable")
            branches.append([np.interp(level, c[order], p[order, axis]) for axis in range(3)])
        widest = max(widest, float(np.linalg.norm(np.subtract(*branches))))
    return widest * MM


def loop_widths(recording: Recording, pulls: list[Pull], tips: np.ndarray) -> dict[str, float]:
    """Each pull's loop width (mm), keyed by the servo pulled (the widest if pulled more than once)."""
    out: dict[str, float] = {}
    for pull in pulls:
        name = recording.servos[pull.servo]
        width = loop_width(recording.commands[pull.rows, pull.servo], tips[pull.rows])
        out[name] = max(out.get(name, 0.0), width)
    return out
