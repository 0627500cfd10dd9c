"""Where things are along the MuJoCo chain: its link frames by arc length, points at any arc
lengths, and point loads (a force and a moment at an arc length) as generalised forces.

The chain (`continuum_mj.backends.mujoco_model`) is ``links_per_section`` links per section,
each link's frame at its start, the ``tip`` body at the end; arc length s runs from the base.
A point at s lies on the chord of the link that holds it (second-order close to the arc).

A point load at s acts on the link that holds s.  At a hinge point a *moment* is split between
the link before and the link after.  The hinge (at a section boundary, its two coincident half
hinges) stands for the arc around its point, half a link on each side, and a moment at the point
bends only the arc before it; so the link after takes the share of the hinge's arc that lies
before the point (1/2 between equal links, 0 at the clamped base, 1 at the tip) and the link
before takes the rest.  All on the link after, the hinge would turn by twice what it should
between equal links, an error of first order in the link length; split, the chain's statics
stay second-order (measured against a Cosserat rod: ``assets/README.md``, "Checked against a
Cosserat rod").  A force at a hinge point has no arm about that hinge, so it needs no split.
"""

from __future__ import annotations

import mujoco
import numpy as np

from continuum_mj.backends.mujoco_model import link_name
from continuum_mj.spec import RobotSpec


class ChainFrames:
    """The link frames of one compiled chain of ``robot`` with ``links`` links per section."""

    def __init__(self, model: mujoco.MjModel, robot: RobotSpec, links: int):
        self.robot = robot
        self.links = int(links)
        self.bodies = np.array([model.body(link_name(k, i)).id for k in range(robot.n_sections)
                                for i in range(self.links)] + [model.body("tip").id])
        lengths = np.repeat(robot.lengths_array / self.links, self.links)
        self.arc = np.concatenate([[0.0], np.cumsum(lengths)])  # arc length of each frame's origin
        self.length = float(self.arc[-1])

    def points(self, data: mujoco.MjData, s) -> np.ndarray:
        """(len(s), 3) positions at arc lengths ``s`` (m, 0 ... robot length), on the link chords."""
        s = np.asarray(s, dtype=float)
        if s.size and (s.min() < -1e-12 or s.max() > self.length + 1e-12):
            raise ValueError(f"arc lengths must be within 0 ... {self.length:g} m, got {s.min():g} ... {s.max():g}")
        frames = data.xpos[self.bodies]
        return np.stack([np.interp(s, self.arc, frames[:, c]) for c in range(3)], -1)

    def apply_wrench(self, model: mujoco.MjModel, data: mujoco.MjData, s: float, force, moment,
                     qfrc: np.ndarray) -> None:
        """Add to ``qfrc`` (nv,) the generalised forces of ``force`` (N) and ``moment`` (N m), both in
        the world frame, acting at arc length ``s`` of the current pose (kinematics computed)."""
        force = np.asarray(force, dtype=float)
        moment = np.asarray(moment, dtype=float)
        point = self.points(data, [s])[0]
        last = len(self.bodies) - 1
        nearest = int(np.abs(self.arc - s).argmin())
        at_hinge = abs(self.arc[nearest] - s) <= 1e-9 * max(self.length, 1.0)  # (the arcs are sums of floats)
        index = nearest if at_hinge else min(int(np.searchsorted(self.arc, s, side="right")) - 1, last)
        share = 1.0  # of the moment, on the link after the point
        if at_hinge:
            before = self.arc[index] - self.arc[index - 1] if index > 0 else 0.0
            after = self.arc[index + 1] - self.arc[index] if index < last else 0.0
            share = before / (before + after)
            if index > 0 and share < 1.0:
                mujoco.mj_applyFT(model, data, np.zeros(3), (1.0 - share) * moment, point,
                                  int(self.bodies[index - 1]), qfrc)
        mujoco.mj_applyFT(model, data, force, share * moment, point, int(self.bodies[index]), qfrc)
