"""The ``continuum-mj`` command line.

    continuum-mj info
    continuum-mj train --algo ddpg --preset fast --seed 0 [--steps N] [--set key=value ...] [--resume RUN]
    continuum-mj train --init RUN --backend mujoco --rung realistic [--steps N]   (fine-tune)
    continuum-mj evaluate MODEL_OR_RUN --backend kinematic|mujoco [--rung R] [--episodes N]
    continuum-mj gap MODEL_OR_RUN [MODEL_OR_RUN ...] [--rungs ideal default ... realistic]
    continuum-mj sweep MODEL_OR_RUN [...] --param tip_mass --values 0 0.01 0.02 [--rung realistic]
    continuum-mj methods --method NAME=RUN,RUN,RUN [--method ...] [--add]   (methods x ladder rungs, over seeds)
    continuum-mj ensemble RUN RUN [RUN ...] --out DIR   (several policies as one: their mean action)
    continuum-mj benchmark [--algos ddpg td3 sac ppo] [--seeds 5] [--rungs default realistic] [--address ADDR]
    continuum-mj render MODEL_OR_RUN --backend kinematic|mujoco [--episodes N] [--side-by-side]
    continuum-mj figures MODEL_OR_RUN    (training curve and task space of a run or a shipped policy)
    continuum-mj export-mjcf [--spatial] [--out PATH]
    continuum-mj calibrate --robot ROBOT.yaml --data DIR --out OUT   (a tendon robot fitted to its recordings)
    continuum-mj main                    (train -> evaluate on both -> gap report -> video)

MODEL_OR_RUN is a run directory, a model .zip, an ensemble directory, ``shipped`` (the pretrained
ddpg_fast) or ``shipped:NAME`` (a policy in assets/policies, e.g. shipped:ppo_fast; ``continuum-mj
info`` lists them).  A rung is a model of the gap ladder (``continuum-mj info``); ``--preset`` is
always a hyperparameter preset.  Every command writes into ``--out`` (``train``: the folder its
run directories go in).  evaluate, gap, sweep, render and main take ``--physics key=value``
(MujocoConfig fields or ``material=NAME``; every MuJoCo rung) and ``--sensing key=value``
(tip_noise in mm, latency in control steps, curvature=measured|commanded), each repeatable.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from pathlib import Path

import gymnasium
import mujoco
import numpy as np

import continuum_mj
from continuum_mj import ENV_IDS
from continuum_mj.assets_io import assets_dir, default_mjcf_path, export_mjcf
from continuum_mj.backends.materials import MATERIAL_DOCS
from continuum_mj.backends.mujoco_model import MujocoConfig, rung_config
from continuum_mj.envs.env import robot_from
from continuum_mj.envs.sensing import SensingConfig, resolve_sensing
from continuum_mj.evaluation.protocol import (
    EvalProtocol,
    evaluate_policy,
    format_summary_table,
    with_overrides,
)
from continuum_mj.io import atomic_write_text
from continuum_mj.ladder import DOCS as RUNG_DOCS
from continuum_mj.ladder import NAMES as RUNG_NAMES
from continuum_mj.ladder import TENDON_LADDER, TENDON_NAMES, rung
from continuum_mj.learning.algorithms import ALGOS
from continuum_mj.learning.config import (
    PRESETS,
    TrainConfig,
    parse_overrides,
    rollout_steps,
)
from continuum_mj.learning.training import TrainingInterrupted, train
from continuum_mj.policies.ensemble import make_ensemble
from continuum_mj.policies.files import shipped_names, training_cost
from continuum_mj.policies.loading import load_policy
from continuum_mj.render.episodes import render_videos
from continuum_mj.render.replay import replay_video
from continuum_mj.reports import calibration as calibration_report
from continuum_mj.reports import plots
from continuum_mj.reports.gap import GAP_RUNGS, run_gap, write_gap_report
from continuum_mj.reports.leaderboard import (
    BASELINE_ROWS,
    DEFAULT_ALGOS,
    DEFAULT_RUNGS,
    aggregate,
    plan_trials,
    run_benchmark,
    write_leaderboard,
)
from continuum_mj.reports.methods import (
    add_methods,
    check_addable,
    conditions,
    learned_runs,
    parse_method,
    run_methods,
    table_task,
    write_methods,
)
from continuum_mj.reports.outputs import (
    RunFiles,
    check_owner,
    default_out,
    record_owner,
)
from continuum_mj.reports.replay import RECORDINGS, replay_recording, write_replay
from continuum_mj.reports.sweep import resolve_sweep, run_sweep, write_sweep
from continuum_mj.robots.backend import rung_description, tendon_rung
from continuum_mj.robots.description import load_robot, shipped_robots
from continuum_mj.spec import RobotSpec
from continuum_mj.validation import parse_pairs, parse_value


def _say(message: str) -> None:
    print(f"[continuum-mj] {message}", flush=True)


def _warn_once(shown: set):
    """``warnings.showwarning`` for the command line: each warning one line on stderr, once."""
    def show(message, category, filename, lineno, file=None, line=None):
        text = str(message).strip().splitlines()[0] if str(message).strip() else category.__name__
        if text not in shown:
            shown.add(text)
            print(f"[continuum-mj] warning: {text}", file=sys.stderr, flush=True)
    return show


def _positive(args: argparse.Namespace, *names: str) -> None:
    """Each named option a whole number >= 1, or one ValueError line naming it."""
    for name in names:
        value = getattr(args, name)
        if value is not None and value < 1:
            flag = "--" + _FLAGS.get(name, name).replace("_", "-")
            raise ValueError(f"{flag} must be a whole number >= 1, got {value}")


_FLAGS = {"episodes_to_render": "episodes", "frames_per_step": "frames_per_step"}


def _cmd_info(args: argparse.Namespace) -> int:
    robot = continuum_mj.RobotSpec()
    versions = {"continuum_mj": continuum_mj.__version__, "mujoco": mujoco.__version__,
                "gymnasium": gymnasium.__version__, "numpy": np.__version__}
    for name in ("stable_baselines3", "torch", "dm_control"):
        try:
            module = __import__(name)
            versions[name] = getattr(module, "__version__", "installed")
        except ImportError:
            versions[name] = "not installed"

    envs = sorted(env_id for env_id in gymnasium.registry if env_id in continuum_mj.ENV_IDS)
    info = {"versions": versions, "robot_spec": robot.to_dict(), "env_ids": envs,
            "shipped_policies": shipped_names(), "robots": shipped_robots(), "rungs": RUNG_DOCS,
            "mujoco_presets": RUNG_DOCS,  # the old name of "rungs", kept for one version
            "materials": MATERIAL_DOCS,
            "physics_keys": list(MujocoConfig.field_names()) + ["material"],
            "sensing_keys": list(SensingConfig().to_dict()),
            "default_mujoco_substeps": rung_config("default").substeps(robot)}
    if args.json:
        print(json.dumps(info, indent=2))
        return 0
    print("continuum_mj", versions["continuum_mj"])
    print("versions:   " + ", ".join(f"{k} {v}" for k, v in versions.items() if k != "continuum_mj"))
    print("robot spec: " + ", ".join(f"{k}={v}" for k, v in robot.to_dict().items()))
    print("env ids:    " + ", ".join(envs))
    print("shipped policies (shipped:NAME): " + ", ".join(info["shipped_policies"]))
    print("robot descriptions (assets/robots/NAME.yaml): " + ", ".join(info["robots"]))
    print("rungs (the gap ladder of MuJoCo models, easiest first; --rung NAME):")
    for name in RUNG_NAMES:
        print(f"  {name:10s} {RUNG_DOCS[name]}")
    print("a tendon robot's rungs (--robot NAME --rung NAME):")
    for name in TENDON_NAMES:
        print(f"  {name:10s} {RUNG_DOCS[name]}")
    print("materials (--physics material=NAME):")
    for name, doc in MATERIAL_DOCS.items():
        print(f"  {name:13s} {doc}")
    print("--physics keys: " + ", ".join(info["physics_keys"]))
    print("--sensing keys: " + ", ".join(info["sensing_keys"]))
    return 0


def _cmd_export_mjcf(args: argparse.Namespace) -> int:
    out = Path(args.out) if args.out else Path(default_mjcf_path(args.spatial).name)  # the current folder
    text = export_mjcf(rung=args.rung, links_per_section=args.links, robot=RobotSpec(spatial=args.spatial))
    for package in (Path(continuum_mj.__file__).resolve().parent, Path(assets_dir()).resolve()):
        if out.resolve().is_relative_to(package):
            raise ValueError(f"--out {out} is inside the installed package ({package}); export-mjcf never writes "
                             "there: choose a path outside it")
    if out.is_file() and out.read_text() != text and not args.force:
        raise ValueError(f"{out} exists and differs from this model; pass --force to replace it")
    atomic_write_text(out, text)
    print(f"wrote {out}")
    return 0


def _train_config(args: argparse.Namespace):
    overrides = parse_overrides(args.set)
    sensing = parse_pairs(args.sensing, "--sensing")
    if sensing:

        SensingConfig.from_fields(sensing)  # checked before the run directory exists
        overrides["env_kwargs"] = {**dict(overrides.get("env_kwargs") or {}), "sensing": sensing}
    if args.robot:
        overrides["env_kwargs"] = {**dict(overrides.get("env_kwargs") or {}), "robot": _robot_argument(args.robot)}
    fields = dict(seed=args.seed, backend=args.backend, rung=args.rung,
                  **({"env_id": args.env} if args.env else {}),
                  total_timesteps=args.steps, eval_freq=args.eval_freq, eval_episodes=args.eval_episodes,
                  checkpoint_freq=args.checkpoint_freq, torch_threads=args.torch_threads)
    if args.init:
        if args.algo or args.preset:
            raise ValueError("--init takes the algorithm and hyperparameters of the policy it starts from; "
                             "change them with --set")
        return TrainConfig.resolve_from(args.init, overrides, init_buffer=args.init_buffer, **fields)
    if args.init_buffer:
        raise ValueError("--init-buffer needs --init RUN")
    return TrainConfig.resolve(args.algo or "ddpg", args.preset or "fast", overrides, **fields)


def _robot_argument(robot: str) -> str:
    """``--robot``: a shipped description's name as given, a .yaml path made absolute (a run records
    it, and is evaluated from anywhere); checked now, before anything is written."""
    load_robot(robot)
    return str(Path(robot).resolve()) if Path(robot).suffix in (".yaml", ".yml") else robot


def _cmd_train(args: argparse.Namespace) -> int:
    config = None if args.resume else _train_config(args)
    if args.resume and (Path(args.resume) / "model.zip").is_file():
        _say(f"{args.resume} is finished already (it has its model.zip); nothing to resume")
        return 0
    if config is not None and args.steps is not None and config.total_timesteps != args.steps:
        _say(f"--steps {args.steps:,} rounded up to {config.total_timesteps:,}: {config.algo} collects whole "
             f"rollouts of {rollout_steps(config.algo, config.hyperparams):,} steps")
    start = time.time()
    run_dir = train(config, args.out, resume=args.resume, progress=not args.no_progress,
                    command=["continuum-mj"] + sys.argv[1:])
    _say(f"trained in {time.time() - start:.0f} s; run directory {run_dir}")
    return 0


def _overrides(args: argparse.Namespace, rungs, robot: str | None = None) -> tuple[dict, dict]:
    """(physics, sensing) overrides, checked against every rung they will be used with (of the
    tendon robot ``robot``'s ladder when one is given), before anything runs or is written (the
    evaluation resolves each rung again, for its env)."""
    physics = parse_pairs(args.physics, "--physics")
    sensing = parse_pairs(args.sensing, "--sensing")
    for name in rungs:
        if robot is None:
            rung_config(name, **physics)
            resolve_sensing(rung(name), sensing)
        else:
            rung_description(robot, name, **physics)
            resolve_sensing(rung(name, TENDON_LADDER), sensing)
    resolve_sensing(None, sensing)
    return physics, sensing


def _robot_of(args: argparse.Namespace, policies) -> str | None:
    """The tendon robot a command runs the policies on: ``--robot``, or the one they were trained on
    (the same for all), None for the chain's robot."""
    if getattr(args, "robot", None):
        return _robot_argument(args.robot)
    robots = {p.env_kwargs.get("robot") for p in policies}
    if len(robots) > 1:
        raise ValueError(f"the policies were trained on different robots {sorted(map(str, robots))}: give --robot")
    return robots.pop() if robots else None


