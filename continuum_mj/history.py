"""Observation history, for robots whose state the observation does not show.

With an actuator lag, sensor latency or tendon friction the present observation does
not tell where the robot is going (the lagged command, the shape inside its friction
band, the chain's velocities).  ``history={"observations": k, "actions": m}`` (an env
argument, both envs) appends the previous k observations and the last m actions, newest
first, to every observation::

    [obs_t, obs_{t-1}, ..., obs_{t-k}, a_{t-1}, ..., a_{t-m}]

At the start of an episode the past observations are copies of the first and the past
actions zeros.  It is built into the envs rather than wrapped around them, so that the
vectorised env's autoreset starts each sub-env's history exactly at its reset, and every
command that loads a policy gets the history from the policy's ``env_kwargs``.
`History` is the one implementation (arrays of B robots) both envs use.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from continuum_mj.validation import check_field


def history_lengths(history: Mapping[str, Any] | None) -> tuple[int, int]:
    """(observations, actions) from a ``history`` option, checked; (0, 0) for none."""
    if history is None:
        return 0, 0
    if not isinstance(history, Mapping):
        raise ValueError(f"history must be a mapping like {{observations: 2, actions: 2}}, got {history!r}")
    unknown = sorted(set(history) - {"observations", "actions"})
    if unknown:
        raise ValueError(f"unknown history key(s) {unknown}; known: ['actions', 'observations']")
    return tuple(check_field("history", key, history.get(key, 0), ("int", 0, True, 64, "control steps"))
                 for key in ("observations", "actions"))


class History:
    """The past observations and actions of ``num`` robots (see the module docstring)."""

    def __init__(self, num: int, obs_dim: int, act_dim: int, observations: int = 0, actions: int = 0):
        self.observations, self.actions = int(observations), int(actions)
        self._obs = np.zeros((int(num), self.observations + 1, obs_dim), np.float32)
        self._act = np.zeros((int(num), self.actions, act_dim), np.float32)

    @property
    def size(self) -> int:
        return self._obs.shape[1] * self._obs.shape[2] + self._act.shape[1] * self._act.shape[2]

    def bounds(self, low: np.ndarray, high: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The augmented observation's bounds from the plain one's (actions are in [-1, 1])."""
        reps, width = self.observations + 1, self.actions * self._act.shape[2]
        return (np.concatenate([np.tile(low, reps), -np.ones(width)]),
                np.concatenate([np.tile(high, reps), np.ones(width)]))

    def reset(self, rows: np.ndarray, obs: np.ndarray) -> None:
        """Robots ``rows`` start an episode with observations ``obs`` (len(rows), obs_dim)."""
        self._obs[rows] = np.asarray(obs, np.float32)[:, None, :]
        self._act[rows] = 0.0

    def push(self, rows: np.ndarray, obs: np.ndarray, actions: np.ndarray) -> None:
        """Robots ``rows`` took ``actions`` and now observe ``obs``."""
        if self.observations:
            self._obs[rows, 1:] = self._obs[rows, :-1]
        self._obs[rows, 0] = obs
        if self.actions:
            self._act[rows, 1:] = self._act[rows, :-1]
            self._act[rows, 0] = np.clip(actions, -1.0, 1.0)

    def view(self, rows: np.ndarray | slice = slice(None)) -> np.ndarray:
        """The augmented observations of ``rows``, (len(rows), size)."""
        obs, act = self._obs[rows], self._act[rows]
        return np.concatenate([obs.reshape(len(obs), -1), act.reshape(len(act), -1)], axis=1)

    def get_state(self) -> dict[str, np.ndarray]:
        return {"obs": self._obs.copy(), "act": self._act.copy()}

    def set_state(self, state: Mapping[str, np.ndarray]) -> None:
        self._obs[...] = state["obs"]
        self._act[...] = state["act"]


def make_history(history: Mapping[str, Any] | None, num: int, obs_dim: int, act_dim: int) -> History | None:
    observations, actions = history_lengths(history)
    return History(num, obs_dim, act_dim, observations, actions) if observations or actions else None
