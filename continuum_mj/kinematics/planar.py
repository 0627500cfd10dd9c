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

Two implementations of that one formula, cross-checked by the tests:
`forward_one` walks one robot's sections on Python floats with ``math`` (no
numpy per-call overhead: the single environment's hot path); the batched
functions evaluate all sections of all robots at once on arrays with the
sections on axis 0 (`_sections`), with sin/cos on SIMD lanes
(`continuum_mj.fastmath`).  Both add up the same terms in the same order, so
they differ only by the 1 ulp between the two sin/cos implementations.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor
from typing import NamedTuple

import numpy as np

from continuum_mj import fastmath

# Below this |h| the sinc derivative is evaluated by its Taylor series; the
# closed form loses digits to cancellation there.  Both agree to ~1e-16 at the
# switch, so the result is continuous to machine precision.
_SERIES_BELOW = 0.1
# Robots per block: bounds the temporaries; measured best of 1024, 4096, 16384 at 10^5 robots.
_BLOCK = 16384
# Batches at least this large are split across threads (numpy and torch release the GIL).
_THREADED_FROM = 65536
_executor: ThreadPoolExecutor | None = None


def _sinc_from(sin_h: np.ndarray, h: np.ndarray) -> np.ndarray:
    if h.all():  # the common case, and 3x cheaper than the masked divide
        return sin_h / h
    return np.divide(sin_h, h, out=np.ones_like(h), where=h != 0.0)


class _Sections(NamedTuple):
    """Per-section geometry; sections on axis 0, the batch on the others."""

    h: np.ndarray             # half bending angle kappa_k l_k / 2
    turn_before: np.ndarray   # Omega_{k-1}, the tangent angle at the section's start
    chord: np.ndarray         # chord length l_k sinc(h_k)
    sin_a: np.ndarray         # sin, cos of the chord direction a_k = Omega_{k-1} + h_k
    cos_a: np.ndarray

    def tip_into(self, out: np.ndarray) -> None:
        """The tip, the sum of the chords (-sum chord sin a, sum chord cos a), into out[0], out[1]."""
        # Row by row, base to tip: the order of the one-robot sum, whatever the batch size
        # (einsum switches to a differently ordered dot product for small batches).
        x, y = out[0], out[1]
        np.multiply(self.chord[0], self.sin_a[0], out=x)
        np.multiply(self.chord[0], self.cos_a[0], out=y)
        for k in range(1, len(self.chord)):
            x += self.chord[k] * self.sin_a[k]
            y += self.chord[k] * self.cos_a[k]
        np.negative(x, out=x)

    def ends(self) -> tuple[np.ndarray, np.ndarray]:
        """Section end points (x, y), each (N, ...): running sums of the chords."""
        return _running_sum(-(self.chord * self.sin_a)), _running_sum(self.chord * self.cos_a)


def _shifted(ends: np.ndarray) -> np.ndarray:
    """Exclusive running value: 0 for section 0, then the previous section's entry."""
    before = np.zeros_like(ends)
    before[1:] = ends[:-1]
    return before


def _running_sum(terms: np.ndarray) -> np.ndarray:
    """Cumulative sum over axis 0, row by row (np.cumsum over a leading axis is ~15x slower)."""
    total = terms.copy()
    for k in range(1, len(total)):
        total[k] += total[k - 1]
    return total


def _lengths_column(lengths: np.ndarray, ndim: int):
    """Section lengths shaped to broadcast against (N, ...) arrays: a scalar when all are equal
    (broadcasting a column costs twice a scalar multiply)."""
    values = lengths.tolist()
    if all(v == values[0] for v in values):
        return values[0]
    return lengths.reshape((-1,) + (1,) * (ndim - 1))


def _sections(kappa_cols: np.ndarray, lengths_col) -> _Sections:
    """`_Sections` of curvatures ``kappa_cols`` (N, ...) with lengths ``lengths_col`` (see `_lengths_column`)."""
    h = (0.5 * lengths_col) * kappa_cols
    turn_before = _shifted(_running_sum(h + h))
    sin_a, cos_a = fastmath.sin_cos(turn_before + h)
    chord = lengths_col * _sinc_from(fastmath.sin(h), h)
    return _Sections(h, turn_before, chord, sin_a, cos_a)