def _rungs_of(args: argparse.Namespace, robot: str | None, default=GAP_RUNGS) -> list[str]:
    """``--rungs``, or ``default`` on the chain's robot (its whole ladder), a tendon robot's own ladder."""
    return list(args.rungs or (TENDON_NAMES if robot else default))


def _protocol(args: argparse.Namespace):
    return EvalProtocol(episodes=args.episodes, horizon=args.horizon, tolerance=args.tolerance, seed=args.eval_seed)


def _out_dir(args: argparse.Namespace, policies, what: str) -> Path:
    """``--out``, or the first policy's default folder for ``what`` (`continuum_mj.reports.outputs`),
    checked to hold no other policies' results."""

    out = Path(args.out) if args.out else default_out(policies[0], what)
    check_owner(out, policies)
    return out


def _owned(out: Path, policies) -> None:
    record_owner(out, policies, " ".join(["continuum-mj"] + sys.argv[1:]))


def _cmd_evaluate(args: argparse.Namespace) -> int:
    if args.backend == "kinematic" and (args.rung or args.physics):
        raise ValueError("--rung and --physics apply to the MuJoCo backend (use --backend mujoco)")
    policy = load_policy(args.model, trust_pickle=args.trust_pickle)
    robot = _robot_of(args, [policy])
    policy = policy.on_robot(robot)
    physics, sensing = _overrides(args, [args.rung or _default_rung(robot)] if args.backend == "mujoco" else [],
                                  robot)
    out = _out_dir(args, [policy], "evaluation")
    protocol = _protocol(args)
    start = time.time()
    result = evaluate_policy(policy.model, protocol, backend=args.backend, rung=args.rung,
                             reachability=args.backend == "mujoco" and not args.no_reachability,
                             **with_overrides(policy.env_kwargs, args.backend, physics, sensing))
    elapsed = time.time() - start
    paths = result.save(out)
    _owned(out, [policy])
    print(format_summary_table([result.summary()]))
    _say(f"{protocol.episodes} episodes in {elapsed:.1f} s; wrote {paths['json']} and {paths['csv']}")
    return 0


