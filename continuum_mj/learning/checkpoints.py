"""Training checkpoints: all a run needs to go on exactly as if it had never stopped.

A checkpoint at N steps is, in the run's ``checkpoints/`` folder:

* ``model_N.zip``: the SB3 model (weights and optimiser states);
* ``buffer_N.npz``: the replay buffer's filled rows, as plain arrays (off-policy algorithms;
  PPO's rollout buffer is empty when a checkpoint is taken);
* ``best_N.zip``: ``best_model.zip`` as it was then (a hard link, no copy), when there was one;
* ``state_N.json`` (`continuum_mj.io.write_state`): everything else the coming steps depend on:
  the random generators (Python's, numpy's global one, torch's, the action space's), the
  action noise's state, the training env's full state (robots, goals, episode clocks, goal
  generators, sensor), SB3's counters and its last observation, the episode statistics, the
  callbacks' clocks and best score, a recurrent policy's memory of the episodes in progress
  (``ppo_lstm``'s LSTM states), and how many rows ``monitor.csv`` and ``evaluations.csv`` had.

Written in that order, each file atomically: the state file, last, marks the checkpoint
complete.  It is taken at the start of a rollout, after the previous step's gradient
updates: the one point of SB3's loop where nothing is half done.  So a run resumed from a
checkpoint makes the same updates as the uninterrupted run, bit for bit (tested): same
weights, replay buffer, monitor rows and evaluations (only wall-clock columns differ).

Resuming unpickles nothing: the model is built from the run's ``config.yaml``, the weights
come through ``torch.load(..., weights_only=True)``, the buffer through
``numpy.load(..., allow_pickle=False)`` and the state from JSON, so a checkpoint folder
from someone else cannot run code (tested with crafted files).
"""

from __future__ import annotations

import os
import random
import shutil
from collections import deque
from pathlib import Path
from typing import Any

import numpy as np
import torch
from sb3_contrib.common.recurrent.type_aliases import RNNStates
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.noise import VectorizedActionNoise

from continuum_mj.io import atomic_output, atomic_write_text, read_state, write_state

FORMAT = 1
_BUFFER_ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")
KEEP = 2  # complete checkpoints kept; older ones are deleted


def steps_of(path: Path) -> int:
    return int(path.stem.split("_")[-1])


def _files(folder: Path, steps: int) -> dict[str, Path]:
    return {"model": folder / f"model_{steps}.zip", "buffer": folder / f"buffer_{steps}.npz",
            "best": folder / f"best_{steps}.zip", "state": folder / f"state_{steps}.json"}


def latest(run_dir: Path) -> Path | None:
    """The model file of the run's newest complete checkpoint, or None.

    One-line ValueError for a run whose checkpoints this version cannot resume safely
    (round 1's pickled buffers)."""
    folder = Path(run_dir) / "checkpoints"
    # The state file is written last, so its model (and buffer, if the algorithm has one) are complete.
    complete = sorted(steps for steps in map(steps_of, folder.glob("state_*.json"))
                      if _files(folder, steps)["model"].is_file())
    if complete:
        return _files(folder, complete[-1])["model"]
    if any(folder.glob("buffer_*.pkl")):
        raise ValueError(f"{run_dir} has checkpoints from an older continuum_mj (pickled replay buffers), "
                         "which cannot be resumed without running code from them; start a new run")
    return None


# -- what is saved ------------------------------------------------------------------------
def _noise_parts(noise) -> list:
    if noise is None:
        return []
    return list(noise.noises) if isinstance(noise, VectorizedActionNoise) else [noise]


def _generators() -> dict[str, Any]:
    version, internal, gauss = random.getstate()
    return {"python": [version, list(internal), gauss], "numpy": np.random.get_state(legacy=False),
            "torch": torch.get_rng_state().numpy()}


def _set_generators(state: dict[str, Any]) -> None:
    version, internal, gauss = state["python"]
    random.setstate((version, tuple(internal), gauss))
    np.random.set_state(state["numpy"])
    torch.set_rng_state(torch.from_numpy(np.asarray(state["torch"], dtype=np.uint8)))


