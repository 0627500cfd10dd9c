"""The hysteresis teacher's speed, three ways on the same episodes in one run: its plans made
one episode at a time (its first loop); for a batch of episodes at once, with the solver
stepping every start at every iteration (the seventh round); and at once with the solver
skipping the starts that are done (`kinematics.refine`'s ``skip_done``, the default).

    python scripts/bench_teacher.py [--episodes 512]

The `hysteresis` baseline is DAgger's teacher (`continuum_mj.learning.distill`) and a leaderboard row;
most of its time is its plans (`baselines.nearest_solution`, at every episode's start and
every ``replan_every`` steps while the tip is off the goal).  Every way runs the teacher through
the same episodes of the kinematic plant pinned to `realistic` (`ladder.REALISTIC_PLANT`, the
plant the DAgger students are taught on) and must give the same actions, bit for bit.
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import time

import numpy as np
from benchmarking import machine_line, print_table

from continuum_mj import kinematics
from continuum_mj.control.baselines import HysteresisController
from continuum_mj.evaluation.protocol import EvalProtocol, evaluate_policy
from continuum_mj.ladder import REALISTIC_PLANT


class OneByOne(HysteresisController):
    """The teacher planning each episode on its own, as its loop did."""

    def _plan(self, rows, goals, keep_direction):
        for j in range(len(rows)):
            super()._plan(rows[j:j + 1], goals[j:j + 1], keep_direction)


@contextlib.contextmanager
def solver(skip_done: bool):
    """`kinematics.refine` with ``skip_done`` for the plans made inside."""
    fast = kinematics.refine
    kinematics.refine = functools.partial(fast, skip_done=skip_done)
    try:
        yield
    finally:
        kinematics.refine = fast


WAYS = (("one episode at a time", OneByOne, False), ("all at once, every start every iteration",
        HysteresisController, False), ("all at once, done starts skipped", HysteresisController, True))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes", type=int, default=512, help="episodes run in one batch (DAgger's: 512)")
    args = parser.parse_args()
    print(f"machine: {machine_line()}")
    protocol = EvalProtocol(episodes=args.episodes)
    results, rows, seconds = {}, [], []
    for name, teacher, skip_done in WAYS:
        start = time.perf_counter()
        with solver(skip_done):
            results[name] = evaluate_policy(teacher(), protocol, randomize=REALISTIC_PLANT)
        seconds.append(time.perf_counter() - start)
        rows.append([name, f"{seconds[-1]:.1f}", f"{args.episodes * protocol.horizon / seconds[-1]:,.0f}",
                     f"{seconds[0] / seconds[-1]:.1f}x"])
    first, *others = results.values()
    same = all(np.array_equal(first.kappa_cmd, r.kappa_cmd) and np.array_equal(first.tip, r.tip) for r in others)
    print(f"\n{args.episodes} episodes of {protocol.horizon} steps, the `hysteresis` teacher on the training plant")
    print_table(["plans", "seconds", "steps/s", "speed-up"], rows)
    print(f"\nskipping the done starts: {seconds[1] / seconds[2]:.2f}x; the same actions bit for bit every way: "
          f"{same}; success {others[-1].summary()['success_final']['value']:.1%}")


if __name__ == "__main__":
    main()
