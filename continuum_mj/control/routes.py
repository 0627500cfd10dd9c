"""Routes around obstacles for a robot with a friction band: planned in curvature space, driven
so that the shape stays on them.

A route is a few corners in curvature space, the start shape first and a solution of the goal
last; between corners the shape moves on the straight segment, which the obstacle task checks
collision-free (`ObstaclesTask.segment_free`, here on a robot fattened by a margin for what the
model leaves out).  The band decides how long a route takes, not only its length: a section
moves only once its drive has crossed the band to the edge on the side it moves to (half the
band from rest, the whole band to reverse), and a shape moves on a straight segment only if every
section that moves on it is at that edge when it starts.  So `RouteFollower` drives each leg in
two phases:

1. preload: the sections whose drive is not yet at the edge of their direction on this leg move
   their drive there (the shape stays put: a drive inside the band moves nothing), the others
   hold;
2. move: every command moves on the straight line from where it stands, the largest change at
   the rate limit; the drives follow through the same first-order lag, so the shape (the drive
   less the band, section by section) moves on the straight segment.  The commands are shifted
   by how much the controller's tip-fed bias has changed since the leg began (what the model
   leaves out, as the controller sees it from the tip), and on a robot with weight by how much
   gravity's sag changes from the leg's start to the point commanded (`continuum_mj.backends.gravity`).

The preload moves each command to the edge and leaves the drive to arrive (within `READY`):
a command that made the drive land on the edge in one step would carry it past.

`route_steps` counts both phases, `plan_route` finds the quickest collision-free route
(straight to one of the goal's solutions, or through one via shape) and `choose_route` the one a
robot takes, trying its margins in turn.
"""

from __future__ import annotations

import numpy as np

from continuum_mj import kinematics
from continuum_mj.backends.friction_band import MOVING
from continuum_mj.spec import RobotSpec
from continuum_mj.tasks.obstacles import PLAN_CLEARANCE

VIAS = 24            # via shapes tried per route (uniform in the reachable box) ...
MONOTONE_VIAS = 8    # ... and per solution, for the MONOTONE_TO nearest, in the box between it and the start
MONOTONE_TO = 6
RETRY_VIAS = 256     # vias tried when none of the first was free
CHECK_CHUNK = 64     # routes checked for collisions at once, quickest first
QUICK_SHAPES = 9     # shapes per segment in the quick rejection before the full check
SOLUTIONS = 24       # starts of the goal's inverse kinematics (its solutions form a curve)
SETTLE = 6           # control steps a leg is given for the lagged drive to arrive (twice: preload, move)
ARRIVED = 1e-3       # 1/m: a shape this close to its corner has arrived
READY = 0.02         # 1/m: a drive this close to its band's edge is there (the lag's tail is left to run)
LATE = 16            # control steps past a leg's last command after which its shape counts as arrived


def route_steps(corners: np.ndarray, band: float, rate: float) -> np.ndarray:
    """Control steps to drive routes ``corners`` (..., P, N) from rest (every drive in the middle
    of its band): per leg the longest preload (half the band to a first edge, the whole band to
    reverse) and then the longest change, both at ``rate`` (1/m per step), and `SETTLE`."""
    legs = np.diff(corners, axis=-2)                                    # (..., P - 1, N)
    side = np.zeros(corners.shape[:-2] + corners.shape[-1:])
    total = np.zeros(corners.shape[:-2])
    for k in range(legs.shape[-2]):
        leg = legs[..., k, :]
        direction = np.where(np.abs(leg) > MOVING, np.sign(leg), 0.0)
        preload = np.where(direction == 0, 0.0, band * np.abs(direction - side))  # 0, b or 2b
        longest = preload.max(axis=-1)
        total = total + (longest + np.abs(leg).max(axis=-1)) / rate + SETTLE * (1 + (longest > 0))
        side = np.where(direction == 0, side, direction)
    return total


def goal_solutions(start: np.ndarray, goal: np.ndarray, robot: RobotSpec, lo: np.ndarray, hi: np.ndarray,
                   rng: np.random.Generator) -> np.ndarray:
    """(S, N): the curvatures within [lo, hi] whose tip is ``goal`` (2,), refined from the start
    and `SOLUTIONS` points of the box; fewer (or none) where starts do not converge."""
    points = np.concatenate([start[None], lo + (hi - lo) * rng.random((SOLUTIONS, len(start)))])
    found, cost = kinematics.refine(goal[None, None], points[None], robot.lengths_array, lo, hi,
                                    model=kinematics.model_of(robot))
    return found[0][cost[0] < 1e-12]