def capture(model, callbacks: dict[str, Any], rows: dict[str, int]) -> dict[str, Any]:
    """The training state besides weights and buffer (see the module docstring)."""
    monitor = model.env  # VecMonitor over Sb3VecEnv
    return {
        "format": FORMAT,
        "num_timesteps": model.num_timesteps, "n_updates": model._n_updates, "episode_num": model._episode_num,
        "progress_remaining": model._current_progress_remaining,
        "last_obs": model._last_obs, "last_episode_starts": model._last_episode_starts,
        "ep_info_buffer": list(model.ep_info_buffer or []), "ep_success_buffer": list(model.ep_success_buffer or []),
        "generators": _generators(), "action_space": dict(model.action_space.np_random.bit_generator.state),
        "noise": [getattr(part, "noise_prev", None) for part in _noise_parts(getattr(model, "action_noise", None))],
        "monitor": {"returns": monitor.episode_returns, "lengths": monitor.episode_lengths,
                    "count": monitor.episode_count},
        "env": monitor.venv.get_state(),
        "lstm_states": _lstm_states(model),
        "callbacks": callbacks, "rows": rows,
    }


def _lstm_states(model) -> list[np.ndarray] | None:
    """A recurrent policy's memory of the episodes in progress (ppo_lstm: the actor's and the
    critic's hidden and cell states, in that order); None for the others."""
    states = getattr(model, "_last_lstm_states", None)
    return None if states is None else [tensor.cpu().numpy() for pair in states for tensor in pair]


def save(model, folder: Path, callbacks: dict[str, Any], rows: dict[str, int], best: Path | None) -> None:
    """A complete checkpoint at the model's step count; then only the newest `KEEP` are kept."""
    steps = model.num_timesteps
    files = _files(folder, steps)
    buffer = getattr(model, "replay_buffer", None)  # PPO's rollout buffer is empty when a rollout starts
    if buffer is not None:
        filled = buffer.buffer_size if buffer.full else buffer.pos
        arrays = {name: getattr(buffer, name)[:filled] for name in _BUFFER_ARRAYS if getattr(buffer, name) is not None}
        with atomic_output(files["buffer"]) as tmp:
            np.savez(tmp, pos=np.int64(buffer.pos), full=np.bool_(buffer.full), **arrays)
    with atomic_output(files["model"]) as tmp:
        model.save(tmp)
    if best is not None and best.is_file():
        _link_or_copy(best, files["best"])
    write_state(files["state"], capture(model, callbacks, rows))  # last: the checkpoint is complete
    complete = sorted(folder.glob("state_*.json"), key=steps_of)
    for old in complete[:-KEEP]:
        for path in _files(folder, steps_of(old)).values():
            path.unlink(missing_ok=True)


def _link_or_copy(source: Path, target: Path) -> None:
    with atomic_output(target) as tmp:
        os.unlink(tmp)
        try:
            os.link(source, tmp)  # best_model.zip is replaced by rename, so this inode never changes
        except OSError:
            shutil.copyfile(source, tmp)


# -- resuming -----------------------------------------------------------------------------
def read(model_path: Path) -> dict[str, Any]:
    state = read_state(_files(model_path.parent, steps_of(model_path))["state"])
    if state.get("format") != FORMAT:
        raise ValueError(f"{model_path.parent} holds checkpoints of another format ({state.get('format')!r}); "
                         f"this version reads format {FORMAT}")
    return state


def restore(model, model_path: Path, state: dict[str, Any]) -> None:
    """Buffer, counters and env state into ``model`` (built from the run's config, the
    checkpoint's weights already loaded: `continuum_mj.policies.loading.load_weights`).

    The generators and the action noise are set by `RestoreGenerators` once ``learn`` has
    set itself up (SB3 resets the noise there)."""

    folder, steps = model_path.parent, steps_of(model_path)
    if getattr(model, "replay_buffer", None) is not None:
        _load_buffer(model.replay_buffer, _files(folder, steps)["buffer"])
    model.num_timesteps = int(state["num_timesteps"])
    model._n_updates = int(state["n_updates"])
    model._episode_num = int(state["episode_num"])
    model._current_progress_remaining = float(state["progress_remaining"])
    model._last_obs = np.asarray(state["last_obs"])
    model._last_episode_starts = np.asarray(state["last_episode_starts"])
    model.ep_info_buffer = deque(state["ep_info_buffer"], maxlen=model._stats_window_size)
    model.ep_success_buffer = deque(state["ep_success_buffer"], maxlen=model._stats_window_size)
    monitor = model.env
    monitor.episode_returns = np.asarray(state["monitor"]["returns"])
    monitor.episode_lengths = np.asarray(state["monitor"]["lengths"])
    monitor.episode_count = int(state["monitor"]["count"])
    monitor.venv.set_state(state["env"])
    if state.get("lstm_states") is not None:
        h_pi, c_pi, h_vf, c_vf = (torch.as_tensor(np.asarray(a), dtype=torch.float32) for a in state["lstm_states"])
        model._last_lstm_states = RNNStates((h_pi, c_pi), (h_vf, c_vf))


