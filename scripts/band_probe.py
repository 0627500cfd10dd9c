"""How wide the friction band is on a MuJoCo rung, section by section and in each direction.

From rest at a few start shapes, one section's command is ramped at the rate limit (up, then
from rest again down) while the others hold; the band is the command's travel before that
section's measured curvature moves by 0.05 1/m.  The play model the `hysteresis` compensator
designs with (`ladder.REALISTIC_PLANT`) has the same half-band, 3 1/m, both ways; under gravity
and a payload the rung's is not symmetric (the research log's "Robust control for the suite,
second round").  About 10 s::

    python scripts/band_probe.py [--rung realistic]
"""

from __future__ import annotations

import argparse

import numpy as np

from continuum_mj.envs.vector import ContinuumVectorEnv
from continuum_mj.ladder import NAMES

STARTS = np.array([[2.0, 6.0, 6.0], [8.0, 8.0, 8.0], [12.0, 4.0, 2.0]])  # 1/m
MOVED = 0.05   # 1/m: a section that has moved this much has left its band
STEPS = 80     # control steps a ramp may take (8 1/m of command at the rate limit)


def band_travel(rung: str) -> np.ndarray:
    """(sections, 2 directions (up, down), starts): command travel (1/m) before each section moves."""
    env = ContinuumVectorEnv(len(STARTS), task="reach", backend="mujoco", rung=rung)
    travel = np.full((STARTS.shape[1], 2, len(STARTS)), np.nan)
    for section in range(STARTS.shape[1]):
        for d, sign in enumerate((1.0, -1.0)):
            _, info = env.reset(seed=0, options={"kappa": STARTS})
            shape0, command0 = info["kappa"][:, section].copy(), info["kappa_cmd"][:, section].copy()
            action = np.zeros(STARTS.shape, np.float32)
            action[:, section] = sign
            for _ in range(STEPS):
                _, _, _, _, info = env.step(action)
                moved = (np.abs(info["kappa"][:, section] - shape0) > MOVED) & np.isnan(travel[section, d])
                travel[section, d, moved] = np.abs(info["kappa_cmd"][moved, section] - command0[moved])
    env.close()
    return travel


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rung", default="realistic", choices=NAMES, help="the MuJoCo rung (default realistic)")
    args = parser.parse_args(argv)
    travel = band_travel(args.rung)
    print(f"command travel (1/m) before a section moves, on MuJoCo {args.rung}, from rest at "
          + ", ".join(str(s.tolist()) for s in STARTS))
    for section, rows in enumerate(travel):
        up, down = (", ".join("-" if np.isnan(v) else f"{v:.1f}" for v in row) for row in rows)
        print(f"  section {section + 1}: up {up}; down {down}")


if __name__ == "__main__":
    main()
