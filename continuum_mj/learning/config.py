"""A training run's configuration: the hyperparameter files, their checks, `TrainConfig`.

Hyperparameters live in ``continuum_mj/learning/hyperparams/{algo}.yml``, keyed by env id then
preset (rl-zoo3 style); any value is overridden with ``--set key=value``.  Every key and value
is checked before anything is built (`check_hyperparams`), the ``distill:`` block's too
(`DistillConfig`, the DAgger settings of `continuum_mj.learning.distill`).
"""

from __future__ import annotations

import dataclasses
import inspect
import time
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

import yaml

from continuum_mj.backends.randomization import Randomization
from continuum_mj.envs.env import ENV_ID, robot_from
from continuum_mj.envs.history import history_lengths
from continuum_mj.envs.sensing import SensingConfig
from continuum_mj.learning import checkpoints
from continuum_mj.learning.algorithms import (
    _OWN_KEYS,
    ALGO_CLASSES,
    ALGOS,
    OFF_POLICY,
    ON_POLICY,
    policy_class,
)
from continuum_mj.policies.files import read_run_config, resolve_model_path
from continuum_mj.tasks import TASKS, make_task, task_name
from continuum_mj.validation import check_block, check_field, parse_pairs

# Periodic evaluation during training (and the choice of best_model.zip) uses
# episodes from this seed, distinct from the held-out test protocol's.
VALIDATION_SEED = 7



PRESETS = ("paper", "fast", "precise", "fast_dr")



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



_ENV_KEYS = ("observation", "reward", "tolerance", "terminate_on_success", "sensing", "history", "task_options",
             "robot")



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

            Randomization.from_fields(value)
        elif key == "distill":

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
    if not isinstance(value, dict):
        raise ValueError(f"hyperparameter.env_kwargs must be a mapping, got {value!r}")
    unknown = sorted(set(value) - set(_ENV_KEYS))
    if unknown:
        raise ValueError(f"unknown env_kwargs key(s) {unknown}; known: {list(_ENV_KEYS)}")
    tolerance = value.get("tolerance", 0.01)
    check_field("env_kwargs", "tolerance", tolerance, ("float", 0.0, False, None, "m"))
    make_task(env_id, robot_from(value.get("robot"), task_name(env_id)), observation=value.get("observation", "default"),
              reward=value.get("reward", "distance"),
              tolerance=tolerance, task_options=value.get("task_options"))
    SensingConfig.from_fields(value.get("sensing"))

    history_lengths(value.get("history"))



def task_of(env_id: str) -> str:
    """The task name (``task=`` of the envs) of an env id."""

    return task_name(env_id)



def load_hyperparams(algo: str, preset: str, env_id: str = ENV_ID) -> dict[str, Any]:
    if algo not in ALGOS:
        raise ValueError(f"unknown algorithm {algo!r}; choose one of {ALGOS}")
    text = resources.files("continuum_mj.learning.hyperparams").joinpath(f"{algo}.yml").read_text()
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
    rung: str | None = None  # the MuJoCo rung trained on (backend "mujoco"; None: default)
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

        env_id = TASKS[task_name(fields.get("env_id", ENV_ID))].env_id
        fields["env_id"] = env_id
        return cls._build(algo, preset, load_hyperparams(algo, preset, env_id), overrides, fields)

    @classmethod
    def resolve_from(cls, init: str | Path, overrides: dict[str, Any] | None = None, *, init_buffer: bool = False,
                     **fields: Any) -> "TrainConfig":
        """A fine-tuning run: the algorithm and hyperparameters of the policy ``init`` (a run
        directory, a model beside its config.yaml, "shipped" or "shipped:NAME") updated by
        ``overrides``; training starts from its weights (and optimiser states)."""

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
                             "rungs set the physics (drop it with --set randomize=null)")
        if hyper.get("distill") is not None:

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
            kwargs["rung"] = self.rung or "default"
        return kwargs

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "TrainConfig":
        """A config from its record (config.yaml); records written before the rung had its name
        call it ``mujoco_preset``."""
        data = dict(data)
        if "mujoco_preset" in data:
            data.setdefault("rung", data.pop("mujoco_preset"))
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



