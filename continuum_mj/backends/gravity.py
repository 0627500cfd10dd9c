"""Gravity's pull on the shape as a curvature offset per section: what the friction band's models
(`continuum_mj.backends.friction_band`, the kinematic plant, the `hysteresis` compensator) add to
a robot whose weight bends it.

The planar robot's plane is vertical on the MuJoCo rungs with gravity: its base points up (+y)
and gravity is -9.81 m/s^2 along y.  Each hinge then carries the moment of everything beyond it,
the backbone's weight and the payload's.  A section's tendon puts one moment on all of its
hinges (its input, less the tendon's friction, `mujoco_model`), so at rest the section's bending
angle is its input's plus the mean of its hinges' gravity moments over EI, and with the friction
band of half-width b::

    shape_k in [drive_k + sag_k - b, drive_k + sag_k + b]
    sag_k   = (1 / l_k) * integral over section k of  m(s) ds
    m(s)    = -( w * integral_s^L (x(t) - x(s)) dt  +  p * (x(L) - x(s)) )      (1/m)

with x the horizontal coordinate of the backbone at arc length s (the kinematic model's: a
positive curvature bends toward -x, where the weight adds to it), w the backbone's weight per
length over EI (``weight``, 1/m^3) and p the payload's weight over EI (``payload``, 1/m^2).
The shape in the integrals is the constant-curvature one, on `POINTS` sub-arcs a section (the
midpoint rule).  Checked against a quadrature of the same integrals and against MuJoCo's
frictionless equilibrium under gravity (`tests/test_gravity.py`: MuJoCo's sag on the `realistic`
robot, up to 1.8 1/m a section against its 3 1/m half-band, is 0.5-2.1 % larger, its spacer disks
being point masses at the ends of the fifths of a section, not spread).

On the spatial robot (base up, gravity along -y as well) the moment about each station is a
vector, r x (0, -W, 0) summed over what lies beyond it, and each bending component's sag is its
share about that component's hinge axis, the station's body z (u_z) and x (u_x): the same
integrals with the moment taken in the backbone's frame (`spatial.arc_frames`).

`load` derives (w, p) from a MuJoCo model's physics: spacer disks counted into the backbone's
weight per length.
"""

from __future__ import annotations

import numpy as np

from continuum_mj.backends.mujoco_model import GRAVITY
from continuum_mj.kinematics import planar, spatial

POINTS = 16     # sub-arcs a section for the midpoint rule (0.2 % of the sag on the realistic robot)
ITERATIONS = 2  # fixed-point passes where the shape and its sag decide each other (sag's slope is < 0.2)


def sag(kappa, lengths, weight, payload) -> np.ndarray:
    """Each curvature's gravity sag (1/m), the shape of ``kappa``: robots of curvatures ``kappa``
    (..., N) planar, or (..., 2N) spatial (u_z of every section, then u_x), and section lengths
    ``lengths`` ((N,) or (..., N)), whose weight per length over EI is ``weight`` (1/m^3) and
    payload's weight over EI ``payload`` (1/m^2), each a number or (...,)."""
    kappa = np.asarray(kappa, dtype=np.float64)
    n = np.shape(lengths)[-1] if np.ndim(lengths) else kappa.shape[-1]
    lengths = np.broadcast_to(np.asarray(lengths, dtype=np.float64), kappa.shape[:-1] + (n,))
    weight, payload = (np.asarray(v, dtype=np.float64)[..., None] for v in (weight, payload))
    mass = weight * np.repeat(lengths / POINTS, POINTS, axis=-1)        # each sub-arc's weight / EI
    if kappa.shape[-1] == n:                                            # planar: the moment about z
        x = planar.backbone(kappa, lengths, 2 * POINTS)[..., 0]        # (..., 2 P N + 1)
        return _moment(x[..., 1::2, None], x[..., -1:, None], mass, payload)[..., 0].reshape(
            kappa.shape[:-1] + (n, POINTS)).mean(axis=-1)
    # spatial: the moment vector at the sub-arcs' midpoints, in each one's frame
    # (and the last section's end, the tip, from the same walk)
    positions, rotations = spatial.arc_frames(kappa, lengths, np.append((np.arange(POINTS) + 0.5) / POINTS, 1.0))
    tip = positions[..., -1, -1:, :]
    shape = positions.shape[:-3] + (n * POINTS,)
    positions, rotations = positions[..., :-1, :].reshape(shape + (3,)), rotations[..., :-1, :, :].reshape(shape + (3, 3))
    arm = _moment(positions, tip, mass, payload)                       # -(sum of weight x lever)
    torque = np.stack([-arm[..., 2], np.zeros(shape), arm[..., 0]], axis=-1)   # lever x (0, -W, 0)
    local = np.einsum("...ji,...j->...i", rotations, torque)           # in the station's frame
    per_section = local.reshape(shape[:-1] + (n, POINTS, 3)).mean(axis=-2)
    return np.concatenate([per_section[..., 2], per_section[..., 0]], axis=-1)


def _moment(points: np.ndarray, tip: np.ndarray, mass: np.ndarray, payload: np.ndarray) -> np.ndarray:
    """-(sum over the sub-arcs beyond each of ``points`` (..., M, D) of their weight times the
    lever from it, plus the payload's at ``tip`` (..., 1, D)): the planar moment's integrand
    (D = 1, x only), or the vector whose cross product with -y is the moment (D = 3)."""
    weighted = mass[..., None] * points
    beyond = np.cumsum(weighted[..., ::-1, :], axis=-2)[..., ::-1, :] - weighted     # over the sub-arcs past i
    beyond_mass = (np.cumsum(mass[..., ::-1], axis=-1)[..., ::-1] - mass)[..., None]
    return -(beyond - points * beyond_mass + payload[..., None] * (tip - points))


def load(config, section_lengths) -> dict[str, float]:
    """``{"weight": w, "payload": p}`` of a MuJoCo model's physics ``config`` (a `MujocoConfig`) on
    sections of ``section_lengths`` (m): zeros where it has no gravity.  The spacer disks (their
    mass a section, spread over its length) count into the backbone's weight."""
    if config.gravity == "none":
        return {"weight": 0.0, "payload": 0.0}
    lengths = np.asarray(section_lengths, dtype=np.float64)
    disks = config.disk_mass * config.disks_per_section / lengths
    if np.ptp(disks) > 1e-12 * disks.max(initial=1.0):
        raise ValueError("gravity.load: the sections' disks spread differently over their lengths; "
                         "one weight per length does not describe the robot")
    ei = config.bending_stiffness
    return {"weight": float((config.line_density + disks[0]) * GRAVITY / ei),
            "payload": float(config.tip_mass * GRAVITY / ei)}
