"""The paper's figures, each drawn from saved results (never from typed-in numbers).

Every figure is written as PNG and PDF, atomically.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from continuum_mj import kinematics  # noqa: E402
from continuum_mj.backends.mujoco_model import SECTION_RGBA  # noqa: E402
from continuum_mj.evaluation.protocol import Z95, EvaluationResult
from continuum_mj.io import atomic_write_bytes  # noqa: E402
from continuum_mj.spec import RobotSpec  # noqa: E402
from continuum_mj.tasks import reach_task  # noqa: E402

# The kinematic model in a mid grey, not black: a black bar hides its black confidence whisker.
BACKEND_COLOURS = {"kinematic": "0.55", "mujoco:ideal": "tab:green", "mujoco:default": "tab:blue",
                   "mujoco:gravity": "tab:orange", "mujoco:payload": "tab:red", "mujoco:open_loop": "tab:brown",
                   "mujoco:friction": "tab:pink", "mujoco:realistic": "tab:purple"}
RUN_COLOURS = ("tab:blue", "tab:red", "tab:green", "tab:orange", "tab:purple", "tab:brown", "tab:gray")


def _colour(label: str) -> str:
    return BACKEND_COLOURS.get(label, "tab:purple")


def save_figure(fig, path_without_suffix: str | Path) -> list[Path]:
    """PNG (150 dpi) and PDF next to each other."""
    base = Path(path_without_suffix)
    written = []
    for suffix, kwargs in ((".png", {"dpi": 150}), (".pdf", {})):
        buffer = io.BytesIO()
        fig.savefig(buffer, format=suffix[1:], bbox_inches="tight", **kwargs)
        written.append(atomic_write_bytes(base.with_suffix(suffix), buffer.getvalue()))
    plt.close(fig)
    return written


def task_space(out: str | Path, robot: RobotSpec | None = None, samples: int = 20000, seed: int = 0) -> list[Path]:
    """Paper Fig. 7: reachable tip positions of uniformly sampled curvatures, with example shapes;
    coloured by the tip angle (planar) or, for the spatial robot, seen along z and coloured by z."""
    robot = robot or RobotSpec()
    task = reach_task(robot)
    rng = np.random.default_rng(seed)
    kappa = task.sample_kappa(rng, (samples,))
    tips = task.tip_of(kappa, angle=not robot.spatial)  # (x, y, theta) or (x, y, z): the third colours
    fig, ax = plt.subplots(figsize=(5.5, 5))
    ax.scatter(tips[:, 0], tips[:, 1], s=1, c=tips[:, 2], cmap="viridis", alpha=0.5, rasterized=True)
    for k in kappa[:5]:
        _draw_robot(ax, k, robot, alpha=0.9)
    ax.set(xlabel="x (m)", ylabel="y (m)", aspect="equal",
           title=f"Task space{' (seen along z, coloured by z)' if robot.spatial else ''}: {samples} tips, "
                 f"κ ~ U({robot.kappa_min:g}, {robot.kappa_max:g}) 1/m")
    ax.grid(alpha=0.3)
    return save_figure(fig, out)


def _draw_robot(ax, kappa, robot: RobotSpec, alpha=1.0, linestyle="-", label=None, points=None) -> None:
    pts = points if points is not None else kinematics.model_of(robot).backbone(kappa, robot.lengths_array, 20)
    per = (len(pts) - 1) // robot.n_sections
    for k in range(robot.n_sections):
        seg = pts[k * per:(k + 1) * per + 1]
        ax.plot(seg[:, 0], seg[:, 1], color=SECTION_RGBA[k % len(SECTION_RGBA)][:3], lw=3, alpha=alpha,
                linestyle=linestyle, label=label if k == 0 else None, solid_capstyle="round")


def _draw_shape(ax, kappa, robot: RobotSpec, colour, linestyle="-", label=None) -> None:
    """The backbone in one neutral colour (figures whose colours belong to backends); the spatial
    robot's seen along z."""
    pts = kinematics.model_of(robot).backbone(kappa, robot.lengths_array, 20)
    ax.plot(pts[:, 0], pts[:, 1], color=colour, lw=3, ls=linestyle, label=label, solid_capstyle="round", zorder=1)


