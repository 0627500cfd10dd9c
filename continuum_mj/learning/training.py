"""Training with stable-baselines3: hyperparameter files, run directories, resume.

Hyperparameters live in ``continuum_mj/learning/hyperparams/{algo}.yml``, keyed by env
id then preset (rl-zoo3 style); any value is overridden with
``--set key=value``.  A run directory ``runs/{env}__{algo}__{seed}__{time}/``
holds ``config.yaml`` (the resolved config), ``command.txt``,
``monitor.csv`` (episode reward, length, success), ``tb/`` (TensorBoard, when
installed), ``evaluations.csv`` (periodic held-out evaluation),
``checkpoints/`` (`continuum_mj.learning.checkpoints`: model, replay buffer and the full training
state, so a resumed run equals the uninterrupted one), ``model.zip`` (the last) and
``best_model.zip`` (best success on the validation episodes, never the test set).
"""

from __future__ import annotations

import shlex
import shutil
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
import yaml
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.monitor import ResultsWriter
from stable_baselines3.common.vec_env import VecMonitor

from continuum_mj.evaluation.protocol import EvalProtocol, evaluate_policy
from continuum_mj.io import atomic_output, atomic_write_text
from continuum_mj.learning import checkpoints
from continuum_mj.learning.algorithms import make_model
from continuum_mj.learning.config import (
    VALIDATION_SEED,
    DistillConfig,
    TrainConfig,
    check_hyperparams,
    run_name,
)
from continuum_mj.learning.distill import distill
from continuum_mj.learning.sb3_vec import Sb3VecEnv
from continuum_mj.policies.files import read_run_config
from continuum_mj.policies.loading import load_weights
from continuum_mj.progress import progress_bar


def new_run_dir(runs_dir: Path, name: str) -> Path:
    """A fresh run directory ``name`` (or ``name-2``, ``name-3``, ...): created atomically, so two
    trainings started in the same second with the same seed never share one."""
    runs_dir.mkdir(parents=True, exist_ok=True)
    for attempt in range(1, 1000):
        candidate = runs_dir / (name if attempt == 1 else f"{name}-{attempt}")
        try:
            candidate.mkdir()
            return candidate
        except FileExistsError:
            continue
    raise RuntimeError(f"no free run directory name for {name} in {runs_dir}")


def make_vec_env(config: TrainConfig, run_dir: Path | None, resume: bool = False):
    n_envs = int(config.hyperparams.get("n_envs", 1))
    env = Sb3VecEnv(n_envs, **config.env_kwargs())
    env.seed(config.seed)
    monitor = VecMonitor(env, info_keywords=("is_success",))
    if run_dir is not None:
        # Appends on resume, so monitor.csv holds the whole run.
        monitor.results_writer = ResultsWriter(str(run_dir / "monitor.csv"),
                                               header={"t_start": monitor.t_start, "env_id": config.env_id},
                                               extra_keys=("is_success",), override_existing=not resume)
    return monitor


class ProgressCallback(BaseCallback):
    """A tqdm bar: steps, recent episode reward and success rate, ETA."""

    def __init__(self, total: int, enabled: bool = True):
        super().__init__()
        self.total, self.enabled, self.bar = total, enabled, None

    def _on_training_start(self) -> None:
        if self.enabled:

            self.bar = progress_bar(total=self.total, initial=self.num_timesteps, unit="step", dynamic_ncols=True,
                            desc="train")

    def _on_step(self) -> bool:
        if self.bar is not None:
            self.bar.update(self.model.num_timesteps - self.bar.n)
            if self.n_calls % 50 == 0 and len(self.model.ep_info_buffer):
                rewards = [e["r"] for e in self.model.ep_info_buffer]
                success = [e.get("is_success", 0.0) for e in self.model.ep_info_buffer]
                self.bar.set_postfix(ep_reward=f"{np.mean(rewards):.1f}", success=f"{np.mean(success):.0%}",
                                    refresh=False)
        return True

    def _on_training_end(self) -> None:
        if self.bar is not None:
            self.bar.close()


