"""The calibration's report: ``continuum-mj calibrate --robot ROBOT --data DIR --out OUT``.

    from continuum_mj.reports.calibration import calibrate
    report = calibrate("ftdcr_v4", "assets/recordings/opencr_ftdcr_v4", "runs/calibrated_v4")

Runs `continuum_mj.calibration.run.run_calibration` and writes into OUT, nothing until all is
computed, each file whole (a temporary file and a rename, under the folder's lock),
``report.json`` last (its presence says the rest is whole):

- ``report.json``: ``{"nominal": {"train": {"rmse_mm", "rmse_unaligned_mm", ...}, "val": {...},
  "loop_width_mm": {servo: mm}}, "calibrated": {...}, "measured_loop_width_mm", "geometry",
  "parameters", "fit", "wall_s", ...}``;
- ``report.md``: the same as tables;
- ``robot_nominal.yaml`` and ``robot_calibrated.yaml``: robot descriptions like any other
  (`continuum_mj.robots.description.load_robot` reads them);
- ``figures/paths.png`` (the simulated over the measured tip paths, held-out recording),
  ``figures/loops.png`` (each pull's hysteresis loop, measured and simulated) and
  ``figures/patterns.png`` (the error per pattern, nominal and calibrated).

The shipped calibration of FTDCR v4 is ``assets/reports/calibration/ftdcr_v4`` (its robot is
``assets/robots/ftdcr_v4_calibrated.yaml``); ``docs/pages/robot.md`` shows its table
(``python scripts/update_docs.py``).
"""

from __future__ import annotations

import io
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from continuum_mj.calibration.geometry import pulls
from continuum_mj.calibration.run import Calibration, run_calibration
from continuum_mj.io import (
    atomic_write_bytes,
    atomic_write_json,
    atomic_write_text,
    folder_lock,
)
from continuum_mj.robots.description import RobotDescription

# Issue 32's targets, with the anchors it measured with OpenCR-MuJoCo's own code on the v4 data.
TARGETS = (  # (what, the report's value, target, comparison, anchor)
    ("held-out tip RMSE, aligned (mm)", lambda r: r["calibrated"]["val"]["rmse_mm"], 6.0, "<=",
     "9.39 (OpenCR-MuJoCo calibrated on this recording)"),
    ("calibration wall time (s)", lambda r: r["wall_s"], 900.0, "<=", "11 worker processes"),
    ("replay, s per settled pose", lambda r: r["calibrated"]["val"]["seconds_per_pose"], 0.056 / 5, "<=",
     "0.056 (5 times faster)"),
)
HEADER = "# A robot description written by continuum-mj calibrate (continuum_mj.calibration); SI units.\n"
COLOURS = {"measured": "black", "nominal": "tab:orange", "calibrated": "tab:blue"}


def calibrate(robot: str | Path | RobotDescription, data: str | Path, out: str | Path, workers: int | None = None,
              progress: bool = True) -> dict:
    """Calibrate and write OUT (module docstring); the report."""
    done = run_calibration(robot, data, workers=workers, progress=progress)
    write_calibration(done, out)
    return done.report


def write_calibration(done: Calibration, out: str | Path) -> Path:
    images = {"paths.png": paths_figure(done), "loops.png": loops_figure(done), "patterns.png": patterns_figure(done)}
    out = Path(out)
    with folder_lock(out):
        for name, image in images.items():
            atomic_write_bytes(out / "figures" / name, image)
        atomic_write_text(out / "robot_nominal.yaml", HEADER + done.nominal.replace(calibrated="robot_calibrated.yaml").to_yaml())
        atomic_write_text(out / "robot_calibrated.yaml", HEADER + done.calibrated.to_yaml())
        atomic_write_text(out / "report.md", markdown(done.report))
        atomic_write_json(out / "report.json", done.report)
    return out


