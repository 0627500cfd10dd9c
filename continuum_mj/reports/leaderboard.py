"""The benchmark leaderboard: algorithms × seeds × ladder rungs, with classical baselines and an oracle.

    continuum-mj benchmark [--algos ddpg td3 sac ppo] [--seeds 5] [--rungs default realistic]
                           [--steps N] [--episodes E] [--out DIR] [--address ADDR] [--workers W]

A *trial* is one unit of work: an (algorithm, seed) trained on the kinematic model with its
training preset (`fast` unless ``--train-preset``) and then evaluated with the held-out
protocol on the kinematic model and every requested MuJoCo rung; or a baseline of
`continuum_mj.control.baselines` (no training, one trial: they are deterministic) evaluated the same
way.  Each trial has its folder ``DIR/trials/NAME/``: the training run (``runs/``, with its
checkpoints), ``attempts.jsonl`` (one line per start: process, host, the checkpoint it resumed
from) and ``trial.json``, written last and atomically, which marks the trial done.

Ray runs the trials, one code path from a laptop to a cluster: `ray.init` starts a local
cluster on this machine's cores (``--workers`` of them, default all) or joins one
(``--address``); each trial is one Ray task with one CPU and one torch thread.  A trial whose
worker dies (killed, out of memory, a lost node) is retried by Ray (`RETRIES` times) and its
training resumes from its last checkpoint (`continuum_mj.learning.training`'s exact resume).  Running the
same command again skips the trials whose ``trial.json`` matches; a trial trained with other
settings in the same folder is an error, one evaluated with other settings is evaluated again
(its finished training is reused).  On a cluster, ``DIR`` must be on a file system every node
sees (the trials' checkpoints are how a retried trial resumes on another node).

The leaderboard (`aggregate`, `markdown`, `write_leaderboard`): for each row (algorithm or
baseline) and model, final-step success as the mean over seeds with a 95 % t-interval and the
per-seed values; precision (median and p95 final distance, success at 5 mm and 2 mm);
steps to reach ÷ the oracle's (over the episodes both reached: the row's mean steps to first
reach on that model ÷ the tolerance oracle's on the kinematic model, the fewest any
controller can take); training wall time and env steps.  Written to ``DIR``:
``leaderboard.md``, ``figures/leaderboard.{png,pdf}`` and ``leaderboard.json`` (last: the index).
"""

from __future__ import annotations

import dataclasses
import json
import logging
import math
import os
import socket
import time
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np
import torch

from continuum_mj.control.baselines import BASELINES, ORACLE_MARGIN, OracleController
from continuum_mj.envs.env import robot_from
from continuum_mj.evaluation.protocol import EvalProtocol, summary_label, task_metric
from continuum_mj.io import atomic_write_json, atomic_write_text, folder_lock
from continuum_mj.ladder import in_ladder_order
from continuum_mj.learning import checkpoints
from continuum_mj.learning.algorithms import ALGOS
from continuum_mj.learning.config import TrainConfig
from continuum_mj.learning.training import train
from continuum_mj.policies.files import read_run_config, training_cost
from continuum_mj.policies.loading import load_policy
from continuum_mj.reports.gap import _t_interval, run_gap, t_interval_text
from continuum_mj.reports.plots import leaderboard_figure
from continuum_mj.tasks import TASKS, make_task, task_name