def _section_lengths(lengths, n_sections: int) -> np.ndarray:
    """``lengths`` as n_sections floats (a scalar broadcasts; broadcast_to only when needed: it is not free)."""
    lengths = np.asarray(lengths, dtype=np.float64)
    return lengths if lengths.shape == (n_sections,) else np.broadcast_to(lengths, (n_sections,))


def _as_inputs(kappa, lengths):
    kappa = np.asarray(kappa, dtype=np.float64)
    if kappa.ndim == 0:
        raise ValueError("kappa must have at least one axis (one entry per section)")
    return kappa, _section_lengths(lengths, kappa.shape[-1])


def _on_axis0(kappa: np.ndarray, lengths: np.ndarray):
    """kappa (..., N) as (N, ...) and lengths shaped to broadcast against it."""
    return np.moveaxis(kappa, -1, 0), _lengths_column(lengths, kappa.ndim)


def _columns(kappa, lengths):
    """(kappa (..., N), its columns (N, ...), lengths to broadcast against them): ``lengths``
    (N,) shared by every robot, or (..., N) each robot its own (a randomised batch)."""
    if np.ndim(lengths) > 1:
        kappa = np.asarray(kappa, dtype=np.float64)
        lengths = np.broadcast_to(np.asarray(lengths, dtype=np.float64), kappa.shape)
        return kappa, np.moveaxis(kappa, -1, 0), np.moveaxis(lengths, -1, 0)
    kappa, lengths = _as_inputs(kappa, lengths)
    return (kappa, *_on_axis0(kappa, lengths))


def _pool() -> ThreadPoolExecutor:
    global _executor
    if _executor is None:
        _executor = ThreadPoolExecutor(max_workers=max(1, min(4, os.cpu_count() or 1)))
    return _executor


def _forward_blocks(kappa_cols: np.ndarray, lengths: np.ndarray, out: np.ndarray) -> None:
    """Tips of ``kappa_cols`` (N, B) into ``out`` (2 or 3, B): x, y[, theta]; either may be a strided view."""
    per_robot = lengths.ndim == 2
    lengths_col = lengths if per_robot else _lengths_column(lengths, 2)
    for a in range(0, kappa_cols.shape[1], _BLOCK):
        block = kappa_cols[:, a:a + _BLOCK]
        sec = _sections(block, lengths_col[:, a:a + _BLOCK] if per_robot else lengths_col)
        sec.tip_into(out[:2, a:a + _BLOCK])
        if len(out) == 3:  # Omega_N = Omega_{N-1} + 2 h_N
            np.add(sec.turn_before[-1], sec.h[-1] + sec.h[-1], out=out[2, a:a + _BLOCK])


def _forward_into(kappa_cols: np.ndarray, lengths: np.ndarray, out: np.ndarray) -> None:
    n = kappa_cols.shape[1]
    workers = _pool()._max_workers if n >= _THREADED_FROM else 1
    if workers == 1:
        _forward_blocks(kappa_cols, lengths, out)
        return
    bounds = np.linspace(0, n, workers + 1).astype(int)
    jobs = [_pool().submit(_forward_blocks, kappa_cols[:, a:b], lengths[:, a:b] if lengths.ndim == 2 else lengths,
                           out[:, a:b])
            for a, b in zip(bounds[:-1], bounds[1:])]
    for job in jobs:
        job.result()


def forward_columns(kappa_cols: np.ndarray, lengths, *, angle: bool = True) -> np.ndarray:
    """`forward` for curvatures laid out sections-first, shape (N, B): returns rows x, y, theta (3, B),
    or x, y (2, B) without ``angle``.

    The layout batched backends keep their state in: every row is contiguous,
    so nothing is transposed per step.  ``lengths`` is (N,), or (N, B): each robot its own
    section lengths (a randomised robot, `continuum_mj.backends.randomization`).
    """
    kappa_cols = np.asarray(kappa_cols, dtype=np.float64)
    if kappa_cols.ndim != 2:
        raise ValueError(f"kappa_cols must have shape (N_sections, batch), got {kappa_cols.shape}")
    lengths = np.asarray(lengths, dtype=np.float64)
    if lengths.ndim == 2:
        if lengths.shape != kappa_cols.shape:
            raise ValueError(f"per-robot lengths must have shape {kappa_cols.shape}, got {lengths.shape}")
    else:
        lengths = _section_lengths(lengths, kappa_cols.shape[0])
    out = np.empty((3 if angle else 2, kappa_cols.shape[1]))
    _forward_into(kappa_cols, lengths, out)
    return out


