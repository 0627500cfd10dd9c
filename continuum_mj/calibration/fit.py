"""The physical fit: the parameters a training recording constrains, by replaying it in order.

    from continuum_mj.calibration.fit import fit_physics, replay
    fitted = fit_physics(description, recordings["train"])   # the geometric step's description in
    fitted.description                                       # the calibrated one (its frame fitted too)

What is fitted (`PARAMETERS`), each segment's own where the hardware's segments differ:

| parameter | in the description | what the data shows |
| --- | --- | --- |
| twist | ``segment_twist`` | refines the pulls' estimate on every row |
| tendon offset | ``tendon_offset`` | the lever of every tendon: tip travel per mm pulled |
| stiffness, per segment | ``segment_stiffness`` (log of EI over the nominal) | how much of a pull the servo's series compliance takes instead of the bend, segment by segment |
| slack, per tendon | ``tendon_slack`` | the servo travel before a tendon pulls (negative: pretension): each tendon's own, as assembled |
| play, per segment | ``tendon_play`` | the drive's hysteresis: loading and unloading part by twice it |

The tendons' series stiffness is held at the description's: with no gravity and no payload every
force in the model scales together (EI, tendon stiffness, tension), so only their ratio shows in a
tip path, and fitting each segment's EI with the tendons held is fitting that ratio.  (A stiffness
per segment's tendons against the first's, for tendons spanning more segments, was tried on v4:
fitted to 1.01 and 1.07, the training RMSE 4.04 mm against 4.05 without; dropped.)

The residual is every row's simulated marker minus the measured one (mm), the recording replayed
from the straight robot in its own order (the play's state carries the history), with the
robot's frame and marker offset fitted in closed form on each replay (`geometry.fit_frame`).
The spacer disks' count, when the description does not give it (OpenCR-MuJoCo's v4 does not),
is chosen by the fit (`disk_candidates`): a short coarse fit with each divisor of the links per
segment, the lowest training RMSE kept.  Fewer disks route a tendon in longer chords, which on
large bends shortens its path by more than r theta: the same pull bends the robot less.

Least squares (SciPy's trust-region reflective, bounds from `PARAMETERS`) with a forward-
difference Jacobian whose columns are replayed in parallel threads (MuJoCo releases the GIL
while it steps).  Coarse to fine: the fit runs first on a chain of `COARSE_SHARE` of the
description's links per segment (4 times faster a replay, the same parameters to within what
the data resolves), then polishes on the description's own links.
"""

from __future__ import annotations

import dataclasses
import math
import os
import time
from concurrent.futures import ThreadPoolExecutor
from typing import Callable

import numpy as np
from scipy.optimize import least_squares

from continuum_mj.calibration.geometry import fit_frame
from continuum_mj.calibration.recordings import Recording
from continuum_mj.robots.description import RobotDescription
from continuum_mj.robots.tendons import TendonRobot, rotation_vector

COARSE_SHARE = 0.5      # links per segment of the coarse stage, as a share of the description's
SEARCH_ITERATIONS = 2   # Jacobians at the most for each disk count tried
COARSE_ITERATIONS = 12  # Jacobians at the most, coarse stage (the search's included)
FINE_ITERATIONS = 3     # Jacobians at the most, on the description's links
MM = 1000.0


@dataclasses.dataclass(frozen=True)
class Parameter:
    """One fitted quantity: its name, its value read from and written into a description, its
    finite-difference step and bounds (in its own units)."""

    name: str
    read: Callable[[RobotDescription], float]
    write: Callable[[RobotDescription, float], dict]
    step: float
    bounds: tuple[float, float]


