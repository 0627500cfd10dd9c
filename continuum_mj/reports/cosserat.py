"""The Cosserat comparison's report: the MuJoCo chain against SoRoSim's static shapes of both rods
at several link counts (`continuum_mj.reference.cosserat`), as ``cosserat.json``, ``cosserat.md``
and two figures.  ``scripts/cosserat_statics.py`` runs it; ``docs/pages/robot.md`` shows its
table (``python scripts/update_docs.py``).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Sequence

import matplotlib.pyplot as plt
import numpy as np

from continuum_mj.io import atomic_write_json, atomic_write_text, folder_lock
from continuum_mj.progress import progress_bar
from continuum_mj.reference.cosserat import RODS, errors, load_statics, solve
from continuum_mj.reports.plots import save_figure


def _stats(values_m: np.ndarray, length: float) -> dict[str, float]:
    mm = values_m * 1000
    return {"mean_mm": float(mm.mean()), "p95_mm": float(np.percentile(mm, 95)), "max_mm": float(mm.max()),
            "mean_pct_L": float(values_m.mean() / length * 100), "max_pct_L": float(values_m.max() / length * 100)}


def run_comparison(data: str | Path, links: Sequence[int] = (10, 20, 50), shapes: int | None = None,
                   progress: bool = True) -> tuple[dict, dict]:
    """(report, solved): per rod and link count the tip and worst-station errors (mm, % of L) over
    the reference's shapes (the first ``shapes`` of each, or all), from the files in ``data``;
    ``solved`` keeps each (statics, chain positions, per-shape errors) for the figures."""
    report = {"source": "SoRoSim statics, ContinuumRoboticsLab/opencr-mujoco 17fff8b (MIT)", "rods": {}}
    solved = {}
    for rod in RODS.values():
        statics = load_statics(Path(data) / rod.file, rod)
        if shapes:
            statics = statics.subset(range(min(shapes, len(statics))))
        rows = {}
        for n in links:
            began = time.perf_counter()
            with progress_bar(total=len(statics), desc=f"{rod.name} {n} links", unit="shape",
                              disable=not progress) as bar:
                positions = solve(statics, n, progress=lambda done: bar.update(1))
            found = errors(statics, positions)
            rows[str(n)] = {"tip": _stats(found["tip"], rod.length), "worst_station": _stats(found["worst"], rod.length),
                            "shapes": len(statics), "wall_s": round(time.perf_counter() - began, 1),
                            "worst_shape": int(found["worst"].argmax())}
            solved[(rod.name, n)] = (statics, positions, found)
        report["rods"][rod.name] = {"length_m": rod.length, "radius_m": rod.radius, "E_Pa": rod.youngs_modulus,
                                    "density": rod.density, "links": rows}
    return report, solved


def markdown(report: dict) -> str:
    lines = ["| rod | links per half | shapes | tip mean mm | tip p95 mm | tip max mm | worst station max mm | "
             "tip mean % L | solve s |", "|---|---|---|---|---|---|---|---|---|"]
    for name, entry in report["rods"].items():
        for n, row in entry["links"].items():
            lines.append(f"| {name} | {n} | {row['shapes']} | {row['tip']['mean_mm']:.3f} | {row['tip']['p95_mm']:.3f} | "
                         f"{row['tip']['max_mm']:.3f} | {row['worst_station']['max_mm']:.3f} | "
                         f"{row['tip']['mean_pct_L']:.3f} | {row['wall_s']:.0f} |")
    return "\n".join(["# The MuJoCo chain against a Cosserat rod (SoRoSim statics)", "",
                      "Static shapes of two clamped rods under gravity and wrenches at the middle and the tip; "
                      "errors of the chain's 14 stations against the reference's "
                      "(`python scripts/cosserat_statics.py`).", "", *lines, ""])


def figures(report: dict, solved: dict, folder: str | Path) -> list[Path]:
    """``error_vs_links`` (mean and worst tip error against links, both rods) and ``worst_shapes``
    (each rod's worst shape at the most links, the chain over the reference)."""
    folder = Path(folder)
    written = []
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
    for ax, key, title in ((axes[0], "mean_mm", "mean tip error"), (axes[1], "max_mm", "worst tip error")):
        for name, entry in report["rods"].items():
            counts = [int(k) for k in entry["links"]]
            ax.loglog(counts, [entry["links"][str(n)]["tip"][key] for n in counts], "o-", label=name)
        ax.set(xlabel="links per half", ylabel="mm", title=title)
        ax.set_xticks(counts, [str(n) for n in counts])
        ax.minorticks_off()
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend()
    written += save_figure(fig, folder / "error_vs_links")
    most = max(int(k) for entry in report["rods"].values() for k in entry["links"])
    fig, axes = plt.subplots(1, len(report["rods"]), figsize=(9, 3.8))
    for ax, name in zip(np.atleast_1d(axes), report["rods"]):
        statics, positions, found = solved[(name, most)]
        shape = int(found["worst"].argmax())
        for (a, b), style, plane in (((0, 1), "-", "x-y"), ((0, 2), "--", "x-z")):
            ax.plot(statics.positions[shape, :, a], statics.positions[shape, :, b], "k" + style, lw=3, alpha=0.3,
                    label=f"Cosserat, {plane}")
            ax.plot(positions[shape, :, a], positions[shape, :, b], "C1" + style, marker=".", lw=1,
                    label=f"chain ({most} links/half), {plane}")
        ax.set(title=f"{name}: worst shape {shape} ({found['worst'][shape] * 1000:.2f} mm)", xlabel="x (m)",
               ylabel="y, z (m)", aspect="equal")
        ax.legend(fontsize=7)
    written += save_figure(fig, folder / "worst_shapes")
    return written


def write_report(report: dict, solved: dict, out: str | Path) -> dict[str, Path]:
    """``cosserat.json``, ``cosserat.md`` and ``figures/`` in ``out``, together."""
    out = Path(out)
    with folder_lock(out):
        figures(report, solved, out / "figures")
        paths = {"json": atomic_write_json(out / "cosserat.json", report),
                 "md": atomic_write_text(out / "cosserat.md", markdown(report))}
    return paths
