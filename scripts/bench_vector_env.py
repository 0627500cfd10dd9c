"""Vectorised kinematic env: env-steps/s at N = 1 ... 16384 against SyncVectorEnv of the single env.

    python scripts/bench_vector_env.py

Targets (issue 6): >= 10 M env-steps/s at N = 4096 on 2 cores, and >= 30x SyncVectorEnv there.
Both are measured in this run, side by side, with random actions and autoreset.

Then the obstacle task, whose episodes cost most (a layout is searched for each): ms per
layout, and env-steps/s of 32 sub-envs (PPO's) with the coming episodes made ahead in a
worker thread (the default) and made in place, side by side.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from benchmarking import machine_line, print_table, rate

import continuum_mj  # noqa: F401  (registers the env)
from continuum_mj.envs.vector import ContinuumVectorEnv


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
    obstacle_episodes()


def obstacle_episodes(n: int = 32, steps: int = 1500) -> None:
    """The obstacle task: layouts per second, and its vectorised env with and without the worker.
    The actions (a fixed random policy, small enough to survive for a while) end episodes by
    collisions and by the horizon, as early training does."""
    import time

    import torch

    from continuum_mj.tasks import make_task

    torch.set_num_threads(1)  # as training runs (`--torch-threads 1`)
    task = make_task("obstacles")
    starts = task.kappa_from_unit(np.random.default_rng(1).random((40, task.spec.n_sections)))
    begin = time.perf_counter()
    for seed, start in enumerate(starts):
        task.layout(start, np.random.default_rng(seed))
    layout_ms = 1000 * (time.perf_counter() - begin) / len(starts)
    actions = np.random.default_rng(0).uniform(-0.4, 0.4, (steps, n, 3)).astype(np.float32)
    result = {}
    for ahead in (True, False):
        env = ContinuumVectorEnv(n, task="obstacles")
        if not ahead:
            env._ahead = None
        env.reset(seed=0)
        begin = time.perf_counter()
        for action in actions:
            env.step(action)
        result[ahead] = n * steps / (time.perf_counter() - begin)
        env.close()
    print(f"\nobstacle task: {layout_ms:.1f} ms per layout (40 layouts)")
    print_table(["episodes", "env-steps/s", "ratio"],
                [["made ahead (worker thread)", f"{result[True]:,.0f}", f"{result[True] / result[False]:.2f}x"],
                 ["made in place", f"{result[False]:,.0f}", "1.00x"]])


if __name__ == "__main__":
    main()