class PeriodicEvaluation(BaseCallback):
    """Every ``freq`` steps: the evaluation protocol on a held-out subset, appended to evaluations.csv."""

    def __init__(self, config: TrainConfig, run_dir: Path):
        super().__init__()
        self.config, self.run_dir = config, run_dir
        self.last = 0
        self.started = time.time()
        self.best: tuple[float, float] | None = None
        self.elapsed_before = 0.0  # s of training before a resume

    def _on_training_start(self) -> None:
        # A resumed run's clock goes on from its checkpoint's: wall_time_s is the training time.
        self.started = time.time() - self.elapsed_before

    def _on_step(self) -> bool:
        if self.num_timesteps - self.last >= self.config.eval_freq:
            self.last = self.num_timesteps
            self.evaluate_now()
        return True

    def evaluate_now(self) -> None:
        # Validation episodes from their own seed: never the held-out test set.
        protocol = EvalProtocol(episodes=self.config.eval_episodes, seed=VALIDATION_SEED)
        kwargs = self.config.env_kwargs()
        result = evaluate_policy(self.model, protocol, backend=kwargs.pop("backend"), **kwargs)
        summary = result.summary()
        path = self.run_dir / "evaluations.csv"
        header = "timesteps,wall_time_s,success_final,reached_any,final_distance_mean_mm,final_distance_median_mm\n"
        line = (f"{self.num_timesteps},{time.time() - self.started:.1f},{summary['success_final']['value']:.4f},"
                f"{summary['reached_any']['value']:.4f},{summary['final_distance_mm']['mean']:.3f},"
                f"{summary['final_distance_mm']['median']:.3f}\n")
        old = path.read_text() if path.exists() else header
        atomic_write_text(path, old + line)
        score = (summary["success_final"]["value"], -summary["final_distance_mm"]["mean"])
        if self.best is None or score > self.best:
            self.best = score
            with atomic_output(self.run_dir / "best_model.zip") as tmp:
                self.model.save(tmp)


class Checkpoint(BaseCallback):
    """A checkpoint (`continuum_mj.learning.checkpoints`) every ``freq`` steps, for --resume.

    Taken when a rollout starts: the previous step's gradient updates are done and nothing
    is half-way, so a resumed run continues exactly as the uninterrupted one."""

    def __init__(self, freq: int, run_dir: Path, evaluation: PeriodicEvaluation):
        super().__init__()
        self.freq, self.run_dir, self.evaluation, self.last = freq, run_dir, evaluation, 0

    def _on_rollout_start(self) -> None:
        if self.num_timesteps - self.last >= self.freq:
            self.last = self.num_timesteps
            self.save()

    def save(self) -> None:
        evaluations = self.run_dir / "evaluations.csv"
        rows = {"monitor": int(self.model.env.episode_count),
                "evaluations": max(0, len(evaluations.read_text().splitlines()) - 1) if evaluations.is_file() else 0}
        callbacks = {"checkpoint_last": self.last, "evaluation_last": self.evaluation.last,
                     "best": None if self.evaluation.best is None else list(self.evaluation.best),
                     "elapsed_s": time.time() - self.evaluation.started}
        checkpoints.save(self.model, self.run_dir / "checkpoints", callbacks, rows, self.run_dir / "best_model.zip")

    def _on_step(self) -> bool:
        return True


def latest_checkpoint(run_dir: Path) -> Path | None:
    """The model file of the run's newest complete checkpoint (`continuum_mj.learning.checkpoints.latest`)."""
    return checkpoints.latest(run_dir)


def _rewind(run_dir: Path, checkpoint: Path | None) -> dict[str, Any] | None:
    """Put the run's logs back where the checkpoint was (or to nothing, without one) before
    resuming; returns the checkpoint's state."""
    if checkpoint is None:  # killed before its first checkpoint: the run starts again
        for name in ("monitor.csv", "evaluations.csv", "best_model.zip"):
            (run_dir / name).unlink(missing_ok=True)
        checkpoints.forget_after(run_dir / "checkpoints", -1)
        return None
    state = checkpoints.read(checkpoint)
    steps = checkpoints.steps_of(checkpoint)
    checkpoints.keep_rows(run_dir / "monitor.csv", 2, state["rows"]["monitor"])
    checkpoints.keep_rows(run_dir / "evaluations.csv", 1, state["rows"]["evaluations"])
    best = run_dir / "checkpoints" / f"best_{steps}.zip"
    if best.is_file():
        with atomic_output(run_dir / "best_model.zip") as tmp:
            shutil.copyfile(best, tmp)
    else:
        (run_dir / "best_model.zip").unlink(missing_ok=True)
    checkpoints.forget_after(run_dir / "checkpoints", steps)
    return state


def _start_from(model, config: TrainConfig) -> None:
    """Fine-tuning: the weights and optimiser states of ``config.init_model``, and with
    ``init_buffer`` the transitions of its run's last checkpoint."""

    load_weights(model, Path(config.init_model))
    if config.init_buffer:
        source = checkpoints.latest(Path(config.init_model).parent)
        checkpoints.load_transitions(model.replay_buffer, source.parent / f"buffer_{checkpoints.steps_of(source)}.npz")