def parameters(description: RobotDescription) -> list[Parameter]:
    """The fitted parameters of a robot (module docstring), per segment where they are."""
    per, nominal = description.tendons_per_segment, description.bending_stiffness
    spacing = 2 * math.pi / per

    def per_segment(values: tuple[float, ...], k: int, value: float, repeat: int) -> list[float]:
        out = list(values)
        out[k * repeat:(k + 1) * repeat] = [value] * repeat
        return out

    out = [Parameter("twist_rad", lambda d: d.twist, lambda d, v: {"segment_twist": v}, 0.003,
                     (-spacing / 2, spacing / 2)),
           Parameter("tendon_offset_mm", lambda d: d.tendon_offset * MM, lambda d, v: {"tendon_offset": v / MM}, 0.01,
                     (0.3 * description.tendon_offset * MM, description.disk_radius * MM))]
    for t in range(description.tendons):
        out.append(Parameter(f"slack_{t}_mm", lambda d, t=t: d.slacks[t] * MM,
                             lambda d, v, t=t: {"tendon_slack": per_segment(d.slacks, t, v / MM, 1)}, 0.01,
                             (-3.0, 5.0)))
    for k in range(description.segments):
        out += [
            Parameter(f"log_stiffness_{k}", lambda d, k=k: math.log(d.stiffnesses[k] / nominal),
                      lambda d, v, k=k: {"segment_stiffness": per_segment(d.stiffnesses, k, nominal * math.exp(v), 1)},
                      0.01, (-4.0, 4.0)),
            Parameter(f"play_{k}_mm", lambda d, k=k: float(np.mean(d.plays[k * per:(k + 1) * per])) * MM,
                      lambda d, v, k=k: {"tendon_play": per_segment(d.plays, k, max(v, 0.0) / MM, per)}, 0.01,
                      (0.0, 3.0)),
        ]
    return out


def with_values(description: RobotDescription, found: list[Parameter], values) -> RobotDescription:
    changes: dict = {}
    for parameter, value in zip(found, values):
        changes.update(parameter.write(description.replace(**changes), float(value)))
    return description.replace(**changes)


@dataclasses.dataclass(frozen=True)
class Replayed:
    """A recording replayed on a described robot, carried into the capture frame."""

    markers: np.ndarray                     # (T, 3) m, capture frame
    positions: np.ndarray                   # (T, 3) m, tip, robot frame
    axes: np.ndarray                        # (T, 3) tip axis, robot frame
    seconds: float


def replay(description: RobotDescription, recording: Recording) -> Replayed:
    """Replay ``recording`` on the description's robot from straight, in order (its servos by
    ``description.servos``), the markers put in the capture frame by its base and marker offset."""
    robot = TendonRobot(description)
    began = time.perf_counter()
    positions, axes = robot.trace(recording.reorder(description.servos))
    seconds = time.perf_counter() - began
    markers = robot.to_lab(positions + description.marker_offset * axes)
    return Replayed(markers=markers, positions=positions, axes=axes, seconds=seconds)


def simulate(description: RobotDescription, recording: Recording) -> Recording:
    """The recording as the description's robot would have made it: its commands replayed
    (`replay`), the markers in place of the measured tips.  A robot with known parameters makes
    recordings a calibration must recover them from."""
    return dataclasses.replace(recording, tips=replay(description, recording).markers)


def framed(description: RobotDescription, recording: Recording) -> tuple[RobotDescription, np.ndarray]:
    """(the description with its base and marker offset fitted to ``recording``, the replay's
    markers in that frame): one replay, the frame in closed form (`geometry.fit_frame`)."""
    replayed = replay(description, recording)
    rotation, translation, offset = fit_frame(replayed.positions, replayed.axes, recording.tips,
                                              description.marker_offset)
    markers = (replayed.positions + offset * replayed.axes) @ rotation.T + translation
    return description.replace(base_rotation=[float(v) for v in rotation_vector(rotation)],
                               base_position=[float(v) for v in translation], marker_offset=offset), markers


@dataclasses.dataclass(frozen=True)
class Fitted:
    description: RobotDescription           # calibrated, frame fitted on the recording
    values: dict[str, float]                # each parameter's fitted value
    start: dict[str, float]                 # and where it started
    evaluations: int                        # replays of the recording
    seconds: float
    disks: dict[str, float]                 # each disk count tried: its train RMSE (mm) after the search


def disk_candidates(description: RobotDescription) -> list[int]:
    """The disk counts the fit chooses among: the description's when it gives them (a build sheet
    that states its disks is taken at its word), else every divisor of the links per segment from
    2 up (a disk on a link boundary)."""
    if description.disks_per_segment:
        return [description.disks_per_segment]
    links = description.links_per_segment[0]
    return [d for d in range(links, 1, -1) if links % d == 0] or [links]


