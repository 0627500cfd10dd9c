"""Control steps per second of the tendon robot in the env, on one core, beside the chain's robot.

    python scripts/bench_tendon_env.py

``ContinuumReach3D-v0`` stepped with random actions (episodes of 200 steps, resets included) on:
FTDCR v4's MuJoCo model on its rungs (`continuum_mj.robots.backend`: 30 links, 9 routed tendons,
20 physics steps of 5 ms a control step), the spatial chain's ``default`` rung (the task's own
robot), and FTDCR v4's kinematic twin.  Target (issue 33): MuJoCo ``ftdcr_v4`` at least 500
control steps per second on one core; the ratio printed is against that figure.
"""

from __future__ import annotations

import numpy as np
from benchmarking import machine_line, print_table, rate

from continuum_mj.envs.env import ContinuumEnv

TARGET = 500.0
STEPS = 200


def episode(env: ContinuumEnv, actions: np.ndarray) -> None:
    env.reset(seed=0)
    for action in actions:
        env.step(action)


def main() -> None:
    print(f"machine: {machine_line()}")
    actions = np.random.default_rng(0).uniform(-1, 1, (STEPS, 6)).astype(np.float32)
    rows = []
    for name, kwargs in (("ftdcr_v4, calibrated", dict(backend="mujoco", robot="ftdcr_v4", rung="calibrated")),
                         ("ftdcr_v4, nominal", dict(backend="mujoco", robot="ftdcr_v4", rung="nominal")),
                         ("spatial chain, default", dict(backend="mujoco")),
                         ("ftdcr_v4, kinematic twin", dict(backend="kinematic", robot="ftdcr_v4"))):
        env = ContinuumEnv(task="reach3d", **kwargs)
        steps_per_second = rate(lambda: episode(env, actions), STEPS, min_seconds=2.0, repeats=2)
        rows.append([name, f"{steps_per_second:,.0f}", f"{steps_per_second / TARGET:.1f}x"])
        env.close()
    print_table(["model (one core)", "control steps/s", "of the 500/s target"], rows)


if __name__ == "__main__":
    main()