def plan_route(start: np.ndarray, goal: np.ndarray, centres: np.ndarray, task, band: float, rate: float,
               lo: np.ndarray, hi: np.ndarray, rng: np.random.Generator, vias: int = VIAS) -> np.ndarray | None:
    """The quickest route (P, N) from ``start`` to a solution of ``goal`` that the obstacle task
    ``task`` (its robot fattened already) finds collision-free among ``centres`` (K, 2): straight
    (P = 2) or through one via (P = 3): ``vias`` drawn in [lo, hi], and `MONOTONE_VIAS` between the
    start and each of its `MONOTONE_TO` nearest solutions; None when none is free."""
    solutions = goal_solutions(start, goal, task.spec, lo, hi, rng)
    if not len(solutions):
        return None
    n = len(start)

    def free(a, b):
        """`segment_free`, after a quick rejection: a segment with a sampled shape already closer
        than `PLAN_CLEARANCE` fails the full check too (a full check's shape is near each sample)."""
        around = np.broadcast_to(centres, (len(a),) + centres.shape)
        fractions = np.linspace(0.0, 1.0, QUICK_SHAPES)[None, :, None]
        shapes = a[:, None] + fractions * (b - a)[:, None]
        quick = task.shape_clearance(shapes, np.broadcast_to(around[:, None], shapes.shape[:2] + centres.shape))
        ok = (quick >= PLAN_CLEARANCE).all(axis=(1, 2))
        if ok.any():
            ok[ok] = task.segment_free(a[ok], b[ok], around[ok])
        return ok

    routes = [np.stack([np.broadcast_to(start, solutions.shape), solutions], axis=1)]  # (S, 2, N)
    # Vias anywhere in the box, and between the start and each solution (no section reverses)
    nearest = solutions[np.argsort(np.abs(solutions - start).max(axis=-1))[:MONOTONE_TO]]
    between = start + rng.random((len(nearest), MONOTONE_VIAS, n)) * (nearest - start)[:, None]
    vias = np.concatenate([lo + (hi - lo) * rng.random((vias, n)), between.reshape(-1, n)])
    vias = vias[free(np.broadcast_to(start, vias.shape), vias)]
    if len(vias):
        pairs = np.stack(np.meshgrid(np.arange(len(vias)), np.arange(len(solutions)), indexing="ij"), -1).reshape(-1, 2)
        routes.append(np.stack([np.broadcast_to(start, (len(pairs), n)), vias[pairs[:, 0]],
                                solutions[pairs[:, 1]]], axis=1))
    best, best_steps = None, np.inf
    for candidates in routes:                     # the straight ones first: a tie keeps the straight route
        steps = route_steps(candidates, band, rate)
        order = np.argsort(steps, kind="stable")
        candidates, steps = candidates[order], steps[order]
        keep = steps < best_steps
        candidates, steps = candidates[keep], steps[keep]
        if not len(candidates):
            continue
        for begin in range(0, len(candidates), CHECK_CHUNK):   # quickest first: the first free one is the best
            chunk = candidates[begin:begin + CHECK_CHUNK]
            ok = np.ones(len(chunk), bool)
            for k in range(chunk.shape[1] - 1):
                if k == 0 and chunk.shape[1] == 3:
                    continue                      # the first legs to the vias are free already
                ok &= free(chunk[:, k], chunk[:, k + 1])
            if ok.any():
                first = int(np.argmax(ok))
                best, best_steps = chunk[first], steps[begin + first]
                break
    return best


def choose_route(start: np.ndarray, goal: np.ndarray, centres: np.ndarray, tasks, band: float, rate: float,
                 lo: np.ndarray, hi: np.ndarray, horizon: int) -> np.ndarray:
    """The route a robot takes (`plan_route`, each plan from the same seed, so a robot's route
    does not depend on its batch): on the robot fattened as each of ``tasks`` in turn, the first
    route that fits in ``horizon`` steps, else the quickest found; where none is free, again with
    `RETRY_VIAS` vias on the last; where still none is, the route that stays at the start (a
    robot that cannot get there without a collision does not try)."""
    found = [plan_route(start, goal, centres, task, band, rate, lo, hi, np.random.default_rng(0)) for task in tasks]
    found = [route for route in found if route is not None] or [
        plan_route(start, goal, centres, tasks[-1], band, rate, lo, hi, np.random.default_rng(1), vias=RETRY_VIAS)]
    found = [route for route in found if route is not None]
    if not found:
        return np.stack([start, start])
    steps = [float(route_steps(route, band, rate)) for route in found]
    fits = [route for route, count in zip(found, steps) if count <= horizon]
    return fits[0] if fits else found[int(np.argmin(steps))]