def _default_rung(robot: str | None) -> str:
    return "default" if robot is None else tendon_rung(load_robot(robot), None).name


def _cmd_gap(args: argparse.Namespace) -> int:
    policies = [load_policy(m, trust_pickle=args.trust_pickle) for m in args.models]
    robot = _robot_of(args, policies)
    policies = [p.on_robot(robot) for p in policies]
    rungs = _rungs_of(args, robot)
    physics, sensing = _overrides(args, rungs, robot)
    protocol = _protocol(args)
    out = _out_dir(args, policies, "gap")
    per_run = [run_gap(p.model, rungs, protocol, p.env_kwargs, progress=_say, bars=True, physics=physics,
                       sensing=sensing, reachability=not args.no_reachability) for p in policies]
    paths = write_gap_report(per_run, out, [p.name for p in policies])
    _owned(out, policies)
    print(paths["md"].read_text())
    _say(f"wrote {paths['md']}, {paths['json']} and figures in {out / 'figures'}")
    return 0


def _cmd_methods(args: argparse.Namespace) -> int:
    methods = dict(parse_method(m) for m in args.method)
    if len(methods) != len(args.method):
        raise ValueError("--method names must differ")
    learned = learned_runs(methods)
    robot = _robot_of(args, list(learned.values()))
    task, _ = table_task(methods, learned.values(), args.env, robot)
    args.rungs = _rungs_of(args, robot)  # (a tendon robot's runs: its own ladder)
    physics, sensing = _overrides(args, args.rungs, robot)
    protocol = _protocol(args)
    existing = None
    if args.add:  # checked before anything is evaluated
        index = Path(args.out) / "methods.json"
        if not index.is_file():
            raise ValueError(f"--add: no table at {index} to add to")
        existing = json.loads(index.read_text())
        check_addable(existing, conditions(args.rungs, protocol, physics, sensing, task), str(index))
    table = run_methods(methods, args.rungs, protocol, progress=_say, cache=Path(args.out) / "runs",
                        physics=physics, sensing=sensing, env_id=args.env, robot=robot, learned=learned)
    paths = write_methods(add_methods(existing, table) if existing else table, args.out)
    print(paths["md"].read_text())
    _say(f"wrote {paths['md']} and {paths['json']}")
    return 0


