"""The bound-aware inverse kinematics both robots share: damped least squares in a curvature box.

One solver for every kinematics module (`planar`, `spatial`): a module gives ``goal_error``
(goal - tip, in metres), ``goal_jacobian`` (d tip / d kappa of those components) and
``COMPONENTS`` (curvature components per section).
"""

from __future__ import annotations

import numpy as np

from continuum_mj.kinematics import planar


def _damped_step(jac: np.ndarray, err: np.ndarray, damping: np.ndarray, eye: np.ndarray) -> np.ndarray:
    """The Levenberg-Marquardt step (J^T J + lambda I)^-1 J^T e, batched."""
    jt = np.swapaxes(jac, -1, -2)
    return np.linalg.solve(jt @ jac + damping[..., None, None] * eye, (jt @ err[..., None]))[..., 0]


def inverse(goal, lengths, kappa_min: float, kappa_max: float, *, starts: int = 64,
            iterations: int = 60, seed: int = 0, model=planar) -> tuple[np.ndarray, np.ndarray | float]:
    """Curvatures within [kappa_min, kappa_max] whose tip is closest to ``goal``.

    Damped least squares (Levenberg-Marquardt on the closed-form Jacobian),
    bound-aware: a curvature at a limit that the step would push further out
    is held there for that step while the others move (an active set), so
    solutions on the faces and edges of the curvature box are found; from
    ``starts`` seeded starting points at once.  Returns (kappa, residual
    distance in m).  A residual above a few micrometres means the goal is
    outside the reachable task space.

    ``model`` is the robot's kinematics module (`planar`, the default, or `spatial`:
    `continuum_mj.kinematics.model_of`).  On the planar robot ``goal`` is a point (x, y) or a
    pose (x, y, theta), a pose's angle error counting as L * theta metres (L the robot's length),
    so the residual is one distance; on the spatial robot a point (x, y, z).  It may be a
    batch (..., 2 or 3): every goal is solved at once, from the same starting points, giving
    kappa (..., N) and residuals (...).  Each start is refined independently of the others,
    and the first k of ``starts`` points are the points ``starts=k`` uses.
    """
    goal = np.asarray(goal, dtype=np.float64)
    lengths = np.asarray(lengths, dtype=np.float64)
    n = model.COMPONENTS * lengths.shape[-1]
    batch = goal.shape[:-1]
    goals = goal.reshape(-1, 1, goal.shape[-1])                          # (G, 1, 2 or 3)
    rng = np.random.default_rng(seed)
    kappa = np.broadcast_to(rng.uniform(kappa_min, kappa_max, (starts, n)), (len(goals), starts, n))
    kappa, cost = refine(goals, kappa, lengths, kappa_min, kappa_max, iterations, model=model)
    best = np.argmin(cost, axis=1)
    rows = np.arange(len(goals))
    found, residual = kappa[rows, best].reshape(batch + (n,)), np.sqrt(cost[rows, best]).reshape(batch)
    return (found, float(residual)) if not batch else (found, residual)


def refine(goals: np.ndarray, kappa: np.ndarray, lengths, kappa_min: float, kappa_max: float,
           iterations: int = 60, model=planar) -> tuple[np.ndarray, np.ndarray]:
    """`inverse`'s solver on given starting points: goals (G, 1, 2 or 3), kappa (G, S, N) into
    every start refined independently and its squared residual (G, S) in m^2."""
    kappa = np.array(kappa, dtype=np.float64)
    n, dims = kappa.shape[-1], goals.shape[-1]
    damping = np.full(kappa.shape[:2], 1e-3)
    err = model.goal_error(goals, kappa, lengths)
    cost = np.einsum("...i,...i->...", err, err)
    eye = np.eye(n)
    for _ in range(iterations):
        jac = model.goal_jacobian(kappa, lengths, dims)  # (G, S, dims, N)
        step = _damped_step(jac, err, damping, eye)
        # Curvatures on a limit that the step pushes outward are held; the rest solve again.
        held = ((kappa <= kappa_min) & (step < 0)) | ((kappa >= kappa_max) & (step > 0))
        if held.any():
            step = np.where(held, 0.0, _damped_step(jac * ~held[..., None, :], err, damping, eye))
        trial = np.clip(kappa + step, kappa_min, kappa_max)
        trial_err = model.goal_error(goals, trial, lengths)
        trial_cost = np.einsum("...i,...i->...", trial_err, trial_err)
        better = trial_cost < cost
        kappa = np.where(better[..., None], trial, kappa)
        err = np.where(better[..., None], trial_err, err)
        cost = np.where(better, trial_cost, cost)
        damping = np.clip(np.where(better, damping * 0.3, damping * 10.0), 1e-9, 1e3)
    return kappa, cost
