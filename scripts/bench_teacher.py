"""The hysteresis teacher's speed: its plans made for a batch of episodes at once, against one
episode at a time (the loop it had before), on the same episodes in one run.

    python scripts/bench_teacher.py [--episodes 512]

The `hysteresis` baseline is DAgger's teacher (`continuum_mj.distill`) and a leaderboard row;
nearly all of its time is its plans (`baselines.nearest_solution`, at every episode's start and
every ``replan_every`` steps while the tip is off the goal).  Both ways run the teacher through
the same episodes of the kinematic plant pinned to `realistic` (`ladder.REALISTIC_PLANT`, the
plant the DAgger students are taught on) and must give the same actions, bit for bit.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from continuum_mj.baselines import HysteresisController
from continuum_mj.benchmarking import machine_line, print_table
from continuum_mj.evaluation import EvalProtocol, evaluate_policy
from continuum_mj.ladder import REALISTIC_PLANT


class OneByOne(HysteresisController):
    """The teacher planning each episode on its own, as its loop did."""

    def _plan(self, rows, goals, keep_direction):
        for j in range(len(rows)):
            super()._plan(rows[j:j + 1], goals[j:j + 1], keep_direction)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes", type=int, default=512, help="episodes run in one batch (DAgger's: 512)")
    args = parser.parse_args()
    print(f"machine: {machine_line()}")
    protocol = EvalProtocol(episodes=args.episodes)
    results, rows, seconds = {}, [], []
    for name, teacher in (("one episode at a time", OneByOne), ("all episodes at once", HysteresisController)):
        start = time.perf_counter()
        results[name] = evaluate_policy(teacher(), protocol, randomize=REALISTIC_PLANT)
        seconds.append(time.perf_counter() - start)
        rows.append([name, f"{seconds[-1]:.1f}", f"{args.episodes * protocol.horizon / seconds[-1]:,.0f}"])
    one, batch = results.values()
    same = np.array_equal(one.kappa_cmd, batch.kappa_cmd) and np.array_equal(one.tip, batch.tip)
    print(f"\n{args.episodes} episodes of {protocol.horizon} steps, the `hysteresis` teacher on the training plant")
    print_table(["plans", "seconds", "steps/s"], rows)
    print(f"\nspeed-up: {seconds[0] / seconds[1]:.1f}x; the same actions bit for bit: {same}; "
          f"success {batch.summary()['success_final']['value']:.1%}")


if __name__ == "__main__":
    main()