def _cmd_ensemble(args: argparse.Namespace) -> int:
    written = make_ensemble(args.models, args.out)
    cost = training_cost(written.parent)
    _say(f"wrote {written}: {len(args.models)} members; training cost {cost['wall_s'] / 60:.1f} min on "
         f"{cost['cores']} cores (members one per core), {cost['steps']['kinematic']:,} kinematic and "
         f"{cost['steps']['mujoco']:,} MuJoCo steps")
    return 0


def _cmd_benchmark(args: argparse.Namespace) -> int:
    robot = _robot_argument(args.robot) if args.robot else None
    rungs = _rungs_of(args, robot, DEFAULT_RUNGS)
    physics, sensing = _overrides(args, rungs, robot)
    trials = plan_trials(args.algos, args.seeds, args.train_preset, args.steps,
                         () if args.no_baselines else args.baselines, parse_overrides(args.set), env_id=args.env,
                         robot=robot)
    protocol = _protocol(args)
    start = time.time()
    records = run_benchmark(trials, rungs, protocol, args.out, address=args.address, workers=args.workers,
                            physics=physics, sensing=sensing, progress=_say)
    command = " ".join(["continuum-mj"] + sys.argv[1:]) if sys.argv[1:2] == ["benchmark"] else "continuum-mj benchmark"
    paths = write_leaderboard(aggregate(records), args.out, header=f"Made by `{command}`.\n\n")
    print(paths["md"].read_text())
    _say(f"{len(trials)} trials in {time.time() - start:.0f} s; wrote {paths['md']}, {paths['json']} and "
         f"{paths['figure']}")
    return 0


def _cmd_render(args: argparse.Namespace) -> int:
    if args.backend == "kinematic" and not args.side_by_side and (args.rung or args.physics):
        raise ValueError("--rung and --physics apply to the MuJoCo backend (use --backend mujoco or --side-by-side)")
    _positive(args, "episodes_to_render", "frames_per_step", "width", "height")
    if args.episodes_to_render > args.episodes:
        raise ValueError(f"--episodes {args.episodes_to_render}: the held-out set has {args.episodes} episodes "
                         "(--protocol-episodes)")
    mujoco_used = args.backend == "mujoco" or args.side_by_side
    policy = load_policy(args.model, trust_pickle=args.trust_pickle)
    robot = _robot_of(args, [policy])
    policy = policy.on_robot(robot)
    physics, sensing = _overrides(args, [args.rung or _default_rung(robot)] if mujoco_used else [], robot)
    out = _out_dir(args, [policy], "videos")
    written = render_videos(policy, args.backend, args.rung, _protocol(args), args.episodes_to_render,
                            out, args.format, args.side_by_side,
                            args.frames_per_step, args.width, args.height, progress=not args.no_progress,
                            camera=args.camera, physics=physics, sensing=sensing)
    _owned(out, [policy])
    for path in written:
        _say(f"wrote {path}")
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    values = [parse_value(v) for v in args.values]
    policies = [load_policy(m, trust_pickle=args.trust_pickle) for m in args.models]
    robot = _robot_of(args, policies)
    policies = [p.on_robot(robot) for p in policies]
    rung = args.rung or _default_rung(robot)
    kind = resolve_sweep(args.param, values, args.backend, rung, robot)  # every value checked before running
    physics, sensing = _overrides(args, [rung] if args.backend == "mujoco" else [], robot)
    if kind == "physics" and args.param in physics or kind == "sensing" and args.param in sensing:
        raise ValueError(f"--{kind} sets {args.param}, the swept parameter; leave it out")
    protocol = _protocol(args)
    out = _out_dir(args, policies, f"sweep_{args.param}")
    runs = {p.name: run_sweep(p.model, args.param, values, protocol, backend=args.backend, rung=rung,
                              env_kwargs=p.env_kwargs, physics=physics, sensing=sensing,
                              reachability=not args.no_reachability, progress=_say) for p in policies}
    paths = write_sweep(runs, args.param, values, out, meta={"backend": args.backend, "rung": rung,
                                                     "physics": physics, "sensing": sensing})
    _owned(out, policies)
    print(paths["md"].read_text())
    _say(f"wrote {paths['json']}, {paths['csv']} and {paths['figure']}")
    return 0


