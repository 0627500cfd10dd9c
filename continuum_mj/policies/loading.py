"""Loading a trained policy, without running any code from its files: one SB3 model, or an
ensemble of several (`Ensemble`: the mean of their actions; made by `continuum_mj.policies.ensemble`).
"""

from __future__ import annotations

import copy
import dataclasses
import json
import zipfile
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from stable_baselines3.common.save_util import load_from_zip_file

from continuum_mj.learning.algorithms import ALGO_CLASSES, ALGOS, OFF_POLICY, make_model
from continuum_mj.learning.config import TrainConfig
from continuum_mj.learning.sb3_vec import Sb3VecEnv
from continuum_mj.policies.files import (
    ENSEMBLE_FILE,
    POLICY_FILES,
    is_ensemble,
    policy_location,
    read_ensemble,
    read_run_config,
    resolve_model_path,
)
from continuum_mj.tasks import task_name


@dataclasses.dataclass
class LoadedPolicy:
    model: Any                  # an SB3 algorithm (has .predict)
    path: Path                  # the model file
    config: dict[str, Any]      # the run's resolved TrainConfig as a dict ({} when unknown)

    @property
    def env_kwargs(self) -> dict[str, Any]:
        """The task and the observation/reward modes the policy was trained with (backend excluded)."""

        kwargs = dict(self.config.get("hyperparams", {}).get("env_kwargs", {}))
        return {"task": task_name(self.config.get("env_id", "ContinuumReach-v0")), **kwargs}

    @property
    def name(self) -> str:
        return self.path.parent.name if self.path.name in POLICY_FILES else self.path.stem

    def on_robot(self, robot: str | None) -> "LoadedPolicy":
        """This policy run on another robot (``--robot``: a description's name or path; None: its own)."""
        if robot is None:
            return self
        config = copy.deepcopy(self.config)
        hyper = config.setdefault("hyperparams", {})
        hyper["env_kwargs"] = {**dict(hyper.get("env_kwargs") or {}), "robot": robot}
        return dataclasses.replace(self, config=config)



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

    An ensemble directory (`continuum_mj.policies.ensemble`) loads as an `Ensemble` of its members.
    """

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



def _load_weights_only(model_path: Path, config: dict[str, Any]):
    """Build the algorithm from the config (one env, a one-transition buffer), then load the weights."""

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
    algos = [config["algo"]] if config.get("algo") in ALGO_CLASSES else list(ALGO_CLASSES)
    errors = []
    for algo in algos:
        try:
            return ALGO_CLASSES[algo].load(model_path, device="cpu")
        except Exception as error:  # SB3 raises many kinds for a file of another algorithm
            errors.append(f"{algo}: {error}")
    raise ValueError(f"could not load {model_path} as a policy ({'; '.join(errors)})")


class Ensemble:
    """The members' deterministic actions averaged (see the module docstring); SB3's
    ``predict`` signature, so evaluation, videos and DAgger call it as any policy."""

    def __init__(self, members: Sequence[Any]):
        self.members = list(members)
        self.observation_space = self.members[0].observation_space
        self.action_space = self.members[0].action_space

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        states = state if state is not None else (None,) * len(self.members)
        actions, new_states = [], []
        for member, member_state in zip(self.members, states):
            action, member_state = member.predict(observation, state=member_state, episode_start=episode_start,
                                                  deterministic=deterministic)
            actions.append(action)
            new_states.append(member_state)
        mean = np.mean(actions, axis=0).astype(np.asarray(actions[0]).dtype)
        return mean, (None if all(s is None for s in new_states) else tuple(new_states))



def load_ensemble(path: str | Path, trust_pickle: bool = False):
    """The `LoadedPolicy` of an ensemble directory: an `Ensemble` of its members, its config
    the members' task and observation (``env_kwargs``) and their configs."""

    folder = Path(path)
    spec = read_ensemble(folder)
    members = [load_policy(folder / member["path"], trust_pickle=trust_pickle) for member in spec["members"]]
    first = members[0].config
    config = {"algo": "ensemble", "env_id": first.get("env_id", "ContinuumReach-v0"),
              "hyperparams": {"env_kwargs": first.get("hyperparams", {}).get("env_kwargs", {})},
              "members": [member.config for member in members]}
    return LoadedPolicy(Ensemble([member.model for member in members]), folder / ENSEMBLE_FILE, config)