DEFAULT_ALGOS = ("ddpg", "td3", "sac", "ppo")
DEFAULT_RUNGS = ("default", "realistic")
BASELINE_ROWS = ("jacobian", "dls_nullspace", "oracle_exact", "oracle", "hysteresis", "hysteresis_gravity")
# The baselines that apply to each task: the oracles plan to a goal point's nearest solution
# (reach only); the null-space term needs redundancy, which the pose task has none of; the
# hysteresis compensator is the exact oracle's plan made for the friction band (a point's reach, planar or spatial),
# `hysteresis_gravity` the same with the robot's weight in its model (`continuum_mj.backends.gravity`).
# On the obstacle task the Jacobian row and the exact oracle go straight at the goal (in task space,
# in curvature space), blind to the obstacles: how often that collides shows that they matter.
BASELINES_FOR = {"reach": BASELINE_ROWS, "pose": ("jacobian", "hysteresis", "hysteresis_gravity"),
                 "track": ("jacobian", "dls_nullspace", "hysteresis", "hysteresis_gravity"),
                 "obstacles": ("jacobian", "oracle_exact", "hysteresis", "hysteresis_gravity"),
                 "reach3d": BASELINE_ROWS}
ENV_ID = "ContinuumReach-v0"
REFERENCE = "oracle"  # the row whose kinematic steps to reach are the time-optimal reference
RETRIES = 3           # Ray re-runs a trial whose worker died this many times
FORMAT = 1


@dataclasses.dataclass(frozen=True)
class Trial:
    """One unit of the sweep: ``kind`` "train" (``name`` an algorithm) or "baseline"."""

    kind: str
    name: str
    seed: int = 0
    train_preset: str = "fast"
    steps: int | None = None  # None: the preset's
    overrides: dict[str, Any] = dataclasses.field(default_factory=dict)  # --set, on every trained row
    env_id: str = ENV_ID      # the task
    robot: str | None = None  # a tendon robot's description (--robot), None for the task's own robot

    @property
    def folder(self) -> str:
        return f"{self.name}__seed{self.seed}" if self.kind == "train" else self.name

    @property
    def row(self) -> str:
        return self.name

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


def plan_trials(algos: Sequence[str], seeds: int, train_preset: str = "fast", steps: int | None = None,
                baselines: Sequence[str] | None = None, overrides: dict[str, Any] | None = None,
                env_id: str = ENV_ID, robot: str | None = None) -> list[Trial]:
    """Every (algorithm, seed) and baseline of a sweep on ``env_id``'s task, each checked before
    anything runs (an algorithm, preset or override that cannot train is one line here, not a
    failed trial).  ``baselines`` None: every one that applies to the task (`BASELINES_FOR`).
    ``robot``: a tendon robot's description, trained and evaluated on (its twin and its ladder)."""

    task = task_name(env_id)
    env_id = TASKS[task].env_id
    applicable = BASELINES_FOR[task]
    baselines = applicable if baselines is None else baselines

    if not isinstance(seeds, int) or isinstance(seeds, bool) or seeds < 0:
        raise ValueError(f"--seeds must be a number of seeds (0: the baselines only), got {seeds!r}")
    if seeds == 0 and not baselines:
        raise ValueError("nothing to run: --seeds 0 trains no algorithm and no baseline is asked for")
    if steps is not None and (not isinstance(steps, int) or steps < 1):
        raise ValueError(f"--steps must be a positive number of env steps, got {steps!r}")
    if len(set(algos)) != len(algos):
        raise ValueError(f"--algos lists an algorithm twice: {list(algos)}")
    for algo in algos:
        if algo not in ALGOS:
            raise ValueError(f"unknown algorithm {algo!r}; choose from {list(ALGOS)}")
    for name in baselines:
        check_baseline(name, env_id)
    trials = [Trial("train", algo, seed, train_preset, steps, dict(overrides or {}), env_id, robot)
              for algo in algos for seed in range(seeds)]
    for trial in trials[::max(seeds, 1)]:
        _train_config(trial)  # the preset exists for the algorithm, every override is one of its keys
    return trials + [Trial("baseline", name, env_id=env_id, robot=robot) for name in baselines]


# A baseline row's training cost: none (a model-based controller is built, not trained).
NO_COST = {"wall_s": 0.0, "steps": {"kinematic": 0, "mujoco": 0}}


