"""What a friction band leaves reachable: the curvatures near the limits, and the goals.

    python scripts/band_reach.py [--episodes 500]

A section driven up against a friction band of half-width b bends only while its command
leads the shape by b, so with the command capped at kappa_max it stops at kappa_max - b (and
at kappa_min + b going down); from a start y it can reach [min(y, kappa_min + b),
max(y, kappa_max - b)] and nothing else, whatever the path.  Printed:

1. MuJoCo: every section commanded at the full rate to each limit for 20 s, on `open_loop`
   (no friction) and on the rungs with the 6 1/m band: the shapes it ends in.
2. The kinematic plant (the `realistic` rung's 3 1/m half-band): the share of the held-out
   protocol's goals that some curvatures in that box reach exactly, and within the success
   tolerance — a ceiling on the rung's success for any controller on the plant (the
   episode's time limit aside) — and the success of the privileged teacher of
   `continuum_mj.learning.distill` there (it sees the shape and the band).
"""

from __future__ import annotations

import argparse

import numpy as np
from benchmarking import machine_line, print_table

from continuum_mj.envs.vector import ContinuumVectorEnv
from continuum_mj.evaluation.protocol import EvalProtocol
from continuum_mj.ladder import REALISTIC_PLANT
from continuum_mj.learning.distill import teacher_on_protocol

HALF_BAND = REALISTIC_PLANT["backlash"][1]  # 1/m: the friction and realistic rungs' band of 6 1/m


def mujoco_limits(rungs=("open_loop", "friction", "realistic"), start=5.0, steps=200) -> list[list[str]]:
    rows = []
    for rung in rungs:
        env = ContinuumVectorEnv(2, "mujoco", rung=rung, autoreset_mode="disabled", max_episode_steps=steps)
        n = env.task.spec.n_curvatures
        env.reset(seed=0, options={"kappa": np.full((2, n), start)})
        up_down = np.array([np.ones(n), -np.ones(n)], np.float32)
        for _ in range(steps):
            _, _, _, _, info = env.step(up_down)
        env.close()
        rows.append([rung, *(" ".join(f"{k:.2f}" for k in info[key][i]) for i in (0, 1)
                               for key in ("kappa_cmd", "kappa"))])
    return rows


def plant_reach(episodes: int) -> tuple[float, float, float, float]:
    """(share reached exactly, share within the tolerance, the teacher's success, the tolerance):
    the held-out protocol's goals against the box the band leaves from each start (the teacher's
    plans), and the teacher driving them on the plant pinned to the rung."""
    protocol = EvalProtocol(episodes=episodes)
    run = teacher_on_protocol(protocol, REALISTIC_PLANT)
    residual = run["plan_residual"]
    return (float(np.mean(residual < 1e-6)), float(np.mean(residual < protocol.tolerance)),
            float(np.mean(run["distance"] < protocol.tolerance)), protocol.tolerance)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=500, help="held-out episodes for the plant's share")
    args = parser.parse_args()
    if args.episodes < 1:
        parser.error(f"--episodes must be positive, got {args.episodes}")
    print(f"machine: {machine_line()}")
    print("MuJoCo, every section at the full rate to each limit for 20 s from 5 1/m (curvatures in 1/m):")
    print_table(["rung", "command (up)", "shape (up)", "command (down)", "shape (down)"], mujoco_limits())
    exact, within, teacher, tolerance = plant_reach(args.episodes)
    print(f"kinematic plant, half-band {HALF_BAND} 1/m: of {args.episodes} held-out goals, {exact * 100:.1f} % "
          f"reachable exactly, {within * 100:.1f} % within {tolerance * 100:g} cm; the privileged teacher "
          f"on the plant pinned to the realistic rung: {teacher * 100:.1f} % success")


if __name__ == "__main__":
    main()