def _cmd_figures(args: argparse.Namespace) -> int:
    source = Path(args.run)
    if source.is_dir() and not (source / "model.zip").is_file():  # a run still training: its logs so far
        policy = RunFiles.of(source)
    else:
        policy = load_policy(args.run)
    out = _out_dir(args, [policy], "figures")
    folder = Path(policy.path).parent
    written = plots.training_curve(folder / "monitor.csv", out / "training_curve",
                                   validation_csv=folder / "evaluations.csv")
    written += plots.task_space(out / "task_space", robot_from(policy.env_kwargs.get("robot"), policy.env_kwargs["task"]))
    _owned(out, [policy])
    for path in written:
        _say(f"wrote {path}")
    return 0


def _cmd_calibrate(args: argparse.Namespace) -> int:
    report = calibration_report.calibrate(args.robot, args.data, args.out, workers=args.workers,
                                          progress=not args.no_progress)
    for name in ("nominal", "calibrated"):
        _say(f"{name}: tip RMSE train {report[name]['train']['rmse_mm']:.2f} mm, held-out "
             f"{report[name]['val']['rmse_mm']:.2f} mm (aligned; unaligned {report[name]['val']['rmse_unaligned_mm']:.2f})")
    _say(f"wrote {Path(args.out) / 'report.json'} (and report.md, robot_calibrated.yaml, figures) in "
         f"{report['wall_s']:.0f} s")
    return 0


def _cmd_replay(args: argparse.Namespace) -> int:
    _positive(args, "every", "width", "height")
    robot = _robot_argument(args.robot)
    out = Path(args.out)
    video = out / f"replay_{args.recording}.{args.format}"
    if args.video:
        done, _ = replay_video(robot, args.data, video, args.recording, args.rung, every=args.every,
                               width=args.width, height=args.height, progress=not args.no_progress)
    else:
        done = replay_recording(robot, args.data, args.recording, args.rung)
    paths = write_replay(done, out)
    report = done.report
    _say(f"{report['robot']} ({report['rung']}) replaying {report['recording']} ({report['rows']} poses): tip RMSE "
         f"{report['rmse_mm']:.2f} mm aligned, {report['rmse_unaligned_mm']:.2f} mm unaligned")
    _say(f"wrote {paths['json']}, {paths['csv']}, {paths['figure']}" + (f" and {video}" if args.video else ""))
    return 0


def _cmd_main(args: argparse.Namespace) -> int:
    """Train (or use the shipped policy) -> evaluate on kinematic and MuJoCo -> gap report -> a video.

    On the chain's robot: DDPG (fast) on planar reach, the paper's job.  With ``--robot``: PPO (fast)
    on the spatial reach task on that tendon robot's kinematic twin, its gap over the robot's ladder."""

    robot = _robot_argument(args.robot) if args.robot else None
    rungs = _rungs_of(args, robot)
    physics, sensing = _overrides(args, rungs, robot)
    out = Path(args.out)
    if (out / "gap.json").is_file():
        _say(f"{out} holds an earlier main job's report: this one replaces it (its training runs stay in "
             f"{out / 'runs'}; pass --out to keep both)")
    algo, env_id = ("ddpg", "ContinuumReach-v0") if robot is None else ("ppo", "ContinuumReach3D-v0")
    if args.use_shipped:
        model = "shipped" if robot is None else f"shipped:{_shipped_for(robot)}"
        out.mkdir(parents=True, exist_ok=True)
        _say(f"using the shipped pretrained policy ({model})")
    else:
        overrides = {} if robot is None else {"env_kwargs": {"robot": robot}}
        config = TrainConfig.resolve(algo, "fast", overrides, seed=args.seed, total_timesteps=args.steps,
                                     env_id=env_id)
        out.mkdir(parents=True, exist_ok=True)
        where = "the kinematic model" if robot is None else f"{Path(robot).stem}'s kinematic twin ({env_id})"
        _say(f"1/4 training {algo.upper()} (fast preset, {config.total_timesteps} steps) on {where}")
        start = time.time()
        model = train(config, out / "runs", progress=not args.no_progress,
                      command=["continuum-mj"] + sys.argv[1:])
        _say(f"trained in {time.time() - start:.0f} s: {model}")
        plots.training_curve(Path(model) / "monitor.csv", out / "figures" / "training_curve",
                             validation_csv=Path(model) / "evaluations.csv")
    policy = load_policy(model).on_robot(robot)
    protocol = _protocol(args)
    _say(f"2/4 evaluating on the kinematic model and the MuJoCo rungs {', '.join(rungs)}")
    results = run_gap(policy.model, rungs, protocol, policy.env_kwargs, progress=_say,
                      bars=not args.no_progress, physics=physics, sensing=sensing)
    _say("3/4 writing the gap report")
    paths = write_gap_report([results], out, [policy.name])
    print(paths["md"].read_text())
    video_rung = _default_rung(robot)
    _say(f"4/4 rendering a side-by-side video of held-out episode 0 (kinematic | MuJoCo {video_rung})")
    videos = render_videos(policy, "mujoco", video_rung, protocol, 1, out / "videos", "mp4", side_by_side=True,
                           progress=not args.no_progress, physics=physics, sensing=sensing)
    _say(f"done: report {paths['md']}, figures {out / 'figures'}, video {videos[0]}")
    return 0


def _shipped_for(robot: str) -> str:
    """The shipped policy trained on ``robot`` (its env_kwargs name it), or one line saying there is none."""
    for name in shipped_names():
        if load_policy(f"shipped:{name}").env_kwargs.get("robot") == robot:
            return name
    raise ValueError(f"no shipped policy was trained on robot {robot!r}: drop --use-shipped to train one")


