"""Loading a trained policy from a run directory or a model file."""

from __future__ import annotations

import dataclasses
import json
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from continuum_mj.assets_io import assets_dir

SHIPPED_POLICY = "ddpg_fast"  # what "shipped" names; "shipped:NAME" names assets/policies/NAME


@dataclasses.dataclass
class LoadedPolicy:
    model: Any                  # an SB3 algorithm (has .predict)
    path: Path                  # the model file
    config: dict[str, Any]      # the run's resolved TrainConfig as a dict ({} when unknown)

    @property
    def env_kwargs(self) -> dict[str, Any]:
        """The task and the observation/reward modes the policy was trained with (backend excluded)."""
        from continuum_mj.tasks import task_name

        kwargs = dict(self.config.get("hyperparams", {}).get("env_kwargs", {}))
        return {"task": task_name(self.config.get("env_id", "ContinuumReach-v0")), **kwargs}

    @property
    def name(self) -> str:
        return self.path.parent.name if self.path.name in ("model.zip", "best_model.zip") else self.path.stem


class EpisodeActions:
    """A policy's actions through one batch of episodes run in lockstep, from their first step.

    ``actions(obs)`` calls the policy's ``predict(obs, state, episode_start, deterministic)``
    and feeds the state it returns back in: a recurrent policy (``ppo_lstm``) keeps its memory
    through the episodes and starts it afresh at the first call; a feed-forward policy or a
    baseline returns no state and is called as before.  A new batch of episodes takes a new
    instance.  The one place an episode's steps call a policy (evaluation, videos, DAgger)."""

    def __init__(self, policy, deterministic: bool = True):
        self.policy, self.deterministic = policy, deterministic
        self._state, self._start = None, True

    def __call__(self, observation):
        count = len(observation) if getattr(observation, "ndim", 1) > 1 else 1
        action, self._state = self.policy.predict(observation, state=self._state,
                                                  episode_start=np.full(count, self._start),
                                                  deterministic=self.deterministic)
        self._start = False
        return action


def shipped_policy_dir(name: str = SHIPPED_POLICY) -> Path:
    return assets_dir() / "policies" / name


def shipped_names() -> list[str]:
    return sorted(p.name for p in (assets_dir() / "policies").iterdir() if (p / "model.zip").is_file())


def resolve_model_path(model_or_run: str | Path) -> tuple[Path, Path | None]:
    """(model file, config file or None) from a run directory, a model .zip, 'shipped' or 'shipped:NAME'."""
    text = str(model_or_run)
    if text == "shipped" or text.startswith("shipped:"):
        name = text.partition(":")[2] or SHIPPED_POLICY
        if name not in shipped_names():
            raise FileNotFoundError(f"no shipped policy {name!r}; shipped: {shipped_names()}")
        model_or_run = shipped_policy_dir(name)
    path = Path(model_or_run)
    if path.is_dir():
        # A run's best_model.zip (chosen on validation episodes) is its policy; model.zip the last.
        model = path / "best_model.zip" if (path / "best_model.zip").is_file() else path / "model.zip"
        if not model.is_file():
            raise FileNotFoundError(f"{path} has no model.zip (not a finished run directory?)")
        config = path / "config.yaml"
        return model, config if config.is_file() else None
    if path.is_file():
        config = path.parent / "config.yaml"
        return path, config if config.is_file() else None
    raise FileNotFoundError(f"no policy at {path}: give a run directory, a model .zip, 'shipped' or "
                            f"'shipped:NAME' (NAME one of {shipped_names()})")


def load_policy(model_or_run: str | Path, *, trust_pickle: bool = False) -> LoadedPolicy:
    """A trained policy, loaded without running any code from the file.

    The architecture comes from the run's ``config.yaml`` (beside the model: a
    run directory, a shipped policy); the weights are the zip's ``policy.pth``,
    read with ``torch.load(..., weights_only=True)``.  None of the zip's
    pickled fields (stable-baselines3 writes the policy class, spaces, noise,
    schedules with cloudpickle) is ever deserialised.  A model with no config
    beside it has its architecture only in those pickles: it is refused unless
    ``trust_pickle=True`` (``--trust-pickle``), which loads it with
    stable-baselines3 itself, running whatever the file contains.
    """
    model_path, config_path = resolve_model_path(model_or_run)
    config = read_run_config(config_path) if config_path else {}
    if not zipfile.is_zipfile(model_path):
        raise ValueError(f"{model_path} is not a stable-baselines3 model file (corrupt or not a .zip)")
    if trust_pickle:
        return LoadedPolicy(_load_with_pickle(model_path, config), model_path, config)
    if not config:
        raise ValueError(f"{model_path} has no config.yaml beside it, so its architecture is only in pickled "
                         "fields; load it with --trust-pickle if you trust the file (that runs code from it)")
    return LoadedPolicy(_load_weights_only(model_path, config), model_path, config)