def table(report: dict) -> str:
    """The headline table: tip RMSE (mm) of both robots on both recordings, and the loop widths."""
    lines = ["| robot | train, aligned | train, unaligned | held-out, aligned | held-out, unaligned | "
             "pull loop width, mean (measured " f"{np.mean(list(report['measured_loop_width_mm'].values())):.1f}) |",
             "|---|---|---|---|---|---|"]
    for name in ("nominal", "calibrated"):
        entry = report[name]
        lines.append(f"| {name} | {entry['train']['rmse_mm']:.2f} | {entry['train']['rmse_unaligned_mm']:.2f} | "
                     f"{entry['val']['rmse_mm']:.2f} | {entry['val']['rmse_unaligned_mm']:.2f} | "
                     f"{np.mean(list(entry['loop_width_mm'].values())):.1f} |")
    return "\n".join(lines)


def markdown(report: dict) -> str:
    fitted, start = report["parameters"]["fitted"], report["parameters"]["start"]
    servos = report["measured_loop_width_mm"]
    lines = [f"# Calibration of {report['robot']}", "",
             f"From `{report['data']}`: {report['rows']['pull']} pull, {report['rows']['train']} training and "
             f"{report['rows']['val']} held-out rows. Tip RMSE in mm; *aligned* subtracts the mean offset between "
             "the simulated and the measured path (OpenCR-MuJoCo's metric), *unaligned* does not; both in the "
             "frame fitted on the training recording.", "", table(report), "",
             f"Wall time {report['wall_s']:.0f} s on {report['cores']} cores ({report['fit']['replays']} replays of "
             f"the training recording in {report['fit']['seconds']:.0f} s); a settled pose replays in "
             f"{report['calibrated']['val']['seconds_per_pose'] * 1000:.1f} ms.", "",
             "## The geometric step (from the pulls)", "",
             f"Tendons' servos, in tendon order: {', '.join(report['geometry']['servos'])}; twist "
             f"{report['geometry']['twist_deg']:.1f} deg; assignment mismatch {report['geometry']['mismatch']:.3f} "
             f"(the best with any servo in another segment: {report['geometry']['runner_up']:.3f}).", "",
             f"Spacer disks: {report['fit']['disks_per_segment']} per segment, chosen on the training recording "
             f"(train RMSE after the search: " + ", ".join(f"{d} disks {v:.2f} mm" for d, v in
                                                         report['fit']['disks_tried'].items()) + ").", "",
             "## Fitted parameters", "", "| parameter | start | fitted |", "|---|---|---|"]
    lines += [f"| {name} | {start[name]:.4g} | {fitted[name]:.4g} |" for name in fitted]
    lines += ["", "## Targets (issue 32)", "", "| measure | this calibration | target | met | OpenCR-MuJoCo |",
              "|---|---|---|---|---|"]
    for what, value, target, _, anchor in TARGETS:
        got = value(report)
        lines.append(f"| {what} | {got:.4g} | <= {target:.4g} | {'yes' if got <= target else 'no'} | {anchor} |")
    lines += ["", "## Hysteresis: each pull's loop width (mm)", "", "| servo | measured | nominal | calibrated |",
              "|---|---|---|---|"]
    lines += [f"| {servo} | {servos[servo]:.1f} | {report['nominal']['loop_width_mm'][servo]:.1f} | "
              f"{report['calibrated']['loop_width_mm'][servo]:.1f} |" for servo in servos]
    lines += ["", "## Error per pattern (mm, aligned)", "", "| recording | pattern | nominal | calibrated |",
              "|---|---|---|---|"]
    for part in ("train", "val"):
        for pattern, value in report["calibrated"][part]["per_pattern_mm"].items():
            lines.append(f"| {part} | {pattern} | {report['nominal'][part]['per_pattern_mm'][pattern]:.2f} | "
                         f"{value:.2f} |")
    return "\n".join(lines) + "\n"


def _png(figure) -> bytes:
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=150, bbox_inches="tight")
    plt.close(figure)
    return buffer.getvalue()


