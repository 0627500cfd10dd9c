"""The evaluation protocol, used everywhere a number is reported.

* A fixed, seeded set of held-out (start curvature, goal) pairs: `EvalProtocol`
  (default 1,000 episodes, seed 20240901, drawn as the env draws them but from
  a generator no training run uses).
* Episodes of T = 200 control steps, tolerance delta = 1 cm, deterministic
  policy actions.
* Reported, each with a 95% confidence interval: success at the final step
  (distance < delta at step T), reached at any step, final distance (mean,
  median, p95, in mm) and steps to first reach (over the episodes that
  reach).  Proportions use the Wilson interval; the others a seeded
  percentile bootstrap over episodes.
* Also reported: the model error, the tip's distance from the analytic tip of
  the commanded curvatures (mean over all steps): how far a MuJoCo rung is
  from constant curvature under this policy (0 on the kinematic model); and,
  with ``reachability=True`` on MuJoCo, the fraction of the goals that the
  physical model can reach at all (`continuum_mj.control.reachability`), so that
  success on a rung measures the controller, not the robot's reach.
* Each episode's env is seeded with protocol.seed + episode index, so a
  sensor model's noise is the same on every backend (paired episodes).

All episodes of one evaluation step together through the vectorised env (on
the MuJoCo backend, one `mujoco.rollout` call per control step for all robots);
the result is identical to running them one by one
(`tests/test_pipeline.py::test_batched_evaluation_equals_one_by_one`).
"""

from __future__ import annotations

import csv
import dataclasses
import functools
import hashlib
import io
import json
import warnings
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from continuum_mj import kinematics
from continuum_mj.control.reachability import protocol_reach
from continuum_mj.defaults import HORIZON, PROTOCOL_EPISODES, PROTOCOL_SEED, TOLERANCE
from continuum_mj.envs.env import env_rung, robot_of
from continuum_mj.envs.vector import ContinuumVectorEnv
from continuum_mj.io import atomic_write_bytes, atomic_write_json, folder_lock
from continuum_mj.ladder import Rung, rung_argument
from continuum_mj.policies.actions import EpisodeActions
from continuum_mj.progress import progress_bar
from continuum_mj.spec import RobotSpec
from continuum_mj.tasks import Task, make_task, own_fields
from continuum_mj.validation import is_number, unit_warnings

Z95 = 1.959963984540054
BOOTSTRAP_SAMPLES = 2000
# Success at the final step is also reported at these tolerances (m), beside the headline one.
PRECISION_TOLERANCES = (0.01, 0.005, 0.002, 0.001)


