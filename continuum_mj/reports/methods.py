"""The methods table: ways of training a policy, against model fidelity.

    continuum-mj methods --method kinematic=shipped,RUN1,RUN2 --method dr=RUN3,RUN4,RUN5 \\
        --episodes 500 --out results/methods

A method is a name and its runs (one per seed).  Every run is evaluated on the held-out
protocol on the kinematic model and every MuJoCo rung (the gap report's `run_gap`); each
cell of the table is the method's mean success over its runs with a 95 % t-interval
(`continuum_mj.reports.gap.aggregate_runs`), and each row says what the training cost: wall time
and env steps on each backend, a fine-tuned run's counted with the run it started from
(``--init``, followed back to the first).  A task with a headline of its own besides success
(tracking's error after the warm-up, pose's angle error, obstacles' collisions:
`protocol.task_metric`) gets it in a second table of the same rows.  A run may be an ensemble
(``continuum-mj ensemble``): its cost is its members', trained one per core.  Written: ``methods.json`` (everything) and
``methods.md`` (the table); ``runs/`` keeps each run's report, so adding a method to the
table evaluates only its runs.

A run may also be a model-based baseline, ``baseline:NAME`` (`leaderboard.BASELINE_ROWS`: the
friction band's compensator ``baseline:hysteresis``, the Jacobian controller, the oracles), on the
task of the table's learned runs (all on one task and robot; ``--env`` names it where the command has
none, adding a baseline to a table with ``--add``): the row the learned methods are
measured against, deterministic (one trial, no training cost).  A baseline row is evaluated with
the static search for the goals each MuJoCo rung can reach at all (`control.reachability`: the
point and pose goals', the obstacle task's without its obstacles; tracking has none), and the table
has that share as its last row: where no method reaches a goal, it tells the rung's reach from the
methods' control.

``--add`` keeps the rows of the table already in ``--out`` and adds the named methods to it (one
of the same name is replaced in place), for a table whose older rows' runs are not on this
machine.  The table records what its numbers depend on besides the runs (`conditions`: the
protocol, the rungs, ``--physics`` and ``--sensing``), and a method is added only under the same
ones; a table written before these were all recorded (only episodes, seed and horizon) is taken
to have the default tolerance and no overrides, the only ones its command could use.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path
from typing import Any, Sequence

from continuum_mj.evaluation.protocol import EvalProtocol, model_label, summary_label
from continuum_mj.io import atomic_write_json, atomic_write_text, folder_lock
from continuum_mj.ladder import in_ladder_order
from continuum_mj.policies.files import training_cost
from continuum_mj.policies.loading import load_policy
from continuum_mj.reports.gap import (
    GAP_RUNGS,
    aggregate_runs,
    gap_report,
    run_gap,
    t_interval_text,
)
from continuum_mj.reports.leaderboard import NO_COST, baseline_policy, check_baseline
from continuum_mj.tasks import TASKS, task_name

BASELINE = "baseline:"  # a run that is a baseline of the leaderboard: "baseline:hysteresis"


def parse_method(text: str) -> tuple[str, list[str]]:
    """``NAME=RUN[,RUN...]`` into (name, runs); one ValueError line otherwise."""
    name, sep, runs = text.partition("=")
    runs = [r.strip() for r in runs.split(",") if r.strip()]
    if not sep or not name.strip() or not runs:
        raise ValueError(f"--method takes NAME=RUN[,RUN...], got {text!r}")
    return name.strip(), runs


def conditions(rungs: Sequence[str] = GAP_RUNGS, protocol: EvalProtocol | None = None,
               physics: dict[str, Any] | None = None, sensing: dict[str, Any] | None = None,
               task: str | None = None) -> dict[str, Any]:
    """What a table's numbers depend on besides its runs, as the table records it: the protocol,
    the rungs (its columns), the overrides of every MuJoCo rung (``physics``) and every model
    (``sensing``), and its task where known (`table_task`)."""
    protocol = protocol or EvalProtocol()
    recorded = {"protocol": {"episodes": protocol.episodes, "seed": protocol.seed, "horizon": protocol.horizon,
                             "tolerance": protocol.tolerance},
                "rungs": ["kinematic"] + [model_label("mujoco", p) for p in in_ladder_order(rungs)],
                "physics": dict(physics or {}), "sensing": dict(sensing or {}), **({"task": task} if task else {})}
    return json.loads(json.dumps(recorded))  # as read back from methods.json


def table_conditions(table: dict[str, Any]) -> dict[str, Any]:
    """`conditions` of a written table; one written before they were all recorded has the
    default tolerance and no overrides (see the module docstring)."""
    default = EvalProtocol()
    rungs = table.get("rungs") or list(next(iter(table["methods"].values()))["success_final"])
    return {"protocol": {"tolerance": default.tolerance, **table["protocol"]}, "rungs": rungs,
            "physics": table.get("physics", {}), "sensing": table.get("sensing", {})}


def check_addable(existing: dict[str, Any], recorded: dict[str, Any], where: str) -> None:
    """One ValueError line naming the first condition under which the table ``where`` was made
    that differs from ``recorded`` (`conditions`): its rows and the new ones would not compare.
    A task is compared where both name one (a table written before tasks were recorded has none)."""
    task = recorded.get("task")
    if task and existing.get("task", task) != task:
        raise ValueError(f"--add: {where} is a table of the {existing['task']} task, not {task}")

    def flat(made: dict[str, Any]) -> dict[str, Any]:  # each protocol field, then rungs, physics, sensing
        return {**made["protocol"], **{key: made[key] for key in ("rungs", "physics", "sensing")}}

    made = flat(table_conditions(existing))
    for key, value in flat(recorded).items():
        if made.get(key) != value:
            raise ValueError(f"--add: {where} was made with {key} {made.get(key)!r}, not {value!r}; a method is added "
                             "to a table only under the protocol, rungs and overrides it was made with")


def add_methods(existing: dict[str, Any], table: dict[str, Any]) -> dict[str, Any]:
    """``existing``'s rows with ``table``'s added (a row of the same name replaced in place);
    the conditions are ``table``'s, checked equal by `check_addable`."""
    rows = dict(existing["methods"])
    rows.update(table["methods"])
    kept = {key: existing[key] for key in ("task", "goals_reachable") if key in existing}  # (the same conditions)
    return {**kept, **table, "methods": rows}


