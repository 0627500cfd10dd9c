"""Several trained policies acting as one: the mean of their actions.

    continuum-mj ensemble RUN RUN [RUN ...] --out DIR

Policies trained from different seeds make errors of their own (the sixth round's diagnosis,
``scripts/student_vs_teacher.py --ensemble``): averaging their actions cancels part of them.
An ensemble is a policy like any other: every command that takes a policy takes its
directory (``load_policy`` returns an `Ensemble` as the model), the methods table counts its
training cost, and ``scripts/ship_policy.py DIR NAME`` ships it.

The rule: each member's deterministic action (an SB3 ``predict``: PPO's mean clipped to the
action box, DDPG's, TD3's and SAC's squashed), averaged over the members.  A recurrent
member keeps its own memory (the state ``predict`` returns is one entry per member).

The directory is self-contained: each member's model and config are copied into
``members/<i>/`` (a shipped policy's layout, loadable on its own), and ``ensemble.yaml``
lists them with each one's source run, the SHA-256 of its model file and its training cost
(`continuum_mj.methods.training_cost`, recorded when the ensemble is made, so a moved or
shipped ensemble keeps it).  The members must share the task and the observation and
reward modes (``env_kwargs``): they see the same observation.  The directory appears whole
or not at all (staged beside it, then renamed; a killed writer's staging directory is swept
by the next write there, `continuum_mj.io.remove_stale_temporaries`), and an existing one is
never overwritten.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import yaml

from continuum_mj.io import current_umask, remove_stale_temporaries

ENSEMBLE_FILE = "ensemble.yaml"
RULE = "mean_action"


def is_ensemble(path: str | Path) -> bool:
    return (Path(path) / ENSEMBLE_FILE).is_file()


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


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _rounded(cost: dict[str, Any]) -> dict[str, Any]:
    return {**cost, "wall_s": round(float(cost["wall_s"]), 1)}


def make_ensemble(runs: Sequence[str | Path], out: str | Path) -> Path:
    """Write the ensemble of ``runs`` (run directories, model files, ``shipped:NAME``) to the
    new directory ``out``; returns its ``ensemble.yaml``.  One ValueError line for fewer than
    two members, an ensemble as a member, members that do not fit together, or an existing
    ``out``, a policy listed twice."""
    from continuum_mj.methods import training_cost
    from continuum_mj.policies import copy_policy, load_policy

    out = Path(out)
    if len(runs) < 2:
        raise ValueError(f"an ensemble takes at least two policies, got {len(runs)}")
    if out.exists():
        raise ValueError(f"{out} exists; an ensemble is written to a new directory")
    loaded = [load_policy(run) for run in runs]  # every member loads before anything is written
    files = [policy.path.resolve() for policy in loaded]
    for run, policy, file in zip(runs, loaded, files):
        if files.count(file) > 1:
            raise ValueError(f"the members list {run} ({file.name}) twice")
        if isinstance(policy.model, Ensemble):
            raise ValueError(f"{run} is an ensemble itself; give its members instead")
        if policy.env_kwargs != loaded[0].env_kwargs:
            raise ValueError(f"{run} was trained with env_kwargs {policy.env_kwargs}, {runs[0]} with "
                             f"{loaded[0].env_kwargs}: an ensemble's members must see the same observation")
        if policy.model.action_space != loaded[0].model.action_space:
            raise ValueError(f"{run} acts in {policy.model.action_space}, {runs[0]} in {loaded[0].model.action_space}")
    out.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(out.parent)  # a killed writer's staging directory
    staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-{os.getpid()}-", dir=out.parent))
    try:
        members = []
        for index, (run, policy) in enumerate(zip(runs, loaded)):
            target = copy_policy(run, staging / "members" / str(index))
            members.append({"path": f"members/{index}", "source": str(run),
                            "model_sha256": _sha256(target / "model.zip"), "training_cost": _rounded(training_cost(run))})
        (staging / ENSEMBLE_FILE).write_text(yaml.safe_dump({"rule": RULE, "members": members}, sort_keys=False))
        os.chmod(staging, 0o777 & ~current_umask())  # mkdtemp's is private
        os.rename(staging, out)  # refuses to replace a directory made meanwhile
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return out / ENSEMBLE_FILE


def read_ensemble(path: str | Path) -> dict[str, Any]:
    """``ensemble.yaml`` of the directory ``path``, checked: the rule, and each member there
    with the model file it was made with.  One ValueError line otherwise."""
    folder = Path(path)
    try:
        spec = yaml.safe_load((folder / ENSEMBLE_FILE).read_text())
    except yaml.YAMLError as error:
        raise ValueError(f"{folder / ENSEMBLE_FILE} is not valid YAML ({str(error).splitlines()[0]})") from None
    if not isinstance(spec, dict) or spec.get("rule") != RULE or not isinstance(spec.get("members"), list) \
            or len(spec["members"]) < 2:
        raise ValueError(f"{folder / ENSEMBLE_FILE} is not a continuum_mj ensemble (rule {RULE!r}, two members or more)")
    for member in spec["members"]:
        model = folder / str(member.get("path")) / "model.zip"
        if not model.is_file():
            raise ValueError(f"ensemble {folder}: member {member.get('path')!r} has no model.zip")
        if _sha256(model) != member.get("model_sha256"):
            raise ValueError(f"ensemble {folder}: {model} is not the model the ensemble was made with (SHA-256 differs)")
    return spec


def load_ensemble(path: str | Path, trust_pickle: bool = False):
    """The `LoadedPolicy` of an ensemble directory: an `Ensemble` of its members, its config
    the members' task and observation (``env_kwargs``) and their configs."""
    from continuum_mj.policies import LoadedPolicy, load_policy

    folder = Path(path)
    spec = read_ensemble(folder)
    members = [load_policy(folder / member["path"], trust_pickle=trust_pickle) for member in spec["members"]]
    first = members[0].config
    config = {"algo": "ensemble", "env_id": first.get("env_id", "ContinuumReach-v0"),
              "hyperparams": {"env_kwargs": first.get("hyperparams", {}).get("env_kwargs", {})},
              "members": [member.config for member in members]}
    return LoadedPolicy(Ensemble([member.model for member in members]), folder / ENSEMBLE_FILE, config)


def ensemble_cost(path: str | Path, cores: int = 2) -> dict[str, Any]:
    """The training cost of an ensemble, from its members' recorded costs: env steps summed;
    wall time the members' measured wall times scheduled one member per core on ``cores``
    cores (longest first onto the least loaded core: for two members on two cores, the longer
    one), as the members were trained side by side; ``member_wall_s`` each member's own."""
    members = read_ensemble(path)["members"]
    costs = [member["training_cost"] for member in members]
    loads = [0.0] * cores
    for wall in sorted((cost["wall_s"] for cost in costs), reverse=True):
        loads[loads.index(min(loads))] += wall
    steps = {backend: sum(cost["steps"].get(backend, 0) for cost in costs) for backend in ("kinematic", "mujoco")}
    cost = {"wall_s": max(loads), "steps": steps, "member_wall_s": [cost["wall_s"] for cost in costs],
            "chain": [run for cost in costs for run in cost["chain"]], "cores": cores}
    missing = [member["missing"] for member in costs if "missing" in member]
    return {**cost, "missing": missing} if missing else cost
