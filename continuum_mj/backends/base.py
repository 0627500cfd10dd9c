"""The Backend contract: what every model of the robot offers.

A backend is a robot you can put in a shape and drive with curvature rates.
The task and the environment read only the properties below, never a
model's internals (dm_control's Physics/Task split), so one task runs on
every backend.

Both backends share `CommandIntegrator`: the commanded curvature integrates
the action and is clipped to the limits in exactly one place.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from continuum_mj.spec import RobotSpec


@runtime_checkable
class Backend(Protocol):
    """A continuum robot model, planar or spatial (``spec.spatial``).  Units: m, rad, s, 1/m."""

    spec: RobotSpec
    name: str

    def reset(self, kappa) -> None:
        """Put the robot at rest in the constant-curvature shape ``kappa`` (1/m)."""

    def step(self, kappa_rate, *, frames: int = 1, on_frame=None) -> None:
        """Advance one control period dt with curvature rates ``kappa_rate`` (1/m/s).

        ``on_frame()``, if given, is called ``frames`` times within the period, the last
        at its end, with the readouts showing the state at that moment (for videos).
        """

    @property
    def kappa(self) -> np.ndarray:
        """Measured section curvatures (1/m), shape (n_curvatures,)."""

    @property
    def kappa_cmd(self) -> np.ndarray:
        """Commanded section curvatures (1/m), shape (n_curvatures,)."""

    @property
    def tip_position(self) -> np.ndarray:
        """Tip (x, y), or (x, y, z) on the spatial robot, in m."""

    @property
    def tip_angle(self) -> float:
        """Tangent angle at the tip (rad, from +y, counter-clockwise); the planar robot only."""

    @property
    def time(self) -> float:
        """Simulated time since reset (s)."""

    @property
    def failure(self) -> str | None:
        """None while the model is healthy; else why it failed (e.g. a physics blow-up)."""

    def backbone(self, points_per_section: int = 20) -> np.ndarray:
        """Points along the robot, shape (n_sections * points_per_section + 1, spec.dims)."""

    def close(self) -> None:
        """Release resources."""


def planar_only(spec: RobotSpec, what: str) -> None:
    """A ValueError naming ``what`` when the robot is the spatial one."""
    if spec.spatial:
        raise ValueError(f"{what} is defined for the planar robot only (this robot is spatial)")


def check_kappa_rate(spec: RobotSpec, kappa_rate) -> np.ndarray:
    """The curvature-rate command as a float array of shape (n_curvatures,), or a ValueError."""
    rate = np.asarray(kappa_rate, dtype=np.float64)
    if rate.shape != (spec.n_curvatures,):
        raise ValueError(f"kappa_rate must have shape ({spec.n_curvatures},), got {rate.shape}")
    if not np.isfinite(rate).all():
        raise ValueError(f"kappa_rate must be finite, got {rate.tolist()}")
    return rate


class CommandIntegrator:
    """Commanded curvature: kappa_cmd <- clip(kappa_cmd + rate * dt, limits).

    The rate is clipped to +-kappa_rate_max first.  Works on one robot
    (shape (N,)) or a batch (shape (B, N)).
    """

    def __init__(self, spec: RobotSpec):
        self.spec = spec

    def advance(self, kappa_cmd: np.ndarray, kappa_rate: np.ndarray) -> np.ndarray:
        spec = self.spec
        # minimum/maximum rather than np.clip: several times faster on small arrays;
        # in place on the one new array, which matters for big batches.
        new = np.maximum(kappa_rate, -spec.kappa_rate_max)
        np.minimum(new, spec.kappa_rate_max, out=new)
        new *= spec.dt
        new += kappa_cmd
        np.maximum(new, spec.kappa_min, out=new)
        return np.minimum(new, spec.kappa_max, out=new)