def run_name(config: TrainConfig) -> str:
    """CleanRL-style: {env}__{algo}__{seed}__{time}."""
    return f"{config.env_id}__{config.algo}__{config.seed}__{time.strftime('%Y%m%d-%H%M%S')}"


@dataclasses.dataclass(frozen=True)
class DistillConfig:
    """The ``distill:`` block (see the module docstring); every key optional."""

    rounds: int = 4
    episodes: int = 512
    epochs: int = 5
    batch_size: int = 1024
    learning_rate: float = 1e-3
    noise: float = 0.1
    log_std: float = -1.0
    teacher: str = "privileged"
    loss: str = "mse"
    exact_share: float = 0.0
    workers: int = 1

    @classmethod
    def from_fields(cls, fields: Mapping[str, Any] | None) -> "DistillConfig | None":
        """From a ``distill:`` block, checked; None for no block."""
        if fields is None:
            return None
        check_block("distill", fields, sorted(_RULES), "like {rounds: 4, episodes: 512}")
        return cls(**{key: check_field("distill", key, fields[key], _RULES[key]) for key in fields})



# The teachers DAgger can learn from: what each labels a state with.
TEACHERS = {
    "privileged": "BandTeacher: the plant's true shape and band (it reads the state)",
    "hysteresis": "the hysteresis baseline for the training robots' plant: from the observations alone",
}



# How the student's mean action is fit to the labels (`action_error`).
LOSSES = {
    "mse": "least squares on the mean action",
    "saturated": "least squares on the action the env applies: a label at a bound of [-1, 1] is met by "
                 "any mean between that bound and SATURATED_CAP beyond it",
}



SATURATED_CAP = 1.5



# The keys' rules (continuum_mj.validation.check_field).
_RULES: dict[str, tuple] = {
    "rounds": ("int", 1, True, 100, "rounds"),
    "episodes": ("int", 1, True, 65536, "episodes"),
    "epochs": ("int", 1, True, 1000, "passes"),
    "batch_size": ("int", 1, True, None, "samples"),
    "learning_rate": ("float", 0.0, False, 1.0, ""),
    "noise": ("float", 0.0, True, 1.0, "action units"),
    "log_std": ("float", -10.0, True, 2.0, ""),
    "teacher": (tuple(TEACHERS),),
    "loss": (tuple(LOSSES),),
    "exact_share": ("float", 0.0, True, 0.9, "of each round's episodes"),
    "workers": ("int", 1, True, 64, "processes"),
}



def check_distill_run(config, teacher: str | None = None) -> None:
    """What DAgger from ``teacher`` (default: the run's ``distill:`` block's) needs of a run (a
    `training.TrainConfig`); one ValueError line."""
    settings = DistillConfig.from_fields(config.hyperparams.get("distill") or {})
    teacher = teacher or settings.teacher
    if settings.workers > 1 and teacher != "hysteresis":
        raise ValueError(f"distill.workers runs the hysteresis teacher in processes; the {teacher} teacher reads "
                         "the plant in this one: give workers: 1")
    if settings.exact_share and (teacher != "hysteresis" or config.backend != "kinematic"):
        raise ValueError("distill.exact_share runs episodes on the exact kinematic model, taught by the hysteresis "
                         "teacher designed for it: it needs teacher: hysteresis and the kinematic backend")
    if config.backend != "kinematic":
        if teacher != "hysteresis":
            raise ValueError(f"distill with the {teacher} teacher needs the kinematic backend: it reads the "
                             "kinematic plant's state (the hysteresis teacher runs on MuJoCo too)")
        return
    if not config.hyperparams.get("randomize"):
        raise ValueError("distill needs a randomize block: the teacher's advantage is the plant it can see")
