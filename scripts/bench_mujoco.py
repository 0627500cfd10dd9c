"""MuJoCo model speed: control steps/s vs links per section and on every ladder rung,
and batched vs serial evaluation.

    python scripts/bench_mujoco.py [--quick]

One control step = dt = 0.1 s of physics (10 physics steps at the default 10 ms).
Targets (issues 3, 6, 10): >= 1,000 control steps/s on one core for 3 x 10 links
(>= 100x real time), on `default` and on `realistic` (friction, lag, payload);
1,000 held-out episodes x 200 steps on `default` in <= 2 min.  Issue 16: the spatial
robot (two hinges per node, two actuators per section) >= 500 control steps/s at 3 x 10,
measured beside the planar one on every rung.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from benchmarking import machine_line, print_table, rate

from continuum_mj import RobotSpec, kinematics
from continuum_mj.backends.mujoco_backend import MujocoBackend
from continuum_mj.backends.mujoco_model import rung_config
from continuum_mj.control.baselines import JacobianController
from continuum_mj.evaluation.protocol import EvalProtocol, evaluate_policy
from continuum_mj.ladder import NAMES as RUNG_NAMES


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="fewer episodes in the evaluation comparison")
    args = parser.parse_args()
    print(f"machine: {machine_line()}")
    robot = RobotSpec()
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (1000, 6))

    def control_rate(rung: str, links: int, spec: RobotSpec = robot, **physics) -> tuple[MujocoBackend, float]:
        backend = MujocoBackend(spec, rung_config(rung, links_per_section=links, **physics))
        backend.reset(np.full(spec.n_curvatures, 4.0))
        steps = max(5, 400 // links)
        counter = iter(range(10**9))

        def run():
            for _ in range(steps):
                backend.step(actions[next(counter) % 1000, :spec.n_curvatures])

        return backend, rate(run, steps, min_seconds=0.5, repeats=2)

    rows = []
    for links in (2, 5, 10, 20, 30, 50):
        backend, per_s = control_rate("default", links)
        rows.append([f"3 x {links}", backend.model.nv, backend.n_substeps, f"{per_s:,.0f}",
                     f"{per_s * robot.dt:,.0f}x"])
    print("\nMuJoCo `default` rung, one core, random actions")
    print_table(["links", "dofs", "physics steps / control step", "control steps/s", "real-time factor"], rows)

    rows = []
    reference = None
    for rung in RUNG_NAMES:
        backend, per_s = control_rate(rung, 10)
        reference = reference or per_s
        rows.append([rung, backend.model.nu, backend.model.opt.noslip_iterations, f"{per_s:,.0f}",
                     f"{per_s * robot.dt:,.0f}x", f"{per_s / reference:.2f}"])
    print("\nevery ladder rung, 3 x 10 links, one core, random actions (target >= 1,000 control steps/s)")
    print_table(["rung", "actuators", "noslip iterations", "control steps/s", "real-time factor",
                 "vs ideal"], rows)

    spatial = RobotSpec(spatial=True)
    rows = []
    for rung in RUNG_NAMES:
        flat, flat_rate = control_rate(rung, 10)
        backend, per_s = control_rate(rung, 10, spatial)
        rows.append([rung, backend.model.nv, backend.model.nu, f"{flat_rate:,.0f}", f"{per_s:,.0f}",
                     f"{per_s / flat_rate:.2f}", f"{per_s * robot.dt:,.0f}x"])
    print("\nthe spatial robot beside the planar one, 3 x 10 links, one core, random actions "
          "(target >= 500 control steps/s)")
    print_table(["rung", "spatial dofs", "spatial actuators", "planar steps/s", "spatial steps/s",
                 "spatial / planar", "spatial real-time factor"], rows)

    shapes = np.random.default_rng(1).uniform(spatial.kappa_min, spatial.kappa_max, (200, spatial.n_curvatures))
    rows = []
    for joints in ("alternating", "fixed", "symmetric"):
        for links in (10, 20):
            backend = MujocoBackend(spatial, rung_config("default", links_per_section=links, spatial_joints=joints))
            errors = []
            for kappa in shapes:
                backend.reset(kappa)
                errors.append(np.linalg.norm(backend.tip_position - kinematics.spatial.forward(kappa, spatial.lengths)))
            per_s = control_rate("default", links, spatial, spatial_joints=joints)[1]
            rows.append([joints, f"3 x {links}", backend.model.nv, f"{max(errors) * 1e3:.3f}",
                         f"{np.mean(errors) * 1e3:.3f}", f"{per_s:,.0f}"])
    print("\nthe spatial hinge arrangements (`spatial_joints`): static tip error against the exact kinematics, "
          "200 random shapes of the curvature box, and speed on `default`, one core")
    print_table(["spatial_joints", "links", "dofs", "static error max mm", "mean mm", "control steps/s"], rows)

    episodes = 100 if args.quick else 1000
    protocol = EvalProtocol(episodes=episodes)
    policy = JacobianController(robot)
    timings = {}
    for label, kwargs in (("batched, 2 threads", {"threads": 2}), ("batched, 1 thread", {"threads": 1}),
                          ("one by one", {"batch_size": 1, "threads": 1})):
        if label == "one by one" and episodes > 100:
            sub = EvalProtocol(episodes=100)
            start = time.perf_counter()
            evaluate_policy(policy, sub, backend="mujoco", rung="default", **kwargs)
            timings[label] = (time.perf_counter() - start) * episodes / 100
            continue
        start = time.perf_counter()
        evaluate_policy(policy, protocol, backend="mujoco", rung="default", **kwargs)
        timings[label] = time.perf_counter() - start
    serial = timings["one by one"]
    print(f"\nheld-out evaluation, {episodes} episodes x 200 steps on `default` (Jacobian baseline policy)"
          + ("; one by one timed on 100 episodes and scaled" if episodes > 100 else ""))
    print_table(["mode", "wall time (s)", "speed-up over one by one"],
                [[k, f"{v:.1f}", f"{serial / v:.2f}x"] for k, v in timings.items()])


if __name__ == "__main__":
    main()