def check_baseline(name: str, env_id: str) -> None:
    """One ValueError line unless ``name`` is a baseline row (`BASELINE_ROWS`) that applies to
    ``env_id``'s task (`BASELINES_FOR`)."""
    if name not in BASELINE_ROWS:
        raise ValueError(f"unknown baseline {name!r}; choose from {list(BASELINE_ROWS)}")
    applicable = BASELINES_FOR[task_name(env_id)]
    if name not in applicable:
        raise ValueError(f"baseline {name!r} does not apply to {env_id}; it has {list(applicable)}")


def baseline_policy(name: str, protocol: EvalProtocol, env_id: str = ENV_ID, robot: str | None = None):
    """(controller, env kwargs) of a baseline row on ``env_id``'s task (on ``robot``'s twin), as the
    leaderboard and the methods table (`continuum_mj.reports.methods`) evaluate it."""

    task = make_task(env_id, robot_from(robot, task_name(env_id)), tolerance=protocol.tolerance)
    env_kwargs = {"task": task_name(env_id), **({"robot": robot} if robot else {})}
    if name == "oracle":  # to the nearest curvatures within the tolerance: the fewest steps to reach
        return OracleController(within=ORACLE_MARGIN * protocol.tolerance, task=task), env_kwargs
    if name == "oracle_exact":  # to the nearest exact inverse-kinematics solution
        return OracleController(within=0.0, task=task), env_kwargs
    return BASELINES[name](task=task), env_kwargs


