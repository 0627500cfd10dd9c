"""Trained policies as files: where a name points (a run directory, a model file, ``shipped``,
``shipped:NAME``), a run's records and training cost, an ensemble's ``ensemble.yaml``.
Nothing here builds a model (`continuum_mj.policies.loading` does)."""

from __future__ import annotations

import csv
import hashlib
import shutil
from pathlib import Path
from typing import Any

import yaml

from continuum_mj.assets_io import assets_dir

SHIPPED_POLICY = "ddpg_fast"  # what "shipped" names; "shipped:NAME" names assets/policies/NAME
# The file a policy directory is named by (a run's, a shipped policy's, an ensemble's).
POLICY_FILES = ("model.zip", "best_model.zip", "ensemble.yaml")


def shipped_policy_dir(name: str = SHIPPED_POLICY) -> Path:
    return assets_dir() / "policies" / name


def shipped_names() -> list[str]:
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


ENSEMBLE_FILE = "ensemble.yaml"



RULE = "mean_action"



def is_ensemble(path: str | Path) -> bool:
    return (Path(path) / ENSEMBLE_FILE).is_file()



def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()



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


def training_cost(run: str | Path) -> dict[str, Any]:
    """Wall time (s, from the run's evaluations.csv) and env steps per backend of a run, with
    those of the run it was fine-tuned from (``init``), and so on back.  An ensemble's, from its
    members' (`continuum_mj.policies.ensemble.ensemble_cost`: steps summed, members one per core)."""

    if is_ensemble(policy_location(run)):
        return ensemble_cost(policy_location(run))
    cost: dict[str, Any] = {"wall_s": 0.0, "steps": {"kinematic": 0, "mujoco": 0}, "chain": []}
    seen = set()
    while run is not None:
        try:
            _, config_path = resolve_model_path(run)
        except FileNotFoundError:  # the run it started from is not on this machine
            cost["missing"] = str(run)
            break
        if config_path is None or config_path in seen:
            break
        seen.add(config_path)
        config = read_run_config(config_path)
        evaluations = config_path.parent / "evaluations.csv"
        if evaluations.is_file():
            rows = list(csv.DictReader(evaluations.read_text().splitlines()))
            cost["wall_s"] += float(rows[-1]["wall_time_s"]) if rows else 0.0
        cost["steps"][config.get("backend", "kinematic")] += int(config.get("total_timesteps") or 0)
        cost["chain"].append(str(run))
        run = config.get("init")
    return cost
