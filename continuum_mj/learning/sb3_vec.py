"""Stable-Baselines3 on the natively vectorised env, without SyncVectorEnv.

`Sb3VecEnv` adapts `ContinuumReachVectorEnv` (run in Gymnasium's same-step
autoreset mode) to SB3's `VecEnv`: done sub-envs come back already reset, the
last observation of the ended episode in ``infos[i]["terminal_observation"]``,
``TimeLimit.truncated`` set on truncation, and ``is_success`` for SB3's
success-rate logging.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from continuum_mj.envs.vector import ContinuumReachVectorEnv


class Sb3VecEnv(VecEnv):
    """SB3 `VecEnv` over `ContinuumReachVectorEnv` (constructor arguments pass through)."""

    def __init__(self, num_envs: int = 1, **env_kwargs: Any):
        self.venv = ContinuumReachVectorEnv(num_envs, autoreset_mode="same_step", **env_kwargs)
        super().__init__(num_envs, self.venv.single_observation_space, self.venv.single_action_space)
        self._actions: np.ndarray | None = None
        self._next_seed: int | None = None

    def seed(self, seed: int | None = None) -> Sequence[None]:
        self._next_seed = seed
        return [None] * self.num_envs

    def reset(self) -> np.ndarray:
        obs, _ = self.venv.reset(seed=self._next_seed)
        self._next_seed = None
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self):
        obs, reward, terminated, truncated, info = self.venv.step(self._actions)
        dones = terminated | truncated
        success = info["is_success"]
        infos: list[dict[str, Any]] = [{"is_success": bool(s)} for s in success]
        if dones.any():
            final = info["final_info"]["is_success"]
            for i in np.flatnonzero(dones):
                infos[i] = {"is_success": bool(final[i]), "terminal_observation": info["final_obs"][i],
                            "TimeLimit.truncated": bool(truncated[i] and not terminated[i])}
                if "physics_failure" in info and info["_physics_failure"][i]:
                    infos[i]["physics_failure"] = info["physics_failure"][i]
        return obs, reward.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def get_state(self) -> dict[str, Any]:
        """For training checkpoints: the vectorised env's state (`ContinuumReachVectorEnv.get_state`)."""
        return {"venv": self.venv.get_state(), "next_seed": self._next_seed}

    def set_state(self, state: dict[str, Any]) -> None:
        self.venv.set_state(state["venv"])
        self._next_seed = state["next_seed"]

    # The rest of SB3's VecEnv API: attributes of the shared env.
    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        return [getattr(self.venv, attr_name)] * len(self._get_indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list[Any]:
        result = getattr(self.venv, method_name)(*method_args, **method_kwargs)
        return [result] * len(self._get_indices(indices))

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [False] * len(self._get_indices(indices))