def forward(kappa, lengths) -> np.ndarray:
    """Tip pose (x, y, theta) in m, m, rad; shape (..., 3).

    theta is the tangent angle at the tip, Omega_N = sum kappa_k l_k
    (the rotation block of the paper's Eq. 2).
    """
    kappa, lengths = _as_inputs(kappa, lengths)
    if kappa.ndim == 1:
        return np.array(forward_one(kappa.tolist(), lengths.tolist()))
    rows = kappa.reshape(-1, kappa.shape[-1])
    out = np.empty((rows.shape[0], 3))
    # Transposed views: each block is transposed in cache, not the whole batch up front.
    _forward_into(rows.T, lengths, out.T)
    return out.reshape(kappa.shape[:-1] + (3,))


def forward_one(kappa: list[float], lengths: list[float]) -> tuple[float, float, float]:
    """`forward` for one robot given as Python lists: (x, y, theta) as floats.

    The hot path of the single environment: no numpy call at all.  The same
    sums as `_sections`, term by term.
    """
    x = y = turn_before = 0.0
    for kappa_k, length in zip(kappa, lengths):
        h = 0.5 * length * kappa_k
        a = turn_before + h
        chord = length * (math.sin(h) / h if h != 0.0 else 1.0)
        x -= chord * math.sin(a)
        y += chord * math.cos(a)
        turn_before += h + h
    return x, y, turn_before


def sinc(h) -> np.ndarray:
    """sin(h)/h, exactly 1 at h = 0 (unnormalised, unlike ``np.sinc``)."""
    h = np.asarray(h, dtype=np.float64)
    return _sinc_from(fastmath.sin(h), h)


def sinc_derivative(h) -> np.ndarray:
    """d/dh sinc(h) = (h cos h - sin h) / h^2, accurate for every h."""
    h = np.asarray(h, dtype=np.float64)
    small = np.abs(h) < _SERIES_BELOW
    safe = np.where(small, 1.0, h)
    sin_safe, cos_safe = fastmath.sin_cos(safe)
    closed = (safe * cos_safe - sin_safe) / (safe * safe)
    h2 = h * h
    # -h/3 + h^3/30 - h^5/840 + h^7/45360 - h^9/3991680
    series = h * (-1.0 / 3.0 + h2 * (1.0 / 30.0 + h2 * (-1.0 / 840.0 + h2 * (1.0 / 45360.0 - h2 / 3991680.0))))
    return np.where(small, series, closed)


def section_ends(kappa, lengths) -> np.ndarray:
    """Base and section end points, shape (..., N + 1, 2); row 0 is the base (0, 0).  ``lengths``
    (N,), or (..., N): each robot its own."""
    kappa, cols, lengths_col = _columns(kappa, lengths)
    x_end, y_end = _sections(cols, lengths_col).ends()
    base = np.zeros((1,) + kappa.shape[:-1])
    xs = np.concatenate([base, x_end])
    ys = np.concatenate([base, y_end])
    return np.moveaxis(np.stack([xs, ys], -1), 0, -2)