def coarse_links(description: RobotDescription, disks: int) -> int:
    """The coarse stage's links per segment: `COARSE_SHARE` of the description's, up to a multiple of the disks."""
    share = max(2, round(description.links_per_segment[0] * COARSE_SHARE))
    return min(description.links_per_segment[0], -(-share // disks) * disks)


def fit_physics(description: RobotDescription, recording: Recording, workers: int | None = None,
                progress: Callable[[str], None] | None = None) -> Fitted:
    """Fit `parameters` on ``recording`` (module docstring); ``progress`` gets one line per step."""
    began = time.perf_counter()
    workers = workers or min(4, os.cpu_count() or 1)
    found = parameters(description)
    x0 = np.array([p.read(description) for p in found])
    low, high = (np.array([p.bounds[i] for p in found]) for i in (0, 1))
    x0 = np.clip(x0, low, high)
    steps = np.array([p.step for p in found])
    evaluations = 0
    say = progress or (lambda message: None)

    def solve(base: RobotDescription, start: np.ndarray, iterations: int, pool) -> tuple[np.ndarray, float]:
        """Least squares from ``start`` on ``base``'s chain: (the values, the unaligned train RMSE mm)."""
        nonlocal evaluations

        def residual(values) -> np.ndarray:
            nonlocal evaluations
            evaluations += 1
            _, markers = framed(with_values(base, found, values), recording)
            return (markers - recording.tips).ravel() * MM

        def jacobian(values) -> np.ndarray:
            here = residual(values)
            # Step inward at an upper bound, so every trial stays within the bounds.
            signed = np.where(values + steps > high, -steps, steps)
            columns = pool.map(lambda i: (residual(values + signed[i] * np.eye(len(values))[i]) - here)
                               / signed[i], range(len(values)))
            return np.array(list(columns)).T

        solution = least_squares(residual, start, jac=jacobian, bounds=(low, high), x_scale=steps * 10,
                                 max_nfev=iterations, method="trf")
        rms = float(np.sqrt((solution.fun.reshape(-1, 3) ** 2).sum(axis=1).mean()))
        return solution.x, rms

    links = description.links_per_segment[0]
    segments = description.segments
    with ThreadPoolExecutor(workers) as pool:
        # The disks: a short coarse fit with each candidate count, the best one kept.
        candidates = disk_candidates(description)
        tried = {}
        for disks in candidates:
            chain = coarse_links(description, disks)
            base = description.replace(links_per_segment=[chain] * segments, disks_per_segment=disks)
            iterations = SEARCH_ITERATIONS if len(candidates) > 1 else COARSE_ITERATIONS
            tried[disks] = solve(base, x0, iterations, pool)
            say(f"{disks} disks per segment ({chain} links): train RMSE {tried[disks][1]:.2f} mm (unaligned) after "
                f"{evaluations} replays, {time.perf_counter() - began:.0f} s")
        disks = min(tried, key=lambda d: tried[d][1])
        x = tried[disks][0]
        chain = coarse_links(description, disks)
        # The rest of the coarse budget on the chosen count (the search was all of it with one count),
        # then the description's own links.
        stages = [(chain, COARSE_ITERATIONS - SEARCH_ITERATIONS)] if len(candidates) > 1 else []
        if chain != links:
            stages.append((links, FINE_ITERATIONS))
        for chain, iterations in stages:
            base = description.replace(links_per_segment=[chain] * segments, disks_per_segment=disks)
            x, rms = solve(base, x, iterations, pool)
            say(f"{disks} disks, {chain} links per segment: train RMSE {rms:.2f} mm (unaligned) after "
                f"{evaluations} replays, {time.perf_counter() - began:.0f} s")
    fitted, _ = framed(with_values(description.replace(disks_per_segment=disks), found, x), recording)
    return Fitted(description=fitted, values={p.name: float(v) for p, v in zip(found, x)},
                  start={p.name: float(v) for p, v in zip(found, x0)}, evaluations=evaluations + 1,
                  seconds=time.perf_counter() - began,
                  disks={str(d): rms for d, (_, rms) in tried.items()})
