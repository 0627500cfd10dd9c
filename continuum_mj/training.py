"""Training with stable-baselines3: hyperparameter files, run directories, resume.

Hyperparameters live in ``continuum_mj/hyperparams/{algo}.yml``, keyed by env
id then preset (rl-zoo3 style); any value is overridden with
``--set key=value``.  A run directory ``runs/{env}__{algo}__{seed}__{time}/``
holds ``config.yaml`` (the resolved config), ``command.txt``,
``monitor.csv`` (episode reward, length, success), ``tb/`` (TensorBoard, when
installed), ``evaluations.csv`` (periodic held-out evaluation),
``checkpoints/`` (`continuum_mj.checkpoints`: model, replay buffer and the full training
state, so a resumed run equals the uninterrupted one), ``model.zip`` (the last) and
``best_model.zip`` (best success on the validation episodes, never the test set).
"""

from __future__ import annotations

import dataclasses
import inspect
import shlex
import shutil
import sys
import time
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import torch
import yaml
from sb3_contrib import RecurrentPPO
from stable_baselines3 import DDPG, PPO, SAC, TD3
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise, VectorizedActionNoise
from stable_baselines3.common.vec_env import VecMonitor

from continuum_mj import checkpoints
from continuum_mj.envs import ENV_ID
from continuum_mj.io import atomic_output, atomic_write_text
from continuum_mj.policies import read_run_config
from continuum_mj.sb3_vec import Sb3VecEnv
from continuum_mj.validation import check_field, parse_pairs

ALGOS = ("ddpg", "td3", "sac", "ppo", "ppo_lstm")
OFF_POLICY = ("ddpg", "td3", "sac")  # with a replay buffer; PPO learns from its own rollouts
ON_POLICY = ("ppo", "ppo_lstm")  # PPO, and PPO with an LSTM policy (sb3-contrib's RecurrentPPO)
# The policy class of each algorithm (rl-zoo3's names): ppo_lstm's keeps an LSTM state per episode.
POLICY = {"ppo_lstm": "MlpLstmPolicy"}
_WITH_NOISE = ("ddpg", "td3")  # deterministic actors explored with action noise
# Periodic evaluation during training (and the choice of best_model.zip) uses
# episodes from this seed, distinct from the held-out test protocol's.
VALIDATION_SEED = 7
PRESETS = ("paper", "fast", "precise", "fast_dr")
# Keys of a config that are ours; everything else goes to the SB3 algorithm.
_OWN_KEYS = {"env_kwargs", "n_envs", "n_timesteps", "policy", "noise_type", "noise_std", "noise_theta",
             "net_arch", "activation_fn", "actor_learning_rate", "critic_learning_rate", "randomize",
             "critic_warmup", "learning_rate_schedule", "distill", "lstm_hidden_size"}


def policy_class(algo: str) -> str:
    """The SB3 policy class name ``algo`` trains (`POLICY`, else ``MlpPolicy``)."""
    return POLICY.get(algo, "MlpPolicy")


# Rules (`continuum_mj.validation`) for our keys and the ones every algorithm here shares;
# any other key must be a parameter of the algorithm's constructor (SB3 checks its value).
_RATE = ("float", 0.0, False, 1.0, "")
_HYPER_RULES: dict[str, tuple] = {
    "n_envs": ("int", 1, True, 65536, "envs"),
    "n_timesteps": ("int", 1, True, None, "steps"),
    "learning_rate": _RATE, "actor_learning_rate": _RATE, "critic_learning_rate": _RATE,
    "gamma": ("float", 0.0, False, 1.0, ""),
    "tau": ("float", 0.0, False, 1.0, ""),
    "batch_size": ("int", 1, True, None, "samples"),
    "buffer_size": ("int", 1, True, None, "transitions"),
    "learning_starts": ("int", 0, True, None, "steps"),
    "critic_warmup": ("int", 0, True, None, "steps"),
    "train_freq": ("int", 1, True, None, "steps"),
    "lstm_hidden_size": ("int", 1, True, 4096, "units"),
    "noise_std": ("float", 0.0, True, None, ""),
    "noise_theta": ("float", 0.0, True, None, ""),
    "noise_type": (("normal", "ornstein-uhlenbeck"),),
    "activation_fn": (("relu", "tanh"),),
    "learning_rate_schedule": (("constant", "linear"),),
}
_ENV_KEYS = ("observation", "reward", "tolerance", "terminate_on_success", "sensing", "history", "task_options")
# Constructor parameters that training sets itself: not hyperparameters.
_SET_BY_TRAINING = {"self", "policy", "env", "seed", "policy_kwargs", "tensorboard_log", "verbose", "device",
                    "_init_setup_model", "action_noise"}


