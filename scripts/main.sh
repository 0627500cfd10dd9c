#!/usr/bin/env bash
# The main job with sensible defaults: set up, then `continuum-mj main`
# (train on the kinematic model -> evaluate on MuJoCo -> gap report -> video).
# Arguments pass through, e.g. `bash scripts/main.sh --out results/my-run --steps 100000`.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup_env.sh"
cd "$ROOT"
exec continuum-mj main "$@"
