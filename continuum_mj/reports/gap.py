"""The sim-to-sim gap: one policy on the kinematic model and on each rung of the ladder.

Every backend runs the same held-out episodes (same starts, same goals, same
sensor noise), so the differences are paired per episode: the 95% intervals
of the differences come from a paired bootstrap over episodes.  Several runs
(seeds) aggregate into mean +- a t-interval over runs.  The MuJoCo rungs run
in ladder order (`continuum_mj.ladder`), each with the fraction of its goals
the physical model can reach (`continuum_mj.control.reachability`).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from scipy import stats

from continuum_mj.evaluation.protocol import (
    BOOTSTRAP_SAMPLES,
    EvalProtocol,
    EvaluationResult,
    evaluate_policy,
    format_summary_table,
    rung_of,
    summary_label,
    task_metric,
    with_overrides,
)
from continuum_mj.io import atomic_write_json, atomic_write_text, folder_lock
from continuum_mj.ladder import DOCS, NAMES, in_ladder_order
from continuum_mj.reports import plots

GAP_RUNGS = NAMES


def paired_difference(a: np.ndarray, b: np.ndarray, seed: int = 0) -> dict[str, Any]:
    """mean(b - a) over episodes with a paired-bootstrap 95% interval."""
    diff = np.asarray(b, dtype=float) - np.asarray(a, dtype=float)
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, len(diff), (BOOTSTRAP_SAMPLES, len(diff)))
    means = diff[idx].mean(axis=1)
    return {"value": float(diff.mean()), "ci95": (float(np.percentile(means, 2.5)), float(np.percentile(means, 97.5)))}


def compare(reference: EvaluationResult, other: EvaluationResult) -> dict[str, Any]:
    """Paired comparison of ``other`` against ``reference`` on the same episodes."""
    if reference.goal.shape != other.goal.shape or not np.array_equal(reference.goal, other.goal):
        raise ValueError("the two evaluations did not run the same episodes (different protocol?)")
    a, b = reference.success_final, other.success_final
    return {
        "against": reference.label, "model": other.label,
        "success_final_diff": paired_difference(a, b),
        "final_distance_mm_diff": paired_difference(reference.final_distance * 1000, other.final_distance * 1000),
        "pairs": {"both_succeed": int((a & b).sum()), "only_reference": int((a & ~b).sum()),
                  "only_model": int((~a & b).sum()), "both_fail": int((~a & ~b).sum())},
    }


def run_gap(policy, rungs: Sequence[str] = GAP_RUNGS, protocol: EvalProtocol | None = None,
            env_kwargs: dict[str, Any] | None = None, progress=None, bars: bool = False,
            physics: dict[str, Any] | None = None, sensing: dict[str, Any] | None = None,
            reachability: bool = True, threads: int | None = None) -> list[EvaluationResult]:
    """Evaluate ``policy`` on the kinematic model then on every MuJoCo rung, in ladder order.

    ``physics`` (MujocoConfig fields) changes every MuJoCo rung; ``sensing``
    (SensingConfig fields) every model, the kinematic one included.
    ``progress(message)`` is told which backend runs; ``bars`` shows progress bars;
    ``reachability`` adds which goals each MuJoCo rung can reach; ``threads``: the MuJoCo
    rollout's native threads (default: the CPU count)."""
    protocol = protocol or EvalProtocol()
    results = []
    for backend, rung in [("kinematic", None)] + [("mujoco", p) for p in in_ladder_order(rungs)]:
        if progress:
            search = ", then the static search for the goals it can reach" if reachability and rung else ""
            progress(f"evaluating on {backend}{':' + rung if rung else ''} ({protocol.episodes} episodes{search})")
        results.append(evaluate_policy(policy, protocol, backend=backend, rung=rung, progress=bars,
                                       reachability=reachability and backend == "mujoco", threads=threads,
                                       **with_overrides(env_kwargs, backend, physics, sensing)))
    return results


def gap_report(results: list[EvaluationResult]) -> dict[str, Any]:
    reference = results[0]
    return {"summaries": [r.summary() for r in results],
            "differences": [compare(reference, r) for r in results[1:]]}


def _t_interval(values: Sequence[float]) -> dict[str, Any]:
    values = np.asarray(values, dtype=float)
    n = len(values)
    mean = float(values.mean())
    if n < 2:
        return {"mean": mean, "ci95": (float("nan"), float("nan")), "runs": n}
    half = float(stats.t.ppf(0.975, n - 1) * values.std(ddof=1) / math.sqrt(n))
    return {"mean": mean, "ci95": (mean - half, mean + half), "runs": n}


def t_interval_text(entry: dict[str, Any], form: str = "{:.1%}") -> str:
    """A rate's `_t_interval` as "97.6% [96.0, 99.2]": the interval clipped to 0-100 %, none
    for a single run; with another ``form`` (e.g. ``"{:.2f}"``, a distance) the mean and the
    interval in it, "12.72 [11.90, 13.54]"."""
    low, high = entry["ci95"]
    if form != "{:.1%}":
        interval = "" if math.isnan(low) else f" [{form.format(low)}, {form.format(high)}]"
        return f"{form.format(entry['mean'])}{interval}"
    interval = "" if math.isnan(low) else f" [{max(low, 0.0) * 100:.1f}, {min(high, 1.0) * 100:.1f}]"
    return f"{entry['mean'] * 100:.1f}%{interval}"