def check_hyperparams(algo: str, hyper: dict[str, Any], env_id: str = ENV_ID) -> None:
    """Every key known, every value of the right type and range, before anything is created;
    one ValueError line naming the key otherwise."""
    accepted = set(inspect.signature(ALGO_CLASSES[algo].__init__).parameters) - _SET_BY_TRAINING
    known = sorted(accepted | _OWN_KEYS)
    for key, value in hyper.items():
        if key not in accepted and key not in _OWN_KEYS:
            raise ValueError(f"unknown hyperparameter {key!r} for {algo}; known: {known}")
        if key == "gradient_steps" and value != -1:
            check_field("hyperparameter", key, value, ("int", 1, True, None, "per env step, or -1"))
        elif key == "net_arch":
            if not isinstance(value, list) or not value:
                raise ValueError(f"hyperparameter.net_arch must be a list of layer widths, e.g. [256, 256], got {value!r}")
            for width in value:
                check_field("hyperparameter", "net_arch width", width, ("int", 1, True, None, "units"))
        elif key == "env_kwargs":
            _check_env_kwargs(value, env_id)
        elif key == "randomize":
            from continuum_mj.randomization import Randomization

            Randomization.from_fields(value)
        elif key == "distill":
            from continuum_mj.distill import DistillConfig

            if algo not in ON_POLICY:
                raise ValueError(f"hyperparameter.distill pretrains a PPO policy, not {algo} (--algo ppo or ppo_lstm)")
            DistillConfig.from_fields(value)
        elif key == "policy" and value != policy_class(algo):
            raise ValueError(f"hyperparameter.policy of {algo} is {policy_class(algo)!r}, got {value!r}")
        elif key == "lstm_hidden_size" and algo != "ppo_lstm":
            raise ValueError(f"hyperparameter.lstm_hidden_size is the width of ppo_lstm's LSTM; {algo} has none")
        elif key == "noise_type" and value is None:
            continue
        elif key in _HYPER_RULES:
            check_field("hyperparameter", key, value, _HYPER_RULES[key])


def _check_env_kwargs(value: Any, env_id: str = ENV_ID) -> None:
    from continuum_mj.sensing import SensingConfig
    from continuum_mj.tasks import make_task

    if not isinstance(value, dict):
        raise ValueError(f"hyperparameter.env_kwargs must be a mapping, got {value!r}")
    unknown = sorted(set(value) - set(_ENV_KEYS))
    if unknown:
        raise ValueError(f"unknown env_kwargs key(s) {unknown}; known: {list(_ENV_KEYS)}")
    tolerance = value.get("tolerance", 0.01)
    check_field("env_kwargs", "tolerance", tolerance, ("float", 0.0, False, None, "m"))
    make_task(env_id, observation=value.get("observation", "default"), reward=value.get("reward", "distance"),
              tolerance=tolerance, task_options=value.get("task_options"))
    SensingConfig.from_fields(value.get("sensing"))
    from continuum_mj.history import history_lengths

    history_lengths(value.get("history"))


class _SplitLearningRate:
    """DDPG/TD3 with separate actor and critic learning rates (the paper's 1e-4 / 3e-4).

    SB3 sets one rate on both optimisers each update; this keeps the critic on
    ``learning_rate`` and puts the actor on ``actor_learning_rate``.  For the first
    ``critic_warmup`` steps the actor's rate is 0: only the critic learns (fine-tuning: the
    critic first learns the new model's values, before it steers the policy).
    """

    actor_learning_rate: float | None = None
    critic_warmup: int = 0

    def _update_learning_rate(self, optimizers) -> None:
        super()._update_learning_rate(optimizers)
        if self.num_timesteps < self.critic_warmup:
            rate = 0.0
        elif self.actor_learning_rate is not None:
            rate = self.actor_learning_rate
        else:
            return  # both on the schedule's rate
        for group in self.actor.optimizer.param_groups:
            group["lr"] = rate


