"""Refresh the README's result tables from the files the commands wrote (no hand-copied numbers).

    python scripts/update_readme.py [--check]

Each block of README.md between ``<!-- generated: NAME -->`` and ``<!-- end: NAME -->`` is
replaced by the table(s) of the result file NAME stands for (``BLOCKS`` below).  With
``--check`` nothing is written and the exit code says whether the README is current
(``tests/test_assets.py`` runs that check).  To refresh a result, re-run the command
recorded beside its block, copy its output folder's report to ``assets/reports/``, run this.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "assets" / "reports"
# block name -> (report file, which tables of it: indices of the markdown tables in the file)
BLOCKS = {
    "ladder": ("ladder/gap.md", (0, 1)),
    "sweep_tip_mass": ("sweep_tip_mass/sweep.md", (0,)),
    "sweep_latency": ("sweep_latency/sweep.md", (0,)),
    "methods": ("methods/methods.md", (0,)),
    "methods_ppo": ("methods_ppo/methods.md", (0,)),
    "hysteresis": ("hysteresis/leaderboard.md", (0, 1)),
    "plant_surrogate": ("plant_surrogate/surrogate.md", (0,)),
    "leaderboard": ("leaderboard/leaderboard.md", (0, 1)),
    "ladder_pose": ("tasks/pose/gap.md", (0,)),
    "ladder_track": ("tasks/track/gap.md", (0,)),
    "ladder_obstacles": ("tasks/obstacles/gap.md", (0,)),
    "leaderboard_obstacles": ("tasks/obstacles/leaderboard.md", (0, 1)),
    "ladder_reach3d": ("tasks/reach3d/gap.md", (0,)),
}


def precision_table(folder: Path) -> str:
    import json

    from continuum_mj.evaluation import summary_label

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
    import json

    lines = ["| task | shipped policy | training | model | success (final) | task metric |",
             "|---|---|---|---|---|---|"]
    for task in sorted(p for p in folder.iterdir() if p.is_dir()):
        about = (task / "about.txt").read_text().splitlines()
        wall = (task / "evaluations.csv").read_text().strip().splitlines()[-1].split(",")
        training = f"{int(wall[0]):,} steps, {float(wall[1]) / 60:.1f} min"
        summaries = json.loads((task / "gap.json").read_text())["reports"][0]["summaries"]
        for s in summaries:
            if s["backend"] == "mujoco" and s["preset"] != "default":
                continue
            label = s["backend"] if s["preset"] is None else f"{s['backend']}:{s['preset']}"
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


def replace_block(readme: str, name: str, body: str) -> str:
    pattern = re.compile(rf"(<!-- generated: {name} -->\n)(?:.*?\n)?(<!-- end: {name} -->)", re.S)
    if not pattern.search(readme):
        raise SystemExit(f"update_readme: README.md has no block {name!r}")
    return pattern.sub(lambda m: m.group(1) + body + "\n" + m.group(2), readme)


def render(readme: str) -> str:
    for name, (report, which) in BLOCKS.items():
        path = RESULTS / report
        if not path.is_file():
            raise SystemExit(f"update_readme: {path} is missing (run the command recorded in the README)")
        found = tables(path.read_text())
        readme = replace_block(readme, name, "\n\n".join(found[i] for i in which))
    for name, (folder, table) in FOLDER_BLOCKS.items():
        readme = replace_block(readme, name, table(RESULTS / folder))
    return readme


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--check", action="store_true", help="only check that the README is current")
    args = parser.parse_args()
    path = ROOT / "README.md"
    current = path.read_text()
    fresh = render(current)
    if args.check:
        if fresh != current:
            print("README.md is out of date with assets/reports: run python scripts/update_readme.py")
            return 1
        return 0
    path.write_text(fresh)
    print("README.md refreshed" if fresh != current else "README.md already current")
    return 0


if __name__ == "__main__":
    sys.exit(main())