def _distill_first(model, config: TrainConfig, evaluation: PeriodicEvaluation) -> None:
    """The preset's ``distill:`` rounds (`continuum_mj.learning.distill`) before PPO's first rollout:
    their env steps count as the run's, each round's policy is validated like PPO's."""

    settings = DistillConfig.from_fields(config.hyperparams["distill"])
    evaluation.init_callback(model)
    evaluation.started = time.time()

    def validated(steps: int) -> None:
        model.num_timesteps = evaluation.num_timesteps = evaluation.last = steps
        evaluation.evaluate_now()

    distill(model, config, settings, validated)
    evaluation.elapsed_before = time.time() - evaluation.started  # PPO's clock goes on from here


def train(config: TrainConfig | None, runs_dir: str | Path = "runs", *, resume: str | Path | None = None,
          progress: bool = True, command: list[str] | None = None,
          callbacks: list[BaseCallback] | None = None) -> Path:
    """Train, writing a run directory; returns its path.

    ``resume`` continues the run in that directory from its last checkpoint
    (``config`` is then read from the run).  ``callbacks`` are extra SB3 callbacks.
    """
    if resume is not None:
        run_dir = Path(resume)
        config_file = run_dir / "config.yaml"
        if not config_file.is_file():
            raise FileNotFoundError(f"cannot resume: {config_file} does not exist (not a run directory, or one "
                                    "killed before it was set up: start a new run)")
        config = TrainConfig.from_dict(read_run_config(config_file))
        if (run_dir / "model.zip").is_file():
            return run_dir  # finished: model.zip is written last
        checkpoint = latest_checkpoint(run_dir)
        state = _rewind(run_dir, checkpoint)
    elif config is None:
        raise ValueError("train() needs a config, or resume= a run directory")
    else:
        check_hyperparams(config.algo, config.hyperparams, config.env_id)
        run_dir = new_run_dir(Path(runs_dir), run_name(config))
        atomic_write_text(run_dir / "config.yaml", yaml.safe_dump(config.to_dict(), sort_keys=False))
        checkpoint = state = None
    torch.set_num_threads(max(1, int(config.torch_threads)))
    cmd = " ".join(shlex.quote(a) for a in (command or sys.argv))
    with open(run_dir / "command.txt", "a") as handle:
        handle.write(cmd + "\n")

    try:
        env = make_vec_env(config, run_dir, resume=state is not None)
        model = make_model(config, env, run_dir)
        if state is not None:
            load_weights(model, checkpoint)
            checkpoints.restore(model, checkpoint, state)
        elif config.init_model:
            _start_from(model, config)
        model.warmup_with_policy = bool(config.init_model)
    except Exception as error:  # SB3 raises many kinds for a setting it cannot build
        if resume is None:  # a new run that could not start leaves no directory behind
            shutil.rmtree(run_dir, ignore_errors=True)
        raise ValueError(f"training could not start: {type(error).__name__}: {error}") from None
    try:
        _learn(model, config, run_dir, state, callbacks, progress)
    except KeyboardInterrupt:
        env.close()
        raise TrainingInterrupted(run_dir, checkpoints.latest(run_dir) is not None) from None
    with atomic_output(run_dir / "model.zip") as tmp:
        model.save(tmp)
    env.close()
    return run_dir


class TrainingInterrupted(KeyboardInterrupt):
    """Ctrl-C during training: ``run_dir`` is the interrupted run, ``resumable`` whether it has a
    complete checkpoint to continue from (``continuum-mj train --resume RUN_DIR``)."""

    def __init__(self, run_dir: Path, resumable: bool):
        super().__init__(str(run_dir))
        self.run_dir, self.resumable = Path(run_dir), resumable


def _learn(model, config: TrainConfig, run_dir: Path, state, callbacks, progress: bool) -> None:
    """The training itself, after set-up: distillation rounds (if any), then the algorithm
    from wherever the run stands, its validation and checkpoints as callbacks."""
    evaluation = PeriodicEvaluation(config, run_dir)
    if state is None and config.hyperparams.get("distill") is not None:
        _distill_first(model, config, evaluation)
    remaining = config.total_timesteps - model.num_timesteps
    checkpoint_callback = Checkpoint(config.checkpoint_freq, run_dir, evaluation)
    first = []
    if state is not None:
        saved = state["callbacks"]
        evaluation.last, checkpoint_callback.last = saved["evaluation_last"], saved["checkpoint_last"]
        evaluation.best = None if saved["best"] is None else tuple(saved["best"])
        evaluation.elapsed_before = float(saved.get("elapsed_s", 0.0))
        first = [checkpoints.RestoreGenerators(state)]
    everything = CallbackList([*first, ProgressCallback(config.total_timesteps, progress), evaluation,
                               checkpoint_callback, *(callbacks or [])])
    if remaining > 0:
        model.learn(remaining, callback=everything, reset_num_timesteps=False, tb_log_name="tb",
                    progress_bar=False)
        evaluation.evaluate_now()  # the final model is a candidate for best_model.zip too