class _WarmupWithPolicy:
    """Fine-tuning: the first ``learning_starts`` steps act with the policy (and its exploration
    noise), not uniformly at random, so the buffer starts with what the trained policy does on
    the new model instead of noise that would drag it away from where it was."""

    warmup_with_policy: bool = False

    def _sample_action(self, learning_starts, action_noise=None, n_envs=1):
        return super()._sample_action(0 if self.warmup_with_policy else learning_starts, action_noise, n_envs)


class SplitDDPG(_WarmupWithPolicy, _SplitLearningRate, DDPG):
    pass


class SplitTD3(_WarmupWithPolicy, _SplitLearningRate, TD3):
    pass


class WarmSAC(_WarmupWithPolicy, SAC):
    pass


ALGO_CLASSES = {"ddpg": SplitDDPG, "td3": SplitTD3, "sac": WarmSAC, "ppo": PPO, "ppo_lstm": RecurrentPPO}


def task_of(env_id: str) -> str:
    """The task name (``task=`` of the envs) of an env id."""
    from continuum_mj.tasks import task_name

    return task_name(env_id)


def load_hyperparams(algo: str, preset: str, env_id: str = ENV_ID) -> dict[str, Any]:
    if algo not in ALGOS:
        raise ValueError(f"unknown algorithm {algo!r}; choose one of {ALGOS}")
    text = resources.files("continuum_mj.hyperparams").joinpath(f"{algo}.yml").read_text()
    table = yaml.safe_load(text)
    if env_id not in table:
        raise ValueError(f"no {algo} hyperparameters for {env_id!r} (have {sorted(table)})")
    if preset not in table[env_id]:
        raise ValueError(f"unknown training preset {preset!r} for {algo}; choose one of {sorted(table[env_id])}")
    return dict(table[env_id][preset])


def parse_overrides(pairs: list[str] | None) -> dict[str, Any]:
    """``--set key=value`` strings into a dict, values parsed as YAML (numbers, lists, dicts);
    ``1e-4`` is a number too (YAML 1.1 reads it as a string)."""
    return parse_pairs(pairs, "--set", _yaml_value)


def _yaml_value(text: str) -> Any:
    value = yaml.safe_load(text)
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            pass
    return value


