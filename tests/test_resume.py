"""Resume and kill safety (issue 14): a resumed run equals the uninterrupted one, and a
command killed with SIGKILL at any moment leaves every output absent or complete."""

import csv
import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import torch
from conftest import TINY, tiny_config
from stable_baselines3.common.callbacks import BaseCallback

from continuum_mj.learning.training import latest_checkpoint, train
from continuum_mj.policies.loading import load_policy


class StopAt(BaseCallback):
    """An interruption at ``steps`` (in the middle of a rollout, between checkpoints)."""

    def __init__(self, steps):
        super().__init__()
        self.steps = steps

    def _on_step(self):
        if self.num_timesteps >= self.steps:
            raise KeyboardInterrupt
        return True


def _config(algo, preset, overrides, steps=600):
    return tiny_config(steps, algo, overrides, preset, seed=3)


def _weights(run):
    model = load_policy(run).model
    return {k: v.detach().numpy().copy() for k, v in model.policy.state_dict().items()}


def _log(path, drop=("t", "wall_time_s")):
    """A log's rows without the wall-clock columns."""
    lines = path.read_text().splitlines()
    rows = list(csv.DictReader(lines[1:] if lines[0].startswith("#") else lines))
    return [{k: v for k, v in row.items() if k not in drop} for row in rows]


def _same_run(a, b):
    wa, wb = _weights(a), _weights(b)
    assert wa.keys() == wb.keys()
    for key in wa:
        np.testing.assert_array_equal(wa[key], wb[key], err_msg=key)
    assert _log(a / "monitor.csv") == _log(b / "monitor.csv")
    assert _log(a / "evaluations.csv") == _log(b / "evaluations.csv")
    best_a = load_policy(a / "best_model.zip", trust_pickle=True).model.policy.state_dict()
    best_b = load_policy(b / "best_model.zip", trust_pickle=True).model.policy.state_dict()
    for key in best_a:
        assert torch.equal(best_a[key], best_b[key]), key


# Normal noise over 4 envs; the paper's Ornstein-Uhlenbeck noise (state between steps) on one
# env with a noisy, late sensor; SAC (torch's generator samples its actions); PPO (no replay
# buffer: its rollouts of 4 x 50 steps start exactly at the checkpoints' 200-step marks), and
# with an LSTM policy.
CASES = {
    "ddpg-fast": ("ddpg", "fast", TINY),
    "ddpg-paper-sensing": ("ddpg", "paper", {**TINY, "n_envs": 1, "learning_starts": 50, "net_arch": [16, 16],
                                             "env_kwargs": {"sensing": {"tip_noise": 1.0, "latency": 2}}}),
    "sac-fast": ("sac", "fast", TINY),
    "ppo-fast": ("ppo", "fast", {"n_envs": 4, "n_steps": 50, "batch_size": 50, "n_epochs": 2, "net_arch": [32, 32]}),
    # RecurrentPPO: its LSTM's memory of the 200-step episodes goes across the checkpoints.
    "ppo_lstm-fast": ("ppo_lstm", "fast", {"n_envs": 4, "n_steps": 50, "batch_size": 50, "n_epochs": 2,
                                           "net_arch": [16], "lstm_hidden_size": 8}),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_resumed_run_equals_the_uninterrupted_one(tmp_path, case):
    algo, preset, overrides = CASES[case]
    whole = train(_config(algo, preset, overrides), tmp_path / "whole", progress=False)
    with pytest.raises(KeyboardInterrupt):
        train(_config(algo, preset, overrides), tmp_path / "cut", progress=False, callbacks=[StopAt(520)])
    (cut,) = (tmp_path / "cut").iterdir()
    assert not (cut / "model.zip").exists() and latest_checkpoint(cut).name == "model_400.zip"
    train(None, resume=cut, progress=False)
    _same_run(whole, cut)
    assert len((cut / "command.txt").read_text().strip().splitlines()) == 2  # the start and the resume


def test_resume_needs_a_run_directory(tmp_path):
    with pytest.raises(FileNotFoundError, match="config.yaml"):
        train(None, resume=tmp_path, progress=False)


@pytest.mark.parametrize("backend,rung,randomize", [
    ("kinematic", None, None), ("mujoco", "realistic", None),
    ("kinematic", None, {"backlash": [0.0, 4.0], "actuator_lag": [0.0, 0.15], "latency": [0, 2]})])
def test_an_env_state_continues_bit_for_bit_in_a_fresh_env(backend, rung, randomize):
    """The checkpointed env state: a fresh env set to it steps exactly as the original goes on
    (robots, goals, episode clocks and autoresets, goal generators, sensor noise and latency)."""
    from continuum_mj.io import _from_plain, _to_plain
    from continuum_mj.learning.sb3_vec import Sb3VecEnv

    kwargs = dict(backend=backend, rung=rung, max_episode_steps=7, randomize=randomize,
                  sensing={"tip_noise": 0.5, "latency": 1})
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (40, 3, 3))
    original = Sb3VecEnv(3, **kwargs)
    original.seed(11)
    original.reset()
    for a in actions[:12]:
        original.step(a)
    state = _from_plain(json.loads(json.dumps(_to_plain(original.get_state()))))  # through the file format
    fresh = Sb3VecEnv(3, **kwargs)
    fresh.set_state(state)
    for a in actions[12:]:
        obs_a, rew_a, done_a, _ = original.step(a)
        obs_b, rew_b, done_b, _ = fresh.step(a)
        np.testing.assert_array_equal(obs_a, obs_b)
        np.testing.assert_array_equal(rew_a, rew_b)
        np.testing.assert_array_equal(done_a, done_b)
    original.close(), fresh.close()


