"""Exact constant-curvature kinematics of a planar N-section continuum robot.

The paper's Eq. 1-3 (Kargin & Kolota), generalised to N sections, in the
paper's frame: base at (0, 0), the straight robot along +y, positive
curvature bends toward -x.  The tangent angle theta(s) is measured from +y,
counter-clockwise, so the unit tangent is t(theta) = (-sin theta, cos theta).

Section k (curvature kappa_k, length l_k) turns the tangent by
omega_k = kappa_k l_k and moves the point by its chord:

    chord_k = l_k * sinc(h_k) * t(Omega_{k-1} + h_k),   h_k = omega_k / 2,

with sinc(h) = sin(h)/h and Omega_k = omega_1 + ... + omega_k.  This is
algebraically Eq. 3, (cos Omega_k - cos Omega_{k-1}) / kappa_k etc., but has
no division by kappa, so it is exact and smooth through kappa = 0.

Every function is batched over any leading dimensions of ``kappa``
(shape (..., N)); ``lengths`` broadcasts against the last axis.

Speed: the sections are walked in a short Python loop over contiguous
(batch,) arrays, composing the tangent angle by rotations so that only the
sin/cos of the half angles are evaluated.  One robot (a 1-D ``kappa``) takes
the same walk on Python floats with ``math``, which avoids numpy's per-call
overhead; both go through the one function `_walk`.
"""

from __future__ import annotations

import math
import os
from typing import Any, NamedTuple
from concurrent.futures import ThreadPoolExecutor

import numpy as np

# Below this |h| the sinc derivative is evaluated by its Taylor series; the
# closed form loses digits to cancellation there.  Both agree to ~1e-16 at the
# switch, so the result is continuous to machine precision.
_SERIES_BELOW = 0.1
# Batches at least this large are split across threads (numpy releases the GIL).
_THREADED_FROM = 65536
_executor: ThreadPoolExecutor | None = None


class _ScalarMath:
    sin = staticmethod(math.sin)
    cos = staticmethod(math.cos)

    @staticmethod
    def sinc_from(sin_h, h):
        return sin_h / h if h != 0.0 else 1.0


class _ArrayMath:
    sin = staticmethod(np.sin)
    cos = staticmethod(np.cos)

    @staticmethod
    def sinc_from(sin_h, h):
        return np.divide(sin_h, h, out=np.ones_like(h), where=h != 0.0)


class _Section(NamedTuple):
    x0: Any        # start point
    y0: Any
    c_start: Any   # cos, sin of Omega_{k-1}, the tangent angle at the start
    s_start: Any
    h: Any         # half bending angle kappa_k l_k / 2
    chord: Any     # chord length l_k sinc(h_k)
    c_mid: Any     # cos, sin of the chord direction angle Omega_{k-1} + h_k
    s_mid: Any


def _walk(kappa_cols, lengths, ops, keep_ends: bool = False):
    """Walk the sections base to tip.

    ``kappa_cols[k]`` is section k's curvature (a float or a (batch,) array).
    Returns (x, y, cos_end, sin_end, sections): the tip, its tangent phasor,
    and, when ``keep_ends`` is set, one `_Section` per section.
    """
    x = y = 0.0
    c_turn, s_turn = 1.0, 0.0  # cos and sin of Omega_{k-1}
    ends = []
    for kappa_k, length in zip(kappa_cols, lengths):
        h = 0.5 * length * kappa_k
        s_h, c_h = ops.sin(h), ops.cos(h)
        chord = length * ops.sinc_from(s_h, h)
        c_mid = c_turn * c_h - s_turn * s_h
        s_mid = s_turn * c_h + c_turn * s_h
        if keep_ends:
            ends.append(_Section(x, y, c_turn, s_turn, h, chord, c_mid, s_mid))
        x = x - chord * s_mid
        y = y + chord * c_mid
        c_turn, s_turn = c_mid * c_h - s_mid * s_h, s_mid * c_h + c_mid * s_h
    return x, y, c_turn, s_turn, ends


def _as_inputs(kappa, lengths):
    kappa = np.asarray(kappa, dtype=np.float64)
    if kappa.ndim == 0:
        raise ValueError("kappa must have at least one axis (one entry per section)")
    lengths = np.broadcast_to(np.asarray(lengths, dtype=np.float64), kappa.shape[-1:])
    return kappa, lengths


def _pool() -> ThreadPoolExecutor:
    global _executor
    if _executor is None:
        _executor = ThreadPoolExecutor(max_workers=max(1, min(4, os.cpu_count() or 1)))
    return _executor


# Robots per block: the walk's temporaries of one block stay in the CPU cache.
_BLOCK = 4096


