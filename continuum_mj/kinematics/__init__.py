"""Exact constant-curvature kinematics, one interface for both robots.

=============  ==========================================================
module         robot
=============  ==========================================================
`planar`       N sections bending in the x-y plane (the paper's Eq. 1-3)
`spatial`      N sections bending in 3-D, u = (u_x, 0, u_z) per section
`solve`        the bound-aware inverse kinematics both share
=============  ==========================================================

The two modules offer the same functions on their own curvature vectors (planar:
N curvatures; spatial: 2N, the planar ones first): ``tip`` (the tip's coordinates, 2 or
3), ``forward_columns`` and ``forward_one`` (the batched and the one-robot hot paths),
``jacobian`` (d tip / d kappa), ``backbone``, ``goal_error`` / ``goal_jacobian`` (for the
solver), and ``COMPONENTS`` / ``DIMS``.  `model_of(spec)` picks a robot's module, so code
that works on any robot never asks which it is.

The planar names stay importable from here (``kinematics.forward`` is the planar tip pose
(x, y, theta), as in the first round).
"""

from __future__ import annotations

from continuum_mj.kinematics import planar, spatial
from continuum_mj.kinematics.planar import (
    backbone,
    forward,
    forward_columns,
    forward_one,
    jacobian,
    section_ends,
    sinc,
    sinc_derivative,
)
from continuum_mj.kinematics.solve import inverse, refine


def model_of(spec):
    """The kinematics module of robot ``spec`` (a `RobotSpec`): `spatial` or `planar`."""
    return spatial if spec.spatial else planar


__all__ = ["backbone", "forward", "forward_columns", "forward_one", "inverse", "jacobian", "model_of", "planar",
           "refine", "section_ends", "sinc", "sinc_derivative", "spatial"]
