"""Copy a finished run's policy (or an ensemble) into assets/policies/NAME (a shipped pretrained policy).

    python scripts/ship_policy.py RUN_DIR [NAME]     (NAME defaults to ddpg_fast, what "shipped" loads)
    python scripts/ship_policy.py ENSEMBLE_DIR NAME  (an ensemble: its ensemble.yaml and its members)

Copies the run's best_model.zip (chosen on validation episodes) as model.zip, with its
config.yaml, command.txt and evaluations.csv (`continuum_mj.policies.copy_policy`), so
`continuum-mj evaluate shipped` (or `shipped:NAME`) works right after installation.
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

from continuum_mj.policies.files import (
    ENSEMBLE_FILE,
    copy_policy,
    is_ensemble,
    read_ensemble,
    shipped_policy_dir,
)
from continuum_mj.policies.loading import load_policy


def main() -> None:
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    run = Path(sys.argv[1])
    name = sys.argv[2] if len(sys.argv) == 3 else shipped_policy_dir().name
    target = Path(__file__).resolve().parents[1] / "assets" / "policies" / name
    try:
        if is_ensemble(run):  # its ensemble.yaml and the members it lists, nothing a command wrote beside them
            members = read_ensemble(run)["members"]  # checked: each member the file it was made with
            shutil.rmtree(target, ignore_errors=True)
            for member in members:
                copy_policy(run / member["path"], target / member["path"])
            shutil.copyfile(run / ENSEMBLE_FILE, target / ENSEMBLE_FILE)
        else:
            copy_policy(run, target)
        load_policy(target)  # it must load
    except (ValueError, FileNotFoundError) as error:
        sys.exit(f"ship_policy: {error}")
    print(f"shipped {run} -> {target}")


if __name__ == "__main__":
    main()