def _forward_columns(kappa_cols: np.ndarray, lengths: np.ndarray, out: np.ndarray) -> None:
    length_list = lengths.tolist()
    for a in range(0, kappa_cols.shape[1], _BLOCK):
        block = kappa_cols[:, a:a + _BLOCK]
        x, y, _, _, _ = _walk(block, length_list, _ArrayMath)
        out[a:a + _BLOCK, 0] = x
        out[a:a + _BLOCK, 1] = y
        out[a:a + _BLOCK, 2] = lengths @ block


def forward(kappa, lengths) -> np.ndarray:
    """Tip pose (x, y, theta) in m, m, rad; shape (..., 3).

    theta is the tangent angle at the tip, Omega_N = sum kappa_k l_k
    (the rotation block of the paper's Eq. 2).
    """
    kappa, lengths = _as_inputs(kappa, lengths)
    if kappa.ndim == 1:
        return np.array(forward_one(kappa.tolist(), lengths.tolist()))
    batch_shape = kappa.shape[:-1]
    cols = np.ascontiguousarray(kappa.reshape(-1, kappa.shape[-1]).T)
    out = np.empty((cols.shape[1], 3))
    n = cols.shape[1]
    workers = _pool()._max_workers if n >= _THREADED_FROM else 1
    if workers == 1:
        _forward_columns(cols, lengths, out)
    else:
        bounds = np.linspace(0, n, workers + 1).astype(int)
        jobs = [_pool().submit(_forward_columns, cols[:, a:b], lengths, out[a:b])
                for a, b in zip(bounds[:-1], bounds[1:])]
        for job in jobs:
            job.result()
    return out.reshape(batch_shape + (3,))


def forward_one(kappa: list[float], lengths: list[float]) -> tuple[float, float, float]:
    """`forward` for one robot given as Python lists: (x, y, theta) as floats.

    The hot path of the single environment: no numpy call at all.
    """
    x, y, _, _, _ = _walk(kappa, lengths, _ScalarMath)
    return x, y, math.fsum(k * length for k, length in zip(kappa, lengths))


def sinc(h) -> np.ndarray:
    """sin(h)/h, exactly 1 at h = 0 (unnormalised, unlike ``np.sinc``)."""
    h = np.asarray(h, dtype=np.float64)
    return _ArrayMath.sinc_from(np.sin(h), h)


def sinc_derivative(h) -> np.ndarray:
    """d/dh sinc(h) = (h cos h - sin h) / h^2, accurate for every h."""
    h = np.asarray(h, dtype=np.float64)
    small = np.abs(h) < _SERIES_BELOW
    safe = np.where(small, 1.0, h)
    closed = (safe * np.cos(safe) - np.sin(safe)) / (safe * safe)
    h2 = h * h
    # -h/3 + h^3/30 - h^5/840 + h^7/45360 - h^9/3991680
    series = h * (-1.0 / 3.0 + h2 * (1.0 / 30.0 + h2 * (-1.0 / 840.0 + h2 * (1.0 / 45360.0 - h2 / 3991680.0))))
    return np.where(small, series, closed)


def _columns(kappa):
    return np.moveaxis(kappa, -1, 0)


def section_ends(kappa, lengths) -> np.ndarray:
    """Base and section end points, shape (..., N + 1, 2); row 0 is the base (0, 0)."""
    kappa, lengths = _as_inputs(kappa, lengths)
    x, y, _, _, ends = _walk(_columns(kappa), lengths.tolist(), _ArrayMath, keep_ends=True)
    xs = [sec.x0 for sec in ends] + [x]
    ys = [sec.y0 for sec in ends] + [y]
    shape = kappa.shape[:-1]
    return np.stack([np.stack([np.broadcast_to(v, shape) for v in xs], -1),
                     np.stack([np.broadcast_to(v, shape) for v in ys], -1)], -1)


def jacobian(kappa, lengths) -> np.ndarray:
    """d(x, y)/d(kappa_1..kappa_N) in closed form (the paper's Eq. 9); shape (..., 2, N).

    Column j has two parts: the bending of section j itself, and the rigid
    rotation, by l_j per unit kappa_j, of everything beyond section j about
    section j's end.  Written with sinc and its derivative, it is exact
    through kappa = 0.
    """
    kappa, lengths = _as_inputs(kappa, lengths)
    tip_x, tip_y, _, _, ends = _walk(_columns(kappa), lengths.tolist(), _ArrayMath, keep_ends=True)
    columns = []
    for sec, length in zip(ends, lengths):
        end_x = sec.x0 - sec.chord * sec.s_mid
        end_y = sec.y0 + sec.chord * sec.c_mid
        # chord_j = l sinc(h) t(a + h) with dh/dkappa_j = l/2, t' = (-cos, -sin):
        #   d chord_j/d kappa_j = (l^2/2) [sinc'(h) t(a+h) + sinc(h) t'(a+h)]
        a = 0.5 * length * length
        d_sinc, s_c = sinc_derivative(sec.h), sec.chord / length
        own_x = a * (-d_sinc * sec.s_mid - s_c * sec.c_mid)
        own_y = a * (d_sinc * sec.c_mid - s_c * sec.s_mid)
        # Everything beyond section j rotates by l_j per unit kappa_j about its end.
        rest_x = -length * (tip_y - end_y)
        rest_y = length * (tip_x - end_x)
        columns.append((own_x + rest_x, own_y + rest_y))
    shape = kappa.shape[:-1]
    jx = np.stack([np.broadcast_to(c[0], shape) for c in columns], -1)
    jy = np.stack([np.broadcast_to(c[1], shape) for c in columns], -1)
    return np.stack([jx, jy], axis=-2)


