"""Robustness curves: the evaluation protocol while one physics or sensing parameter varies.

    continuum-mj sweep shipped --rung realistic --param tip_mass --values 0 0.005 0.01 0.02

Every value runs the same held-out episodes (same starts, goals and sensor
noise), so the values are compared pairwise per episode: each row carries
the paired difference in success against the first value.  The parameter is
a `MujocoConfig` field (or ``material``) set on the chosen rung, or a
`SensingConfig` field; everything else stays the rung's.  Several policies
overlay in one figure.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import Any, Sequence

from continuum_mj.backends.mujoco_model import _FIELDS as PHYSICS
from continuum_mj.backends.mujoco_model import MujocoConfig, rung_config
from continuum_mj.envs.sensing import _FIELDS as SENSING
from continuum_mj.envs.sensing import SensingConfig, resolve_sensing
from continuum_mj.evaluation.protocol import (
    EvalProtocol,
    EvaluationResult,
    evaluate_policy,
    rung_of,
    with_overrides,
)
from continuum_mj.io import atomic_write_json, atomic_write_text, folder_lock
from continuum_mj.ladder import as_rung
from continuum_mj.reports import plots
from continuum_mj.reports.gap import paired_difference
from continuum_mj.robots.backend import rung_description, tendon_rung
from continuum_mj.robots.description import _RULES as DESCRIPTION
from continuum_mj.robots.description import load_robot


def resolve_sweep(param: str, values: Sequence[Any], backend: str, rung: str | None, robot: Any = None) -> str:
    """"physics" or "sensing": which kind of parameter ``param`` is; every value is checked first.
    On a tendon robot (``robot``: its description) the physics parameters are its description's keys."""

    if not values:
        raise ValueError("--values needs at least one value")
    if robot is not None and param not in SensingConfig().to_dict():
        if backend != "mujoco":
            raise ValueError(f"{param} is a physics parameter of the tendon robot: sweep it with --backend mujoco")
        for value in values:
            rung_description(robot, rung, **{param: value})
        return "physics"
    if robot is not None:
        for value in values:
            resolve_sensing(tendon_rung(load_robot(robot), rung) if backend == "mujoco" else None, {param: value})
        return "sensing"
    if param in MujocoConfig.field_names() or param == "material":
        if backend != "mujoco":
            raise ValueError(f"{param} is a MuJoCo physics parameter: sweep it with --backend mujoco")
        for value in values:
            rung_config(rung or "default", **{param: value})
        return "physics"
    if param in SensingConfig().to_dict():
        for value in values:
            resolve_sensing(as_rung(rung) if backend == "mujoco" else None, {param: value})
        return "sensing"
    raise ValueError(f"unknown sweep parameter {param!r}; physics keys: "
                     f"{sorted(MujocoConfig.field_names()) + ['material']}; sensing keys: {sorted(SensingConfig().to_dict())}")


def axis_label(param: str) -> str:
    """``param (unit)`` from the field tables of the physics and the sensor."""

    rule = PHYSICS.get(param) or SENSING.get(param) or DESCRIPTION.get(param) or ()
    unit = rule[4].split(",")[0] if len(rule) == 5 and rule[4] else ""
    return f"{param} ({unit})" if unit else param


def run_sweep(policy, param: str, values: Sequence[Any], protocol: EvalProtocol | None = None, *,
              backend: str = "mujoco", rung: str | None = "default", env_kwargs: dict | None = None,
              physics: dict | None = None, sensing: dict | None = None, reachability: bool = True,
              progress=None) -> list[EvaluationResult]:
    """One evaluation per value of ``param`` (the rest of the physics and sensing as given)."""
    protocol = protocol or EvalProtocol()
    kind = resolve_sweep(param, values, backend, rung, (env_kwargs or {}).get("robot"))
    results = []
    for value in values:
        fields = {"physics": dict(physics or {}), "sensing": dict(sensing or {})}
        fields[kind][param] = value
        kwargs = with_overrides(env_kwargs, backend, fields["physics"], fields["sensing"])
        if progress:
            progress(f"sweep {param}={value} on {backend}{':' + rung if backend == 'mujoco' else ''} "
                     f"({protocol.episodes} episodes)")
        results.append(evaluate_policy(policy, protocol, backend=backend,
                                       rung=rung if backend == "mujoco" else None,
                                       reachability=reachability and backend == "mujoco", **kwargs))
    return results


