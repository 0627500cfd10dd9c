"""How well the kinematic plant stands in for a MuJoCo rung: the same policies on both.

    python scripts/plant_surrogate.py [NAME=]POLICY [[NAME=]POLICY ...] [--episodes 500] [--out FILE.md]

Each policy runs the held-out protocol on MuJoCo ``realistic`` and on the kinematic model
made into that rung's robot by the domain-randomisation plant with every range pinned to the
rung's value (`ladder.REALISTIC_PLANT`: a 0.1 s lag, a 6 1/m friction band, the tip sensed with 1 mm
noise one step late, curvatures known only as commanded), then on the plant with the friction
band alone.  If the plant captures what makes the rung hard, the success rates agree; the
kinematic plant costs a fraction of MuJoCo's time (printed).
"""

from __future__ import annotations

import argparse
import time

from benchmarking import machine_line, print_table

from continuum_mj.evaluation.protocol import EvalProtocol, evaluate_policy
from continuum_mj.ladder import REALISTIC_PLANT
from continuum_mj.policies.loading import load_policy

MODELS = (("mujoco:realistic", {"backend": "mujoco", "rung": "realistic"}),
          ("kinematic plant = realistic", {"backend": "kinematic", "randomize": REALISTIC_PLANT}),
          ("kinematic plant, friction band only", {"backend": "kinematic", "randomize": {"backlash": [3.0, 3.0]}}))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("policies", nargs="+")
    parser.add_argument("--episodes", type=int, default=500)
    parser.add_argument("--out", help="also write the table (markdown) here")
    args = parser.parse_args()
    print(f"machine: {machine_line()}")
    protocol = EvalProtocol(episodes=args.episodes)
    rows = []
    for given in args.policies:
        label, _, run = given.rpartition("=")
        policy = load_policy(run)
        row = [label or policy.name]
        for _, kwargs in MODELS:
            start = time.perf_counter()
            result = evaluate_policy(policy.model, protocol, **policy.env_kwargs, **kwargs)
            success = result.summary()["success_final"]
            row.append(f"{success['value'] * 100:.1f}% [{success['ci95'][0] * 100:.1f}, "
                       f"{success['ci95'][1] * 100:.1f}] ({time.perf_counter() - start:.0f} s)")
        rows.append(row)
    header = ["policy", *(label for label, _ in MODELS)]
    print_table(header, rows)
    if args.out:
        from continuum_mj.io import atomic_write_text

        lines = [f"Final-step success on {args.episodes} held-out episodes (seed {protocol.seed}); "
                 "evaluation wall time in brackets.", "", "| " + " | ".join(header) + " |",
                 "|" + "---|" * len(header), *("| " + " | ".join(r) + " |" for r in rows)]
        atomic_write_text(args.out, "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
