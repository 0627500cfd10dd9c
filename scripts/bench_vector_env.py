"""Vectorised kinematic env: env-steps/s at N = 1 ... 16384 against SyncVectorEnv of the single env.

    python scripts/bench_vector_env.py

Targets (issue 6): >= 10 M env-steps/s at N = 4096 on 2 cores, and >= 30x SyncVectorEnv there.
Both are measured in this run, side by side, with random actions and autoreset.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

import continuum_mj  # noqa: F401  (registers the env)
from continuum_mj.benchmarking import machine_line, print_table, rate


def steps_per_second(envs, n: int, seconds: float) -> float:
    envs.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-1, 1, (n, 3)).astype(np.float32)
    calls = max(1, 20_000 // n)

    def run():
        for _ in range(calls):
            envs.step(actions)

    return rate(run, calls * n, min_seconds=seconds, repeats=3)


def main() -> None:
    print(f"machine: {machine_line()}")
    rows = []
    for n in (1, 64, 1024, 4096, 16384):
        native = gym.make_vec("ContinuumReach-v0", num_envs=n, vectorization_mode="vector_entry_point")
        fast = steps_per_second(native, n, 0.5)
        # SyncVectorEnv is slow at large N: time it for a shorter while.
        sync = gym.make_vec("ContinuumReach-v0", num_envs=n, vectorization_mode="sync")
        slow = steps_per_second(sync, n, 0.3)
        rows.append([f"{n:,}", f"{fast:,.0f}", f"{slow:,.0f}", f"{fast / slow:.1f}x"])
        native.close()
        sync.close()
    print_table(["num_envs", "native env-steps/s", "SyncVectorEnv env-steps/s", "ratio"], rows)


if __name__ == "__main__":
    main()
