"""Refresh the tables of the README and the documentation site from the files the commands
wrote and from the code (no hand-copied numbers).

    python scripts/update_docs.py [--check]

Each block of README.md and of docs/pages/*.md between ``<!-- generated: NAME -->`` and
``<!-- end: NAME -->`` is replaced by what NAME stands for: the table(s) of a report in
``assets/reports/`` (``BLOCKS``), a table made from a folder of runs (``FOLDER_BLOCKS``), or a
table made from the code (``CODE_BLOCKS``: the ladder's rungs, the index of the reports).  With
``--check`` nothing is written and the exit code says whether every document is current
(``tests/test_docs.py`` runs that check).  To refresh a result, re-run the command recorded
beside its block, copy its output folder's report to ``assets/reports/``, run this.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

from continuum_mj.evaluation.protocol import rung_of, summary_label
from continuum_mj.ladder import LADDER, TENDON_LADDER

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "assets" / "reports"
# block name -> (report file, which tables of it: indices of the markdown tables in the file)
BLOCKS = {
    "headline": ("leaderboard/leaderboard.md", (0,)),
    "cosserat": ("cosserat/cosserat.md", (0,)),
    "calibration_v4": ("calibration/ftdcr_v4/report.md", (0,)),
    "ladder": ("ladder/gap.md", (0, 1)),
    "sweep_tip_mass": ("sweep_tip_mass/sweep.md", (0,)),
    "sweep_latency": ("sweep_latency/sweep.md", (0,)),
    "methods": ("methods/methods.md", (0,)),
    "methods_ppo": ("methods_ppo/methods.md", (0,)),
    "hysteresis": ("hysteresis/leaderboard.md", (0, 1)),
    "plant_surrogate": ("plant_surrogate/surrogate.md", (0,)),
    "leaderboard": ("leaderboard/leaderboard.md", (0, 1)),
    "ladder_pose": ("tasks/pose/gap.md", (0,)),
    "leaderboard_pose": ("tasks/pose/leaderboard.md", (0, 1)),
    "methods_pose": ("tasks/pose/methods/methods.md", (0, 1)),
    "ladder_pose_robust": ("tasks/pose/robust/gap.md", (0,)),
    "methods_obstacles": ("tasks/obstacles/methods/methods.md", (0, 1)),
    "ladder_track": ("tasks/track/gap.md", (0,)),
    "leaderboard_track": ("tasks/track/leaderboard.md", (0, 1)),
    "ladder_track_robust": ("tasks/track/robust/gap.md", (0,)),
    "methods_track": ("tasks/track/methods/methods.md", (0, 1)),
    "ladder_obstacles": ("tasks/obstacles/gap.md", (0,)),
    "leaderboard_obstacles": ("tasks/obstacles/leaderboard.md", (0, 1)),
    "leaderboard_obstacles_baselines": ("tasks/obstacles/baselines/leaderboard.md", (0, 1)),
    "ladder_reach3d": ("tasks/reach3d/gap.md", (0,)),
    "leaderboard_reach3d": ("tasks/reach3d/leaderboard.md", (0, 1)),
    "ladder_reach3d_robust": ("tasks/reach3d/robust/gap.md", (0,)),
    "methods_reach3d": ("tasks/reach3d/methods/methods.md", (0,)),
    "gap_ftdcr_v4": ("robots/ftdcr_v4/gap/gap.md", (0,)),
    "methods_ftdcr_v4": ("robots/ftdcr_v4/methods/methods.md", (0,)),
    "sweep_ftdcr_v4": ("robots/ftdcr_v4/sweep_servo_stiffness/sweep.md", (0,)),
}


def precision_table(folder: Path) -> str:
    lines = ["| variant | model | success 1 cm | final ≤ 5 mm | final ≤ 2 mm | final ≤ 1 mm | median mm | "
             "p95 mm | training |", "|---|---|---|---|---|---|---|---|---|"]
    for run in sorted(p for p in folder.iterdir() if p.is_dir()):
        about = (run / "about.txt").read_text().splitlines()
        wall = (run / "evaluations.csv").read_text().strip().splitlines()[-1].split(",")
        training = f"{int(wall[0]):,} steps, {float(wall[1]):.0f} s"
        for name in ("kinematic", "mujoco_default"):
            path = run / f"{name}.json"
            if not path.is_file():
                continue
            s = json.loads(path.read_text())
            at = s["success_final_at"]
            lines.append(f"| {about[0]} | {summary_label(s)} | {s['success_final']['value'] * 100:.1f}% | "
                         + " | ".join(f"{at[k]['value'] * 100:.1f}%" for k in ("5 mm", "2 mm", "1 mm"))
                         + f" | {s['final_distance_mm']['median']:.2f} | {s['final_distance_mm']['p95']:.2f} | "
                         f"{training} |")
    return "\n".join(lines)


def tasks_table(folder: Path) -> str:
    """One row per task of the suite: its shipped policy, training cost and headline numbers on
    kinematic and MuJoCo ``default``, from each task folder's about.txt (the policy's name, then
    the training command), evaluations.csv (the run's validation log) and gap.json."""
    lines = ["| task | shipped policy | training | model | success (final) | task metric |",
             "|---|---|---|---|---|---|"]
    for task in sorted(p for p in folder.iterdir() if p.is_dir()):
        about = (task / "about.txt").read_text().splitlines()
        wall = (task / "evaluations.csv").read_text().strip().splitlines()[-1].split(",")
        training = f"{int(wall[0]):,} steps, {float(wall[1]) / 60:.1f} min"
        summaries = json.loads((task / "gap.json").read_text())["reports"][0]["summaries"]
        for s in summaries:
            if s["backend"] == "mujoco" and rung_of(s) != "default":
                continue
            label = summary_label(s)
            lo, hi = s["success_final"]["ci95"]
            lines.append(f"| {task.name} | `{about[0]}` | {training} | {label} | "
                         f"{s['success_final']['value'] * 100:.1f}% [{lo * 100:.1f}, {hi * 100:.1f}] | "
                         f"{_task_metric(s)} |")
    return "\n".join(lines)


def _task_metric(summary) -> str:
    if "final_angle_error_deg" in summary:
        return f"final angle error median {summary['final_angle_error_deg']['median']:.2f}°"
    if "tracking_error_mm" in summary:
        error = summary["tracking_error_mm"]
        return f"tracking error mean {error['mean']:.2f} mm, p95 {error['p95']:.2f} mm"
    if "collisions" in summary:
        return f"episodes with a collision {summary['collisions']['value'] * 100:.1f}%"
    return "—"


# Blocks built from a folder of runs: each subfolder holds about.txt (a description line, then
# the training command), evaluations.csv (the run's validation log: its last wall time is the
# training time) and the run's summaries (precision: the `continuum-mj evaluate` JSONs; tasks:
# the `continuum-mj gap` report).
FOLDER_BLOCKS = {"precision": ("precision", precision_table), "tasks": ("tasks", tasks_table)}


def rungs_table() -> str:
    """The gap ladder at a glance, from `continuum_mj.ladder` itself."""
    return "\n".join(["| rung | what it models |", "|---|---|"]
                     + [f"| `{rung.name}` | {rung.doc} |" for rung in LADDER])


def reports_index() -> str:
    """Every report in assets/reports/, with the figures beside it (the results page's index)."""
    lines = ["| report | figures |", "|---|---|"]
    for report in sorted(RESULTS.rglob("*.md")):
        folder = report.parent
        figures = sorted((folder / "figures").glob("*.png")) if (folder / "figures").is_dir() else []
        rel = report.relative_to(RESULTS).as_posix()
        links = ", ".join(f"[{f.stem}](reports/{f.relative_to(RESULTS).as_posix()})" for f in figures) or "—"
        lines.append(f"| `assets/reports/{rel}` | {links} |")
    return "\n".join(lines)


def tendon_rungs_table() -> str:
    """A tendon robot's rungs, from `continuum_mj.ladder.TENDON_LADDER` itself."""
    return "\n".join(["| rung | what it models | sensing |", "|---|---|---|"]
                     + [f"| `{rung.name}` | {rung.doc} | {', '.join(f'{k}={v}' for k, v in rung.sensing.items()) or 'perfect'} |"
                        for rung in TENDON_LADDER])


CODE_BLOCKS = {"rungs": rungs_table, "tendon_rungs": tendon_rungs_table, "reports": reports_index}


def tables(markdown: str) -> list[str]:
    """The markdown tables of a document, in order."""
    found, current = [], []
    for line in markdown.splitlines() + [""]:
        if line.startswith("|"):
            current.append(line)
        elif current:
            found.append("\n".join(current))
            current = []
    return found


BLOCK = re.compile(r"(<!-- generated: (\w+) -->\n)(?:.*?\n)?(<!-- end: \2 -->)", re.S)


def block_body(name: str) -> str:
    """What the block NAME holds; an unknown name, or a report that is missing, stops the script."""
    if name in BLOCKS:
        report, which = BLOCKS[name]
        path = RESULTS / report
        if not path.is_file():
            raise SystemExit(f"update_docs: {path} is missing (run the command recorded beside its block)")
        found = tables(path.read_text())
        return "\n\n".join(found[i] for i in which)
    if name in FOLDER_BLOCKS:
        folder, table = FOLDER_BLOCKS[name]
        return table(RESULTS / folder)
    if name in CODE_BLOCKS:
        return CODE_BLOCKS[name]()
    raise SystemExit(f"update_docs: unknown block {name!r}; known: {sorted({*BLOCKS, *FOLDER_BLOCKS, *CODE_BLOCKS})}")


def render(text: str) -> str:
    """The document with each of its generated blocks filled in."""
    return BLOCK.sub(lambda m: m.group(1) + block_body(m.group(2)) + "\n" + m.group(3), text)


def documents() -> list[Path]:
    return [ROOT / "README.md", *sorted((ROOT / "docs" / "pages").glob("*.md"))]


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--check", action="store_true", help="only check that every document is current")
    args = parser.parse_args()
    stale = []
    for path in documents():
        current = path.read_text()
        fresh = render(current)
        if fresh != current:
            stale.append(path.relative_to(ROOT).as_posix())
            if not args.check:
                path.write_text(fresh)
    if args.check:
        if stale:
            print(f"out of date with assets/reports and the code: {', '.join(stale)}; run python scripts/update_docs.py")
            return 1
        return 0
    print(f"refreshed {', '.join(stale)}" if stale else "every document already current")
    return 0


if __name__ == "__main__":
    sys.exit(main())
