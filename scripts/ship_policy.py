"""Copy a finished run's policy into assets/policies/NAME (a shipped pretrained policy).

    python scripts/ship_policy.py RUN_DIR [NAME]     (NAME defaults to ddpg_fast, what "shipped" loads)

Copies the run's best_model.zip (chosen on validation episodes) as model.zip, with its
config.yaml, command.txt and evaluations.csv, so `continuum-mj evaluate shipped` (or
`shipped:NAME`) works right after installation.
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

from continuum_mj.policies import load_policy, resolve_model_path, shipped_policy_dir


def main() -> None:
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    run = Path(sys.argv[1])
    name = sys.argv[2] if len(sys.argv) == 3 else shipped_policy_dir().name
    model, config = resolve_model_path(run)
    if config is None:
        sys.exit(f"{run} has no config.yaml: not a run directory")
    target = Path(__file__).resolve().parents[1] / "assets" / "policies" / name
    target.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(model, target / "model.zip")
    for name in ("config.yaml", "command.txt", "evaluations.csv"):
        if (run / name).is_file():
            shutil.copyfile(run / name, target / name)
    load_policy(target)  # it must load
    print(f"shipped {model} -> {target}")


if __name__ == "__main__":
    main()