# -- SIGKILL at random moments ----------------------------------------------------------------
CLI = [sys.executable, "-m", "continuum_mj.cli"]
TRAIN = ["train", "--seed", "3", "--steps", "6000", "--set", "n_envs=4", "--set", "learning_starts=100",
         "--set", "net_arch=[32,32]", "--set", "buffer_size=5000", "--set", "batch_size=32",
         "--set", "gradient_steps=1", "--eval-freq", "1000", "--eval-episodes", "4", "--checkpoint-freq", "400",
         "--no-progress"]


def _kill_after(args, delay):
    """Start the command, SIGKILL it after ``delay`` s (unless it finished); True if it was killed."""
    process = subprocess.Popen(CLI + args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        process.wait(timeout=delay)
        return False
    except subprocess.TimeoutExpired:
        process.send_signal(signal.SIGKILL)
        process.wait()
        return True


def _visible(folder):
    """The outputs (TensorBoard's event logs are its own)."""
    return sorted(p for p in folder.rglob("*") if p.is_file() and not p.name.startswith(".")
                  and "tfevents" not in p.name)


def _temporaries(folder):
    return sorted(p for p in folder.rglob(".*.tmp-*"))


def _check_file(path):
    """Complete and valid, by kind."""
    from continuum_mj.evaluation.protocol import EvaluationResult
    from continuum_mj.io import read_state

    if path.suffix == ".json":
        if path.parent.name == "checkpoints":
            read_state(path)
        else:
            json.loads(path.read_text())
    elif path.suffix == ".npz" and path.parent.name == "checkpoints":
        with np.load(path, allow_pickle=False) as data:
            [data[k] for k in data.files]
    elif path.suffix == ".npz":
        EvaluationResult.load(path)  # also checks it belongs to the JSON beside it
    elif path.suffix == ".csv":
        lines = path.read_text().splitlines()
        body = lines[1:] if lines and lines[0].startswith("#") else lines
        rows = list(csv.reader(body))
        assert rows and all(len(r) == len(rows[0]) for r in rows), path
    elif path.suffix == ".zip":
        import zipfile

        with zipfile.ZipFile(path) as archive:
            assert archive.testzip() is None
    elif path.suffix == ".png":
        from PIL import Image

        Image.open(path).verify()
    elif path.suffix == ".pdf":
        data = path.read_bytes()
        assert data.startswith(b"%PDF") and b"%%EOF" in data[-64:], path
    elif path.suffix == ".mp4":
        import imageio.v2 as imageio

        assert imageio.mimread(path, memtest=False), path
    elif path.suffix in (".md", ".yaml", ".txt"):
        path.read_text()
    else:
        raise AssertionError(f"unexpected output {path}")


@pytest.mark.slow
@pytest.mark.parametrize("command", ["evaluate", "gap", "render"])
def test_a_killed_command_leaves_its_outputs_absent_or_complete(tmp_path, command):
    out = tmp_path / "out"
    args = {"evaluate": ["evaluate", "shipped", "--backend", "mujoco", "--episodes", "100"],
            "gap": ["gap", "shipped", "--rungs", "default", "--episodes", "30"],
            "render": ["render", "shipped", "--episodes", "4", "--width", "160", "--height", "120",
                       "--frames-per-step", "1", "--no-progress"]}[command] + ["--out", str(out)]
    delays = np.random.default_rng(14).uniform(2.5, 7.0, 3)
    killed = 0
    for delay in delays:
        killed += _kill_after(args, float(delay))
        if out.exists():
            for path in _visible(out):
                _check_file(path)
            if command == "gap" and (out / "gap.json").exists():  # the index is written last
                assert (out / "gap.md").exists() and (out / "figures").is_dir()
    assert killed >= 2
    assert subprocess.run(CLI + args, capture_output=True).returncode == 0
    for path in _visible(out):
        _check_file(path)
    assert not _temporaries(out)  # the killed writers' temporaries are cleaned up


@pytest.mark.slow
def test_a_training_killed_again_and_again_resumes_to_the_uninterrupted_run(tmp_path):
    from continuum_mj.io import read_state

    began = time.perf_counter()
    assert subprocess.run(CLI + TRAIN + ["--out", str(tmp_path / "whole")], capture_output=True).returncode == 0
    took = time.perf_counter() - began  # the kills fall at shares of it: as busy a machine, as far in
    (whole,) = (tmp_path / "whole").iterdir()
    runs = tmp_path / "cut"
    kills, resumed_from = 0, []
    for delay in np.random.default_rng(3).uniform(0.45, 0.8, 3) * took:
        started = sorted(runs.iterdir()) if runs.exists() else []
        if started and latest_checkpoint(started[0]) is not None:
            resumed_from.append(int(latest_checkpoint(started[0]).stem.split("_")[1]))
        args = TRAIN + ["--out", str(runs)] + (["--resume", str(started[0])] if started else [])
        kills += _kill_after(args, float(delay))
        for run in (sorted(runs.iterdir()) if runs.exists() else []):
            for path in _visible(run):
                if path.name != "monitor.csv":  # an append log: a cut last line is repaired on resume
                    _check_file(path)
            for state in (run / "checkpoints").glob("state_*.json"):
                read_state(state)
    assert kills >= 2 and resumed_from  # killed mid-training, resumed from a checkpoint at least once
    (cut,) = runs.iterdir()  # killed before its directory existed, a run leaves none
    assert subprocess.run(CLI + TRAIN + ["--out", str(runs), "--resume", str(cut)],
                          capture_output=True).returncode == 0
    _same_run(whole, cut)
    for path in _visible(cut):
        _check_file(path)
    assert not _temporaries(cut / "checkpoints")


def test_resuming_runs_no_code_from_the_checkpoint_files(tmp_path, crafted):
    """A run folder from elsewhere: payloads in the model's pickled fields are never read (the
    resume goes on), a buffer or state holding objects is refused in one line, and round 1's
    pickled buffers are refused rather than unpickled."""
    import base64
    import shutil

    from continuum_mj.io import read_state, write_state

    with pytest.raises(KeyboardInterrupt):
        train(_config("ddpg", "fast", TINY), tmp_path / "runs", progress=False, callbacks=[StopAt(520)])
    (run,) = (tmp_path / "runs").iterdir()
    folder = run / "checkpoints"
    pristine = tmp_path / "pristine"
    shutil.copytree(run, pristine)

    model = folder / "model_400.zip"
    import zipfile

    data = json.loads(zipfile.ZipFile(model).read("data"))
    payload = base64.b64encode(crafted.pickle()).decode()
    for field in data.values():
        if isinstance(field, dict) and ":serialized:" in field:
            field[":serialized:"] = payload
    crafted.copy_zip(pristine / "checkpoints" / "model_400.zip", model, {"data": json.dumps(data)})
    train(None, resume=run, progress=False)
    assert (run / "model.zip").is_file() and not crafted.marker.exists()

    def refused(edit, message):
        shutil.rmtree(run)
        shutil.copytree(pristine, run)
        edit()
        with pytest.raises(ValueError, match=message) as error:
            train(None, resume=run, progress=False)
        assert "\n" not in str(error.value) and not crafted.marker.exists()

    def object_buffer():
        np.savez(folder / "buffer_400.npz", pos=np.int64(1), full=np.bool_(False),
                 observations=np.array([crafted], dtype=object))

    def object_state():
        state = read_state(folder / "state_400.json")
        write_state(folder / "state_400.json", state)
        text = (folder / "state_400.json").read_text().replace('"dtype": "<f4"', '"dtype": "|O"', 1)
        (folder / "state_400.json").write_text(text)

    def pickled_buffers():  # round 1's checkpoints
        for path in folder.iterdir():
            path.unlink()
        (folder / "buffer_400.pkl").write_bytes(crafted.pickle())
        shutil.copy(pristine / "checkpoints" / "model_400.zip", folder / "model_400.zip")

    refused(object_buffer, "not a replay buffer of this run")
    refused(object_state, "not a continuum_mj state file")
    refused(pickled_buffers, "cannot be resumed without running code")