def _read_monitor(path: Path):
    """The finished training episodes of a monitor log (None when there is no log)."""
    if not path.is_file():
        return None
    try:
        data = np.atleast_1d(np.genfromtxt(path, delimiter=",", names=True, skip_header=1))
        if data.size == 0:
            raise ValueError(f"{path} has no finished episodes yet")
        data["r"], data["l"]
    except (ValueError, KeyError, IndexError, TypeError) as error:
        first = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
        raise ValueError(f"{path} is not a complete monitor log ({first})") from None
    return data


def _read_validation(path: Path | None):
    """(steps, success %) of a run's validation log ``evaluations.csv`` (None when there is none)."""
    if path is None or not Path(path).is_file():
        return None
    try:
        data = np.atleast_1d(np.genfromtxt(path, delimiter=",", names=True))
        return (np.asarray(data["timesteps"], float), 100 * np.asarray(data["success_final"], float)) if data.size \
            else None
    except (ValueError, KeyError, IndexError, TypeError):
        raise ValueError(f"{path} is not a validation log (timesteps, success_final, ...)") from None


def training_curve(monitor_csv: str | Path, out: str | Path, window: int = 250,
                   validation_csv: str | Path | None = None) -> list[Path]:
    """Paper Fig. 8: the training episodes' reward with its moving average, and success: the
    training episodes' moving average and the validation episodes' (the run's ``evaluations.csv``,
    given as ``validation_csv``).  Only what there is gets drawn: a panel without data is left
    out (a shipped policy has its validation log, not its monitor log), a moving average needs
    two episodes, and the legend names only lines that are drawn."""
    path = Path(monitor_csv)
    data = _read_monitor(path)
    validation = _read_validation(validation_csv)
    if data is None and validation is None:
        raise FileNotFoundError(f"no monitor log at {path}" + (" and no validation log" if validation_csv else ""))
    has_success = validation is not None or (data is not None and "is_success" in data.dtype.names
                                             and len(data) >= 2)
    panels = (["reward"] if data is not None else []) + (["success"] if has_success else [])
    fig, axes = plt.subplots(len(panels), 1, figsize=(7, 2.6 * len(panels) + 0.4), sharex=True, squeeze=False)
    ax_of = dict(zip(panels, axes[:, 0]))
    if data is not None:
        steps = np.cumsum(data["l"])
        rewards = data["r"]
        w = min(window, len(rewards))
        ax = ax_of["reward"]
        ax.plot(steps, rewards, color="0.6", lw=0.5, marker="." if len(rewards) < 50 else None,
                label=f"training episode ({len(rewards)})")
        if w >= 2:
            moving = np.convolve(rewards, np.ones(w) / w, mode="valid")
            ax.plot(steps[w - 1:], moving, color="tab:blue", lw=2, label=f"{w}-episode moving average")
        ax.set(ylabel="episode reward")
        ax.legend(fontsize=8)
    if has_success:
        ax = ax_of["success"]
        if data is not None and "is_success" in data.dtype.names and len(data) >= 2:
            w = min(window, len(data))
            success = np.convolve(data["is_success"], np.ones(w) / w, mode="valid")
            ax.plot(np.cumsum(data["l"])[w - 1:], 100 * success, color="tab:green", lw=2,
                    label=f"training episodes, {w}-episode moving average")
        if validation is not None:
            ax.plot(*validation, "o-", color="tab:red", lw=1.5, ms=4, label="validation episodes (final step)")
        ax.set(ylabel="success (%)", ylim=(0, 102))
        ax.legend(fontsize=8, loc="lower right")
    axes[-1, 0].set(xlabel="environment steps")
    for ax in axes[:, 0]:
        ax.grid(alpha=0.3)
    return save_figure(fig, out)


