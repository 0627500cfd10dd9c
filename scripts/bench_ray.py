"""The benchmark sweep on Ray with 1 and with 2 workers, side by side in one run.

    python scripts/bench_ray.py [--trials 4] [--algo ddpg] [--steps 15000] [--episodes 200]

The same sweep (``--trials`` seeds of one algorithm, trained on the kinematic model, each
evaluated on the kinematic model) runs twice into fresh folders, through the same code as
``continuum-mj benchmark`` (`continuum_mj.reports.leaderboard.run_benchmark`): once on a local Ray
cluster of 1 CPU, once on 2.  Printed: each sweep's wall time (Ray's start included), the
speed-up, and whether the two sweeps' results are identical (each trial has its own seed and
one torch thread, so where it runs does not change what it learns).  Target (issue 12): at
least 1.7x from 1 to 2 workers on this 2-core machine.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from benchmarking import machine_line, print_table

from continuum_mj.evaluation.protocol import EvalProtocol
from continuum_mj.reports.leaderboard import plan_trials, run_benchmark


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--trials", type=int, default=4, help="seeds of the algorithm (default %(default)s)")
    parser.add_argument("--algo", default="ddpg")
    parser.add_argument("--steps", type=int, default=15000, help="training steps per trial (default %(default)s)")
    parser.add_argument("--episodes", type=int, default=200, help="held-out episodes per trial (default %(default)s)")
    args = parser.parse_args()
    trials = plan_trials([args.algo], args.trials, steps=args.steps, baselines=())
    protocol = EvalProtocol(episodes=args.episodes)
    print(f"# Ray sweep, 1 vs 2 workers ({machine_line()})")
    print(f"{args.trials} trials of {args.algo}, {args.steps:,} training steps and {args.episodes} held-out "
          "episodes each (kinematic model)\n")
    rows, outcomes = [], {}
    with tempfile.TemporaryDirectory() as scratch:
        for workers in (1, 2):
            out = Path(scratch) / f"workers{workers}"
            start = time.perf_counter()
            records = run_benchmark(trials, (), protocol, out, workers=workers)
            seconds = time.perf_counter() - start
            outcomes[workers] = [json.dumps(r["summaries"], sort_keys=True) for r in records]
            rows.append([workers, f"{seconds:.1f}", f"{args.trials * 3600 / seconds:.0f}"])
    speedup = float(rows[0][1]) / float(rows[1][1])
    print_table(["Ray workers", "sweep wall time (s)", "trials per hour"], rows)
    print(f"\nspeed-up from 1 to 2 workers: {speedup:.2f}x (target >= 1.7x)")
    print(f"results identical on 1 and 2 workers: {outcomes[1] == outcomes[2]}")


if __name__ == "__main__":
    main()
