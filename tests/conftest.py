import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
import pytest

import continuum_mj  # noqa: F401  (registers the env ids)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


class _Payload:
    """Unpickling this runs a shell command that leaves a marker file."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


class Crafted:
    """Hostile files for the safe-loading tests: anything that unpickles one touches ``marker``."""

    def __init__(self, marker):
        self.marker = marker

    def pickle(self, key=None) -> bytes:
        """A pickle whose loading runs the payload (inside a dict under ``key``, if given)."""
        import pickle

        payload = _Payload(self.marker)
        return pickle.dumps(payload if key is None else {key: payload})

    @staticmethod
    def copy_zip(source, target, replace):
        """``source`` zip copied to ``target`` with the members in ``replace`` swapped."""
        import zipfile

        with zipfile.ZipFile(source) as src, zipfile.ZipFile(target, "w") as dst:
            for name in src.namelist():
                dst.writestr(name, replace.get(name, src.read(name)))


@pytest.fixture
def crafted(tmp_path):
    return Crafted(tmp_path / "pwned")


# -- shared helpers ------------------------------------------------------------------------
# Tiny training configurations: seconds of training, enough to exercise every code path.
TINY = {"n_envs": 4, "learning_starts": 100, "net_arch": [32, 32], "buffer_size": 5000, "batch_size": 32,
        "gradient_steps": 1}  # the off-policy algorithms (DDPG, TD3, SAC)
PPO_TINY = {"n_envs": 2, "n_steps": 32, "batch_size": 32, "n_epochs": 1, "net_arch": [8]}


def tiny_config(steps=600, algo="ddpg", overrides=None, preset="fast", **fields):
    """A `TrainConfig` of ``algo``'s ``preset`` with ``overrides`` (default: `TINY`, or `PPO_TINY`
    for PPO and PPO-LSTM) for ``steps`` steps; ``fields`` (seed, backend, ...) as `TrainConfig`'s,
    validating every 300 steps on 4 episodes and checkpointing every 200 unless given."""
    from continuum_mj.learning.config import TrainConfig

    if overrides is None:
        overrides = PPO_TINY if algo.startswith("ppo") else TINY
    fields = {"seed": 0, "eval_freq": 300, "eval_episodes": 4, "checkpoint_freq": 200, **fields}
    return TrainConfig.resolve(algo, preset, dict(overrides), total_timesteps=steps, **fields)


def run_cli(args, env=None, cwd=None):
    """``continuum-mj ARGS`` in a new interpreter (``env`` added to the environment): for what
    must see a fresh process (the environment, a kill, Ray)."""
    import subprocess
    import sys

    return subprocess.run([sys.executable, "-m", "continuum_mj.cli", *map(str, args)], capture_output=True, text=True,
                          env={**os.environ, **(env or {})}, cwd=cwd)


def run_cli_here(args, capsys):
    """The command run in this process (``cli.main``, as the console script runs it): the same
    exit status and stderr as `run_cli` without paying for a new interpreter's imports."""
    import subprocess

    from continuum_mj import cli

    capsys.readouterr()
    try:
        code = cli.main([str(a) for a in args])
    except SystemExit as stop:  # argparse's errors
        code = stop.code
    captured = capsys.readouterr()
    return subprocess.CompletedProcess(args, code, captured.out, captured.err)


def cli_ok(*args, cwd=None, env=None) -> str:
    """``continuum-mj ARGS`` in a new interpreter, which must succeed; its stdout."""
    out = run_cli(args, env=env, cwd=cwd)
    assert out.returncode == 0, out.stderr[-3000:]
    return out.stdout
