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


_MAX_DAMPING = 1e3  # the damping's ceiling (and 1e-9 its floor)


def refine(goals: np.ndarray, kappa: np.ndarray, lengths, kappa_min, kappa_max,
           iterations: int = 60, model=planar, skip_done: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """`inverse`'s solver on given starting points: goals (G, 1, 2 or 3), kappa (G, S, N) into
    every start refined independently and its squared residual (G, S) in m^2.  ``kappa_min``,
    ``kappa_max``: scalars, or arrays broadcasting to kappa's shape (a box per goal, say).

    Each iteration tries the damped step at every start and keeps it where the residual falls
    (then the damping falls 0.3×; else it rises 10×).  Work goes only where something can still
    change, with the same numbers as trying every start every time: the Jacobian is evaluated
    again only at the starts that moved, and a start whose step was refused at the ceiling of
    the damping is done (its next step would be the same, refused again).  Past its first
    iterations most starts are done (a refused step at the ceiling comes about a dozen refusals
    after convergence).  ``skip_done`` False steps every start at every iteration and evaluates
    every Jacobian again, as the solver first did: the same numbers, slower
    (`scripts/bench_teacher.py` measures both)."""
    kappa = np.array(kappa, dtype=np.float64)
    shape, n, dims = kappa.shape[:2], kappa.shape[-1], goals.shape[-1]
    flat = (-1, n)
    kappa = kappa.reshape(flat)
    goals = np.broadcast_to(goals, shape + (dims,)).reshape(-1, dims)
    lo, hi = (np.broadcast_to(np.asarray(b, dtype=np.float64), shape + (n,)).reshape(flat)
              for b in (kappa_min, kappa_max))
    damping = np.full(len(kappa), 1e-3)
    err = model.goal_error(goals, kappa, lengths)
    cost = np.einsum("...i,...i->...", err, err)
    jac = model.goal_jacobian(kappa, lengths, dims)  # (G S, dims, N), kept at kappa
    eye = np.eye(n)
    live, moved = np.arange(len(kappa)), np.arange(0)  # starts not done; starts whose jac is stale
    for _ in range(iterations):
        if moved.size:
            jac[moved] = model.goal_jacobian(kappa[moved], lengths, dims)
        if not live.size:
            break
        k, e, d, j = kappa[live], err[live], damping[live], jac[live]
        step = _damped_step(j, e, d, eye)
        # Curvatures on a limit that the step pushes outward are held; the rest solve again.
        held = ((k <= lo[live]) & (step < 0)) | ((k >= hi[live]) & (step > 0))
        if held.any():
            step = np.where(held, 0.0, _damped_step(j * ~held[..., None, :], e, d, eye))
        trial = np.clip(k + step, lo[live], hi[live])
        trial_err = model.goal_error(goals[live], trial, lengths)
        trial_cost = np.einsum("...i,...i->...", trial_err, trial_err)
        better = trial_cost < cost[live]
        kept = live[better]
        kappa[kept], err[kept], cost[kept] = trial[better], trial_err[better], trial_cost[better]
        damping[live] = np.clip(np.where(better, d * 0.3, d * 10.0), 1e-9, _MAX_DAMPING)
        if skip_done:  # stale Jacobians where it moved; refused at the ceiling: done
            moved, live = kept, live[better | (d < _MAX_DAMPING)]
        else:
            moved = live
    return kappa.reshape(shape + (n,)), cost.reshape(shape)
