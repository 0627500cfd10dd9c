"""A policy's actions through a batch of episodes: the one loop evaluation, videos and DAgger
share (`EpisodeActions`)."""

from __future__ import annotations

import numpy as np


class EpisodeActions:
    """A policy's actions through one batch of episodes run in lockstep, from their first step.

    ``actions(obs)`` calls the policy's ``predict(obs, state, episode_start, deterministic)``
    and feeds the state it returns back in: a recurrent policy (``ppo_lstm``) keeps its memory
    through the episodes and starts it afresh at the first call; a feed-forward policy or a
    baseline returns no state and is called as before.  A new batch of episodes takes a new
    instance.  The one place an episode's steps call a policy (evaluation, videos, DAgger)."""

    def __init__(self, policy, deterministic: bool = True):
        self.policy, self.deterministic = policy, deterministic
        self._state, self._start = None, True

    def __call__(self, observation):
        count = len(observation) if getattr(observation, "ndim", 1) > 1 else 1
        action, self._state = self.policy.predict(observation, state=self._state,
                                                  episode_start=np.full(count, self._start),
                                                  deterministic=self.deterministic)
        self._start = False
        return action
