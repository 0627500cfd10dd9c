"""Kinematic model speed: single-env steps/s, batched forward kinematics robots/s, and one
spatial robot's tip and Jacobian as the planners call them (SLSQP, one robot a call): the
coefficient functions on Python floats and the cross products written out, against the array
paths they replace (the same numbers bit for bit, `tests/test_spatial.py`).

    python scripts/bench_kinematics.py

Targets (issue 2): single env step >= 50,000 steps/s; batched forward >= 10 M robots/s.
"""

from __future__ import annotations

import contextlib

import gymnasium as gym
import numpy as np
from benchmarking import machine_line, print_table, rate

import continuum_mj  # noqa: F401  (registers the env)
from continuum_mj import kinematics
from continuum_mj.kinematics import spatial


@contextlib.contextmanager
def array_paths():
    """The spatial model's single-robot calls on its array paths (as before the fast paths)."""
    fast = spatial.coefficients, spatial._cross
    spatial.coefficients, spatial._cross = spatial.array_coefficients, np.cross
    try:
        yield
    finally:
        spatial.coefficients, spatial._cross = fast


def main() -> None:
    print(f"machine: {machine_line()}")
    env = gym.make("ContinuumReach-v0")
    env.reset(seed=0)
    action = np.array([0.3, -0.2, 0.1], np.float32)
    steps = 1000

    def run_env():
        for _ in range(steps):
            env.step(action)

    raw = env.unwrapped

    def run_raw():
        for _ in range(steps):
            raw.step(action)

    print("\nsingle env (gym.make wrappers included / bare env)")
    print_table(["what", "steps/s"], [["gym.make('ContinuumReach-v0').step", f"{rate(run_env, steps):,.0f}"],
                                      ["ContinuumReachEnv.step (unwrapped)", f"{rate(run_raw, steps):,.0f}"]])

    rng = np.random.default_rng(0)
    lengths = np.full(3, 0.1)
    rows = []
    for batch in (1, 1_000, 100_000):
        kappa = rng.uniform(-4, 16, (batch, 3))
        rows.append([f"{batch:,}", f"{rate(lambda: kinematics.forward(kappa, lengths), batch):,.0f}"])
    one = rng.uniform(-4, 16, 3)
    rows.append(["1 (1-D input)", f"{rate(lambda: kinematics.forward(one, lengths), 1):,.0f}"])
    print("\nbatched kinematics.forward")
    print_table(["robots per call", "robots/s"], rows)

    one, lengths, rows = rng.uniform(-4, 16, 6), np.array([0.1, 0.12, 0.08]), []
    for name, call in (("forward", spatial.forward), ("jacobian", spatial.jacobian)):
        fast = rate(lambda: call(one, lengths), 1)
        with array_paths():
            slow = rate(lambda: call(one, lengths), 1)
        rows.append([name, f"{slow:,.0f}", f"{fast:,.0f}", f"{fast / slow:.1f}x"])
    print("\none spatial robot a call (the planners' SLSQP polish)")
    print_table(["call", "array paths, calls/s", "fast paths, calls/s", "speed-up"], rows)


if __name__ == "__main__":
    main()
