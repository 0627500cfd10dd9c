"""The tendon-friction band as a controller models it: the play operator, what it leaves
reachable, and the command that holds a shape.

Coulomb friction in the tendons gives each section a band of half-width b (1/m) around
its drive inside which the shape stays put; the quasi-static model is the play operator
(`continuum_mj.backends.plant`, the `friction` and `realistic` rungs' hysteresis)::

    lagged  a <- a + (1 - exp(-dt / lag)) (command + offset - a)
    shape   y <- clip(y, a + g(y) - b, a + g(y) + b)

where g is gravity's sag on a robot whose weight bends it (`continuum_mj.backends.gravity`;
it depends on the whole shape, so the new shape and its sag are solved together by
`gravity.ITERATIONS` fixed-point passes), 0 on a weightless one.

The model itself is `play_step` (with `lag_factor`), the kinematic plant's update too; three
consequences every band-aware controller uses are written once here as well (the privileged
teacher of `continuum_mj.learning.distill` and the `hysteresis` baseline of
`continuum_mj.control.baselines`):

* `reachable_box`: the drive is capped at the curvature limits, so a section driven up
  bends to at most kappa_max - b (+ g) and driven down to kappa_min + b (+ g); from a shape y
  it can reach [min(y, kappa_min + b + g), max(y, kappa_max - b + g)] (within the limits) and
  nothing else, whatever the path.
* `hold_action`: to bring a section to a curvature and keep it there, drive the command to
  that curvature plus the band on the side the shape comes from, and leave it there on
  arrival (any command within the band holds the shape; the arrival edge is the one a
  real robot's friction holds best, and it costs no reversal).
* `PlayObserver`: where the shape is, from the commands alone: a robot without shape
  sensing (the `realistic` rung) knows its commands, and the play operator, started at
  rest in the commanded shape, says where friction has left the shape.  Exact on the
  kinematic plant with the same band and lag (tested); on MuJoCo it is a model.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from continuum_mj.backends import gravity
from continuum_mj.spec import RobotSpec

MOVING = 1e-4  # 1/m: a section farther than this from where it is driven to is still moving there


def lag_factor(lag, dt: float):
    """The first-order lag's step factor 1 - exp(-dt / lag) for lags ``lag`` (s), 1 for no lag."""
    lag = np.asarray(lag, dtype=np.float64)
    return np.where(lag > 0, -np.expm1(-dt / np.where(lag > 0, lag, 1.0)), 1.0)


def play_step(target: np.ndarray, lagged: np.ndarray, shape: np.ndarray, alpha, band,
              spec: RobotSpec, sag: Callable[[np.ndarray], np.ndarray] | None = None
              ) -> tuple[np.ndarray, np.ndarray]:
    """(lagged, shape) one control period on: the drive ``lagged`` follows ``target`` (the
    command plus offset, within the limits) with step factor ``alpha``, and the shape moves
    only where the drive (plus gravity's ``sag`` of the shape, a function of it in the same
    layout; None: no weight) has left it more than ``band`` behind (the module docstring's model)."""
    lagged = lagged + alpha * (target - lagged)
    if sag is None:
        return lagged, np.clip(np.clip(shape, lagged - band, lagged + band), spec.kappa_min, spec.kappa_max)
    moved = shape
    for _ in range(gravity.ITERATIONS):
        centre = lagged + sag(moved)
        moved = np.clip(np.clip(shape, centre - band, centre + band), spec.kappa_min, spec.kappa_max)
    return lagged, moved


def reachable_box(shape: np.ndarray, band, spec: RobotSpec, sag=0.0) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi): the curvatures a section of half-band ``band`` can reach from ``shape``
    (elementwise, any layout), its drive's reach moved by gravity's ``sag`` (here, at ``shape``)."""
    low = np.clip(spec.kappa_min + band + sag, spec.kappa_min, spec.kappa_max)
    high = np.clip(spec.kappa_max - band + sag, spec.kappa_min, spec.kappa_max)
    return np.minimum(shape, low), np.maximum(shape, high)


def hold_action(aim: np.ndarray, shape: np.ndarray, side: np.ndarray, band, command: np.ndarray,
                spec: RobotSpec, offset=0.0, gain=1.0) -> tuple[np.ndarray, np.ndarray]:
    """(action in [-1, 1], side): the action that drives each curvature's ``command`` toward
    holding ``shape`` at ``aim`` (the plant's ``offset`` and rate ``gain`` undone), and the
    side (+1 from below, -1 from above, 0 not yet moved) it approaches from, kept on arrival."""
    gap = aim - shape
    side = np.where(np.abs(gap) > MOVING, np.sign(gap), side)
    hold = np.clip(aim + side * band - offset, spec.kappa_min, spec.kappa_max)
    step = gain * spec.kappa_rate_max * spec.dt
    return np.clip((hold - command) / step, -1.0, 1.0), side


class PlayObserver:
    """The shape of B robots estimated from their commands (see the module docstring): the
    play operator of half-band ``band`` (1/m, per curvature or one for all) behind a
    first-order lag of ``lag`` seconds, with gravity's ``sag`` (a function of the (B,
    n_curvatures) shapes; None: no weight), on (B, n_curvatures) arrays."""

    def __init__(self, spec: RobotSpec, band, lag: float, offset=0.0,
                 sag: Callable[[np.ndarray], np.ndarray] | None = None):
        self.spec, self.band, self.offset, self.sag = spec, band, offset, sag
        self.alpha = float(lag_factor(lag, spec.dt))
        self.lagged: np.ndarray | None = None
        self.shape: np.ndarray | None = None

    def update(self, command: np.ndarray, new: np.ndarray) -> np.ndarray:
        """The estimate after the step that left the robots at ``command`` (B, N); robots
        ``new`` (B,) bool have just been reset, at rest in their command.  Returns the shape."""
        spec = self.spec
        target = np.clip(command + self.offset, spec.kappa_min, spec.kappa_max)
        if self.shape is None or self.shape.shape != command.shape:
            self.lagged, self.shape, new = target.copy(), target.copy(), np.ones(len(command), bool)
        rest = new[:, None]
        lagged, moved = play_step(target, self.lagged, self.shape, self.alpha, self.band, spec, self.sag)
        self.lagged, self.shape = np.where(rest, target, lagged), np.where(rest, target, moved)
        return self.shape