class _Parser(argparse.ArgumentParser):
    """argparse with its errors as one line (the usage is one ``--help`` away)."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


class _Renamed(argparse.Action):
    """An old spelling of an option, kept for one version: it sets the new option and says so."""

    def __init__(self, option_strings, dest, new: str = "", **kwargs):
        self.new = new
        super().__init__(option_strings, dest, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        print(f"{parser.prog}: {option_string} is deprecated and goes in the next version: use {self.new}",
              file=sys.stderr)
        setattr(namespace, self.dest, values)


def _option(p: argparse.ArgumentParser, new: str, *old: str, **kwargs) -> None:
    """``new`` with ``kwargs``, and each ``old`` spelling as a deprecated alias of it."""
    action = p.add_argument(new, **kwargs)
    for spelling in old:
        p.add_argument(spelling, dest=action.dest, action=_Renamed, new=new, help=argparse.SUPPRESS,
                       **{k: v for k, v in kwargs.items() if k in ("type", "nargs", "choices", "metavar")})


def _add_rung(p: argparse.ArgumentParser, default=None, old: str = "--preset") -> None:
    _option(p, "--rung", old, default=default, choices=list(RUNG_NAMES) + list(TENDON_NAMES),
            help="the MuJoCo model, a rung of the gap ladder (a tendon robot's: its own; `continuum-mj info` lists them; "
                 + ("default %(default)s)" if default else "default: default)"))


def _add_robot(p: argparse.ArgumentParser) -> None:
    p.add_argument("--robot", default=None, metavar="ROBOT",
                   help="a tendon robot's description: a shipped name (e.g. ftdcr_v4) or a .yaml path: its kinematic "
                        "twin and its MuJoCo model, its own rungs (nominal, calibrated, sensed); default the task's robot")


def _add_rungs(p: argparse.ArgumentParser, default, robot: bool = False) -> None:
    """``--rungs``; on a command that takes ``--robot`` the default (None) is the robot's ladder (`_rungs_of`)."""
    _option(p, "--rungs", "--presets", nargs="+", default=None if robot else list(default),
            choices=list(RUNG_NAMES) + list(TENDON_NAMES) if robot else list(RUNG_NAMES),
            help=f"MuJoCo rungs of the gap ladder (default: {' '.join(default)}"
                 + ("; a tendon robot's: all of its own" if robot else "") + "; reported in ladder order)")