def sweep_rows(runs: dict[str, list[EvaluationResult]], param: str, values: Sequence[Any]) -> list[dict[str, Any]]:
    """One row per (run, value): success and final distance with 95% intervals, the paired
    success difference against the run's first value, and the goals reachable."""

    rows = []
    for run, results in runs.items():
        first = results[0].success_final
        for value, result in zip(values, results):
            s = result.summary()
            diff = paired_difference(first, result.success_final)
            reach = s.get("goals_reachable")
            d = s["final_distance_mm"]
            rows.append({"run": run, "param": param, "value": value,
                         "success": s["success_final"]["value"], "success_lo": s["success_final"]["ci95"][0],
                         "success_hi": s["success_final"]["ci95"][1],
                         "success_diff_vs_first": diff["value"], "success_diff_lo": diff["ci95"][0],
                         "success_diff_hi": diff["ci95"][1],
                         "final_distance_mm": d["mean"], "final_distance_mm_lo": d["mean_ci95"][0],
                         "final_distance_mm_hi": d["mean_ci95"][1], "final_distance_median_mm": d["median"],
                         "goals_reachable": None if reach is None else reach["value"],
                         "model_error_mm": s["model_error_mm"]["mean"], "physics_failures": s["physics_failures"],
                         "episodes": s["episodes"], "tolerance_mm": s["tolerance_m"] * 1000})
    return rows


def markdown_table(rows: list[dict[str, Any]], param: str) -> str:
    lines = [f"| run | {param} | success (final) | paired diff vs first (points) | final distance mean mm "
             "| median mm | goals reachable | model error mm |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        reach = "-" if r["goals_reachable"] is None else f"{r['goals_reachable'] * 100:.1f}%"
        lines.append(f"| {r['run']} | {r['value']} | {r['success'] * 100:.1f}% [{r['success_lo'] * 100:.1f}, "
                     f"{r['success_hi'] * 100:.1f}] | {r['success_diff_vs_first'] * 100:+.1f} "
                     f"[{r['success_diff_lo'] * 100:+.1f}, {r['success_diff_hi'] * 100:+.1f}] | "
                     f"{r['final_distance_mm']:.2f} [{r['final_distance_mm_lo']:.2f}, {r['final_distance_mm_hi']:.2f}] | "
                     f"{r['final_distance_median_mm']:.2f} | {reach} | {r['model_error_mm']:.2f} |")
    return "\n".join(lines)


def write_sweep(runs: dict[str, list[EvaluationResult]], param: str, values: Sequence[Any], out_dir: str | Path,
                meta: dict[str, Any] | None = None) -> dict[str, Path]:
    """sweep.json (rows and full summaries), sweep.csv, sweep.md and figures/sweep_{param}.png/.pdf."""

    out_dir = Path(out_dir)
    first = next(iter(runs.values()))
    values = list(values)
    rows = sweep_rows(runs, param, values)
    meta = dict(meta or {})
    title = f"{param} on {meta.get('backend', 'mujoco')}" + (f":{rung_of(meta)}" if meta.get("backend") == "mujoco"
                                                              else "")
    text = (f"# Robustness sweep: {title}\n\n{first[0].protocol.episodes} held-out episodes per value "
            f"(seed {first[0].protocol.seed}), paired across values; 95% intervals: Wilson (success), "
            "bootstrap (distance, paired differences).\n\n" + markdown_table(rows, param) + "\n")
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)
    paths = {"json": out_dir / "sweep.json", "csv": out_dir / "sweep.csv", "md": out_dir / "sweep.md"}
    with folder_lock(out_dir):  # another command writing here waits: the sweep's files land together
        figure = plots.sweep_curve(rows, axis_label(param), out_dir / "figures" / f"sweep_{param}", title=title)
        atomic_write_text(paths["csv"], buffer.getvalue())
        atomic_write_text(paths["md"], text)
        atomic_write_json(paths["json"], {"param": param, "values": values, **meta, "rows": rows,  # last: the index
                                          "summaries": {run: [r.summary() for r in results]
                                                        for run, results in runs.items()}})
    paths["figure"] = figure[0]
    return paths