def trajectories(results: Sequence[EvaluationResult], out: str | Path, episodes: Sequence[int] = (0, 1, 2, 3),
                 robot: RobotSpec | None = None) -> list[Path]:
    """Paper Fig. 10: test trajectories in the x-y plane with the robot's start and end shapes,
    kinematic and MuJoCo rollouts of the same episode overlaid (the spatial robot's seen along z)."""
    robot = robot or results[0].robot
    episodes = [e for e in episodes if e < len(results[0].goal)] or [0]
    fig, axes = plt.subplots(1, len(episodes), figsize=(4 * len(episodes), 4.2), squeeze=False)
    # The robot is drawn in greys, so the backends' colours are theirs alone; paths that coincide
    # (every rung with shape feedback) stay visible: the first drawn widest, each later one
    # narrower and dashed on top, each ending in its own marker.
    widths = np.linspace(4.0, 1.2, max(len(results), 2))
    for ax, ep in zip(axes[0], episodes):
        reference = results[0]
        _draw_shape(ax, reference.kappa[ep, 0], robot, colour="0.75", linestyle="--", label="start shape")
        _draw_shape(ax, reference.kappa[ep, -1], robot, colour="0.35", label=f"end shape ({reference.label})")
        for index, result in enumerate(results):
            colour = _colour(result.label)
            ax.plot(result.tip[ep, :, 0], result.tip[ep, :, 1], color=colour, lw=widths[index],
                    ls="-" if index == 0 else (0, (4, 1.5)), alpha=0.9, label=result.label)
            ax.plot(*result.tip[ep, -1, :2], marker="os^vD<>p"[index % 8], color=colour, ms=5, mec="white", mew=0.5)
        target = reference.target_point[ep][:, :2]  # (the spatial robot's seen along z)
        goal = target[-1]
        if reference.task_name == "track":  # the target's path, ending where the goal marker is
            ax.plot(target[:, 0], target[:, 1], color="tab:red", lw=1, ls=":", label="target path")
        ax.add_patch(plt.Circle(goal, reference.protocol.tolerance, color="tab:red", fill=False, lw=1))
        ax.plot(*goal, marker="*", color="tab:red", ms=10, ls="none",
                label=f"{'final target' if reference.task_name == 'track' else 'goal'} "
                      f"(±{reference.protocol.tolerance * 100:g} cm)")
        ax.set(title=f"episode {ep}", xlabel="x (m)", ylabel="y (m)", aspect="equal")
        ax.grid(alpha=0.3)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=min(len(labels), 6), fontsize=8, frameon=False,
               bbox_to_anchor=(0.5, -0.02 - 0.04 * (len(labels) // 7)))
    fig.subplots_adjust(bottom=0.2)
    return save_figure(fig, out)


def error_vs_step(results: Sequence[EvaluationResult], out: str | Path) -> list[Path]:
    """Paper Fig. 11a: distance to goal vs step, mean with 95% confidence band over episodes."""
    fig, ax = plt.subplots(figsize=(7, 4))
    for result in results:
        mm = result.distance * 1000
        mean = mm.mean(axis=0)
        half = Z95 * mm.std(axis=0, ddof=1) / np.sqrt(len(mm)) if len(mm) > 1 else np.zeros_like(mean)
        steps = np.arange(mm.shape[1])
        ax.plot(steps, mean, color=_colour(result.label), label=result.label)
        ax.fill_between(steps, mean - half, mean + half, color=_colour(result.label), alpha=0.25)
    headline = results[0].protocol.tolerance
    for tolerance in results[0].protocol.tolerances:
        main = tolerance == headline
        ax.axhline(tolerance * 1000, color="tab:red", ls="--" if main else ":", lw=1 if main else 0.8,
                   label=f"tolerance {tolerance * 1000:g} mm" + (" (headline)" if main else ""))
    ax.set(xlabel="step", ylabel="distance to goal (mm)", yscale="log",
           title=f"Error vs step, mean and 95% CI over {results[0].distance.shape[0]} episodes")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    return save_figure(fig, out)


def episode_detail(results: Sequence[EvaluationResult], out: str | Path, episode: int = 0) -> list[Path]:
    """Paper Fig. 11b-d for one episode: the error and position of each coordinate (x, y, and z
    on the spatial robot) and the curvatures vs step, each overlaying the backends."""
    dims = results[0].tip.shape[-1]
    fig, axes = plt.subplots(3, dims, figsize=(5 * dims, 8), sharex=True)
    for result in results:
        colour = _colour(result.label)
        tip, target = result.tip[episode], result.target_point[episode]
        steps = np.arange(tip.shape[0])
        for j in range(dims):
            axes[0][j].plot(steps, (target[:, j] - tip[:, j]) * 1000, color=colour, label=result.label)
            axes[1][j].plot(steps, tip[:, j], color=colour, label=result.label)
        for k in range(result.kappa.shape[2]):
            ax = axes[2][0] if k < 2 else axes[2][1]
            ax.plot(steps, result.kappa[episode, :, k], color=colour, ls=["-", "--", ":"][k % 3],
                    label=f"{result.label} κ{k + 1}")
    for j, axis in enumerate("xyz"[:dims]):
        axes[0][j].set(ylabel=f"{axis} error (mm)")
        axes[1][j].plot(results[0].target_point[episode][:, j], color="tab:red", ls="--", lw=1)
        axes[1][j].set(ylabel=f"{axis} (m)")
    axes[2][0].set(ylabel="κ1, κ2 (1/m)", xlabel="step")
    axes[2][1].set(ylabel="κ3… (1/m)", xlabel="step")
    for ax in axes[2][2:]:
        ax.axis("off")
    for ax in axes.ravel():
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    axes[2][0].legend(fontsize=6, ncol=2)
    fig.suptitle(f"Episode {episode}")
    return save_figure(fig, out)


def gap_bars(results: Sequence[EvaluationResult], out: str | Path) -> list[Path]:
    """Final-step success per backend with Wilson 95% intervals, and final-distance distributions."""
    summaries = [r.summary() for r in results]
    labels = [r.label for r in results]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    values = np.array([s["success_final"]["value"] for s in summaries]) * 100
    ci = np.array([s["success_final"]["ci95"] for s in summaries]) * 100
    axes[0].bar(labels, values, color=[_colour(l) for l in labels],
                yerr=np.clip([values - ci[:, 0], ci[:, 1] - values], 0, None), capsize=4,
                error_kw={"ecolor": "black", "elinewidth": 1.2}, label="success, 95 % Wilson interval")
    axes[0].set(ylabel="success at final step (%), 95 % interval", ylim=(0, 100))
    axes[1].boxplot([r.final_distance * 1000 for r in results], tick_labels=labels, showfliers=False)
    tolerance = results[0].protocol.tolerance
    axes[1].axhline(tolerance * 1000, color="tab:red", ls="--", lw=1,
                    label=f"tolerance {tolerance * 1000:g} mm: success below")
    axes[1].legend(fontsize=8, loc="upper left")
    axes[1].set(ylabel="final distance (mm): median, quartiles, 1.5 IQR", yscale="log")
    for ax in axes:
        ax.tick_params(axis="x", rotation=30)
        ax.grid(alpha=0.3, axis="y")
    return save_figure(fig, out)


def sweep_curve(rows: Sequence[dict], param: str, out: str | Path, title: str = "") -> list[Path]:
    """Robustness curve: success at the final step and mean final distance against a
    parameter, with 95% bands, one line per run; the goals the physical model can reach
    as a dashed line where they were searched."""
    runs = list(dict.fromkeys(r["run"] for r in rows))
    values = list(dict.fromkeys(r["value"] for r in rows))
    numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)
    position = {v: (float(v) if numeric else i) for i, v in enumerate(values)}
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for colour, run in zip(RUN_COLOURS * 10, runs):
        mine = [r for r in rows if r["run"] == run]
        x = np.array([position[r["value"]] for r in mine])
        for ax, key in ((axes[0], "success"), (axes[1], "final_distance_mm")):
            y = np.array([r[key] for r in mine]) * (100 if key == "success" else 1)
            lo = np.array([r[f"{key}_lo"] for r in mine]) * (100 if key == "success" else 1)
            hi = np.array([r[f"{key}_hi"] for r in mine]) * (100 if key == "success" else 1)
            ax.plot(x, y, "o-", color=colour, label=run)
            ax.fill_between(x, lo, hi, color=colour, alpha=0.2)
        reach = [r["goals_reachable"] for r in mine]
        if all(v is not None for v in reach):
            axes[0].plot(x, np.array(reach) * 100, "--", color=colour, lw=1, label=f"{run}: goals reachable")
    axes[0].set(ylabel="success at final step (%)", ylim=(0, 102))
    axes[1].set(ylabel="final distance, mean (mm)")
    axes[1].axhline(rows[0]["tolerance_mm"], color="tab:red", ls=":", lw=1, label="tolerance")
    for ax in axes:
        ax.set(xlabel=param)
        if not numeric:
            ax.set_xticks(range(len(values)), [str(v) for v in values])
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    if title:
        fig.suptitle(title, fontsize=10)
    return save_figure(fig, out)


def gap_figures(results: Sequence[EvaluationResult], folder: str | Path) -> dict[str, Path]:
    folder = Path(folder)
    written = {
        "gap": gap_bars(results, folder / "gap")[0],
        "error_vs_step": error_vs_step(results, folder / "error_vs_step")[0],
        "trajectories": trajectories(results, folder / "trajectories")[0],
        "episode_detail": episode_detail(results, folder / "episode_detail")[0],
        "task_space": task_space(folder / "task_space", results[0].robot)[0],
    }
    return written


def leaderboard_figure(table: dict, out: str | Path) -> list[Path]:
    """The leaderboard at a glance: success per method and model (mean, 95 % t-interval, each
    seed a dot), precision (median final distance, p95 as a tick), training wall time."""
    labels, rows = table["models"], table["rows"]
    names = list(rows)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6), gridspec_kw={"width_ratios": [3, 3, 1.6]})
    width = 0.8 / len(labels)
    x = np.arange(len(names))
    floor = 0.01  # mm: exact controllers end 1e-12 mm from the goal on the kinematic model
    for j, label in enumerate(labels):
        colour, offset = _colour(label), (j - (len(labels) - 1) / 2) * width
        entries = [rows[name]["models"][label] for name in names]
        means = np.array([100 * e["success_final"]["mean"] for e in entries])
        low = np.array([100 * e["success_final"]["ci95"][0] for e in entries])
        high = np.array([100 * e["success_final"]["ci95"][1] for e in entries])
        has = ~np.isnan(low)
        errors = np.where(has, [means - np.maximum(low, 0), np.minimum(high, 100) - means], 0)
        axes[0].bar(x + offset, means, width, color=colour, alpha=0.75, label=label, yerr=errors, capsize=2,
                    error_kw={"lw": 1})
        for i, e in enumerate(entries):
            if len(e["per_seed"]) > 1:
                axes[0].plot(np.full(len(e["per_seed"]), x[i] + offset), 100 * np.asarray(e["per_seed"]), "o",
                             color="black", ms=2.5, alpha=0.6)
        medians = [max(e["final_distance_median_mm"], floor) for e in entries]
        axes[1].bar(x + offset, medians, width, color=colour, alpha=0.75, label=label)
        axes[1].plot(x + offset, [max(e["final_distance_p95_mm"], floor) for e in entries], "_", color=colour, ms=9,
                     mew=2)
    protocol = table["evaluation"]["protocol"]
    axes[0].set(ylabel="success at the final step (%)", ylim=(0, 105),
                title=f"Success, {protocol['episodes']} held-out episodes (mean, 95% CI; dots: seeds)")
    axes[1].axhline(protocol["tolerance"] * 1000, color="tab:red", ls="--", lw=1, label="tolerance")
    axes[1].set(ylabel="final distance (mm): median (bar), p95 (tick)", yscale="log", ylim=(floor, None),
                title=f"Precision (axis floor {floor:g} mm)")
    learned = [name for name in names if rows[name]["kind"] == "train"]
    minutes = [rows[name]["wall_s"] / 60 for name in learned]
    axes[2].bar(np.arange(len(learned)), minutes, 0.6, color="0.6")
    for i, name in enumerate(learned):
        seeds = np.asarray(rows[name]["wall_s_per_seed"]) / 60
        axes[2].plot(np.full(len(seeds), i), seeds, "o", color="black", ms=2.5, alpha=0.6)
    axes[2].set_xticks(np.arange(len(learned)), learned, rotation=30, ha="right")
    axes[2].set(ylabel="training wall time (min, 1 CPU each)", title="Cost")
    for ax in axes[:2]:
        ax.set_xticks(x, names, rotation=30, ha="right")
    for ax in axes:
        ax.grid(alpha=0.3, axis="y")
    axes[0].legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    return save_figure(fig, out)