class RouteFollower:
    """Drives routes on B robots of half-band ``band`` whose commands move at most ``rate`` (1/m)
    a step (the module docstring's two phases per leg), reading their shapes and drives as
    estimated (`friction_band.PlayObserver`).
    ``start(count, rows, routes)`` gives robots their routes; ``act(command, shape, lagged, bias)``
    returns the actions of the robots on a route (NaN rows for the others) and which have
    arrived at their route's end this step (their route is then done: None).  ``sag``, a function
    of (B, N) shapes, is gravity's (None: no weight)."""

    def __init__(self, robot: RobotSpec, band: float, offset: float, rate: float, sag=None):
        self.robot, self.band, self.offset, self.rate = robot, band, offset, rate
        self.sag = sag
        self.routes: list[np.ndarray | None] = []
        self.leg = self.progress = self.base = self.moving = self.wait = self.bias0 = self.sag0 = None

    def start(self, count: int, rows: np.ndarray, routes: list[np.ndarray | None]) -> None:
        """Robots ``rows`` start the ``routes`` (None: no route) of a batch of ``count``."""
        if len(self.routes) != count:
            self.routes = [None] * count
            self.leg, self.progress = np.zeros(count, int), np.zeros(count)
            self.base, self.moving = np.zeros((count, self.robot.n_curvatures)), np.zeros(count, bool)
            self.wait = np.zeros(count, int)
            self.bias0 = np.zeros((count, self.robot.n_curvatures))
            self.sag0 = np.zeros((count, self.robot.n_curvatures))  # gravity's sag at the leg's start
        for row, route in zip(rows, routes):
            self.routes[row] = route
        self.leg[rows], self.progress[rows], self.moving[rows] = 0, 0.0, False

    def act(self, command: np.ndarray, shape: np.ndarray, lagged: np.ndarray, bias: np.ndarray | None = None
            ) -> tuple[np.ndarray, np.ndarray]:
        """(actions (B, N), NaN where no route; arrived (B,) bool) for the commands ``command``, the
        shapes and the drives (B, N) as the controller estimates them, and its curvature bias."""
        robot, band = self.robot, self.band
        actions, arrived = np.full_like(command, np.nan), np.zeros(len(command), bool)
        for row, route in enumerate(self.routes):
            if route is None:
                continue
            a, b = route[self.leg[row]], route[self.leg[row] + 1]
            direction = np.where(np.abs(b - a) > MOVING, np.sign(b - a), 0.0)
            if not self.moving[row]:
                sag = 0.0 if self.sag is None else self.sag(shape[row][None])[0]
                held = shape[row] - sag                 # the drive's centre that holds the shape
                hold = np.clip(held + direction * band - self.offset, robot.kappa_min, robot.kappa_max)
                ready = (direction == 0) | ((np.abs(command[row] - hold) < MOVING)
                                            & (direction * (lagged[row] - held) >= band - READY))
                if not ready.all():  # preload: each command to its band's edge (the drive follows), the rest hold
                    actions[row] = np.where(direction == 0, 0.0, np.clip((hold - command[row]) / self.rate, -1.0, 1.0))
                    continue
                self.moving[row], self.base[row], self.wait[row] = True, command[row].copy(), 0
                self.bias0[row] = 0.0 if bias is None else bias[row]
                self.sag0[row] = 0.0 if self.sag is None else self.sag(a[None])[0]
            span = max(np.abs(b - a).max(), MOVING)
            progress = min(1.0, self.progress[row] + self.rate / span)
            self.progress[row] = progress
            shift = 0.0 if bias is None else bias[row] - self.bias0[row]
            if self.sag is not None:  # gravity's sag at the point commanded, less at the leg's start
                shift = shift + (self.sag((a + progress * (b - a))[None])[0] - self.sag0[row])
            actions[row] = np.clip((self.base[row] + progress * (b - a) - shift - command[row]) / self.rate, -1.0, 1.0)
            if progress >= 1.0:
                self.wait[row] += 1
                if np.abs(shape[row] - b).max() < ARRIVED or self.wait[row] > LATE:
                    if self.leg[row] + 2 < len(route):
                        self.leg[row], self.progress[row], self.moving[row] = self.leg[row] + 1, 0.0, False
                    else:
                        self.routes[row], arrived[row] = None, True
        return actions, arrived