def run_methods(methods: dict[str, list[str]], rungs: Sequence[str] = GAP_RUNGS,
                protocol: EvalProtocol | None = None, progress=None, cache: str | Path | None = None,
                physics: dict[str, Any] | None = None, sensing: dict[str, Any] | None = None,
                env_id: str | None = None, robot: str | None = None,
                learned: dict[str, Any] | None = None) -> dict[str, Any]:
    """Every run of every method through the ladder; the table's numbers (see the module docstring).

    ``cache``: a folder keeping each run's report, keyed by the model file's digest (a baseline's
    name, task and robot), the rungs, the protocol and the overrides, so a table re-made with one
    more method evaluates only the new runs.  ``physics``/``sensing``: as
    `continuum_mj.reports.gap.run_gap`'s.  ``env_id``/``robot``: the task (and tendon robot) of the
    baseline rows where no learned run says it; recorded as the table's ``task``.  ``learned``: the
    learned runs already loaded (`learned_runs`), by run."""
    protocol = protocol or EvalProtocol()
    task, policies = _load_runs(methods, protocol, env_id, robot, learned)  # all loadable first
    table = {**conditions(rungs, protocol, physics, sensing, task), "methods": {}}
    for name, loaded in policies.items():
        reports = []
        for run, (model, env_kwargs, source) in zip(methods[name], loaded):
            baseline = run.startswith(BASELINE)
            key = _cache_key(source, rungs, protocol, physics, sensing)
            cached = Path(cache) / f"{key}.json" if cache else None
            if cached is not None and cached.is_file():
                reports.append(json.loads(cached.read_text()))
                continue
            if progress:
                progress(f"{name}: {run}")
            reports.append(gap_report(run_gap(model, rungs, protocol, env_kwargs, progress=progress,
                                              physics=physics, sensing=sensing, reachability=baseline)))
            if cached is not None:
                atomic_write_json(cached, reports[-1])
        aggregate = aggregate_runs(reports)
        costs = [NO_COST if run.startswith(BASELINE) else training_cost(run) for run in methods[name]]
        table["methods"][name] = {
            "runs": methods[name], "success_final": aggregate["success_final"],
            "per_run": [{summary_label(s): s["success_final"]["value"]
                         for s in report["summaries"]} for report in reports],
            "wall_s": sum(c["wall_s"] for c in costs) / len(costs),
            "steps": {backend: sum(c["steps"][backend] for c in costs) // len(costs) for backend in costs[0]["steps"]},
        }
        if "task_metric" in aggregate:
            table["methods"][name]["task_metric"] = aggregate["task_metric"]
        reach = {summary_label(s): s["goals_reachable"]["value"] for s in reports[0]["summaries"]
                 if s.get("goals_reachable")}
        if reach:  # (a baseline row, on a task with the static search)
            table.setdefault("goals_reachable", reach)
    return table


def table_task(methods: dict[str, list[str]], learned, env_id: str | None = None,
               robot: str | None = None) -> tuple[str | None, str | None]:
    """(task, tendon robot) of a table: its ``learned`` runs' (loaded policies, all on one), or
    ``env_id``'s; (None, None) for a table of learned runs that names none.  One ValueError line
    where they differ, or where a baseline row has none to run on."""
    where = {(p.env_kwargs["task"], p.env_kwargs.get("robot")) for p in learned}
    if env_id is not None:
        where |= {(task_name(env_id), robot)}
    baselines = [run for runs in methods.values() for run in runs if run.startswith(BASELINE)]
    if len(where) > 1 or (baselines and not where):
        raise ValueError(f"a table's rows run on one task: its learned runs' or --env's (a baseline row, "
                         f"{baselines[0] if baselines else 'none'}, on theirs); "
                         + ("there are none" if not where else f"they differ: {sorted(map(str, where))}"))
    return next(iter(where)) if where else (None, None)


def learned_runs(methods: dict[str, list[str]]) -> dict[str, Any]:
    """The learned runs of ``methods`` (all but the baselines), loaded, by run."""
    return {run: load_policy(run) for runs in methods.values() for run in runs if not run.startswith(BASELINE)}


def _load_runs(methods: dict[str, list[str]], protocol: EvalProtocol, env_id: str | None = None,
               robot: str | None = None, learned: dict[str, Any] | None = None
               ) -> tuple[str | None, dict[str, list[tuple[Any, dict, bytes]]]]:
    """The table's task, and each run as (policy, env kwargs, what its cache key digests): a learned
    run loaded from its files, a ``baseline:NAME`` built for the learned runs' task and robot, or
    ``env_id``'s (one ValueError line where they are unknown or differ)."""
    for name, runs in methods.items():
        if len(runs) > 1 and any(run.startswith(BASELINE) for run in runs):
            raise ValueError(f"method {name!r}: a baseline is one deterministic trial, its method's only run; got {runs}")
    learned = learned_runs(methods) if learned is None else learned
    task, robot = table_task(methods, learned.values(), env_id, robot)
    loaded = {}
    for name, runs in methods.items():
        loaded[name] = []
        for run in runs:
            if run in learned:
                policy = learned[run]
                loaded[name].append((policy.model, policy.env_kwargs, Path(policy.path).read_bytes()))
                continue
            baseline, task_id = run[len(BASELINE):], TASKS[task].env_id
            check_baseline(baseline, task_id)
            model, env_kwargs = baseline_policy(baseline, protocol, task_id, robot)
            loaded[name].append((model, env_kwargs, json.dumps([run, task_id, robot]).encode()))
    return task, loaded


def _cache_key(source: bytes, rungs: Sequence[str], protocol: EvalProtocol,
               physics: dict[str, Any] | None = None, sensing: dict[str, Any] | None = None) -> str:
    digest = hashlib.sha256(source)
    overrides = [physics or {}, sensing or {}] if physics or sensing else []  # none: the keys written before them
    digest.update(json.dumps([list(rungs), dataclasses.asdict(protocol)] + overrides, sort_keys=True).encode())
    return digest.hexdigest()[:24]


def markdown_table(table: dict[str, Any]) -> str:
    methods = table["methods"]
    columns = list(next(iter(methods.values()))["success_final"])
    made = table_conditions(table)
    protocol = made["protocol"]
    overrides = "".join(f"; {name} {', '.join(f'{k}={v}' for k, v in made[name].items())} on every "
                        f"{'MuJoCo rung' if name == 'physics' else 'model'}"
                        for name in ("physics", "sensing") if made[name])
    lines = [f"Final-step success (within {protocol['tolerance'] * 100:g} cm{overrides}) on {protocol['episodes']} "
             f"held-out episodes (seed {protocol['seed']}), mean over "
             "each method's runs [95% t-interval, clipped to 0-100%]; cost per run: training wall time on 2 CPU cores and env steps "
             "per backend (a fine-tuned run's include the run it started from; an ensemble's are its members', "
             "trained one per core); a baseline's row (runs —) is one trial of a model-based controller, which is "
             "deterministic.", "",
             "| method | runs | " + " | ".join(columns) + " | wall time | kinematic steps | MuJoCo steps |",
             "|---|---|" + "---|" * len(columns) + "---|---|---|"]
    for name, row in methods.items():
        cells = [t_interval_text(row["success_final"][column]) for column in columns]
        cost = (["—"] * 3 if _is_baseline(row) else
                [f"{row['wall_s'] / 60:.1f} min", f"{row['steps']['kinematic']:,}", f"{row['steps']['mujoco']:,}"])
        lines.append(f"| {name} | {_runs_text(row)} | " + " | ".join(cells + cost) + " |")
    reach = table.get("goals_reachable")
    if reach:  # the gap report's column, as a row: "100% (exact)" on the kinematic model, which drew the goals
        cells = [f"{reach[column]:.1%}" if column in reach else "100% (exact)" for column in columns]
        note = TASKS[table["task"]].static_reach_note if table.get("task") in TASKS else ""
        lines.append(f"| goals reachable at all (static search{', ' + note if note else ''}, with a baseline row) "
                     "| — | " + " | ".join(cells)
                     + " | — | — | — |")
    return "\n".join(lines) + "\n" + _task_metric_table(methods, columns)


def _is_baseline(row: dict[str, Any]) -> bool:
    return all(run.startswith(BASELINE) for run in row["runs"])


def _runs_text(row: dict[str, Any]) -> str:
    """How many runs a row averages; "—" for a baseline's (deterministic: one trial)."""
    return "—" if _is_baseline(row) else str(len(row["runs"]))


def _task_metric_table(methods: dict[str, Any], columns: list[str]) -> str:
    """The task's own headline (`protocol.task_metric`: tracking error, angle error, collisions)
    as a second table of the same rows, for a table of a task that has one; else nothing."""
    measured = {name: row["task_metric"] for name, row in methods.items() if "task_metric" in row}
    if not measured:
        return ""
    title = next(iter(measured.values()))["title"]
    lines = ["", f"The task's own headline, {title}: mean over each method's runs [95% t-interval].", "",
             "| method | runs | " + " | ".join(columns) + " |", "|---|---|" + "---|" * len(columns)]
    for name, entry in measured.items():
        cells = [t_interval_text(entry["models"][column], entry["format"]) for column in columns]
        lines.append(f"| {name} | {_runs_text(methods[name])} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def write_methods(table: dict[str, Any], out_dir: str | Path) -> dict[str, Path]:
    out_dir = Path(out_dir)
    paths = {"md": out_dir / "methods.md", "json": out_dir / "methods.json"}
    with folder_lock(out_dir):
        atomic_write_text(paths["md"], "# Methods against model fidelity\n\n" + markdown_table(table))
        atomic_write_json(paths["json"], table)  # last: the index
    return paths
