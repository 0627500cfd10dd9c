"""The spatial robot's actuation: pull-only tendons routed through sites, against the
two-moment model the MuJoCo chain uses (issue 16: "say which and why, measured").

    python scripts/tendon_routing.py

Builds the spatial chain (`default` physics, open loop: no shape feedback, so only the
tendons load it) and adds, for each section, four MuJoCo spatial tendons at a radius r from
the backbone (+x, -x, +z, -z), each routed through a site on every link from the base to
the section's end, with a motor that can only pull.  A constant tension T on one tendon is
held until the chain is at rest, and its shape compared with what the two-moment model gives
the same section: a pure moment r T about one bending axis, so a constant curvature
r T / EI (the feed-forward the chain's controller applies).  Printed: the pulled section's
mean curvature against r T / EI, how uniform its hinge angles are (constant curvature:
all equal), the curvature leaked into the other sections, and the speed of both models.
"""

from __future__ import annotations

import time

import mujoco
import numpy as np
from benchmarking import machine_line, print_table

from continuum_mj import RobotSpec
from continuum_mj.backends.mujoco_model import (
    JointLayout,
    build_model_spec,
    link_name,
    rung_config,
)

RADIUS = 0.008  # m: the tendons' offset from the backbone (a 16 mm spacer disk on a 10 mm rod)
SIDES = {"+x": (RADIUS, 0.0, 0.0), "-x": (-RADIUS, 0.0, 0.0), "+z": (0.0, 0.0, RADIUS), "-z": (0.0, 0.0, -RADIUS)}


def routed_model(robot: RobotSpec, config) -> mujoco.MjModel:
    """The chain of ``config`` plus four pull-only site tendons per section (module docstring)."""
    spec = build_model_spec(robot, config)
    n = config.links_per_section
    bodies = ["world"] + [link_name(k, i) for k in range(robot.n_sections) for i in range(n)] + ["tip"]
    for body in bodies:
        frame = spec.worldbody if body == "world" else spec.body(body)
        for side, offset in SIDES.items():
            frame.add_site(name=f"{body}{side}", pos=list(offset), size=[0.001, 0, 0])
    for k in range(robot.n_sections):
        for side in SIDES:
            tendon = spec.add_tendon(name=f"s{k}{side}")
            for body in bodies[:n * (k + 1) + 2]:  # base, every link up to the section's end
                tendon.wrap_site(f"{body}{side}")
            spec.add_actuator(name=f"pull_s{k}{side}", trntype=mujoco.mjtTrn.mjTRN_TENDON, target=f"s{k}{side}",
                              gaintype=mujoco.mjtGain.mjGAIN_FIXED, gainprm=[1.0] + [0.0] * 9,
                              ctrllimited=True, ctrlrange=[-1e3, 0.0])  # pull only
    return spec.compile()


def held_shape(model, layout, robot, actuator: str, tension: float) -> np.ndarray:
    data = mujoco.MjData(model)
    data.ctrl[model.actuator(actuator).id] = -tension
    mujoco.mj_step(model, data, 3000)  # 30 s: at rest (damping time 0.1 s)
    return data.qpos.copy()


def main() -> None:
    print(f"machine: {machine_line()}")
    robot = RobotSpec(spatial=True)
    config = rung_config("default", feedback_gain=0.0, feedback_damping=0.0)
    model = routed_model(robot, config)
    layout = JointLayout.build(robot, config.links_per_section)
    rows = []
    for section, side in ((0, "+x"), (0, "+z"), (2, "-z")):
        for tension in (0.5, 5.0, 15.0):
            qpos = held_shape(model, layout, robot, f"pull_s{section}{side}", tension)
            kappa = layout.section_curvature(qpos, robot.curvature_lengths)
            entry = section + (robot.n_sections if "z" in side else 0)
            hinges = [j for j, e in enumerate(layout.section) if e == entry]
            per_point = len(hinges) // (config.links_per_section + 1)  # ("symmetric" splits z in halves)
            hinges = hinges[per_point:-per_point]  # the full hinge points: without the section's two ends
            full = qpos[hinges] / np.asarray(layout.fractions)[hinges]  # each point's bending
            ideal = RADIUS * tension / config.bending_stiffness
            others = np.delete(np.abs(kappa), entry).max()
            rows.append([f"s{section} {side}", f"{tension:g}", f"{ideal:.2f}", f"{abs(kappa[entry]):.3f}",
                         f"{abs(kappa[entry]) / ideal:.3f}", f"{np.std(full) / abs(np.mean(full)):.1e}",
                         f"{others:.3f}"])
    print(f"\none tendon pulled with tension T at r = {RADIUS * 1e3:g} mm, held at rest; the two-moment model "
          "gives its section the constant curvature r T / EI")
    print_table(["tendon", "T (N)", "r T / EI (1/m)", "site tendons: κ magnitude (1/m)", "ratio", "hinge spread (std/mean)",
                 "largest κ elsewhere (1/m)"], rows)

    moments = build_model_spec(robot, rung_config("default")).compile()
    timings = []
    for label, m in (("two-moment (the chain's)", moments), ("12 site tendons (+ the chain's 6, idle)", model)):
        data = mujoco.MjData(m)
        data.ctrl[:] = 0.0
        start = time.perf_counter()
        mujoco.mj_step(m, data, 5000)
        timings.append([label, m.ntendon, m.nu, f"{5000 / (time.perf_counter() - start) / 10:,.0f}"])
    print("\nspeed, one core (control steps/s: 10 physics steps each)")
    print_table(["actuation", "tendons", "actuators", "control steps/s"], timings)


if __name__ == "__main__":
    main()
