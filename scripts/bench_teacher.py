"""The hysteresis teacher's speed, four ways on the same episodes in one run: its plans made
one episode at a time (its first loop); for a batch of episodes at once, with the solver
stepping every start at every iteration (the seventh round); at once with the solver skipping
the starts that are done (`kinematics.refine`'s ``skip_done``, the default); and that, the
batch's rows split among worker processes (`control.pool.ControllerPool`, DAgger's
``distill.workers``).

    python scripts/bench_teacher.py [--episodes 512] [--task reach3d] [--workers 2]

On the spatial robot (``--task reach3d``) the first two ways are left out (one at a time takes
an hour): the last two side by side.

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
from continuum_mj.control.pool import ControllerPool
from continuum_mj.evaluation.protocol import EvalProtocol, evaluate_policy
from continuum_mj.ladder import REALISTIC_PLANT
from continuum_mj.spec import RobotSpec
from continuum_mj.tasks import make_task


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


def ways(task, workers: int):
    """(name, make the teacher, skip_done) for each way (the spatial robot's: the last two)."""
    make = functools.partial(HysteresisController, task=task)
    every = [("one episode at a time", functools.partial(OneByOne, task=task), False),
             ("all at once, every start every iteration", make, False),
             ("all at once, done starts skipped", make, True),
             (f"all at once, done starts skipped, in {workers} processes",
              functools.partial(ControllerPool, make, workers), True)]
    return every if not task.spec.spatial else every[2:]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes", type=int, default=512, help="episodes run in one batch (DAgger's: 512)")
    parser.add_argument("--task", choices=("reach", "reach3d"), default="reach", help="the planar or the spatial reach")
    parser.add_argument("--workers", type=int, default=2, help="processes of the last way")
    args = parser.parse_args()
    print(f"machine: {machine_line()}")
    protocol = EvalProtocol(episodes=args.episodes)
    task = make_task(args.task, RobotSpec(spatial=args.task == "reach3d"))
    results, rows, seconds = {}, [], []
    for name, make, skip_done in ways(task, args.workers):
        start = time.perf_counter()
        teacher = make()
        with solver(skip_done):
            results[name] = evaluate_policy(teacher, protocol, task=args.task, randomize=REALISTIC_PLANT)
        if isinstance(teacher, ControllerPool):
            teacher.close()
        seconds.append(time.perf_counter() - start)
        rows.append([name, f"{seconds[-1]:.1f}", f"{args.episodes * protocol.horizon / seconds[-1]:,.0f}",
                     f"{seconds[0] / seconds[-1]:.1f}x"])
    first, *others = results.values()
    same = all(np.array_equal(first.kappa_cmd, r.kappa_cmd) and np.array_equal(first.tip, r.tip) for r in others)
    print(f"\n{args.episodes} episodes of {protocol.horizon} steps, the `hysteresis` teacher on the training plant "
          f"({args.task})")
    print_table(["plans", "seconds", "steps/s", "speed-up"], rows)
    steps = (f"skipping the done starts: {seconds[1] / seconds[2]:.2f}x; " if len(seconds) == 4 else "")
    print(f"\n{steps}in {args.workers} processes: {seconds[-2] / seconds[-1]:.2f}x; the same actions bit for bit "
          f"every way: {same}; success {others[-1].summary()['success_final']['value']:.1%}")


if __name__ == "__main__":
    main()
