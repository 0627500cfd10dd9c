"""Loading a trained policy from a run directory or a model file."""

from __future__ import annotations

import dataclasses
import zipfile
from pathlib import Path
from typing import Any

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
        """Observation/reward mode the policy was trained with (backend excluded)."""
        return dict(self.config.get("hyperparams", {}).get("env_kwargs", {}))

    @property
    def name(self) -> str:
        return self.path.parent.name if self.path.name in ("model.zip", "best_model.zip") else self.path.stem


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


def load_policy(model_or_run: str | Path) -> LoadedPolicy:
    from continuum_mj.training import ALGO_CLASSES

    model_path, config_path = resolve_model_path(model_or_run)
    config = yaml.safe_load(config_path.read_text()) if config_path else {}
    if not zipfile.is_zipfile(model_path):
        raise ValueError(f"{model_path} is not a stable-baselines3 model file (corrupt or not a .zip)")
    algos = [config["algo"]] if config.get("algo") in ALGO_CLASSES else list(ALGO_CLASSES)
    errors = []
    for algo in algos:
        try:
            model = ALGO_CLASSES[algo].load(model_path, device="cpu")
            return LoadedPolicy(model, model_path, config)
        except Exception as error:  # SB3 raises many kinds for a file of another algorithm
            errors.append(f"{algo}: {error}")
    raise ValueError(f"could not load {model_path} as a policy ({'; '.join(errors)})")
