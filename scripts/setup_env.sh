#!/usr/bin/env bash
# Create (or reuse) the project's virtual environment in .venv and install the
# project into it.  Sourced by scripts/test.sh and scripts/main.sh; safe to re-run.
#   PYTHON=python3.12 bash scripts/test.sh   picks the interpreter (>= 3.11)
#   VENV=/path/to/venv                        puts the environment elsewhere
#   TORCH_SPEC='torch==2.13.0'                the torch wheel installed first (a CPU build)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PYTHON="${PYTHON:-python3}"
VENV="${VENV:-$ROOT/.venv}"
# The CPU build of torch goes in first: an unpinned torch would pull a multi-GB CUDA build.
TORCH_SPEC="${TORCH_SPEC:-torch==2.13.0}"

"$PYTHON" - <<'PY'
import sys
if sys.version_info < (3, 11):
    sys.exit(f"continuum_mj needs Python >= 3.11, found {sys.version.split()[0]}; set PYTHON=...")
PY

if [ ! -x "$VENV/bin/python" ]; then
    echo "[setup] creating virtual environment in $VENV"
    "$PYTHON" -m venv "$VENV"
    "$VENV/bin/python" -m pip install --quiet --upgrade pip
fi
PIP=("$VENV/bin/python" -m pip install --quiet --disable-pip-version-check)
if ! "$VENV/bin/python" -c "import torch" >/dev/null 2>&1; then
    echo "[setup] installing $TORCH_SPEC"
    "${PIP[@]}" "$TORCH_SPEC"
fi
echo "[setup] installing continuum_mj and its test tools"
"${PIP[@]}" -e "$ROOT[test]" 2> >(grep -v "^WARNING: Location" >&2)
export PATH="$VENV/bin:$PATH"
export MUJOCO_GL="${MUJOCO_GL:-egl}"