def _train_config(trial: Trial):
    steps = trial.steps
    # Checkpoints (what a retried trial resumes from) and validation at least six times a run.
    every = None if steps is None else max(500, min(25_000, steps // 6))
    fields = {} if every is None else {"checkpoint_freq": every, "eval_freq": every}
    overrides = dict(trial.overrides)
    if trial.robot:
        overrides["env_kwargs"] = {**dict(overrides.get("env_kwargs") or {}), "robot": trial.robot}
    return TrainConfig.resolve(trial.name, trial.train_preset, overrides, seed=trial.seed,
                               total_timesteps=steps, torch_threads=1, env_id=trial.env_id, **fields)


def _equivalent_command(trial: Trial, config) -> list[str]:
    """The ``continuum-mj train`` command that makes the same run (recorded in its command.txt)."""
    command = ["continuum-mj", "train", "--algo", trial.name, "--preset", trial.train_preset, "--seed", str(trial.seed)]
    if trial.env_id != ENV_ID:
        command += ["--env", trial.env_id]
    if trial.robot:
        command += ["--robot", trial.robot]
    if trial.steps is not None:
        command += ["--steps", str(trial.steps), "--eval-freq", str(config.eval_freq),
                    "--checkpoint-freq", str(config.checkpoint_freq)]
    for key, value in trial.overrides.items():
        command += ["--set", f"{key}={json.dumps(value)}"]
    return command


def _training(trial: Trial, folder: Path) -> tuple[Path, int | None]:
    """Train the trial's policy, resuming its run if one was started; (run dir, resumed-from steps)."""

    config = _train_config(trial)
    runs = folder / "runs"
    folders = sorted(p for p in runs.glob("*") if p.is_dir())
    started = [p for p in folders if (p / "config.yaml").is_file()]
    for empty in (p for p in folders if not any(p.iterdir())):
        empty.rmdir()  # killed between creating its run directory and writing its config
    if not started:
        return train(config, runs, progress=False, command=_equivalent_command(trial, config)), None
    run_dir = started[-1]
    existing = read_run_config(run_dir / "config.yaml")
    wanted = config.to_dict()
    existing.setdefault("env_id", ENV_ID)  # (runs of the first round, when reach was the only task)
    different = [key for key in ("env_id", "algo", "preset", "seed", "total_timesteps", "hyperparams")
                 if existing.get(key) != wanted[key]]
    if different:
        raise ValueError(f"{folder} holds a training run with other settings ({', '.join(different)} differ): "
                         "use another --out, or delete that trial folder")
    latest = None if (run_dir / "model.zip").is_file() else checkpoints.latest(run_dir)
    resumed = None if latest is None else checkpoints.steps_of(latest)
    return train(None, resume=run_dir, progress=False), resumed


def run_trial(trial: dict[str, Any], rungs: Sequence[str], protocol: dict[str, Any], out_dir: str,
              physics: dict[str, Any] | None = None, sensing: dict[str, Any] | None = None) -> dict[str, Any]:
    """Run one trial (train if it is one, then evaluate) and write its ``trial.json``; returns it.

    ``physics`` / ``sensing``: overrides on every MuJoCo rung / every model (`run_gap`'s).
    The body of a Ray task; also callable directly.  Plain dicts in and out (Ray ships them)."""
    torch.set_num_threads(1)
    trial = Trial(**trial)
    eval_protocol = EvalProtocol(**protocol)
    folder = Path(out_dir) / "trials" / trial.folder
    folder.mkdir(parents=True, exist_ok=True)
    attempt = {"pid": os.getpid(), "host": socket.gethostname(), "started": time.time()}
    started = time.time()
    if trial.kind == "train":
        with open(folder / "attempts.jsonl", "a") as log:  # the pid first: what a test kills
            log.write(json.dumps({**attempt, "stage": "training"}) + "\n")
        run_dir, resumed = _training(trial, folder)
        with open(folder / "attempts.jsonl", "a") as log:
            log.write(json.dumps({**attempt, "stage": "trained", "resumed_from_steps": resumed}) + "\n")
        policy = load_policy(run_dir)
        model, env_kwargs, cost = policy.model, policy.env_kwargs, training_cost(run_dir)
        cost["run"] = str(run_dir.relative_to(out_dir))
    else:
        (model, env_kwargs), cost = (baseline_policy(trial.name, eval_protocol, trial.env_id, trial.robot),
                                     NO_COST)
    results = run_gap(model, rungs, eval_protocol, env_kwargs, reachability=False, threads=1, physics=physics,
                      sensing=sensing)
    record = {
        "format": FORMAT, "trial": trial.to_dict(),
        "evaluation": _evaluation_key(rungs, eval_protocol, physics, sensing),
        "summaries": [r.summary() for r in results],
        "first_reach_step": {r.label: r.first_reach_step.tolist() for r in results},
        "cost": {key: cost[key] for key in ("wall_s", "steps", "run") if key in cost},
        "evaluation_s": time.time() - started if trial.kind == "baseline" else None,
    }
    atomic_write_json(folder / "trial.json", record)  # last: the trial is done
    return record


def _evaluation_key(rungs: Sequence[str], protocol: EvalProtocol, physics: dict | None = None,
                    sensing: dict | None = None) -> dict[str, Any]:
    """What a trial's evaluation depends on (overrides only when there are some)."""

    key = {"rungs": list(in_ladder_order(rungs)), "protocol": dataclasses.asdict(protocol)}
    if physics:
        key["physics"] = dict(physics)
    if sensing:
        key["sensing"] = dict(sensing)
    return key


def done_record(trial: Trial, rungs: Sequence[str], protocol: EvalProtocol, out_dir: Path,
                physics: dict | None = None, sensing: dict | None = None) -> dict | None:
    """The trial's ``trial.json`` if it is done with these settings, else None."""
    path = Path(out_dir) / "trials" / trial.folder / "trial.json"
    if not path.is_file():
        return None
    try:
        record = json.loads(path.read_text())
    except json.JSONDecodeError:
        return None  # cannot happen with atomic writes; a hand-edited file is redone
    if isinstance(record.get("trial"), dict):
        record["trial"].setdefault("env_id", ENV_ID)  # (records of the first round: reach)
    if isinstance(record.get("evaluation"), dict) and "presets" in record["evaluation"]:
        record["evaluation"]["rungs"] = record["evaluation"].pop("presets")  # (the rung's old name)
    wanted = json.loads(json.dumps({"trial": trial.to_dict(),
                                    "evaluation": _evaluation_key(rungs, protocol, physics, sensing)}))
    if record.get("format") != FORMAT or any(record.get(key) != value for key, value in wanted.items()):
        return None  # (compared through JSON, which has lists where the settings have tuples)
    return record


def run_benchmark(trials: Sequence[Trial], rungs: Sequence[str], protocol: EvalProtocol, out_dir: str | Path,
                  *, address: str | None = None, workers: int | None = None, physics: dict | None = None,
                  sensing: dict | None = None, progress: Callable[[str], None] | None = None) -> list[dict[str, Any]]:
    """Every trial not yet done, on Ray; the records of all of them, in ``trials`` order.

    ``physics`` / ``sensing``: overrides of every trial's evaluation (`run_trial`)."""
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise ValueError(f"--workers must be a positive number of CPUs, got {workers!r}")
    if address is not None:
        if workers is not None:
            raise ValueError("--workers sets the size of a local cluster; with --address the cluster has its own")
        check_address(address)
    out_dir = Path(out_dir).resolve()
    say = progress or (lambda message: None)
    records: dict[int, dict] = {}
    for index, trial in enumerate(trials):
        record = done_record(trial, rungs, protocol, out_dir, physics, sensing)
        if record is not None:
            records[index] = record
    pending = [i for i in range(len(trials)) if i not in records]
    say(f"{len(trials)} trials: {len(records)} done already, {len(pending)} to run")
    if pending:
        evaluation = {"rungs": list(rungs), "protocol": dataclasses.asdict(protocol), "out_dir": str(out_dir),
                      "physics": physics or None, "sensing": sensing or None}
        records.update(_run_on_ray(trials, pending, evaluation, address, workers, say))
    return [records[i] for i in range(len(trials))]


def _run_on_ray(trials, pending, evaluation: dict[str, Any], address, workers, say) -> dict[int, dict]:
    import ray  # here, not at the top: its import costs over a second, and only the benchmark needs it

    options = dict(include_dashboard=False, log_to_driver=False, logging_level=logging.ERROR,
                   ignore_reinit_error=True)
    if address is None:
        options.update(num_cpus=workers or os.cpu_count() or 1, object_store_memory=200 * 1024 ** 2)
    try:
        ray.init(address=address, **options)
    except (ConnectionError, ValueError, RuntimeError) as error:
        raise RuntimeError(f"could not start or join a Ray cluster (--address {address!r}): "
                           f"{str(error).splitlines()[0] if str(error) else type(error).__name__}") from None
    try:
        task = ray.remote(num_cpus=1, max_retries=RETRIES, retry_exceptions=False)(run_trial)
        futures = {task.remote(trials[i].to_dict(), **evaluation): i for i in pending}
        say(f"Ray: {int(ray.cluster_resources().get('CPU', 0))} CPUs; {len(futures)} trials submitted")
        done, failed, start = {}, [], time.time()
        while futures:
            ready, _ = ray.wait(list(futures), num_returns=1)
            index = futures.pop(ready[0])
            try:
                done[index] = ray.get(ready[0])
                headline = done[index]["summaries"][0]["success_final"]["value"]
                say(f"[{len(done) + len(failed)}/{len(pending)}] {trials[index].folder}: kinematic success "
                    f"{headline:.1%} ({time.time() - start:.0f} s)")
            except ray.exceptions.RayError as error:
                cause = getattr(error, "cause", None) or error
                failed.append(f"{trials[index].folder}: {type(cause).__name__}: {str(cause).splitlines()[0]}")
                say(f"[{len(done) + len(failed)}/{len(pending)}] {trials[index].folder} FAILED")
    finally:
        ray.shutdown()
    if failed:
        raise RuntimeError(f"{len(failed)} trial(s) failed ({'; '.join(failed)}); the others are kept, and "
                           "running the same command again runs only what is missing")
    return done


def check_address(address: str, timeout: float = 5.0) -> None:
    """A ``HOST:PORT`` that nothing answers on is one line (Ray itself would retry for minutes);
    ``auto`` and ``ray://`` addresses are left to Ray."""
    if address == "auto" or "://" in address:
        return
    host, sep, port = address.rpartition(":")
    if not sep or not host or not port.isdigit():
        raise ValueError(f"--address takes HOST:PORT (a Ray head node, e.g. 10.0.0.5:6379), 'auto' or ray://..., "
                         f"got {address!r}")
    try:
        socket.create_connection((host, int(port)), timeout=timeout).close()
    except OSError as error:
        raise RuntimeError(f"no Ray cluster answers at {address} ({error.strerror or error}); start one with "
                           "`ray start --head` on its head node") from None


# -- the table ----------------------------------------------------------------------------------
def _steps_ratio(steps: Sequence[int], reference: Sequence[int]) -> float:
    """Mean steps to first reach over the episodes both reached, ÷ the reference's on them."""
    steps, reference = np.asarray(steps), np.asarray(reference)
    both = (steps > 0) & (reference > 0)
    return float(steps[both].mean() / reference[both].mean()) if both.any() else float("nan")


def _task_metric(summaries: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """The task's own headline metric (`protocol.task_metric`), mean over seeds; none for reach."""
    measured = [task_metric(s) for s in summaries]
    if measured[0] is None:
        return {}
    title, form, _ = measured[0]
    return {"task_metric": {"title": title, "format": form, "value": float(np.mean([m[2] for m in measured]))}}


def aggregate(records: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """The leaderboard's numbers (see the module docstring) from the trials' records."""
    rows: dict[str, list[dict]] = {}
    for record in records:
        rows.setdefault(Trial(**record["trial"]).row, []).append(record)
    labels = [summary_label(s) for s in records[0]["summaries"]]
    reference = next((r for r in records if r["trial"]["name"] == REFERENCE), None)
    reference_steps = None if reference is None else reference["first_reach_step"]["kinematic"]
    table = {"format": FORMAT, "models": labels, "evaluation": records[0]["evaluation"], "rows": {},
             "task": records[0]["summaries"][0].get("task", "reach")}
    for name, group in rows.items():
        trial = group[0]["trial"]
        entry = {"kind": trial["kind"], "seeds": [r["trial"]["seed"] for r in group],
                 "train_preset": trial["train_preset"] if trial["kind"] == "train" else None, "models": {}}
        for i, label in enumerate(labels):
            summaries = [r["summaries"][i] for r in group]
            values = [s["success_final"]["value"] for s in summaries]
            ratios = ([_steps_ratio(r["first_reach_step"][label], reference_steps) for r in group]
                      if reference_steps is not None else [float("nan")])
            entry["models"][label] = {
                "success_final": _t_interval(values), "per_seed": values,
                "success_5mm": float(np.mean([s["success_final_at"]["5 mm"]["value"] for s in summaries])),
                "success_2mm": float(np.mean([s["success_final_at"]["2 mm"]["value"] for s in summaries])),
                "final_distance_median_mm": float(np.mean([s["final_distance_mm"]["median"] for s in summaries])),
                "final_distance_p95_mm": float(np.mean([s["final_distance_mm"]["p95"] for s in summaries])),
                "steps_over_oracle": float(np.mean(ratios)),
                **_task_metric(summaries),
            }
        entry["wall_s"] = float(np.mean([r["cost"]["wall_s"] for r in group]))
        entry["wall_s_per_seed"] = [r["cost"]["wall_s"] for r in group]
        entry["steps"] = {k: int(np.mean([r["cost"]["steps"][k] for r in group])) for k in group[0]["cost"]["steps"]}
        table["rows"][name] = entry
    return table


def markdown(table: dict[str, Any]) -> str:
    """The leaderboard as markdown tables (success, precision, per-seed values, cost)."""
    labels, rows = table["models"], table["rows"]
    protocol = table["evaluation"]["protocol"]
    first = next(iter(rows.values()))["models"][labels[0]]
    metric = first.get("task_metric")

    rule = TASKS[table.get("task", "reach")].success_rule
    lines = [f"Held-out protocol: {protocol['episodes']} episodes (seed {protocol['seed']}), T = {protocol['horizon']} "
             f"steps, success = {rule.format(cm=protocol['tolerance'] * 100)}. Learned rows: mean over seeds "
             "[95% t-interval]; baselines are deterministic (one trial).", "",
             "### Success at the final step", "",
             "| method | seeds | " + " | ".join(labels) + " | training wall time | env steps |",
             "|---|---|" + "---|" * len(labels) + "---|---|"]
    for name, row in rows.items():
        cells = [t_interval_text(row["models"][label]["success_final"]) for label in labels]
        cost = ("—" if row["kind"] == "baseline" else f"{row['wall_s'] / 60:.1f} min")
        steps = "—" if row["kind"] == "baseline" else f"{row['steps']['kinematic']:,}"
        seeds = len(row["seeds"]) if row["kind"] == "train" else "—"
        lines.append(f"| {name} | {seeds} | " + " | ".join(cells) + f" | {cost} | {steps} |")
    lines += ["", "### Precision and speed", "",
              "Final distance (median, p95; mean over seeds), success at the final step within 5 mm and 2 mm, "
              f"and steps to first reach ÷ the `{REFERENCE}` row's on the kinematic model (over the episodes both "
              "reached; 1.00 is time-optimal).", "",
              "| method | model | median mm | p95 mm | final ≤ 5 mm | final ≤ 2 mm | steps ÷ oracle |"
              + (f" {metric['title']} |" if metric else ""),
              "|---|---|---|---|---|---|---|" + ("---|" if metric else "")]
    for name, row in rows.items():
        for label in labels:
            m = row["models"][label]
            ratio = "—" if math.isnan(m["steps_over_oracle"]) else f"{m['steps_over_oracle']:.2f}"
            extra = f" {m['task_metric'].get('format', '{:.2f}').format(m['task_metric']['value'])} |" if metric else ""
            lines.append(f"| {name} | {label} | {m['final_distance_median_mm']:.2f} | {m['final_distance_p95_mm']:.2f} | "
                         f"{m['success_5mm'] * 100:.1f}% | {m['success_2mm'] * 100:.1f}% | {ratio} |{extra}")
    trained = {name: row for name, row in rows.items() if row["kind"] == "train"}
    if not trained:  # a board of baselines only
        return "\n".join(lines) + "\n"
    lines += ["", "### Per seed (success at the final step)", "",
              "| method | seed | " + " | ".join(labels) + " | training wall time |",
              "|---|---|" + "---|" * len(labels) + "---|"]
    for name, row in trained.items():
        for j, seed in enumerate(row["seeds"]):
            cells = [f"{row['models'][label]['per_seed'][j] * 100:.1f}%" for label in labels]
            lines.append(f"| {name} | {seed} | " + " | ".join(cells) + f" | {row['wall_s_per_seed'][j] / 60:.1f} min |")
    return "\n".join(lines) + "\n"


def write_leaderboard(table: dict[str, Any], out_dir: str | Path, header: str = "") -> dict[str, Path]:
    out_dir = Path(out_dir)
    paths = {"md": out_dir / "leaderboard.md", "json": out_dir / "leaderboard.json"}
    with folder_lock(out_dir):
        figures = leaderboard_figure(table, out_dir / "figures" / "leaderboard")
        atomic_write_text(paths["md"], "# Leaderboard\n\n" + header + markdown(table))
        atomic_write_json(paths["json"], table)  # last: the index
    paths["figure"] = figures[0]
    return paths
