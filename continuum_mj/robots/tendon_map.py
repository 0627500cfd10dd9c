"""The constant-curvature tendon map: the tendon displacements a controller commands for a shape,
and the kinematic twin of a tendon robot (the constant-curvature model its policies train on).

    from continuum_mj.robots.tendon_map import TendonMap
    tendon_map = TendonMap(load_robot("ftdcr_v4"))
    pulls = tendon_map.displacements(kappa)   # (tendons,) m pulled, for the spatial curvatures kappa (2N,)
    twin = tendon_map.twin                    # the RobotSpec of the robot's constant-curvature model

The map (the one real tendon-robot controllers use, e.g. Webster & Jones 2010, sec. 3.2).  A
segment k of length l_k bent with the constant curvature vector u = (u_x, 0, u_z) in its body frame
(`continuum_mj.kinematics.spatial`: tangent +y, u_z the in-plane curvature, positive toward -x;
u_x positive toward +z) carries a tendon at p = (r cos a, 0, r sin a) from the backbone (r =
``tendon_offset``, a its angle, `RobotDescription.tendon_angles`).  The tendon's path through the
segment is the curve c(s) + R(s) p, whose speed is |e_y + u x p| = 1 + u_z p_x - u_x p_z exactly
(u x p lies along the tangent), so its length there is l_k (1 + u_z p_x - u_x p_z).  A tendon
ending at segment K runs through segments 0..K; its servo pulls it by the length it lost:

    d = sum_{k <= K} l_k (u_x,k p_z - u_z,k p_x)          (m, pulled positive)

linear in the curvatures, d = A kappa (`matrix`).  The tendons of a segment sum to zero when they
are spread evenly (sum p = 0), so a bend pulls some and lets the others out by as much: a servo
that lets its tendon out by exactly its lengthening leaves it just taut, and the MuJoCo model
(`continuum_mj.robots.backend`) then does with these displacements what its physics does (the
tendon's chords through the disks, the servo's compliance, slack, play, its force limit).

The kinematic twin: the spatial constant-curvature robot of the description's segment lengths,
whose curvature box is as large as the servos' travel allows: every shape in the box [-K, K]^(2N)
asks at most ``tendon_travel`` of every servo, K = travel / max_i sum_j |A_ij| (the box's worst
corner for the tendon that runs furthest); its rate limit asks at most ``tendon_speed`` of every
servo (the same ratio).  The control period is the default robot's 0.1 s.
"""

from __future__ import annotations

import math

import numpy as np

from continuum_mj.robots.description import RobotDescription, load_robot
from continuum_mj.spec import RobotSpec


class TendonMap:
    """A tendon robot's constant-curvature tendon map and its kinematic twin (module docstring)."""

    def __init__(self, description: RobotDescription | str):
        self.description = d = load_robot(description)
        n = d.segments
        self.matrix = np.zeros((d.tendons, 2 * n))
        for i, (segment, angle) in enumerate(d.tendon_angles()):
            px, pz = d.tendon_offset * math.cos(angle), d.tendon_offset * math.sin(angle)
            for k in range(segment + 1):
                self.matrix[i, k] = -d.segment_lengths[k] * px      # u_z of segment k
                self.matrix[i, n + k] = d.segment_lengths[k] * pz   # u_x of segment k
        self.travel = d.tendon_travel
        self.limit = self.travel / np.abs(self.matrix).sum(axis=1).max()  # K, 1/m
        self.twin = RobotSpec(n_sections=n, lengths=d.segment_lengths, spatial=True, kappa_min=-self.limit,
                              kappa_max=self.limit, kappa_rate_max=self.limit * d.servo_speed / self.travel)

    def displacements(self, kappa) -> np.ndarray:
        """The servos' displacements (m, pulled positive; shape (..., tendons)) for curvatures
        ``kappa`` (..., 2N), within the travel: a servo stops at the end of its range."""
        pulls = np.asarray(kappa, dtype=np.float64) @ self.matrix.T
        return np.clip(pulls, -self.travel, self.travel)


def kinematic_twin(description: RobotDescription | str) -> RobotSpec:
    """The `RobotSpec` of a tendon robot's constant-curvature model (module docstring)."""
    return TendonMap(description).twin