def aggregate_runs(reports: list[dict[str, Any]]) -> dict[str, Any]:
    """Mean +- 95% t-interval over runs of each backend's success and of each gap."""
    labels = [summary_label(s) for s in reports[0]["summaries"]]
    out = {"runs": len(reports), "success_final": {}, "final_distance_mm": {}, "success_final_diff": {}}
    for i, label in enumerate(labels):
        out["success_final"][label] = _t_interval([r["summaries"][i]["success_final"]["value"] for r in reports])
        out["final_distance_mm"][label] = _t_interval([r["summaries"][i]["final_distance_mm"]["mean"] for r in reports])
    for j, label in enumerate(labels[1:]):
        out["success_final_diff"][label] = _t_interval(
            [r["differences"][j]["success_final_diff"]["value"] for r in reports])
    measured = [[task_metric(s) for s in r["summaries"]] for r in reports]
    if measured[0][0] is not None:  # the task's own headline (`protocol.task_metric`)
        title, form, _ = measured[0][0]
        out["task_metric"] = {"title": title, "format": form, "models": {
            label: _t_interval([m[i][2] for m in measured]) for i, label in enumerate(labels)}}
    return out


def _other_tolerances(summary: dict[str, Any]) -> list[str]:
    headline = f"{summary['tolerance_m'] * 1000:g} mm"
    return [key for key in summary.get("success_final_at", {}) if key != headline]


def _rung_lines(summaries: list[dict[str, Any]]) -> list[str]:
    """One line per MuJoCo rung in the report: what it models (`continuum_mj.ladder`)."""

    lines = [f"- `{rung_of(s)}`: {DOCS[rung_of(s)]}" for s in summaries if rung_of(s) in DOCS]
    return ["Rungs, easiest first:", "", *lines, ""] if lines else []


def markdown_report(report: dict[str, Any], title: str, aggregate: dict[str, Any] | None = None) -> str:
    lines = [f"# Sim-to-sim gap: {title}", ""]
    s0 = report["summaries"][0]
    lines += [f"Protocol: {s0['episodes']} held-out episodes (seed {s0['protocol_seed']}), "
              f"T = {s0['horizon']} steps, tolerance {s0['tolerance_m'] * 100:g} cm (success at the final step "
              f"also judged at {', '.join(_other_tolerances(s0))}); "
              "95% intervals: Wilson (rates), bootstrap (distances); model error = tip distance from the "
              "analytic tip of the commanded curvatures, mean over steps.", "",
              format_summary_table(report["summaries"]), "", *_rung_lines(report["summaries"]),
              "## Differences against the kinematic model (paired by episode)", "",
              "| model | success diff (points) | final distance diff (mm) | both succeed | only kinematic | only this | both fail |",
              "|---|---|---|---|---|---|---|"]
    for d in report["differences"]:
        s, m, p = d["success_final_diff"], d["final_distance_mm_diff"], d["pairs"]
        lines.append(f"| {d['model']} | {s['value'] * 100:+.1f} [{s['ci95'][0] * 100:+.1f}, {s['ci95'][1] * 100:+.1f}] | "
                     f"{m['value']:+.2f} [{m['ci95'][0]:+.2f}, {m['ci95'][1]:+.2f}] | {p['both_succeed']} | "
                     f"{p['only_reference']} | {p['only_model']} | {p['both_fail']} |")
    if aggregate:
        lines += ["", f"## Over {aggregate['runs']} runs (mean, 95% t-interval over runs)", "",
                  "| model | success (final) | success diff vs kinematic |", "|---|---|---|"]
        for label, entry in aggregate["success_final"].items():
            diff = aggregate["success_final_diff"].get(label)
            diff_text = (f"{diff['mean'] * 100:+.1f} [{diff['ci95'][0] * 100:+.1f}, {diff['ci95'][1] * 100:+.1f}]"
                         if diff else "")
            lines.append(f"| {label} | {entry['mean'] * 100:.1f}% [{entry['ci95'][0] * 100:.1f}, "
                         f"{entry['ci95'][1] * 100:.1f}] | {diff_text} |")
    return "\n".join(lines) + "\n"


def write_gap_report(results_per_run: list[list[EvaluationResult]], out_dir: str | Path,
                     titles: Sequence[str]) -> dict[str, Path]:
    """gap.md + gap.json + per-run evaluation files + figures in ``out_dir``."""

    out_dir = Path(out_dir)
    with folder_lock(out_dir):  # another command writing here waits: the report's files land together
        reports = []
        for results, title in zip(results_per_run, titles):
            run_dir = out_dir / title if len(results_per_run) > 1 else out_dir
            for result in results:
                result.save(run_dir / "evaluations")
            reports.append(gap_report(results))
        aggregate = aggregate_runs(reports) if len(reports) > 1 else None
        document = {"runs": list(titles), "reports": reports, "aggregate": aggregate}
        paths = {"json": out_dir / "gap.json", "md": out_dir / "gap.md"}
        figures = plots.gap_figures(results_per_run[0], out_dir / "figures")
        atomic_write_text(paths["md"], "\n".join(markdown_report(r, t, aggregate if i == len(reports) - 1 else None)
                                                 for i, (r, t) in enumerate(zip(reports, titles))))
        atomic_write_json(paths["json"], document)  # last: the report is complete once gap.json exists
        paths.update({f"figure:{name}": p for name, p in figures.items()})
    return paths
