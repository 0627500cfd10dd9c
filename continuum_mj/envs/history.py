"""Observation history, for robots whose state the observation does not show.

With an actuator lag, sensor latency or tendon friction the present observation does
not tell where the robot is going (the lagged command, the shape inside its friction
band, the chain's velocities).  ``history={"observations": k, "actions": m, "travel": c,
"first": f}`` (an env argument, both envs; every key optional) appends the previous k
observations, the episode's first observation (f = 1), the last m actions, newest first, and
each curvature's travel since its last reversal to every observation::

    [obs_t, obs_{t-1}, ..., obs_{t-k}, (obs_0), a_{t-1}, ..., a_{t-m}, r_1, ..., r_n]

The first observation is where the episode started from (at rest, so shape and command
agree) and its goal: what a controller that plans once, at the start, decides its plan from,
so a policy that imitates one (`continuum_mj.learning.distill`) sees what the plan it follows
depends on all the way through the episode (whether it helps: docs/pages/research-log.md).

The travel is the memory of tendon friction.  Inside a friction band the shape stays
put while the command moves, and how far the command has gone since it last changed
direction says where in the band the robot is: after a reversal the shape follows only
once the command has crossed the band.  ``r_i`` is the command travel of curvature i since
its last reversal (the last action of the other sign, or the episode's start), counted in
control steps at the full rate (the sum of |a|), signed by the direction, divided by
``c`` and clipped to [-1, 1]: ``c`` is the longest dead time it tells apart, 64 steps
(6.4 1/m at the paper's rate) for the `realistic` rung's 6 1/m band.  It is computed from
the actions alone (a command held at a curvature limit still counts), so it is the same
on every backend and needs no sensor.

At the start of an episode the past observations are copies of the first, the past actions
zeros and the travel zero. It is built into the envs rather than wrapped around them, so
that the vectorised env's autoreset starts each sub-env's history exactly at its reset,
and every command that loads a policy gets the history from the policy's ``env_kwargs``.
`History` is the one implementation (arrays of B robots) both envs use.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from continuum_mj.validation import check_block, check_field

# Each key's rule (continuum_mj.validation.check_field): three lengths and a flag.
_RULES = {"observations": ("int", 0, True, 64, "control steps"), "actions": ("int", 0, True, 64, "control steps"),
          "travel": ("int", 0, True, 64, "control steps"), "first": ("int", 0, True, 1, "a flag")}
KEYS = tuple(_RULES)


def history_lengths(history: Mapping[str, Any] | None) -> tuple[int, int, int, int]:
    """(observations, actions, travel, first) from a ``history`` option, checked; zeros for none."""
    if history is None:
        return 0, 0, 0, 0
    check_block("history", history, sorted(KEYS), "like {observations: 2, actions: 2}")
    return tuple(check_field("history", key, history.get(key, 0), _RULES[key]) for key in KEYS)


class History:
    """The past observations and actions of ``num`` robots (see the module docstring)."""

    def __init__(self, num: int, obs_dim: int, act_dim: int, observations: int = 0, actions: int = 0,
                 travel: int = 0, first: int = 0):
        self.observations, self.actions, self.travel = int(observations), int(actions), int(travel)
        self._obs = np.zeros((int(num), self.observations + 1, obs_dim), np.float32)
        self._first = np.zeros((int(num), int(first), obs_dim), np.float32)
        self._act = np.zeros((int(num), self.actions, act_dim), np.float32)
        # Signed travel since the last reversal, in full-rate steps (unscaled, unclipped).
        self._travel = np.zeros((int(num), act_dim if self.travel else 0), np.float64)

    @property
    def size(self) -> int:
        return self._frames * self._obs.shape[2] + self._act.shape[1] * self._act.shape[2] + self._travel.shape[1]

    @property
    def _frames(self) -> int:
        """The observations in the augmented one: the present, the past ones and the first."""
        return self._obs.shape[1] + self._first.shape[1]

    def bounds(self, low: np.ndarray, high: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The augmented observation's bounds from the plain one's (actions and travel are in [-1, 1])."""
        width = self.actions * self._act.shape[2] + self._travel.shape[1]
        return (np.concatenate([np.tile(low, self._frames), -np.ones(width)]),
                np.concatenate([np.tile(high, self._frames), np.ones(width)]))

    def reset(self, rows: np.ndarray, obs: np.ndarray) -> None:
        """Robots ``rows`` start an episode with observations ``obs`` (len(rows), obs_dim)."""
        self._obs[rows] = np.asarray(obs, np.float32)[:, None, :]
        self._first[rows] = np.asarray(obs, np.float32)[:, None, :]
        self._act[rows] = 0.0
        self._travel[rows] = 0.0

    def push(self, rows: np.ndarray, obs: np.ndarray, actions: np.ndarray) -> None:
        """Robots ``rows`` took ``actions`` and now observe ``obs``."""
        if self.observations:
            self._obs[rows, 1:] = self._obs[rows, :-1]
        self._obs[rows, 0] = obs
        if self.actions:
            self._act[rows, 1:] = self._act[rows, :-1]
            self._act[rows, 0] = np.clip(actions, -1.0, 1.0)
        if self.travel:
            step = np.clip(np.asarray(actions, np.float64), -1.0, 1.0)
            travel = self._travel[rows]
            # The same direction (or no motion) adds to the leg; the other sign starts a new one.
            self._travel[rows] = np.where(step * travel < 0.0, step, travel + step)

    def view(self, rows: np.ndarray | slice = slice(None)) -> np.ndarray:
        """The augmented observations of ``rows``, (len(rows), size)."""
        obs, first, act = self._obs[rows], self._first[rows], self._act[rows]
        travel = np.clip(self._travel[rows] / max(self.travel, 1), -1.0, 1.0).astype(np.float32)
        return np.concatenate([obs.reshape(len(obs), -1), first.reshape(len(first), -1), act.reshape(len(act), -1),
                               travel], axis=1)

    def get_state(self) -> dict[str, np.ndarray]:
        return {"obs": self._obs.copy(), "act": self._act.copy(), "travel": self._travel.copy(),
                "first": self._first.copy()}

    def set_state(self, state: Mapping[str, np.ndarray]) -> None:
        self._obs[...] = state["obs"]
        self._act[...] = state["act"]
        self._travel[...] = state.get("travel", 0.0)
        self._first[...] = state.get("first", 0.0)


def make_history(history: Mapping[str, Any] | None, num: int, obs_dim: int, act_dim: int) -> History | None:
    lengths = history_lengths(history)
    return History(num, obs_dim, act_dim, *lengths) if any(lengths) else None
