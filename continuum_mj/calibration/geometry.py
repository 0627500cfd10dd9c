"""The geometric step: what a robot description cannot know, found from the single-tendon pulls.

    from continuum_mj.calibration.geometry import identify
    found = identify(description, recordings["pull"])
    found.servos          # the servo driving each of the model's tendons, in tendon order
    found.twist           # rad: each segment's tendons turned from the previous segment's
    found.rotation        # (3, 3) robot frame -> motion-capture frame (the base's orientation)

Which servo drives which tendon, how far each segment's tendons are turned from the previous
segment's, and how the robot stands in the motion-capture frame: none of it is in the build
sheet, all of it shows in the pulls, where one tendon at a time is pulled and released with the
others slack.

1. **The robot's axis** in the capture frame: the pulls move the tip across the axis far more than
   along it, so the axis is the direction in which the pooled tip displacements vary least,
   pointing away from where a bend takes the tip (a bend shortens the tip's reach).
2. **Each segment's pull, simulated**: the description's robot pulls the first tendon of each
   segment with each recorded pull's command profile (the others slack at the recording's
   commands), its tip displacements carried into the capture frame by the rotation taking the
   robot's straight axis onto the found axis.  The chain is the same all round its axis (symmetric
   hinges), so a tendon at angle a pulls the same path turned by a about the axis.
3. **The assignment**: for a base turn psi about the axis and a twist tau, the model's tendon j
   of segment k sits at the description's angle of segment k's first tendon plus k tau and j
   turns of 2 pi / tendons_per_segment, and the mismatch of servo i's recorded pull with that
   tendon's simulated one (sum of squared tip-displacement differences over its rows, over the
   recorded pull's own size) is closed-form in the turn.  Over a 1-degree grid of psi and tau
   (tau within one tendon spacing: a full spacing only renames a segment's tendons) the best
   one-to-one assignment of servos to tendons (Hungarian) is found, then psi and tau refined with
   that assignment held.  The segment of a servo shows both in its pull's direction (the
   segments' tendon sets are turned from each other) and in its size (a pull of a base
   segment's tendon moves the tip furthest).

The base's position and the marker's offset beyond the tip are then fitted with the rotation
on every row of a replayed recording (`fit_frame`): the closed-form best rigid fit (Kabsch),
alternated with the offset's linear least squares.
"""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
from scipy.optimize import linear_sum_assignment, minimize

from continuum_mj.calibration.recordings import Recording
from continuum_mj.robots.description import RobotDescription
from continuum_mj.robots.tendons import TendonRobot, rotation_matrix

GRID = np.radians(np.arange(360))   # the base turn's grid (1 degree)
MARKER_MAX = 0.05                   # m: the marker offset's fitted range


@dataclasses.dataclass(frozen=True)
class Geometry:
    """What the pulls showed (module docstring)."""

    servos: tuple[str, ...]         # the servo of each model tendon, in tendon order
    twist: float                    # rad
    rotation: np.ndarray            # (3, 3) robot frame -> capture frame
    axis: np.ndarray                # the robot's straight axis in the capture frame
    mismatch: float                 # the assignment's summed relative mismatch (0: the pulls exactly)
    runner_up: float                # the best assignment's mismatch with any servo's segment changed


@dataclasses.dataclass(frozen=True)
class Pull:
    servo: int                      # the recording's column pulled
    rows: np.ndarray                # its rows in the recording


def pulls(recording: Recording) -> list[Pull]:
    """The pulls of a recording: each run of rows with one pattern, and the servo it pulls most."""
    out, patterns = [], recording.patterns
    for _, group in itertools.groupby(range(len(recording)), key=lambda row: patterns[row]):
        rows = np.array(list(group))
        if len(rows) >= 3:
            out.append(Pull(servo=int(np.argmax(recording.commands[rows].max(axis=0))), rows=rows))
    pulled = {pull.servo for pull in out}
    never = [recording.servos[i] for i in range(len(recording.servos)) if i not in pulled]
    if never:
        raise ValueError(f"recording {recording.name}: no single-tendon pull of servo(s) {never} (each servo's "
                         f"tendon must be pulled alone at least once, in a run of 3 or more rows)")
    return out


def robot_axis(recording: Recording, found: list[Pull]) -> np.ndarray:
    """The straight robot's axis in the capture frame, unit (module docstring, step 1)."""
    moves = np.concatenate([recording.tips[p.rows] - recording.tips[p.rows[0]] for p in found])
    _, _, vt = np.linalg.svd(moves - moves.mean(axis=0), full_matrices=False)
    axis = vt[-1]
    return axis if (moves @ axis).mean() < 0 else -axis