@dataclasses.dataclass(frozen=True)
class EvalProtocol:
    episodes: int = PROTOCOL_EPISODES
    horizon: int = HORIZON
    tolerance: float = TOLERANCE
    seed: int = PROTOCOL_SEED

    def __post_init__(self) -> None:
        # (the command line's flags in brackets: --episodes, --horizon, --tolerance, --eval-seed)
        for name, flag, low in (("episodes", "episodes", 1), ("horizon", "horizon", 1), ("seed", "eval-seed", 0)):
            value = getattr(self, name)
            if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < low:
                raise ValueError(f"the protocol's {name} (--{flag}) must be a whole number >= {low}, got {value!r}")
        if not is_number(self.tolerance) or not self.tolerance > 0:
            raise ValueError(f"the protocol's tolerance (--tolerance) must be a positive number of metres "
                             f"(1 cm is 0.01), got {self.tolerance!r}")

    @property
    def tolerances(self) -> tuple[float, ...]:
        """The headline tolerance and the precision ones (1 cm, 5, 2, 1 mm), largest first."""
        return tuple(sorted({self.tolerance, *PRECISION_TOLERANCES}, reverse=True))

    def episodes_for(self, robot: RobotSpec, task: Task | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(start curvatures (E, N), goal rows (E, goal_size)): the same for every backend and policy."""
        starts, goals, _ = self.draw(task or make_task("reach", robot))
        return starts, goals

    def draw(self, task: Task) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        """(starts, goal rows, reset options that set those goals): the task's episodes drawn as the
        env draws them (the start shapes' uniforms, then the goals'), from the protocol's own seed.
        Drawn once per protocol and task and then remembered (read-only arrays): an obstacle
        layout costs tens of milliseconds, and training's validation, the gap ladder's rungs and
        the methods table draw the same episodes again and again."""
        starts, goals, options = _drawn(self, task)
        return starts, goals, dict(options)


@functools.lru_cache(maxsize=16)
def _drawn(protocol: EvalProtocol, task: Task) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    for line in unit_warnings(task.spec, horizon=protocol.horizon):
        warnings.warn(line, stacklevel=3)
    rng = np.random.default_rng(protocol.seed)
    start_unit = rng.random((protocol.episodes, task.spec.n_curvatures))
    goal_unit = rng.random((protocol.episodes, task.goal_uniforms))
    starts, goals = task.episode(start_unit, goal_unit)
    options = task.protocol_options(goal_unit, goals)
    for array in (starts, goals, *options.values()):
        array.flags.writeable = False
    return starts, goals, options


def wilson_interval(successes: int, n: int) -> tuple[float, float]:
    if n == 0:
        return float("nan"), float("nan")
    p = successes / n
    denom = 1 + Z95**2 / n
    centre = (p + Z95**2 / (2 * n)) / denom
    half = Z95 * np.sqrt(p * (1 - p) / n + Z95**2 / (4 * n * n)) / denom
    return float(max(0.0, centre - half)), float(min(1.0, centre + half))


def bootstrap_interval(values: np.ndarray, statistic, seed: int = 0) -> tuple[float, float]:
    values = np.asarray(values, dtype=np.float64)
    if len(values) == 0:
        return float("nan"), float("nan")
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, len(values), (BOOTSTRAP_SAMPLES, len(values)))
    stats = statistic(values[idx], axis=1)
    return float(np.percentile(stats, 2.5)), float(np.percentile(stats, 97.5))


def _p95(values, axis=None):
    return np.percentile(values, 95, axis=axis)


def model_label(backend: str, rung: str | None) -> str:
    """A model's name in reports: ``kinematic`` or ``mujoco:RUNG``."""
    return backend if rung is None else f"{backend}:{rung}"


def rung_of(summary: Mapping[str, Any]) -> str | None:
    """The rung of a result's summary (None on the kinematic model); files written before the
    rung had its name call it ``preset``."""
    return summary.get("rung", summary.get("preset"))


def summary_label(summary: Mapping[str, Any]) -> str:
    """`model_label` of a result's summary."""
    return model_label(summary["backend"], rung_of(summary))


@dataclasses.dataclass
class EvaluationResult:
    """Per-episode trajectories and metrics of one policy on one backend."""

    backend: str
    rung: str | None          # the rung's name (None on the kinematic model)
    protocol: EvalProtocol
    distance: np.ndarray      # (E, T + 1) m, step 0 is the start (to the goal point or moving target)
    tip: np.ndarray           # (E, T + 1, D) m (D = 2 planar, 3 spatial)
    goal: np.ndarray          # (E, goal_size) the goal rows (reach: x, y in m)
    kappa: np.ndarray         # (E, T + 1, N) measured, 1/m
    kappa_cmd: np.ndarray     # (E, T + 1, N) 1/m
    failures: np.ndarray      # (E,) "" or the physics failure
    lengths: np.ndarray       # (N,) section lengths of the robot, m
    reachable: np.ndarray | None = None  # (E,) bool: the goal is reachable by this physical model
    setup: dict[str, Any] = dataclasses.field(default_factory=dict)  # physics and sensing used
    task: dict[str, Any] = dataclasses.field(default_factory=lambda: {"task": "reach"})  # `Task.to_kwargs`
    extras: dict[str, np.ndarray] = dataclasses.field(default_factory=dict)  # the task's `record` keys, per step

    @property
    def label(self) -> str:
        return model_label(self.backend, self.rung)

    @property
    def robot(self) -> RobotSpec:
        """The robot evaluated (the first round's records give only the section lengths)."""
        return RobotSpec.from_dict(self.task["robot"]) if "robot" in self.task else \
            RobotSpec(lengths=tuple(self.lengths.tolist()))

    def task_at(self, tolerance: float | None = None) -> Task:
        """The task evaluated, judged at ``tolerance`` (default: the protocol's)."""
        kwargs = {k: v for k, v in self.task.items() if k not in ("task", "observation", "reward", "tolerance", "robot")}
        return make_task(self.task["task"], self.robot, task_options=kwargs,
                         tolerance=self.protocol.tolerance if tolerance is None else tolerance)

    @property
    def task_name(self) -> str:
        return self.task["task"]

    def step_success(self, tolerance: float | None = None) -> np.ndarray:
        """(E, T + 1) bool: each step's success by the task's rule (reach: distance < tolerance;
        pose: and the angle within its tolerance)."""
        return self.task_at(tolerance).step_success({"distance": self.distance, **self.extras})

    @property
    def target_point(self) -> np.ndarray:
        """(E, T + 1, D) m: the point the tip was to be at, each step (the goal point, or the
        tracking task's moving target)."""
        if "target" in self.extras:
            return self.extras["target"]
        return np.broadcast_to(self.goal[:, None, :self.tip.shape[-1]], self.tip.shape)

    @property
    def final_distance(self) -> np.ndarray:
        return self.distance[:, -1]

    @property
    def success_final(self) -> np.ndarray:
        return self.step_success()[:, -1] & (self.failures == "")

    def success_within(self, tolerance: float) -> np.ndarray:
        """Success at the final step judged at another tolerance (m)."""
        return self.step_success(tolerance)[:, -1] & (self.failures == "")

    @property
    def reached(self) -> np.ndarray:
        return self.step_success()[:, 1:].any(axis=1)

    @property
    def first_reach_step(self) -> np.ndarray:
        """Step (1 ... T) of the first success, or -1."""
        inside = self.step_success()[:, 1:]
        return np.where(inside.any(axis=1), inside.argmax(axis=1) + 1, -1)

    @property
    def model_error(self) -> np.ndarray:
        """(E, T + 1) m: tip distance from the analytic tip of the commanded curvatures,
        i.e. how far the model is from constant curvature (0 on the kinematic model)."""

        analytic = kinematics.model_of(self.robot).tip(self.kappa_cmd, self.lengths)
        return np.linalg.norm(self.tip - analytic, axis=-1)

    def summary(self) -> dict[str, Any]:
        n = len(self.final_distance)
        success, reached = self.success_final, self.reached
        mm = self.final_distance * 1000
        steps = self.first_reach_step[self.first_reach_step > 0].astype(float)
        return {
            "task": self.task_name, "backend": self.backend, "rung": self.rung, "episodes": n,
            "horizon": self.protocol.horizon, "tolerance_m": self.protocol.tolerance,
            "protocol_seed": self.protocol.seed,
            "success_final": {"value": float(success.mean()), "ci95": wilson_interval(int(success.sum()), n)},
            "success_final_at": {_tolerance_key(t): {"value": float(ok.mean()), "ci95": wilson_interval(int(ok.sum()), n)}
                                 for t in self.protocol.tolerances for ok in [self.success_within(t)]},
            "reached_any": {"value": float(reached.mean()), "ci95": wilson_interval(int(reached.sum()), n)},
            "final_distance_mm": {
                "mean": float(mm.mean()), "mean_ci95": bootstrap_interval(mm, np.mean),
                "median": float(np.median(mm)), "median_ci95": bootstrap_interval(mm, np.median),
                "p95": float(_p95(mm)), "p95_ci95": bootstrap_interval(mm, _p95)},
            "steps_to_first_reach": {
                "mean": float(steps.mean()) if len(steps) else float("nan"),
                "mean_ci95": bootstrap_interval(steps, np.mean),
                "median": float(np.median(steps)) if len(steps) else float("nan")},
            "physics_failures": int((self.failures != "").sum()),
            "goals_reachable": (None if self.reachable is None else
                                {"value": float(self.reachable.mean()),
                                 "ci95": wilson_interval(int(self.reachable.sum()), n)}),
            "model_error_mm": {"mean": float(self.model_error.mean() * 1000),
                               "p95": float(_p95(self.model_error) * 1000)},
            **self.task_at().summary_extras({"distance": self.distance, **self.extras}, self.failures),
            **self.setup,
        }

    def per_episode_rows(self) -> list[dict[str, Any]]:
        rows = []
        for i in range(len(self.final_distance)):
            goal = ({"goal_x": f"{self.goal[i, 0]:.6f}", "goal_y": f"{self.goal[i, 1]:.6f}"}
                    if self.task_name == "reach" else {"goal": " ".join(f"{g:.6f}" for g in self.goal[i])})
            rows.append({"episode": i, "start_kappa": " ".join(f"{k:.6f}" for k in self.kappa_cmd[i, 0]), **goal,
                         "final_distance_mm": f"{self.final_distance[i] * 1000:.4f}",
                         "success_final": int(self.success_final[i]), "reached_any": int(self.reached[i]),
                         "first_reach_step": int(self.first_reach_step[i]), "physics_failure": self.failures[i],
                         "goal_reachable": "" if self.reachable is None else int(self.reachable[i])})
        return rows

    def save(self, folder: str | Path, name: str | None = None) -> dict[str, Path]:
        """``{name}.json`` (summary), ``{name}.csv`` (per episode), ``{name}.npz`` (trajectories)."""
        folder = Path(folder)
        name = name or self.label.replace(":", "_")
        rows = self.per_episode_rows()
        buffer = io.StringIO()
        writer = csv.DictWriter(buffer, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
        paths = {"json": folder / f"{name}.json", "csv": folder / f"{name}.csv", "npz": folder / f"{name}.npz"}
        npz = io.BytesIO()
        np.savez_compressed(npz, distance=self.distance, tip=self.tip, goal=self.goal, kappa=self.kappa,
                            kappa_cmd=self.kappa_cmd, failures=self.failures.astype(str), lengths=self.lengths,
                            backend=self.backend, rung=self.rung or "",
                            protocol=json.dumps(dataclasses.asdict(self.protocol)),
                            reachable=np.zeros(0, bool) if self.reachable is None else self.reachable,
                            setup=json.dumps(self.setup), task=json.dumps(self.task),
                            **{f"extra_{key}": value for key, value in self.extras.items()})

        csv_bytes, npz_bytes = buffer.getvalue().encode("utf-8"), npz.getvalue()
        with folder_lock(folder):  # the three files of one result land together
            atomic_write_bytes(paths["csv"], csv_bytes)
            atomic_write_bytes(paths["npz"], npz_bytes)
            # The JSON last, with the others' digests: it exists only once they do, and a
            # CSV or NPZ from another save (a writer killed between its files) is detected.
            atomic_write_json(paths["json"], {**self.summary(), "files": {"csv": _digest(csv_bytes),
                                                                          "npz": _digest(npz_bytes)}})
        return paths

    @classmethod
    def load(cls, path: str | Path) -> "EvaluationResult":
        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"no evaluation results at {path}")
        _check_companion(path)
        try:
            data = np.load(path, allow_pickle=False)
            rung = data["rung"] if "rung" in data else data["preset"]  # (the first rounds' name)
            return cls(backend=str(data["backend"]), rung=str(rung) or None,
                       protocol=EvalProtocol(**json.loads(str(data["protocol"]))), distance=data["distance"],
                       tip=data["tip"], goal=data["goal"], kappa=data["kappa"], kappa_cmd=data["kappa_cmd"],
                       failures=data["failures"].astype(object), lengths=data["lengths"],
                       reachable=(data["reachable"] if "reachable" in data and len(data["reachable"]) else None),
                       setup=json.loads(str(data["setup"])) if "setup" in data else {},
                       task=json.loads(str(data["task"])) if "task" in data else {"task": "reach"},
                       extras={key[len("extra_"):]: data[key] for key in data.files if key.startswith("extra_")})
        except Exception as error:  # numpy/zipfile raise many kinds for a cut or foreign file
            first = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
            raise ValueError(f"{path} is not a continuum_mj evaluation file (corrupt or incomplete): {first}") from None


def _digest(data: bytes) -> str:
    return "sha256:" + hashlib.sha256(data).hexdigest()


def _check_companion(npz_path: Path) -> None:
    """An NPZ whose JSON (written after it) records another digest is from an interrupted save."""
    summary_path = npz_path.with_suffix(".json")
    try:
        recorded = json.loads(summary_path.read_text()).get("files", {}).get("npz")
    except (OSError, ValueError, AttributeError):
        return  # no summary beside it (a copied NPZ), or not ours: the NPZ stands alone
    if recorded and recorded != _digest(npz_path.read_bytes()):
        raise ValueError(f"{npz_path} and {summary_path.name} are from different saves (a save was interrupted); "
                         "run the evaluation again")


def check_policy_matches(policy, env) -> None:
    """A clear error when the policy's spaces do not fit the env's."""
    obs_shape = getattr(getattr(policy, "observation_space", None), "shape", None)
    act_shape = getattr(getattr(policy, "action_space", None), "shape", None)
    env_obs, env_act = env.single_observation_space.shape, env.single_action_space.shape
    if obs_shape is not None and tuple(obs_shape) != tuple(env_obs):
        raise ValueError(f"policy/env mismatch: the policy takes observations of shape {tuple(obs_shape)} but this "
                         f"env gives {tuple(env_obs)} (trained with another observation mode or number of sections?)")
    if act_shape is not None and tuple(act_shape) != tuple(env_act):
        raise ValueError(f"policy/env mismatch: the policy outputs actions of shape {tuple(act_shape)} but this env "
                         f"takes {tuple(env_act)} (a robot with another number of sections?)")


def with_overrides(env_kwargs: Mapping[str, Any] | None, backend: str, physics: Mapping[str, Any] | None = None,
                   sensing: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """``env_kwargs`` plus the caller's physics (``mujoco_options``, MuJoCo only) and sensing fields:
    what every command that evaluates or renders passes to the env."""
    kwargs = dict(env_kwargs or {})
    if physics and backend == "mujoco":
        kwargs["mujoco_options"] = dict(physics)
    if sensing:
        kwargs["sensing"] = dict(sensing)
    return kwargs


def protocol_task(protocol: EvalProtocol, env_kwargs: Mapping[str, Any], robot: RobotSpec) -> tuple[Task, dict]:
    """(the task of ``env_kwargs`` judged at the protocol's tolerance, the env kwargs that build
    it): a task whose goals are checked over the episode (tracking's paths) is checked over the
    protocol's horizon."""
    env_kwargs = dict(env_kwargs)
    name = env_kwargs.get("task", "reach")
    options = dict(env_kwargs.get("task_options") or {})
    if "horizon" in own_fields(name) and "horizon" not in options:
        env_kwargs["task_options"] = options = {**options, "horizon": protocol.horizon}
    return make_task(name, robot, task_options=options, tolerance=protocol.tolerance), env_kwargs


def evaluate_policy(policy, protocol: EvalProtocol | None = None, *, backend: str = "kinematic",
                    rung: Rung | str | None = None, robot: RobotSpec | None = None, batch_size: int | None = None,
                    threads: int | None = None, progress: bool = False, reachability: bool = False,
                    preset: Any = None, **env_kwargs: Any) -> EvaluationResult:
    """Run ``policy`` (anything with SB3's ``predict``) on the protocol's episodes.

    Episodes run in batches of ``batch_size`` (default: all at once); ``progress``
    shows a bar over the control steps.  ``env_kwargs`` go to the env
    (``observation``, ``reward``, ``mujoco_options``, ``sensing``, ...);
    ``reachability`` adds, on MuJoCo, which goals the physical model can reach.
    ``rung`` (MuJoCo only; a name, a `Rung`, None for ``default``) is resolved once and the
    result records the physics and sensing the env ran with.  ``preset=`` is its old name.
    """
    protocol = protocol or EvalProtocol()
    spec, description = robot_of(robot, env_kwargs.get("task", "reach"))
    resolved = env_rung(backend, rung_argument(rung, preset), description)
    robot = spec if robot is None else robot  # (a description stays one: the env builds its MuJoCo model)
    task, env_kwargs = protocol_task(protocol, env_kwargs, spec)
    starts, goals, goal_options = protocol.draw(task)
    batch = min(batch_size or protocol.episodes, protocol.episodes)
    label = model_label(backend, None if resolved is None else resolved.name)
    chunks = []
    for begin in range(0, protocol.episodes, batch):
        end = min(begin + batch, protocol.episodes)
        env = ContinuumVectorEnv(end - begin, backend, rung=resolved, robot=robot,
                                 tolerance=protocol.tolerance, autoreset_mode="disabled",
                                 max_episode_steps=protocol.horizon, threads=threads, **env_kwargs)
        check_policy_matches(policy, env)
        # Episode e's env is seeded with protocol.seed + e (its sensor noise), whatever the batching.
        chunk_options = {key: value[begin:end] for key, value in goal_options.items()}
        chunks.append(_run_batch(policy, env, starts[begin:end], chunk_options, protocol.horizon,
                                 label if progress else None,
                                 seed=protocol.seed + begin))
        env.close()
    stacked = {key: np.concatenate([c[key] for c in chunks]) for key in chunks[0]}
    extras = {key: stacked.pop(key) for key in task.record}
    setup = {"sensing": env.sensing.to_dict()}
    if description is not None:
        setup["robot"] = description.name
    reachable = None
    if backend == "mujoco":
        setup["physics"] = env.backend.physics
        found = protocol_reach(task, env.backend.built_from, protocol) if reachability else None
        reachable = None if found is None else found.reachable  # (None: the task has no goal to hold)
    return EvaluationResult(backend=backend, rung=None if resolved is None else resolved.name, protocol=protocol, goal=goals,
                            lengths=spec.lengths_array, reachable=reachable, setup=setup,
                            task={**env.task.to_kwargs(), "robot": spec.to_dict()}, extras=extras, **stacked)


def _run_batch(policy, env: ContinuumVectorEnv, starts, goal_options: Mapping[str, np.ndarray], horizon: int,
               progress_label: str | None = None, seed: int | None = None) -> dict[str, np.ndarray]:
    # The goals are given as the task's protocol gives them (reach: by their witnesses, reachable
    # by construction, never searched again).
    obs, info = env.reset(seed=seed, options={"kappa": starts, **goal_options})
    record = {key: [info[key]] for key in ("distance", "tip", "kappa", "kappa_cmd") + env.task.record}
    failures = np.full(env.num_envs, "", dtype=object)
    steps = range(horizon)
    if progress_label:

        steps = progress_bar(steps, desc=f"evaluate {progress_label}", unit="step", leave=False)
    actions = EpisodeActions(policy)
    for _ in steps:
        obs, _, _, truncated, info = env.step(actions(obs))
        for key in record:
            record[key].append(info[key])
        if "physics_failure" in info:
            failures = np.where((failures == "") & info["_physics_failure"], info["physics_failure"], failures)
    out = {key: np.stack(values, axis=1) for key, values in record.items()}
    out["failures"] = failures
    return out


def _tolerance_key(tolerance: float) -> str:
    """A tolerance as a short label: "10 mm", "2 mm", "0.5 mm"."""
    return f"{tolerance * 1000:g} mm"


def _reach_text(summary: Mapping[str, Any]) -> str:
    """Goals reachable by the model: 100 % by construction on kinematic, '-' when not searched."""
    entry = summary.get("goals_reachable")
    if summary["backend"] == "kinematic":
        return "100% (exact)"
    if not entry:
        return "-"
    lo, hi = entry["ci95"]
    return f"{entry['value'] * 100:.1f}% [{lo * 100:.1f}, {hi * 100:.1f}]"


def _task_columns(summary: Mapping[str, Any]) -> tuple[list[str], list[str]]:
    """(headers, cells) of a summary's task metrics: the pose task's final angle error, the
    tracking task's error after its warm-up, the obstacle task's collisions (none for reach)."""
    if "final_angle_error_deg" in summary:
        angle = summary["final_angle_error_deg"]
        return ["final angle err. median ° | p95 °"], [f"{angle['median']:.2f} | {angle['p95']:.2f}"]
    if "tracking_error_mm" in summary:
        error, within = summary["tracking_error_mm"], summary["tracking_within"]
        headline = _tolerance_key(summary["tolerance_m"])
        return [f"tracking err. mean mm | p95 mm | steps ≤ {headline} | ≤ 5 mm"], [
            f"{error['mean']:.2f} | {error['p95']:.2f} | {within[headline] * 100:.1f}% | "
            f"{within['5 mm'] * 100:.1f}%"]
    if "collisions" in summary:
        clearance = summary["min_clearance_mm"]
        return ["collisions | min clearance median mm"], [
            f"{summary['collisions']['value'] * 100:.1f}% | {clearance['median']:.1f}"]
    return [], []


# A task's own headline beside success: (summary key, statistic, title, format); none for reach.
TASK_METRICS = (("tracking_error_mm", "mean", "tracking error mean mm", "{:.2f}"),
                ("final_angle_error_deg", "median", "final angle error median °", "{:.2f}"),
                ("collisions", "value", "episodes with a collision", "{:.1%}"))


def task_metric(summary: Mapping[str, Any]) -> tuple[str, str, float] | None:
    """(title, format, value) of the summary's task headline (`TASK_METRICS`: the tracking
    task's mean error after its warm-up, the pose task's median final angle error, the obstacle
    task's share of episodes with a collision); None for reach, whose headline is success."""
    for key, statistic, title, form in TASK_METRICS:
        if key in summary:
            return title, form, float(summary[key][statistic])
    return None


def format_summary_table(summaries: list[Mapping[str, Any]]) -> str:
    """A markdown table of evaluation summaries (one row each), with the task's own columns."""
    def pct(entry):
        lo, hi = entry["ci95"]
        return f"{entry['value'] * 100:.1f}% [{lo * 100:.1f}, {hi * 100:.1f}]"

    headline = _tolerance_key(summaries[0]["tolerance_m"]) if summaries else ""
    extra = [k for k in (summaries[0].get("success_final_at", {}) if summaries else {}) if k != headline]
    task_headers = _task_columns(summaries[0])[0] if summaries else []
    task_count = sum(h.count("|") + 1 for h in task_headers)
    lines = ["| model | episodes | success (final) | " + "".join(f"final ≤ {k} | " for k in extra)
             + "".join(f"{h} | " for h in task_headers)
             + "reached (any) | final dist. mean mm | median mm | p95 mm | steps to reach | model error mm "
             "| goals reachable |",
             "|---|---|---|" + "---|" * (len(extra) + task_count) + "---|---|---|---|---|---|---|"]
    for s in summaries:
        d = s["final_distance_mm"]
        label = summary_label(s)
        lo, hi = d["mean_ci95"]
        at = "".join(f"{s['success_final_at'][k]['value'] * 100:.1f}% | " for k in extra)
        task_cells = "".join(f"{c} | " for c in _task_columns(s)[1])
        lines.append(f"| {label} | {s['episodes']} | {pct(s['success_final'])} | {at}{task_cells}"
                     f"{pct(s['reached_any'])} | "
                     f"{d['mean']:.2f} [{lo:.2f}, {hi:.2f}] | {d['median']:.2f} | {d['p95']:.2f} | "
                     f"{s['steps_to_first_reach']['mean']:.1f} | {s['model_error_mm']['mean']:.2f} | "
                     f"{_reach_text(s)} |")
    return "\n".join(lines)
