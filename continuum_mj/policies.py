"""Loading a trained policy from a run directory or a model file."""

from __future__ import annotations

import dataclasses
import json
import shutil
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from continuum_mj.assets_io import assets_dir

SHIPPED_POLICY = "ddpg_fast"  # what "shipped" names; "shipped:NAME" names assets/policies/NAME
# The file a policy directory is named by (a run's, a shipped policy's, an ensemble's).
POLICY_FILES = ("model.zip", "best_model.zip", "ensemble.yaml")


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
        return self.path.parent.name if self.path.name in POLICY_FILES else self.path.stem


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
    from continuum_mj.ensemble import is_ensemble

    return sorted(p.name for p in (assets_dir() / "policies").iterdir()
                  if (p / "model.zip").is_file() or is_ensemble(p))


def policy_location(model_or_run: str | Path) -> Path:
    """The path a policy name stands for: 'shipped' and 'shipped:NAME' resolved, others as given."""
    text = str(model_or_run)
    if text == "shipped" or text.startswith("shipped:"):
        name = text.partition(":")[2] or SHIPPED_POLICY
        if name not in shipped_names():
            raise FileNotFoundError(f"no shipped policy {name!r}; shipped: {shipped_names()}")
        return shipped_policy_dir(name)
    return Path(model_or_run)


def resolve_model_path(model_or_run: str | Path) -> tuple[Path, Path | None]:
    """(model file, config file or None) of one trained policy: a run directory, a model .zip,
    'shipped' or 'shipped:NAME'.  An ensemble has several: a ValueError naming its members."""
    from continuum_mj.ensemble import is_ensemble

    path = policy_location(model_or_run)
    if is_ensemble(path):
        raise ValueError(f"{path} is an ensemble of several policies, not one model (one of them: "
                         f"{path / 'members' / '0'})")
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

    An ensemble directory (`continuum_mj.ensemble`) loads as an `Ensemble` of its members.
    """
    from continuum_mj.ensemble import is_ensemble, load_ensemble

    if is_ensemble(policy_location(model_or_run)):
        return load_ensemble(policy_location(model_or_run), trust_pickle=trust_pickle)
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


RUN_RECORDS = ("config.yaml", "command.txt", "evaluations.csv")  # what travels with a copied policy


def copy_policy(model_or_run: str | Path, target: str | Path) -> Path:
    """Copy one trained policy into the directory ``target`` in a shipped policy's layout: its
    model file (a run's best_model.zip, chosen on validation episodes) as ``model.zip``, with
    the run's `RUN_RECORDS`.  Returns ``target``."""
    model, config = resolve_model_path(model_or_run)
    if config is None:
        raise ValueError(f"{model_or_run} has no config.yaml beside it: not a run directory")
    target = Path(target)
    target.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(model, target / "model.zip")
    for name in RUN_RECORDS:
        if (config.parent / name).is_file():
            shutil.copyfile(config.parent / name, target / name)
    return target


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