def paths_figure(done: Calibration) -> bytes:
    """The held-out recording's tip path, measured and simulated, seen from above and from the side."""
    val = done.recordings["val"]
    paths = {"measured": val.tips, **{n: done.markers[n]["val"] for n in ("nominal", "calibrated")}}
    return tip_paths_figure(paths, "held-out recording",
                            f"{done.report['robot']}: tip paths, held-out aligned RMSE nominal "
                            f"{done.report['nominal']['val']['rmse_mm']:.1f} mm, calibrated "
                            f"{done.report['calibrated']['val']['rmse_mm']:.1f} mm")


def tip_paths_figure(paths: dict[str, np.ndarray], what: str, title: str) -> bytes:
    """Tip paths ({name: (T, 3) m}, the measured one named "measured") from above and from the side."""
    figure, axes = plt.subplots(1, 2, figsize=(11, 5))
    for name, points in paths.items():
        mm = points * 1000
        style = dict(color=COLOURS.get(name, "tab:blue"), lw=1.6 if name == "measured" else 1.0, label=name)
        axes[0].plot(mm[:, 0], mm[:, 1], **style)
        axes[1].plot(mm[:, 0], mm[:, 2], **style)
    for ax, (x, y) in zip(axes, (("x", "y"), ("x", "z"))):
        ax.set_xlabel(f"{x} (mm)")
        ax.set_ylabel(f"{y} (mm)")
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
    axes[0].set_title(f"{what}, from above")
    axes[1].set_title("from the side")
    axes[0].legend()
    figure.suptitle(title)
    return _png(figure)


def loops_figure(done: Calibration) -> bytes:
    """Each pull's tip distance from its start against its servo's command: the hysteresis loops."""
    pull = done.recordings["pull"]
    found = pulls(pull)
    columns = min(len(found), 3)
    rows = -(-len(found) // columns)
    figure, axes = plt.subplots(rows, columns, figsize=(4 * columns, 3 * rows), squeeze=False)
    for ax, one in zip(axes.ravel(), found):
        command = pull.commands[one.rows, one.servo] * 1000
        for name, points in (("measured", pull.tips), *((n, done.markers[n]["pull"]) for n in ("nominal", "calibrated"))):
            moved = np.linalg.norm(points[one.rows] - points[one.rows[0]], axis=1) * 1000
            ax.plot(command, moved, color=COLOURS[name], lw=1.4 if name == "measured" else 1.0, marker=".", ms=3,
                    label=name)
        ax.set_title(f"{pull.servos[one.servo]} pulled", fontsize=9)
        ax.set_xlabel("command (mm)")
        ax.set_ylabel("tip moved (mm)")
        ax.grid(alpha=0.3)
    for ax in axes.ravel()[len(found):]:
        ax.axis("off")
    axes[0, 0].legend(fontsize=8)
    figure.suptitle("single-tendon pulls: the hysteresis loops")
    return _png(figure)


def patterns_figure(done: Calibration) -> bytes:
    """The aligned tip RMSE per pattern, nominal and calibrated, training and held-out patterns."""
    labels, values = [], {"nominal": [], "calibrated": []}
    for part in ("train", "val"):
        for pattern in done.report["calibrated"][part]["per_pattern_mm"]:
            labels.append(f"{'held-out: ' if part == 'val' else ''}{pattern}")
            for name in values:
                values[name].append(done.report[name][part]["per_pattern_mm"][pattern])
    figure, ax = plt.subplots(figsize=(max(8, 0.4 * len(labels)), 4.5))
    x = np.arange(len(labels))
    for offset, name in ((-0.2, "nominal"), (0.2, "calibrated")):
        ax.bar(x + offset, values[name], width=0.4, color=COLOURS[name], label=name)
    ax.set_xticks(x, labels, rotation=70, ha="right", fontsize=8)
    ax.set_ylabel("tip RMSE, aligned (mm)")
    ax.grid(axis="y", alpha=0.3)
    ax.legend()
    figure.suptitle("error per pattern")
    return _png(figure)
