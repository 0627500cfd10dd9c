"""Exact piecewise-constant-curvature kinematics of a spatial N-section continuum robot.

The planar model (`continuum_mj.kinematics.planar`) bent out of its plane.  Section k
(length l_k) has a constant curvature vector u_k = (u_x, 0, u_z) in its body frame,
whose tangent is body +y: u_z is the planar curvature (positive bends toward -x),
u_x bends out of the plane (positive toward +z); there is no twist.  The section's
end pose is the product of exponentials exp(l_k xi_k), xi_k = (u_k, e_y) (angular,
linear), and the tip pose their product, base to tip.

With phi = l u and theta^2 = s = |phi|^2, Rodrigues' formula and its SE(3) twin give,
in functions of s alone (so nothing divides by |u|, and the straight shape is exact):

    R_k = I + S(s) [phi] + A(s) [phi]^2,
    p_k = l (I + A(s) [phi] + B(s) [phi]^2) e_y = l (-A phi_z, 1 - B s, A phi_x),

    S = sin(theta) / theta,  A = (1 - cos theta) / theta^2,  B = (theta - sin theta) / theta^3,

each evaluated by its Taylor series in s below `_SERIES_BELOW` (where the closed forms
cancel) and in closed form above.  With every u_x = 0 this is the planar model: R_k is
the rotation by omega_k = kappa_k l_k about z and p_k the planar chord (tested to rounding).

The curvatures of a robot are one vector of 2N numbers, ``kappa = (u_z of sections 1..N,
u_x of sections 1..N)``: its first N entries are the planar robot's curvatures, so the
planar robot is this one with the second half held at zero.  Every function is batched
over any leading dimensions of ``kappa`` (..., 2N); ``lengths`` (N,) broadcasts.

The closed-form Jacobian (`jacobian`): a change of section k's curvature moves the
section's own end (the derivative of p_k) and rotates everything beyond it rigidly about
that end by the angle R_0k J_r(phi) l e_i, with J_r = I - A [phi] + B [phi]^2 the right
Jacobian of SO(3): the planar Jacobian's two parts, in 3-D.
"""

from __future__ import annotations

import math

import numpy as np

from continuum_mj.kinematics.planar import checked_points

COMPONENTS = 2  # curvature components per section: u_z (in the plane), u_x (out of it)
DIMS = 3        # the tip's coordinates
# Below this s = theta^2 the coefficient functions are evaluated by their Taylor series
# (7 terms: the first omitted one is below 1e-18 there); above, the closed forms lose at
# most ~1e-14 to cancellation.
_SERIES_BELOW = 0.04
_SERIES_TERMS = 7


# Taylor coefficients in s of S, A, B (sum_k (-1)^k s^k / (2k + offset)!, offset 1, 2, 3) and of
# dA/ds, dB/ds, highest power first (Horner's order); computed once.
_TAYLOR = [[(-1) ** k / math.factorial(2 * k + offset) for k in range(_SERIES_TERMS)] for offset in (1, 2, 3)]
_SERIES = [c[::-1] for c in _TAYLOR] + [[k * c for k, c in enumerate(_TAYLOR[i])][1:][::-1] for i in (1, 2)]


def _series(s, coeffs):
    """A polynomial in s by Horner's rule, on floats or arrays alike."""
    total = coeffs[0]
    for c in coeffs[1:]:
        total = total * s + c
    return total


def _closed(s, sqrt, sin):
    """(S, A, B, dA/ds, dB/ds) in closed form for s > 0, with ``sqrt``/``sin`` of math or numpy."""
    theta = sqrt(s)
    sin_t, half = sin(theta), sin(0.5 * theta)
    versine = 2.0 * half * half  # 1 - cos theta, without the cancellation
    return (sin_t / theta, versine / s, (theta - sin_t) / (theta * s),
            (theta * sin_t - 2.0 * versine) / (2.0 * s * s),
            (theta * versine - 3.0 * (theta - sin_t)) / (2.0 * s * s * theta))


def coefficients(s) -> tuple[np.ndarray, ...]:
    """(S, A, B, dA/ds, dB/ds) of s = theta^2 (see the module docstring), exact for every s >= 0.
    One s (the planners' single-robot calls) is computed on Python floats: the same operations,
    the same numbers bit for bit (tested), without numpy's per-call cost."""
    if np.ndim(s) == 0:
        s = float(s)
        values = [_series(s, c) for c in _SERIES] if s < _SERIES_BELOW else _closed(s, math.sqrt, math.sin)
        return tuple(np.float64(value) for value in values)
    return array_coefficients(s)