def read_run_config(path: Path) -> dict[str, Any]:
    """A run's ``config.yaml`` as a dict; one ValueError line for a corrupt or foreign file."""
    try:
        config = yaml.safe_load(path.read_text())
    except yaml.YAMLError as error:
        raise ValueError(f"{path} is not a valid run config (YAML: {str(error).splitlines()[0]})") from None
    if not isinstance(config, dict) or "algo" not in config or "hyperparams" not in config:
        raise ValueError(f"{path} is not a continuum_mj run config (no algo / hyperparams)")
    return config


def _load_weights_only(model_path: Path, config: dict[str, Any]):
    """Build the algorithm from the config (one env, a one-transition buffer), then load the weights."""
    from continuum_mj.training import ALGOS, OFF_POLICY, TrainConfig, make_model
    from continuum_mj.sb3_vec import Sb3VecEnv

    if config.get("algo") not in ALGOS:
        raise ValueError(f"run config of {model_path}: unknown algo {config.get('algo')!r}; known: {list(ALGOS)}")
    try:
        train_config = TrainConfig.from_dict(dict(config))
    except TypeError as error:
        raise ValueError(f"run config of {model_path} has unknown fields ({error})") from None
    hyper = {**train_config.hyperparams, "n_envs": 1}
    if train_config.algo in OFF_POLICY:  # a one-transition buffer: nothing is trained
        hyper.update(buffer_size=1, learning_starts=0)
    else:  # one env's rollout buffer, in whole mini-batches (nothing is trained either)
        hyper["batch_size"] = int(hyper.get("n_steps", 2048))
    train_config = dataclasses.replace(train_config, hyperparams=hyper, backend="kinematic")
    env = Sb3VecEnv(1, **train_config.env_kwargs())
    try:
        model = make_model(train_config, env, None)
        data = load_weights(model, model_path)
        if isinstance(data.get("num_timesteps"), int):  # how far it was trained
            model.num_timesteps = data["num_timesteps"]
    finally:
        env.close()
    return model


def load_weights(model, model_path: Path) -> dict[str, Any]:
    """Put the weights (and optimiser states) of the SB3 file ``model_path`` into ``model``, an
    algorithm built with the same architecture, without unpickling anything: the ``.pth`` files
    through ``torch.load(..., weights_only=True)``.  Returns the zip's plain JSON fields (the
    pickled ones are never read).  One ValueError line for a file that does not fit."""
    from stable_baselines3.common.save_util import load_from_zip_file

    try:
        with zipfile.ZipFile(model_path) as archive:
            names = archive.namelist()
            if "policy.pth" not in names:
                raise ValueError(f"{model_path} has no policy.pth (not a stable-baselines3 model?)")
            data = json.loads(archive.read("data")) if "data" in names else {}
        _, params, variables = load_from_zip_file(model_path, load_data=False, device="cpu")
        model.set_parameters(params, exact_match=True, device="cpu")
        for name, value in (variables or {}).items():  # SAC's entropy coefficient
            getattr(model, name).data.copy_(value.data)
    except ValueError:
        raise
    except (RuntimeError, KeyError, AttributeError, zipfile.BadZipFile, json.JSONDecodeError) as error:
        raise ValueError(f"could not load the weights of {model_path} safely: {str(error).splitlines()[0]}") from None
    except Exception as error:  # torch's unpickler refusing a payload, among others
        if "weights_only" in str(error) or "Unpickl" in type(error).__name__:
            raise ValueError(f"{model_path}: policy.pth holds more than plain tensors (refused: "
                             "weights are loaded with weights_only=True)") from None
        raise
    return {key: value for key, value in data.items() if not (isinstance(value, dict) and ":serialized:" in value)}


def _load_with_pickle(model_path: Path, config: dict[str, Any]):
    from continuum_mj.training import ALGO_CLASSES

    algos = [config["algo"]] if config.get("algo") in ALGO_CLASSES else list(ALGO_CLASSES)
    errors = []
    for algo in algos:
        try:
            return ALGO_CLASSES[algo].load(model_path, device="cpu")
        except Exception as error:  # SB3 raises many kinds for a file of another algorithm
            errors.append(f"{algo}: {error}")
    raise ValueError(f"could not load {model_path} as a policy ({'; '.join(errors)})")