def onto(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The least rotation taking unit vector ``a`` onto unit vector ``b``."""
    v, c = np.cross(a, b), float(a @ b)
    if np.linalg.norm(v) < 1e-12:
        if c > 0:
            return np.eye(3)
        other = np.eye(3)[np.argmin(np.abs(a))]
        return rotation_matrix(np.cross(a, other) / np.linalg.norm(np.cross(a, other)) * math.pi)
    return rotation_matrix(v / np.linalg.norm(v) * math.atan2(np.linalg.norm(v), c))


def identify(description: RobotDescription, recording: Recording) -> Geometry:
    """The servo of each tendon, the twist and the base's rotation from a pulls recording."""
    if len(recording.servos) != description.tendons:
        raise ValueError(f"recording {recording.name}: {len(recording.servos)} servos for the description's "
                         f"{description.tendons} tendons")
    found = pulls(recording)
    axis = robot_axis(recording, found)
    up = onto(np.array([0.0, 1.0, 0.0]), axis)  # the robot's straight axis (+y) onto the found one
    robot = TendonRobot(description)
    n, per = description.tendons, description.tendons_per_segment
    firsts = [k * per for k in range(description.segments)]
    # terms[i, k] = (A, B, C, D): servo i's mismatch with segment k's pull turned by beta about the axis
    # is A - 2 (B + C cos beta + D sin beta), over the recorded pulls' squared size.
    terms = np.zeros((n, description.segments, 4))
    size = np.zeros(n)
    for pull in found:
        measured = recording.tips[pull.rows] - recording.tips[pull.rows[0]]
        size[pull.servo] += float((measured ** 2).sum())
        others = np.delete(recording.commands[pull.rows], pull.servo, axis=1).mean(axis=1)
        for k, first in enumerate(firsts):
            commands = np.repeat(others[:, None], n, axis=1)
            commands[:, first] = recording.commands[pull.rows, pull.servo]
            robot.reset()
            path = robot.replay(commands) @ up.T
            path -= path[0]
            along = np.outer(path @ axis, axis)
            across = path - along
            terms[pull.servo, k] += [(measured ** 2).sum() + (path ** 2).sum(), (measured * along).sum(),
                                     (measured * across).sum(), (measured * np.cross(axis, across)).sum()]
    terms /= np.maximum(size, 1e-18)[:, None, None]
    angles = np.array([angle for _, angle in description.tendon_angles()])
    segment = np.repeat(np.arange(description.segments), per)

    def costs(psi: float, tau: float) -> np.ndarray:
        """(servos, tendons) mismatch for a base turn psi and a twist tau."""
        shift = segment * (tau - description.twist)  # each tendon's angle change from the description's
        beta = psi - (angles + shift - angles[np.array(firsts)][segment])
        a, b, c, d = (terms[:, segment, q] for q in range(4))
        return a - 2 * (b + c * np.cos(beta) + d * np.sin(beta))

    def best(psi: float, tau: float) -> tuple[float, np.ndarray]:
        matrix = costs(psi, tau)
        rows, cols = linear_sum_assignment(matrix)
        return float(matrix[rows, cols].sum()), cols

    spacing = 2 * math.pi / per
    taus = np.radians(np.arange(-180 / per, 180 / per))
    score, psi, tau = min((best(p, t)[0], p, t) for p in GRID for t in taus)
    # Refine psi and tau with the assignment held.
    cols = best(psi, tau)[1]
    refined = minimize(lambda x: float(costs(*x)[np.arange(n), cols].sum()), [psi, tau], method="Nelder-Mead",
                       options={"xatol": 1e-5, "fatol": 1e-9})
    psi, tau = float(refined.x[0]), float(refined.x[1])
    score, cols = best(psi, tau)
    # The best assignment in which some servo's segment differs: how clearly the pulls decide.
    matrix = costs(psi, tau)
    runner_up = math.inf
    for servo in range(n):
        for k in range(description.segments):
            if k != segment[cols[servo]]:
                forced = matrix.copy()
                forced[servo, segment != k] = 1e9  # servo held in segment k
                rows, other = linear_sum_assignment(forced)
                runner_up = min(runner_up, float(matrix[rows, other].sum()))
    servos = [""] * n
    for servo, tendon in enumerate(cols):
        servos[tendon] = recording.servos[servo]
    tau = (tau + spacing / 2) % spacing - spacing / 2
    return Geometry(servos=tuple(servos), twist=tau, rotation=rotation_matrix(axis * psi) @ up, axis=axis,
                    mismatch=score, runner_up=runner_up)


def fit_frame(positions: np.ndarray, axes: np.ndarray, measured: np.ndarray, offset: float,
              rounds: int = 6) -> tuple[np.ndarray, np.ndarray, float]:
    """(rotation, translation, marker offset) that best carry the simulated tip (positions and axes,
    robot frame) plus the offset along its axis onto the measured markers, in least squares."""
    for _ in range(rounds):
        rotation, translation = kabsch(positions + offset * axes, measured)
        turned = axes @ rotation.T
        rest = measured - positions @ rotation.T - translation
        offset = float(np.clip((turned * rest).sum() / max((turned ** 2).sum(), 1e-18), 0.0, MARKER_MAX))
    rotation, translation = kabsch(positions + offset * axes, measured)
    return rotation, translation, offset


def kabsch(points: np.ndarray, targets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The proper rotation R and translation t minimising sum |R p + t - q|^2."""
    cp, cq = points.mean(axis=0), targets.mean(axis=0)
    u, _, vt = np.linalg.svd((points - cp).T @ (targets - cq))
    flip = np.sign(np.linalg.det(vt.T @ u.T))
    rotation = vt.T @ np.diag([1.0, 1.0, flip]) @ u.T
    return rotation, cq - rotation @ cp