def backbone(kappa, lengths, points_per_section: int = 20) -> np.ndarray:
    """Points along the robot, equally spaced in arc length within each section.

    Returns shape (..., N * points_per_section + 1, 2): the base, then
    ``points_per_section`` points per section ending at that section's end.
    Each sub-arc of length s = (i / P) l_k is the same chord formula with h
    scaled by i / P, so the points lie exactly on the arcs.
    """
    if isinstance(points_per_section, bool) or int(points_per_section) != points_per_section \
            or points_per_section < 1:
        raise ValueError(f"points_per_section must be a positive integer, got {points_per_section!r}")
    points_per_section = int(points_per_section)
    kappa, lengths = _as_inputs(kappa, lengths)
    _, _, _, _, ends = _walk(_columns(kappa), lengths.tolist(), _ArrayMath, keep_ends=True)
    frac = np.arange(1, points_per_section + 1) / points_per_section
    xs, ys = [np.zeros(kappa.shape[:-1] + (1,))], [np.zeros(kappa.shape[:-1] + (1,))]
    for sec, length in zip(ends, lengths):
        def col(v):
            return np.asarray(v)[..., None]
        sub_h = col(sec.h) * frac
        chord = length * frac * sinc(sub_h)
        c_sub, s_sub = np.cos(sub_h), np.sin(sub_h)
        c_mid = col(sec.c_start) * c_sub - col(sec.s_start) * s_sub
        s_mid = col(sec.s_start) * c_sub + col(sec.c_start) * s_sub
        xs.append(col(sec.x0) - chord * s_mid)
        ys.append(col(sec.y0) + chord * c_mid)
    shape = kappa.shape[:-1]
    x = np.concatenate([np.broadcast_to(v, shape + v.shape[-1:]) for v in xs], -1)
    y = np.concatenate([np.broadcast_to(v, shape + v.shape[-1:]) for v in ys], -1)
    return np.stack([x, y], axis=-1)


def inverse(goal, lengths, kappa_min: float, kappa_max: float, *, starts: int = 64,
            iterations: int = 60, seed: int = 0) -> tuple[np.ndarray, float]:
    """Curvatures within [kappa_min, kappa_max] whose tip is closest to ``goal``.

    Damped least squares (Levenberg-Marquardt on the closed-form Jacobian),
    projected onto the curvature box, from ``starts`` seeded starting points
    at once.  Returns (kappa, residual distance in m).  A residual above a
    few micrometres means the goal is outside the reachable task space.
    """
    goal = np.asarray(goal, dtype=np.float64)
    lengths = np.asarray(lengths, dtype=np.float64)
    n = lengths.shape[-1]
    rng = np.random.default_rng(seed)
    kappa = rng.uniform(kappa_min, kappa_max, (starts, n))
    damping = np.full(starts, 1e-3)
    err = goal - forward(kappa, lengths)[:, :2]
    cost = np.einsum("bi,bi->b", err, err)
    eye = np.eye(n)
    for _ in range(iterations):
        jac = jacobian(kappa, lengths)  # (B, 2, N)
        jt = np.swapaxes(jac, -1, -2)
        step = np.linalg.solve(jt @ jac + damping[:, None, None] * eye, (jt @ err[..., None]))[..., 0]
        trial = np.clip(kappa + step, kappa_min, kappa_max)
        trial_err = goal - forward(trial, lengths)[:, :2]
        trial_cost = np.einsum("bi,bi->b", trial_err, trial_err)
        better = trial_cost < cost
        kappa = np.where(better[:, None], trial, kappa)
        err = np.where(better[:, None], trial_err, err)
        cost = np.where(better, trial_cost, cost)
        damping = np.clip(np.where(better, damping * 0.3, damping * 10.0), 1e-9, 1e3)
    best = int(np.argmin(cost))
    return kappa[best], float(np.sqrt(cost[best]))