@dataclasses.dataclass
class TrainConfig:
    algo: str = "ddpg"
    preset: str = "fast"
    seed: int = 0
    env_id: str = ENV_ID
    backend: str = "kinematic"
    mujoco_preset: str | None = None
    total_timesteps: int | None = None
    eval_freq: int = 25_000
    eval_episodes: int = 200
    checkpoint_freq: int = 25_000
    torch_threads: int = 1
    hyperparams: dict[str, Any] = dataclasses.field(default_factory=dict)
    # Fine-tuning: the policy this run starts from (as given, e.g. "shipped" or a run directory)
    # and its model file; with init_buffer, that run's replay buffer too.
    init: str | None = None
    init_model: str | None = None
    init_buffer: bool = False

    @classmethod
    def resolve(cls, algo: str = "ddpg", preset: str = "fast", overrides: dict[str, Any] | None = None,
                **fields: Any) -> "TrainConfig":
        from continuum_mj.tasks import TASKS, task_name

        env_id = TASKS[task_name(fields.get("env_id", ENV_ID))].env_id
        fields["env_id"] = env_id
        return cls._build(algo, preset, load_hyperparams(algo, preset, env_id), overrides, fields)

    @classmethod
    def resolve_from(cls, init: str | Path, overrides: dict[str, Any] | None = None, *, init_buffer: bool = False,
                     **fields: Any) -> "TrainConfig":
        """A fine-tuning run: the algorithm and hyperparameters of the policy ``init`` (a run
        directory, a model beside its config.yaml, "shipped" or "shipped:NAME") updated by
        ``overrides``; training starts from its weights (and optimiser states)."""
        from continuum_mj.policies import resolve_model_path

        model, config_path = resolve_model_path(init)
        if config_path is None:
            raise ValueError(f"--init {init}: no config.yaml beside {model}, so its architecture is unknown")
        source = cls.from_dict(read_run_config(config_path))
        if init_buffer and source.algo not in OFF_POLICY:
            raise ValueError(f"--init-buffer: {source.algo} has no replay buffer (it learns from its own rollouts)")
        if init_buffer and checkpoints.latest(config_path.parent) is None:
            raise ValueError(f"--init-buffer: {config_path.parent} has no checkpoint with a replay buffer")
        hyper = {**source.hyperparams, "n_timesteps": fields.pop("total_timesteps", None)
                 or source.hyperparams["n_timesteps"]}
        if fields.get("env_id", source.env_id) != source.env_id:
            raise ValueError(f"--init {init}: that policy was trained on {source.env_id}, not {fields['env_id']}")
        fields["env_id"] = source.env_id
        hyper.pop("distill", None)  # it starts from the weights, distilled or not
        if fields.get("backend", "kinematic") != "kinematic":
            hyper.pop("randomize", None)  # the kinematic model's randomisation: MuJoCo has its own physics
        return cls._build(source.algo, source.preset, hyper, overrides,
                          {**fields, "init": str(init), "init_model": str(model), "init_buffer": init_buffer})

    @classmethod
    def _build(cls, algo: str, preset: str, hyper: dict[str, Any], overrides: dict[str, Any] | None,
               fields: dict[str, Any]) -> "TrainConfig":
        for key, value in (overrides or {}).items():
            if key == "env_kwargs" and isinstance(value, dict):
                hyper["env_kwargs"] = {**hyper.get("env_kwargs", {}), **value}
            else:
                hyper[key] = value
        check_hyperparams(algo, hyper, fields.get("env_id", ENV_ID))
        seed = fields.get("seed", 0)
        if not isinstance(seed, int) or isinstance(seed, bool) or not 0 <= seed < 2 ** 32:
            raise ValueError(f"--seed must be a whole number from 0 to 2**32 - 1, got {seed!r}")
        config = cls(algo=algo, preset=preset, hyperparams=hyper, **fields)
        if hyper.get("randomize") and config.backend != "kinematic":
            raise ValueError("hyperparameter.randomize applies to the kinematic backend; on MuJoCo the ladder's "
                             "presets set the physics (drop it with --set randomize=null)")
        if hyper.get("distill") is not None:
            from continuum_mj.distill import check_distill_run

            check_distill_run(config)
        if config.total_timesteps is None:
            config.total_timesteps = int(hyper["n_timesteps"])
        if config.total_timesteps < 1:
            raise ValueError(f"--steps must be positive, got {config.total_timesteps}")
        if hyper.get("distill") is None:  # (distillation's rounds count their own steps first)
            config.total_timesteps = whole_rollouts(algo, hyper, config.total_timesteps)
        return config

    def env_kwargs(self) -> dict[str, Any]:
        """The training (and validation) env's arguments: the policy's env_kwargs, the backend, and
        the randomisation (never part of a loaded policy's env_kwargs: evaluation is nominal)."""
        kwargs = dict(self.hyperparams.get("env_kwargs", {}))
        kwargs["task"] = task_of(self.env_id)
        kwargs["backend"] = self.backend
        if self.hyperparams.get("randomize"):
            kwargs["randomize"] = self.hyperparams["randomize"]
        if self.backend == "mujoco":
            kwargs["preset"] = self.mujoco_preset or "default"
        return kwargs

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "TrainConfig":
        return cls(**data)


def rollout_steps(algo: str, hyper: Mapping[str, Any]) -> int:
    """The environment steps an algorithm collects between two looks at its step budget: one
    rollout of every env (PPO: n_envs x n_steps), or n_envs x train_freq steps (off-policy)."""
    per_env = hyper.get("n_steps", 2048) if algo in ON_POLICY else hyper.get("train_freq", 1)
    return int(hyper.get("n_envs", 1)) * int(per_env)


