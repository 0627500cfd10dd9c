"""Where a command's results go, and whose results a folder holds.

Every command that writes a policy's results (``evaluate``, ``gap``, ``sweep``, ``render``,
``figures``) writes them into one folder: ``--out``, or by default `default_out`: the run
directory's ``evaluation/``, ``gap/``, ... for a trained run, ``results/NAME/...`` for a
shipped policy or a bare model file (so two shipped policies never share a folder).

A folder records the policies whose results it holds in `OWNER_FILE`.  Results of other
policies are refused with one line before anything runs (`check_owner`) rather than
replacing the earlier ones: the same ``--out`` keeps one policy's (or one set of seeds')
results, on as many rungs as you like.  A folder written before this record existed has
none and is taken as it is.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any, Sequence

from continuum_mj.io import atomic_write_json
from continuum_mj.policies.files import POLICY_FILES, read_run_config
from continuum_mj.tasks import task_name

OWNER_FILE = "policies.json"


@dataclasses.dataclass(frozen=True)
class RunFiles:
    """The results' source when there is no policy to load yet: a run still training, named by
    its directory (``path``: the model file it will have)."""

    name: str
    path: Path

    @classmethod
    def of(cls, run_dir: str | Path) -> "RunFiles":
        run_dir = Path(run_dir)
        return cls(run_dir.resolve().name, run_dir / "model.zip")

    @property
    def env_kwargs(self) -> dict[str, Any]:
        """The run's task, from its config.yaml (reach when it has none yet)."""

        config = self.path.parent / "config.yaml"
        env_id = read_run_config(config).get("env_id", "ContinuumReach-v0") if config.is_file() else "reach"
        return {"task": task_name(env_id)}


def policy_record(policy) -> dict[str, str]:
    """A loaded policy (or `RunFiles`) as the owner file names it: its name and its model file's
    full path."""
    return {"name": policy.name, "model": str(Path(policy.path).resolve())}


def default_out(policy, what: str) -> Path:
    """``what`` (evaluation, gap, videos, ...) beside a trained run's model, else under
    ``results/NAME/`` (a shipped policy, a model file that is not a run's)."""

    path = Path(policy.path)
    in_run = path.name in POLICY_FILES and "assets" not in path.parts
    return path.parent / what if in_run else Path("results") / policy.name / what


def check_owner(out: str | Path, policies: Sequence[Any], option: str = "--out") -> None:
    """A one-line ValueError when ``out`` holds the results of other policies than ``policies``."""
    index = Path(out) / OWNER_FILE
    if not index.is_file():
        return
    try:
        held = json.loads(index.read_text())["policies"]
        held_models = sorted(p["model"] for p in held)
    except (ValueError, KeyError, TypeError):
        raise ValueError(f"{index} is not a continuum_mj owner file; choose another {option}") from None
    if held_models != sorted(policy_record(p)["model"] for p in policies):
        names = ", ".join(p["name"] for p in held)
        raise ValueError(f"{option} {out} holds the results of {names}; results of "
                         f"{', '.join(p.name for p in policies)} would replace them: choose another {option}")


def record_owner(out: str | Path, policies: Sequence[Any], command: str) -> Path:
    """Write ``out``'s owner file (after the results: it names what the folder holds)."""
    return atomic_write_json(Path(out) / OWNER_FILE, {"policies": [policy_record(p) for p in policies],
                                                      "command": command})
