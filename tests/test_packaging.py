"""The package as a user installs it: a wheel built from this checkout, installed outside it.

The wheel builds without a warning (every data file declared, the licence an SPDX string) and,
installed into a folder of its own and imported from anywhere but the checkout, runs
``continuum-mj info``, loads a shipped policy and builds both models of the robot.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

USE = """
import sys, pathlib
import numpy as np, gymnasium as gym
import continuum_mj
from continuum_mj.policies.loading import load_policy
from continuum_mj.policies.files import shipped_names
home = pathlib.Path(continuum_mj.__file__).resolve()
assert str(home).startswith(sys.argv[1]), home  # the installed copy, not the checkout
policy = load_policy("shipped:ppo_fast")
for backend in ("kinematic", "mujoco"):
    env = gym.make("ContinuumReach-v0", backend=backend)
    obs, _ = env.reset(seed=0)
    action, _ = policy.model.predict(obs, deterministic=True)
    env.step(action)
real = gym.make("ContinuumReach3D-v0", robot="ftdcr_v4", backend="mujoco")  # its descriptions, calibrated too
obs, _ = real.reset(seed=0)
real.step(load_policy("shipped:ppo_reach3d_ftdcr_v4").model.predict(obs, deterministic=True)[0])
assert real.unwrapped.rung.name == "calibrated"
print("ok", len(shipped_names()), home.parent)
"""


@pytest.mark.slow
def test_a_wheel_builds_without_warnings_and_works_installed_outside_the_checkout(tmp_path):
    built = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--disable-pip-version-check",
                            "-w", str(tmp_path / "dist"), str(ROOT)], capture_output=True, text=True)
    assert built.returncode == 0, built.stderr[-2000:]
    warnings = [line for line in (built.stdout + built.stderr).splitlines()
                if "warning" in line.lower() and "Location" not in line]  # (pip's notes on this machine's indexes)
    assert not warnings, "\n".join(warnings[:5])
    (wheel,) = (tmp_path / "dist").glob("continuum_mj-*.whl")
    target = tmp_path / "site"
    installed = subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "--disable-pip-version-check",
                                "--target", str(target), str(wheel)], capture_output=True, text=True)
    assert installed.returncode == 0, installed.stderr[-2000:]
    away = tmp_path / "elsewhere"
    away.mkdir()
    env = {**os.environ, "PYTHONPATH": str(target)}
    info = subprocess.run([sys.executable, str(target / "bin" / "continuum-mj"), "info"], cwd=away, env=env,
                          capture_output=True, text=True)
    assert info.returncode == 0 and "ContinuumReach-v0" in info.stdout, info.stderr
    used = subprocess.run([sys.executable, "-c", USE, str(target)], cwd=away, env=env, capture_output=True, text=True)
    shipped = len([p for p in (ROOT / "assets" / "policies").iterdir() if p.is_dir()])  # every one in the wheel
    assert used.returncode == 0 and used.stdout.startswith(f"ok {shipped} "), used.stderr[-2000:]