def whole_rollouts(algo: str, hyper: Mapping[str, Any], steps: int) -> int:
    """``steps`` rounded up to whole rollouts (`rollout_steps`): what stable-baselines3 trains for
    a budget of ``steps``, so the run's config records what it does."""
    chunk = rollout_steps(algo, hyper)
    return -(-int(steps) // chunk) * chunk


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


def run_name(config: TrainConfig) -> str:
    """CleanRL-style: {env}__{algo}__{seed}__{time}."""
    return f"{config.env_id}__{config.algo}__{config.seed}__{time.strftime('%Y%m%d-%H%M%S')}"


def _action_noise(hyper: dict[str, Any], n_actions: int, n_envs: int):
    kind = hyper.get("noise_type")
    if kind is None:
        return None
    std = float(hyper.get("noise_std", 0.1)) * np.ones(n_actions)
    if kind == "normal":
        noise = NormalActionNoise(np.zeros(n_actions), std)
    elif kind == "ornstein-uhlenbeck":
        # The paper's OU process: theta 0.15, sigma 0.2, unit time step (one control step).
        noise = OrnsteinUhlenbeckActionNoise(np.zeros(n_actions), std, theta=float(hyper.get("noise_theta", 0.15)),
                                             dt=1.0)
    else:
        raise ValueError(f"unknown noise_type {kind!r}; choose 'normal' or 'ornstein-uhlenbeck'")
    return VectorizedActionNoise(noise, n_envs) if n_envs > 1 else noise


def make_vec_env(config: TrainConfig, run_dir: Path | None, resume: bool = False):
    n_envs = int(config.hyperparams.get("n_envs", 1))
    env = Sb3VecEnv(n_envs, **config.env_kwargs())
    env.seed(config.seed)
    monitor = VecMonitor(env, info_keywords=("is_success",))
    if run_dir is not None:
        from stable_baselines3.common.monitor import ResultsWriter

        # Appends on resume, so monitor.csv holds the whole run.
        monitor.results_writer = ResultsWriter(str(run_dir / "monitor.csv"),
                                               header={"t_start": monitor.t_start, "env_id": config.env_id},
                                               extra_keys=("is_success",), override_existing=not resume)
    return monitor


def make_model(config: TrainConfig, env, run_dir: Path | None):
    hyper = config.hyperparams
    algo_kwargs = {k: v for k, v in hyper.items() if k not in _OWN_KEYS}
    activation = {"relu": torch.nn.ReLU, "tanh": torch.nn.Tanh}[hyper.get("activation_fn", "relu")]
    policy_kwargs = {"net_arch": list(hyper.get("net_arch", [256, 256])), "activation_fn": activation}
    if "lstm_hidden_size" in hyper:
        policy_kwargs["lstm_hidden_size"] = int(hyper["lstm_hidden_size"])
    if config.algo in _WITH_NOISE:
        algo_kwargs["action_noise"] = _action_noise(hyper, env.action_space.shape[0], env.num_envs)
        if "critic_learning_rate" in hyper:
            algo_kwargs["learning_rate"] = float(hyper["critic_learning_rate"])
    if hyper.get("learning_rate_schedule", "constant") == "linear":
        # rl-zoo3's "lin_" rates: from the rate at the start to 0 at the run's last step.
        from stable_baselines3.common.utils import LinearSchedule

        start = algo_kwargs.get("learning_rate",
                                inspect.signature(ALGO_CLASSES[config.algo]).parameters["learning_rate"].default)
        algo_kwargs["learning_rate"] = LinearSchedule(float(start), 0.0, 1.0)
    tb = None
    if run_dir is not None:
        try:
            import tensorboard  # noqa: F401

            tb = str(run_dir / "tb")
        except ImportError:
            tb = None
    model = ALGO_CLASSES[config.algo](policy_class(config.algo), env, seed=config.seed,
                                      policy_kwargs=policy_kwargs, tensorboard_log=tb, verbose=0,
                                      **algo_kwargs)
    if config.algo in _WITH_NOISE:
        if "actor_learning_rate" in hyper:
            model.actor_learning_rate = float(hyper["actor_learning_rate"])
        model.critic_warmup = int(hyper.get("critic_warmup", 0))
    return model


class ProgressCallback(BaseCallback):
    """A tqdm bar: steps, recent episode reward and success rate, ETA."""

    def __init__(self, total: int, enabled: bool = True):
        super().__init__()
        self.total, self.enabled, self.bar = total, enabled, None

    def _on_training_start(self) -> None:
        if self.enabled:
            from continuum_mj.progress import progress_bar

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
        from continuum_mj.evaluation import EvalProtocol, evaluate_policy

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
    """A checkpoint (`continuum_mj.checkpoints`) every ``freq`` steps, for --resume.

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
    """The model file of the run's newest complete checkpoint (`continuum_mj.checkpoints.latest`)."""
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
    from continuum_mj.policies import load_weights

    load_weights(model, Path(config.init_model))
    if config.init_buffer:
        source = checkpoints.latest(Path(config.init_model).parent)
        checkpoints.load_transitions(model.replay_buffer, source.parent / f"buffer_{checkpoints.steps_of(source)}.npz")


def _distill_first(model, config: TrainConfig, evaluation: PeriodicEvaluation) -> None:
    """The preset's ``distill:`` rounds (`continuum_mj.distill`) before PPO's first rollout:
    their env steps count as the run's, each round's policy is validated like PPO's."""
    from continuum_mj.distill import DistillConfig, distill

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

