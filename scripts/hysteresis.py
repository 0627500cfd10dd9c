"""The actuation hysteresis loop of the ladder rungs: commanded vs reached section curvature
over an up-down ramp, and where the tip stays after a pull and release.

    python scripts/hysteresis.py [--out assets/media/hysteresis] [--rate 0.5]

Every section is ramped together at ``--rate`` (1/m/s, default half the rate limit)
from 0 up to the upper limit, down to the lower one and back to 0, then held 3 s.
Printed per rung: the band (reached curvature on the way down minus on the way up,
at the mid command), as a share of the curvature range; and the tip's distance, after
the release and the hold, from where the same rung's robot rests when reset to the
straight command (the pull-and-release test of a real robot).
"""

from __future__ import annotations

import argparse

import numpy as np
from benchmarking import print_table

from continuum_mj import RobotSpec
from continuum_mj.backends.mujoco_backend import MujocoBackend
from continuum_mj.backends.mujoco_model import rung_config

RUNGS = ("open_loop", "friction", "realistic")


def loop(rung: str, rate: float, robot: RobotSpec):
    backend = MujocoBackend(robot, rung_config(rung))
    backend.reset(np.zeros(robot.n_sections))
    rest = backend.tip_position
    steps = lambda span: int(round(span / (rate * robot.dt)))  # noqa: E731
    plan = ([rate] * steps(robot.kappa_max) + [-rate] * steps(robot.kappa_max - robot.kappa_min)
            + [rate] * steps(-robot.kappa_min))
    commanded, reached = [], []
    for r in plan:
        backend.step(np.full(robot.n_sections, r))
        commanded.append(backend.kappa_cmd)
        reached.append(backend.kappa)
    for _ in range(30):
        backend.step(np.zeros(robot.n_sections))
    return np.array(commanded), np.array(reached), np.linalg.norm(backend.tip_position - rest)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--out", default=None, help="write the loop figure here (PNG + PDF)")
    parser.add_argument("--rate", type=float, default=0.5, help="ramp rate, 1/m/s")
    args = parser.parse_args()
    robot = RobotSpec()
    mid = 0.5 * (robot.kappa_min + robot.kappa_max)
    up_end = int(round(robot.kappa_max / (args.rate * robot.dt)))
    loops, rows = {}, []
    for rung in RUNGS:
        commanded, reached, tip_offset = loop(rung, args.rate, robot)
        loops[rung] = (commanded, reached)
        up = np.interp(mid, commanded[:up_end, 0], reached[:up_end, 0])
        down_c, down_r = commanded[up_end:, 0], reached[up_end:, 0]
        descending = np.argmin(down_c)
        down = np.interp(mid, down_c[:descending][::-1], down_r[:descending][::-1])
        band = down - up
        rows.append([rung, f"{band:.2f}", f"{band / (robot.kappa_max - robot.kappa_min):.0%}",
                     f"{tip_offset * 1000:.1f}"])
    print(f"up-down ramp at {args.rate} 1/m/s, section 1, band at kappa_cmd = {mid:g} 1/m")
    print_table(["rung", "band (1/m)", "share of the range", "tip offset after release (mm)"], rows)
    if args.out:
        from continuum_mj.reports import plots

        fig, ax = plots.plt.subplots(figsize=(5, 4))
        for rung, (commanded, reached) in loops.items():
            ax.plot(commanded[:, 0], reached[:, 0], label=rung)
        ax.plot([robot.kappa_min, robot.kappa_max], [robot.kappa_min, robot.kappa_max], "k:", lw=1,
                label="reached = commanded")
        ax.set(xlabel="commanded curvature, section 1 (1/m)", ylabel="reached curvature (1/m)",
               title=f"Hysteresis over an up-down ramp ({args.rate} 1/m/s)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        for path in plots.save_figure(fig, args.out):
            print(f"wrote {path}")


if __name__ == "__main__":
    main()