def jacobian(kappa, lengths) -> np.ndarray:
    """d(x, y)/d(kappa_1..kappa_N) in closed form (the paper's Eq. 9); shape (..., 2, N).

    Column j has two parts: the bending of section j itself, and the rigid
    rotation, by l_j per unit kappa_j, of everything beyond section j about
    section j's end.  Written with sinc and its derivative, it is exact
    through kappa = 0.  ``lengths`` (N,), or (..., N): each robot its own.
    """
    kappa, cols, lengths_col = _columns(kappa, lengths)
    sec = _sections(cols, lengths_col)
    x_end, y_end = sec.ends()
    # chord_j = l sinc(h) t(a + h) with dh/dkappa_j = l/2, t' = (-cos, -sin):
    #   d chord_j/d kappa_j = (l^2/2) [sinc'(h) t(a+h) + sinc(h) t'(a+h)]
    a = 0.5 * lengths_col * lengths_col
    d_sinc, s_c = sinc_derivative(sec.h), sec.chord / lengths_col
    own_x = a * (-d_sinc * sec.sin_a - s_c * sec.cos_a)
    own_y = a * (d_sinc * sec.cos_a - s_c * sec.sin_a)
    # Everything beyond section j rotates by l_j per unit kappa_j about its end.
    rest_x = -lengths_col * (y_end[-1] - y_end)
    rest_y = lengths_col * (x_end[-1] - x_end)
    return np.stack([np.moveaxis(own_x + rest_x, 0, -1), np.moveaxis(own_y + rest_y, 0, -1)], axis=-2)


def checked_points(points_per_section) -> int:
    """``points_per_section`` as an int, or a ValueError (every model's `backbone` takes it)."""
    if isinstance(points_per_section, bool) or int(points_per_section) != points_per_section \
            or points_per_section < 1:
        raise ValueError(f"points_per_section must be a positive integer, got {points_per_section!r}")
    return int(points_per_section)


def backbone(kappa, lengths, points_per_section: int = 20) -> np.ndarray:
    """Points along the robot, equally spaced in arc length within each section.

    Returns shape (..., N * points_per_section + 1, 2): the base, then
    ``points_per_section`` points per section ending at that section's end.
    Each sub-arc of length s = (i / P) l_k is the same chord formula with h
    scaled by i / P, so the points lie exactly on the arcs.  ``lengths`` (N,), or (..., N): each
    robot its own (a randomised robot).
    """
    points_per_section = checked_points(points_per_section)
    kappa, cols, lengths_col = _columns(kappa, lengths)
    sec = _sections(cols, lengths_col)
    x0, y0 = (_shifted(end) for end in sec.ends())
    frac = np.arange(1, points_per_section + 1) / points_per_section      # (P,)
    sub_h = sec.h[..., None] * frac                                       # (N, ..., P)
    chord = np.asarray(lengths_col)[..., None] * frac * sinc(sub_h)
    sin_d, cos_d = fastmath.sin_cos(sec.turn_before[..., None] + sub_h)
    xs = x0[..., None] - chord * sin_d
    ys = y0[..., None] + chord * cos_d
    points = np.stack([xs, ys], -1)                                        # (N, ..., P, 2)
    points = np.moveaxis(points, 0, -3)                                    # (..., N, P, 2)
    points = points.reshape(kappa.shape[:-1] + (-1, 2))
    base = np.zeros(kappa.shape[:-1] + (1, 2))
    return np.concatenate([base, points], axis=-2)


def goal_error(goals: np.ndarray, kappa: np.ndarray, lengths) -> np.ndarray:
    """goal - tip of ``kappa``: (x, y) or, for a pose goal, (x, y, L theta) (m); ``lengths`` (N,)."""
    dims = goals.shape[-1]
    tip = forward(kappa, lengths)[..., :dims]
    if dims == 3:
        reach = float(np.sum(lengths))
        return np.concatenate([goals[..., :2] - tip[..., :2], reach * (goals[..., 2:] - tip[..., 2:])], axis=-1)
    return goals - tip


def goal_jacobian(kappa: np.ndarray, lengths, dims: int) -> np.ndarray:
    """d(tip)/d(kappa) of `goal_error`'s components: the position rows, then L d(theta)/d(kappa) =
    L (l_1, ..., l_N)."""
    jac = jacobian(kappa, lengths)
    if dims == 2:
        return jac
    lengths = np.asarray(lengths, dtype=np.float64)
    angle_row = np.broadcast_to(float(np.sum(lengths)) * lengths, kappa.shape)[..., None, :]
    return np.concatenate([jac, angle_row], axis=-2)


COMPONENTS = 1  # curvature components per section
DIMS = 2        # the tip's coordinates


def tip(kappa, lengths) -> np.ndarray:
    """The tip's coordinates (x, y) in m, shape (..., 2) (`forward` without the angle)."""
    return forward(kappa, lengths)[..., :2]