def array_coefficients(s) -> tuple[np.ndarray, ...]:
    """`coefficients` on numpy arrays, whatever their shape (the path of a batch)."""
    s = np.asarray(s, dtype=np.float64)
    small = s < _SERIES_BELOW
    closed = _closed(np.where(small, 1.0, s), np.sqrt, np.sin)
    return tuple(np.where(small, _series(s, c), b) for c, b in zip(_SERIES, closed))


def _as_inputs(kappa, lengths):
    kappa = np.asarray(kappa, dtype=np.float64)
    if kappa.ndim == 0 or kappa.shape[-1] % 2:
        raise ValueError(f"spatial kappa must have 2N entries on its last axis (u_z then u_x of each section), "
                         f"got shape {kappa.shape}")
    n = kappa.shape[-1] // 2
    lengths = np.asarray(lengths, dtype=np.float64)
    if lengths.shape[-1:] != (n,) and lengths.ndim:
        raise ValueError(f"lengths must have {n} entries (one per section), got shape {lengths.shape}")
    return kappa, np.broadcast_to(lengths, kappa.shape[:-1] + (n,))


def _section(phi_x: np.ndarray, phi_z: np.ndarray, length):
    """(R (..., 3, 3), p (..., 3), coefficients) of one section of bending angles phi = l u."""
    s = phi_x * phi_x + phi_z * phi_z
    S, A, B, dA, dB = coef = coefficients(s)
    R = np.empty(s.shape + (3, 3))
    R[..., 0, 0] = 1.0 + A * (phi_x * phi_x - s)
    R[..., 0, 1] = -S * phi_z
    R[..., 0, 2] = A * phi_x * phi_z
    R[..., 1, 0] = S * phi_z
    R[..., 1, 1] = 1.0 - A * s
    R[..., 1, 2] = -S * phi_x
    R[..., 2, 0] = A * phi_x * phi_z
    R[..., 2, 1] = S * phi_x
    R[..., 2, 2] = 1.0 + A * (phi_z * phi_z - s)
    p = np.stack([-A * phi_z, 1.0 - B * s, A * phi_x], -1) * length[..., None]
    return R, p, coef


def _walk(kappa: np.ndarray, lengths: np.ndarray):
    """Base to tip: per section its start frame (R_0(k-1), o_(k-1)), bending angles and
    coefficients; and the tip frame (R, p)."""
    n = kappa.shape[-1] // 2
    R = np.broadcast_to(np.eye(3), kappa.shape[:-1] + (3, 3))
    o = np.zeros(kappa.shape[:-1] + (3,))
    sections = []
    for k in range(n):
        length = lengths[..., k]
        phi_z, phi_x = kappa[..., k] * length, kappa[..., n + k] * length
        R_k, p_k, coef = _section(phi_x, phi_z, length)
        sections.append((R, o, phi_x, phi_z, length, coef))
        o = o + np.einsum("...ij,...j->...i", R, p_k)
        R = R @ R_k
    return sections, (R, o)


def pose(kappa, lengths) -> tuple[np.ndarray, np.ndarray]:
    """The tip frame: rotation (..., 3, 3) and position (..., 3) in m."""
    kappa, lengths = _as_inputs(kappa, lengths)
    return _walk(kappa, lengths)[1]


def forward(kappa, lengths) -> np.ndarray:
    """Tip position (x, y, z) in m, shape (..., 3)."""
    return pose(kappa, lengths)[1]


tip = forward  # the tip's coordinates, as `planar.tip`


def forward_columns(kappa_cols: np.ndarray, lengths, *, angle: bool = False) -> np.ndarray:
    """`forward` for curvatures laid out components-first, (2N, B), with lengths (N,) or (N, B):
    rows x, y, z (3, B), the layout of the batched backends.  No tip angle in 3-D."""
    if angle:
        raise ValueError("the spatial robot's tip has an orientation, not an angle: use pose()")
    kappa_cols = np.asarray(kappa_cols, dtype=np.float64)
    lengths = np.asarray(lengths, dtype=np.float64)
    return forward(kappa_cols.T, lengths.T if lengths.ndim == 2 else lengths).T


def forward_one(kappa: list[float], lengths: list[float]) -> tuple[float, float, float]:
    """`forward` for one robot on Python floats (the single env's hot path: no numpy call)."""
    n = len(lengths)
    # the world rotation, row-major, and the position
    r = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    x = y = z = 0.0
    for k, length in enumerate(lengths):
        px, pz = kappa[n + k] * length, kappa[k] * length
        s = px * px + pz * pz
        S, A, B = [_series(s, c) for c in _SERIES[:3]] if s < _SERIES_BELOW else _closed(s, math.sqrt, math.sin)[:3]
        # p_k and R_k as in `_section`
        lx, ly, lz = -A * pz * length, (1.0 - B * s) * length, A * px * length
        x += r[0] * lx + r[1] * ly + r[2] * lz
        y += r[3] * lx + r[4] * ly + r[5] * lz
        z += r[6] * lx + r[7] * ly + r[8] * lz
        m = (1.0 + A * (px * px - s), -S * pz, A * px * pz,
             S * pz, 1.0 - A * s, -S * px,
             A * px * pz, S * px, 1.0 + A * (pz * pz - s))
        r = [r[3 * i] * m[j] + r[3 * i + 1] * m[3 + j] + r[3 * i + 2] * m[6 + j] for i in range(3) for j in range(3)]
    return x, y, z


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b over the last axis (3,): numpy's ``cross`` formula, component by component, without
    its axis bookkeeping (the same numbers bit for bit)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], -1)