def _add_protocol_args(p: argparse.ArgumentParser, out_default: str | None = None, loads_files: bool = True,
                       episodes_flag: str = "--episodes") -> None:
    """The evaluation protocol's options, their defaults `EvalProtocol`'s (one place)."""

    protocol = EvalProtocol()
    p.add_argument(episodes_flag, dest="episodes", type=int, default=protocol.episodes,
                   help="held-out episodes (default %(default)s)")
    p.add_argument("--horizon", type=int, default=protocol.horizon,
                   help="control steps per episode (default %(default)s)")
    p.add_argument("--tolerance", type=float, default=protocol.tolerance,
                   help="success tolerance in m (default %(default)s, 1 cm)")
    p.add_argument("--eval-seed", type=int, default=protocol.seed, help="seed of the held-out episode set")
    p.add_argument("--out", default=out_default, help="output folder" + (" (default %(default)s)" if out_default else ""))
    if loads_files:
        p.add_argument("--trust-pickle", action="store_true",
                       help="load a model .zip that has no config.yaml beside it with stable-baselines3, which "
                            "unpickles its fields (runs code from the file: only for files you trust)")
    p.add_argument("--physics", action="append", metavar="KEY=VALUE",
                   help="a MuJoCo physics field on every MuJoCo rung, e.g. tip_mass=0.02 or material=niti_tdcr "
                        "(repeatable; `continuum-mj info` lists the keys)")
    p.add_argument("--sensing", action="append", metavar="KEY=VALUE",
                   help="a sensor field on every model: tip_noise=MM, latency=STEPS, curvature=measured|commanded "
                        "(repeatable)")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="continuum-mj", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("info", help="versions, the robot spec and the registered env ids")
    p.add_argument("--json", action="store_true", help="print as JSON")
    p.set_defaults(func=_cmd_info)

    p = sub.add_parser("export-mjcf", help="regenerate the MJCF model file")
    p.add_argument("--out", help="output path (default: continuum_planar_3x10.xml, or continuum_spatial_3x10.xml "
                                 "with --spatial, in the current folder; never the installed package)")
    _add_rung(p, default="default")
    p.add_argument("--links", type=int, default=10, help="links per section")
    p.add_argument("--spatial", action="store_true", help="the spatial robot")
    p.add_argument("--force", action="store_true", help="replace an existing file that differs")
    p.set_defaults(func=_cmd_export_mjcf)

    p = sub.add_parser("train", help="train a policy (stable-baselines3)")
    p.add_argument("--algo", default=None, choices=ALGOS, help="algorithm (default ddpg)")
    p.add_argument("--preset", default=None, choices=PRESETS, help="hyperparameter preset (default fast)")
    p.add_argument("--init", metavar="RUN", help="fine-tune: start from this policy (run directory, 'shipped', "
                   "'shipped:NAME'), with its algorithm and hyperparameters (change them with --set)")
    p.add_argument("--init-buffer", action="store_true",
                   help="with --init: start with the replay buffer of that run's last checkpoint too")
    p.add_argument("--env", default=None, choices=ENV_IDS,
                   help="the task's env id (default ContinuumReach-v0; with --init: the policy's)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--steps", type=int, default=None, help="environment steps (default: the preset's)")
    p.add_argument("--backend", default="kinematic", choices=("kinematic", "mujoco"))
    _add_rung(p, old="--mujoco-preset")
    _add_robot(p)
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a hyperparameter (repeatable)")
    p.add_argument("--sensing", action="append", metavar="KEY=VALUE",
                   help="train with a sensor model, e.g. latency=1 (repeatable; kept in the run's env_kwargs, "
                        "so evaluation shows the policy the same sensor)")
    _option(p, "--out", "--runs-dir", default="runs",
            help="the folder the run directory is made in (default %(default)s)")
    p.add_argument("--resume", metavar="RUN_DIR", help="continue an interrupted run from its last checkpoint")
    p.add_argument("--eval-freq", type=int, default=25_000)
    p.add_argument("--eval-episodes", type=int, default=200)
    p.add_argument("--checkpoint-freq", type=int, default=25_000)
    p.add_argument("--torch-threads", type=int, default=1)
    p.add_argument("--no-progress", action="store_true")
    p.set_defaults(func=_cmd_train)

    p = sub.add_parser("evaluate", help="the evaluation protocol on one backend")
    p.add_argument("model", help="run directory, model .zip, or 'shipped'")
    p.add_argument("--backend", default="kinematic", choices=("kinematic", "mujoco"))
    _add_rung(p)
    _add_robot(p)
    p.add_argument("--no-reachability", action="store_true",
                   help="skip the search for which goals the MuJoCo model can reach")
    _add_protocol_args(p)
    p.set_defaults(func=_cmd_evaluate)

    p = sub.add_parser("gap", help="sim-to-sim gap report: kinematic vs every MuJoCo rung")
    p.add_argument("models", nargs="+", help="run directories / model files / 'shipped' (several: seeds)")
    _add_rungs(p, GAP_RUNGS, robot=True)
    _add_robot(p)
    p.add_argument("--no-reachability", action="store_true",
                   help="skip the search for which goals each MuJoCo rung can reach")
    _add_protocol_args(p)
    p.set_defaults(func=_cmd_gap)

    p = sub.add_parser("methods", help="the methods table: training methods (several runs each) on every rung")
    p.add_argument("--method", action="append", required=True, metavar="NAME=RUN[,RUN...]",
                   help="a method and its runs, one per seed (repeatable); baseline:NAME (e.g. baseline:hysteresis) "
                        "is a model-based controller's row on the learned runs' task")
    _add_rungs(p, GAP_RUNGS, robot=True)
    p.add_argument("--env", default=None, choices=ENV_IDS,
                   help="the task of the baseline rows where no learned run of the command says it (--add)")
    p.add_argument("--add", action="store_true",
                   help="keep the rows of the table already in --out and add these methods to it (one of the same "
                        "name is replaced); the protocol, rungs and overrides must be the table's")
    _add_protocol_args(p, out_default="results/methods")
    p.set_defaults(func=_cmd_methods)

    p = sub.add_parser("ensemble", help="several trained policies as one: the mean of their actions")
    p.add_argument("models", nargs="+", help="two or more run directories / model files / 'shipped:NAME'")
    p.add_argument("--out", required=True, help="the ensemble's directory (new; every command loads it)")
    p.set_defaults(func=_cmd_ensemble)

    p = sub.add_parser("benchmark", help="the leaderboard: algorithms x seeds x rungs, with baselines, on Ray")
    p.add_argument("--algos", nargs="+", default=list(DEFAULT_ALGOS), choices=ALGOS,
                   help="algorithms trained (default: %(default)s)")
    p.add_argument("--seeds", type=int, default=5, help="seeds per algorithm, 0 ... N-1 (default %(default)s; 0: the baselines only)")
    _option(p, "--preset", "--train-preset", dest="train_preset", default="fast", choices=PRESETS,
            help="hyperparameter preset (default fast)")
    p.add_argument("--steps", type=int, default=None, help="training steps per trial (default: the preset's)")
    _add_rungs(p, DEFAULT_RUNGS, robot=True)
    _add_robot(p)
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a hyperparameter of every trained algorithm (repeatable)")
    p.add_argument("--baselines", nargs="+", default=None, choices=BASELINE_ROWS,
                   help="classical rows (default: all that apply to the task; 'oracle', reach only, is the "
                        "steps-to-reach reference)")
    p.add_argument("--env", default="ContinuumReach-v0", choices=ENV_IDS, help="the task (default %(default)s)")
    p.add_argument("--no-baselines", action="store_true", help="learned rows only")
    p.add_argument("--address", default=None,
                   help="join this Ray cluster (e.g. auto or HOST:6379); default: a local cluster on this machine")
    p.add_argument("--workers", type=int, default=None,
                   help="CPUs of the local cluster, one trial each (default: all of this machine's)")
    _add_protocol_args(p, out_default="results/benchmark", loads_files=False)
    p.set_defaults(func=_cmd_benchmark)

    p = sub.add_parser("sweep", help="robustness curve: success and final distance while one parameter varies")
    p.add_argument("models", nargs="+", help="run directories / model files / 'shipped' (several: overlaid)")
    p.add_argument("--param", required=True, help="a physics key (e.g. tip_mass) or a sensing key (e.g. latency)")
    p.add_argument("--values", nargs="+", required=True, help="the parameter's values")
    p.add_argument("--backend", default="mujoco", choices=("kinematic", "mujoco"))
    _add_rung(p)
    _add_robot(p)
    p.add_argument("--no-reachability", action="store_true", help="skip the reachability search per value")
    _add_protocol_args(p)
    p.set_defaults(func=_cmd_sweep)

    p = sub.add_parser("render", help="videos of held-out test episodes (headless)")
    p.add_argument("model", help="run directory, model .zip, or 'shipped'")
    p.add_argument("--backend", default="kinematic", choices=("kinematic", "mujoco"))
    _add_rung(p)
    _add_robot(p)
    _option(p, "--episodes", "--render-episodes", dest="episodes_to_render", type=int, default=1,
            help="how many videos: held-out episodes 0 ... N-1 (default %(default)s)")
    p.add_argument("--format", default="mp4", choices=("mp4", "gif"))
    p.add_argument("--side-by-side", action="store_true", help="kinematic | MuJoCo in one frame")
    p.add_argument("--frames-per-step", type=int, default=4, help="frames per control step (smooth motion)")
    p.add_argument("--camera", default="overview", choices=("overview", "tip_follow"), help="a camera of the model")
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)
    p.add_argument("--no-progress", action="store_true")
    _add_protocol_args(p, episodes_flag="--protocol-episodes")
    p.set_defaults(func=_cmd_render)

    p = sub.add_parser("figures", help="training curve and task space of a run or a shipped policy")
    p.add_argument("run", metavar="MODEL_OR_RUN", help="run directory, 'shipped' or 'shipped:NAME'")
    p.add_argument("--out", help="output folder (default RUN/figures, results/NAME/figures for a shipped policy)")
    p.set_defaults(func=_cmd_figures)

    p = sub.add_parser("calibrate", help="fit a tendon robot's MuJoCo model to its motion-capture recordings")
    p.add_argument("--robot", required=True, help="a robot description: a shipped name or a .yaml path")
    p.add_argument("--data", required=True, help="folder of the robot's *_tendon_pull.csv, *_train.csv, *_val.csv")
    p.add_argument("--out", required=True, help="output folder (report.json, report.md, robot_calibrated.yaml, figures)")
    p.add_argument("--workers", type=int, default=None, help="threads replaying in parallel (default: the cores, at most 4)")
    p.add_argument("--no-progress", action="store_true")
    p.set_defaults(func=_cmd_calibrate)

    p = sub.add_parser("replay", help="drive the env with a real robot's recorded servo commands: the measured and "
                       "the simulated tip paths (report, figure, video)")
    p.add_argument("--robot", required=True, help="a tendon robot's description: a shipped name or a .yaml path")
    p.add_argument("--data", required=True, help="folder of the robot's *_tendon_pull.csv, *_train.csv, *_val.csv")
    p.add_argument("--recording", default="val", choices=RECORDINGS, help="which recording (default %(default)s, "
                   "the held-out one)")
    _add_rung(p)
    p.add_argument("--out", required=True, help="output folder (replay.json, paths.csv, figures/paths.png, the video)")
    p.add_argument("--video", action="store_true", help="also a video of the replay")
    p.add_argument("--format", default="mp4", choices=("mp4", "gif"))
    p.add_argument("--every", type=int, default=2, help="a video frame every N poses (default %(default)s)")
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)
    p.add_argument("--no-progress", action="store_true")
    p.set_defaults(func=_cmd_replay)

    p = sub.add_parser("main", help="the whole job: train -> evaluate on both -> gap report -> video")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--steps", type=int, default=None, help="training steps (default: the fast preset's)")
    p.add_argument("--use-shipped", action="store_true", help="skip training; use the shipped policy")
    _add_rungs(p, GAP_RUNGS, robot=True)
    _add_robot(p)
    p.add_argument("--no-progress", action="store_true")
    _add_protocol_args(p, out_default="results/main")
    p.set_defaults(func=_cmd_main)
    return parser


def main(argv: list[str] | None = None) -> int:
    try:
        parser = build_parser()  # imports MuJoCo, which refuses a bad MUJOCO_GL at import time
    except RuntimeError as error:
        print(f"continuum-mj: error: {error}", file=sys.stderr)
        return 2
    args = parser.parse_args(argv)
    try:
        with warnings.catch_warnings():  # (restored after the command: main() may run in a caller's process)
            warnings.showwarning = _warn_once(set())
            return args.func(args)
    except (ValueError, OSError, RuntimeError) as error:  # OSError: missing, existing or unwritable paths
        print(f"continuum-mj {args.command}: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as interrupt:

        if isinstance(interrupt, TrainingInterrupted):
            how = (f"continue it with: continuum-mj train --resume {interrupt.run_dir}" if interrupt.resumable else
                   "it has no checkpoint yet to resume from (the first comes at --checkpoint-freq steps): "
                   "start it again")
            print(f"continuum-mj {args.command}: interrupted; the training run is {interrupt.run_dir}: {how}",
                  file=sys.stderr)
        else:
            print(f"continuum-mj {args.command}: interrupted; every file written so far is complete, the rest was "
                  "not written", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
