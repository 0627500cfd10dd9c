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
(`continuum_mj.policies.files.training_cost`, recorded when the ensemble is made, so a moved or
shipped ensemble keeps it).  The members must share the task and the observation and
reward modes (``env_kwargs``): they see the same observation.  The directory appears whole
or not at all (staged beside it, then renamed; a killed writer's staging directory is swept
by the next write there, `continuum_mj.io.remove_stale_temporaries`), and an existing one is
never overwritten.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path
from typing import Any, Sequence

import yaml

from continuum_mj.io import current_umask, remove_stale_temporaries
from continuum_mj.policies.files import (
    ENSEMBLE_FILE,
    RULE,
    _sha256,
    copy_policy,
    training_cost,
)
from continuum_mj.policies.loading import Ensemble, load_policy


def _rounded(cost: dict[str, Any]) -> dict[str, Any]:
    return {**cost, "wall_s": round(float(cost["wall_s"]), 1)}


def make_ensemble(runs: Sequence[str | Path], out: str | Path) -> Path:
    """Write the ensemble of ``runs`` (run directories, model files, ``shipped:NAME``) to the
    new directory ``out``; returns its ``ensemble.yaml``.  One ValueError line for fewer than
    two members, an ensemble as a member, members that do not fit together, or an existing
    ``out``, a policy listed twice."""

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