def jacobian(kappa, lengths) -> np.ndarray:
    """d(x, y, z)/d(kappa) in closed form (see the module docstring); shape (..., 3, 2N),
    columns in the order of ``kappa`` (u_z of every section, then u_x)."""
    kappa, lengths = _as_inputs(kappa, lengths)
    n = kappa.shape[-1] // 2
    sections, (R_tip, tip_pos) = _walk(kappa, lengths)
    jac = np.empty(kappa.shape[:-1] + (3, 2 * n))
    ends = [section[:2] for section in sections[1:]] + [(R_tip, tip_pos)]  # each section's end frame
    for k, ((R, o, px, pz, length, (S, A, B, dA, dB)), (R_end, end)) in enumerate(zip(sections, ends)):
        s = px * px + pz * pz
        beyond = tip_pos - end
        l2 = (length * length)[..., None]
        # the section's own end: l^2 d(p_k / l)/d(phi_i), in the section's start frame
        own_x = np.stack([-2 * dA * px * pz, -2 * px * (dB * s + B), 2 * dA * px * px + A], -1) * l2
        own_z = np.stack([-(2 * dA * pz * pz + A), -2 * pz * (dB * s + B), 2 * dA * pz * px], -1) * l2
        # the rotation of everything beyond: l J_r(phi) e_i in the end frame
        turn_x = np.stack([1 + B * (px * px - s), -A * pz, B * px * pz], -1) * length[..., None]
        turn_z = np.stack([B * px * pz, A * px, 1 + B * (pz * pz - s)], -1) * length[..., None]
        for column, own, turn in ((k, own_z, turn_z), (n + k, own_x, turn_x)):
            w = np.einsum("...ij,...j->...i", R_end, turn)
            jac[..., :, column] = np.einsum("...ij,...j->...i", R, own) + _cross(w, beyond)
    return jac


def arc_frames(kappa, lengths, fractions) -> tuple[np.ndarray, np.ndarray]:
    """(positions (..., N, F, 3), rotations (..., N, F, 3, 3)): the backbone's frame at each of
    ``fractions`` (F,) of every section's arc length, exactly on the arcs (a sub-arc of length
    f l has the section's curvature: bending angles f phi)."""
    kappa, lengths = _as_inputs(kappa, lengths)
    fractions = np.asarray(fractions, dtype=np.float64)
    positions, rotations = [], []
    for R, o, px, pz, length, _ in _walk(kappa, lengths)[0]:
        R_f, p, _ = _section(px[..., None] * fractions, pz[..., None] * fractions, length[..., None] * fractions)
        positions.append(o[..., None, :] + np.einsum("...ij,...pj->...pi", R, p))
        rotations.append(R[..., None, :, :] @ R_f)
    return np.stack(positions, axis=-3), np.stack(rotations, axis=-4)


def backbone(kappa, lengths, points_per_section: int = 20) -> np.ndarray:
    """Points along the robot, equally spaced in arc length within each section, exactly on
    the arcs: shape (..., N * points_per_section + 1, 3), the base first."""
    points_per_section = checked_points(points_per_section)
    kappa = np.asarray(kappa, dtype=np.float64)
    frac = np.arange(1, points_per_section + 1) / points_per_section                  # (P,)
    points = arc_frames(kappa, lengths, frac)[0]
    points = points.reshape(points.shape[:-3] + (-1, 3))
    return np.concatenate([np.zeros(points.shape[:-2] + (1, 3)), points], axis=-2)


def goal_error(goals: np.ndarray, kappa: np.ndarray, lengths) -> np.ndarray:
    """goal - tip (x, y, z) in m (the IK's error, `continuum_mj.kinematics.solve`)."""
    if goals.shape[-1] != DIMS:
        raise ValueError(f"a spatial goal is a point (x, y, z), got {goals.shape[-1]} numbers")
    return goals - forward(kappa, lengths)


def goal_jacobian(kappa: np.ndarray, lengths, dims: int) -> np.ndarray:
    """d(tip)/d(kappa) of `goal_error`'s components."""
    return jacobian(kappa, lengths)