def _stored(buffer, data):
    """(name, the buffer's array, the file's rows) for each array the buffer keeps."""
    for name in _BUFFER_ARRAYS:
        target = getattr(buffer, name)
        if target is not None:
            yield name, target, data[name]


def _load_buffer(buffer, path: Path) -> None:
    try:
        with np.load(path, allow_pickle=False) as data:
            pos, full = int(data["pos"]), bool(data["full"])
            for name, target, rows in _stored(buffer, data):
                if rows.shape[1:] != target.shape[1:] or rows.dtype != target.dtype or len(rows) > len(target):
                    raise ValueError(f"its {name} have shape {rows.shape} ({rows.dtype}), the run's buffer "
                                     f"{target.shape} ({target.dtype})")
                target[:len(rows)] = rows
    except ValueError as error:
        raise ValueError(f"{path} is not a replay buffer of this run: {str(error).splitlines()[0]}") from None
    except (OSError, KeyError, EOFError) as error:
        raise ValueError(f"{path} is not a complete replay buffer: {str(error).splitlines()[0]}") from None
    buffer.pos, buffer.full = pos, full


def load_transitions(buffer, path: Path) -> int:
    """Another run's replay buffer (``buffer_N.npz``) as the first transitions of ``buffer``,
    whatever the two runs' numbers of envs (SB3 samples transitions independently); the newest
    are kept when it holds more than fit.  Returns how many were loaded."""
    n_envs = buffer.n_envs
    with np.load(path, allow_pickle=False) as data:
        flat = {}
        for name, target, rows in _stored(buffer, data):
            if rows.shape[2:] != target.shape[2:] or rows.dtype != target.dtype:
                raise ValueError(f"{path}: its {name} have shape {rows.shape[2:]} per transition, this run's "
                                 f"{target.shape[2:]} (another observation mode or robot?)")
            flat[name] = rows.reshape(-1, *rows.shape[2:])
    count = min(len(next(iter(flat.values()))) // n_envs, buffer.buffer_size)
    for name, rows in flat.items():
        getattr(buffer, name)[:count] = rows[len(rows) - count * n_envs:].reshape(count, n_envs, *rows.shape[1:])
    buffer.pos, buffer.full = count % buffer.buffer_size, count == buffer.buffer_size
    return count * n_envs


class RestoreGenerators(BaseCallback):
    """Sets the generators and the action noise from a checkpoint when training starts
    (after SB3's ``_setup_learn``, which resets the noise)."""

    def __init__(self, state: dict[str, Any]):
        super().__init__()
        self.state = state

    def _on_training_start(self) -> None:
        _set_generators(self.state["generators"])
        self.model.action_space.np_random.bit_generator.state = self.state["action_space"]
        for part, prev in zip(_noise_parts(getattr(self.model, "action_noise", None)), self.state["noise"]):
            if prev is not None:
                part.noise_prev = np.asarray(prev)

    def _on_step(self) -> bool:
        return True


def keep_rows(path: Path, header_lines: int, rows: int) -> None:
    """Cut the log ``path`` back to its header and first ``rows`` rows (the checkpoint's); a last
    line half-written by a killed writer goes with the rest."""
    if not path.is_file():
        return
    lines = path.read_text().splitlines(keepends=True)
    if len(lines) < header_lines + rows:
        raise ValueError(f"{path} has {len(lines) - header_lines} rows, the checkpoint counted {rows}: "
                         "not the log of this run")
    atomic_write_text(path, "".join(lines[:header_lines + rows]))


def forget_after(folder: Path, steps: int) -> None:
    """Delete checkpoint files from after ``steps`` (a resumed run writes them again)."""
    for path in folder.glob("*_*.*"):
        try:
            later = steps_of(path) > steps
        except ValueError:
            continue
        if later:
            path.unlink(missing_ok=True)
