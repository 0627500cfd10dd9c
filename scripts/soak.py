"""Soak: a million random-action MuJoCo control steps over every link count and ladder rung.

    python scripts/soak.py [--steps 1000000] [--batch 64] [--eval-episodes 10000]

For links per section in 1, 2, 5, 10, 20, 50 and every rung of the ladder, a batch of
``--batch`` robots (`MujocoBatch`, one `mujoco.rollout` call per control step) takes random
actions, restarting each robot from random curvatures every 200 steps; the steps are shared
among the configurations in inverse proportion to their cost (degrees of freedom), at least
200 per robot each.  Printed: the steps run, the blow-ups (every one must surface as a
physics failure; a non-finite readout on a healthy robot is counted as silent and must be 0),
the resident memory after a warm-up pass and at the end (growth <= 5 %: nothing leaks), and
the peak memory of a ``--eval-episodes`` held-out evaluation on the kinematic model.
"""

from __future__ import annotations

import argparse
import resource
import time

import numpy as np
from benchmarking import machine_line, print_table

from continuum_mj import RobotSpec
from continuum_mj.backends.batched import MujocoBatch
from continuum_mj.backends.mujoco_model import rung_config
from continuum_mj.ladder import NAMES as RUNG_NAMES

LINKS = (1, 2, 5, 10, 20, 50)
EPISODE = 200


def resident_mb() -> float:
    """The current resident set size (MB), from /proc."""
    with open("/proc/self/statm") as handle:
        pages = int(handle.read().split()[1])
    return pages * resource.getpagesize() / 2**20


def soak(robot: RobotSpec, links: int, rung: str, periods: int, batch: int, rng: np.random.Generator):
    """``periods`` control steps of ``batch`` robots: (steps run, blow-ups reported, silent non-finite)."""
    robots = MujocoBatch(robot, batch, rung_config(rung, links_per_section=links), threads=2)
    try:
        failed_before = np.zeros(batch, dtype=bool)
        blowups = silent = 0
        for t in range(periods):
            if t % EPISODE == 0:
                robots.reset(np.arange(batch), rng.uniform(robot.kappa_min, robot.kappa_max, (batch, 3)))
                failed_before[:] = False
            robots.step(rng.uniform(-1, 1, (batch, 3)) * robot.kappa_rate_max)
            failed = robots.failed
            blowups += int((failed & ~failed_before).sum())
            failed_before = failed
            healthy = ~failed
            readouts = np.concatenate([robots.tip_position, robots.kappa], axis=1)[healthy]
            silent += int((~np.isfinite(readouts)).any(axis=1).sum())
        return periods * batch, blowups, silent
    finally:
        robots.close()


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=1_000_000, help="control steps in all")
    parser.add_argument("--batch", type=int, default=64, help="robots stepped together")
    parser.add_argument("--eval-episodes", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    print(f"machine: {machine_line()}")
    robot = RobotSpec()
    rng = np.random.default_rng(args.seed)
    configs = [(links, rung) for links in LINKS for rung in RUNG_NAMES]
    weights = np.array([1.0 / (links + 1) for links, _ in configs])
    shares = np.maximum(EPISODE * args.batch, np.round(args.steps * weights / weights.sum())).astype(int)

    for links, rung in configs:  # warm-up: every model and batch built and stepped a little
        soak(robot, links, rung, 10, args.batch, rng)
    warm = resident_mb()
    start = time.perf_counter()
    rows, total, blowups, silent = [], 0, 0, 0
    for (links, rung), share in zip(configs, shares):
        began = time.perf_counter()
        n, b, s = soak(robot, links, rung, max(EPISODE, int(share) // args.batch), args.batch, rng)
        total, blowups, silent = total + n, blowups + b, silent + s
        rows.append([f"3 x {links}", rung, f"{n:,}", b, s, f"{n / (time.perf_counter() - began):,.0f}"])
        print(f"  3 x {links:<2} {rung:<10} {n:>9,} steps  blow-ups {b}  silent {s}", flush=True)
    end = resident_mb()
    print()
    print_table(["links", "rung", "control steps", "blow-ups (reported)", "silent non-finite",
                 "control steps/s"], rows)
    print(f"\n{total:,} control steps in {time.perf_counter() - start:.0f} s; blow-ups {blowups} "
          f"(each a physics failure), silent non-finite readouts {silent}")
    growth = (end - warm) / warm
    print(f"resident memory: {warm:.0f} MB after the warm-up, {end:.0f} MB at the end "
          f"({growth * 100:+.1f} %; target <= +5 %)")

    from continuum_mj.control.baselines import JacobianController
    from continuum_mj.evaluation.protocol import EvalProtocol, evaluate_policy

    before = resident_mb()
    evaluate_policy(JacobianController(robot), EvalProtocol(episodes=args.eval_episodes))
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"{args.eval_episodes:,}-episode held-out evaluation (kinematic, Jacobian baseline): peak resident "
          f"{peak:.0f} MB (from {before:.0f} MB before it)")


if __name__ == "__main__":
    main()
