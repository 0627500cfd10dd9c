"""The robot description shared by every model of the robot.

`RobotSpec` holds only what both models need (geometry, limits, control
period).  Anything that exists only in the physics model (links, stiffness,
timestep, ...) lives in `continuum_mj.backends.mujoco_model.MujocoConfig`, so
the kinematic model never sees it.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Mapping

import numpy as np


def _is_bad_number(value: Any) -> bool:
    try:
        return not math.isfinite(float(value))
    except (TypeError, ValueError):
        return True


@dataclasses.dataclass(frozen=True)
class RobotSpec:
    """A continuum robot of ``n_sections`` constant-curvature sections, planar or spatial.

    Units: metres, seconds, radians; curvature in 1/m.

    The planar robot bends in the x-y plane: one curvature per section.  The spatial robot
    (``spatial=True``, `continuum_mj.kinematics.spatial`) also bends out of it: each section
    has a curvature vector (u_x, 0, u_z) in its body frame, and the robot's curvatures are
    one vector of 2N numbers, u_z of every section (the planar curvatures) then u_x.  The
    limits are a box: every component within [kappa_min, kappa_max], each driven at up to
    kappa_rate_max, so the spatial robot with its u_x held at zero is the planar robot.

    Attributes:
        n_sections: number of sections, any N >= 1 (paper: 3).
        lengths: arc length of each section in m; a single number is used for
            every section (paper: 0.1 m each).
        kappa_min, kappa_max: curvature limits in 1/m (paper: -4 and 16).
        kappa_rate_max: largest |dκ/dt| in 1/m/s; an action of ±1 commands it.
        dt: control period in s (paper: 0.1 s).
        spatial: False for the planar robot, True for the spatial one.
    """

    n_sections: int = 3
    lengths: tuple[float, ...] | float = 0.1
    kappa_min: float = -4.0
    kappa_max: float = 16.0
    kappa_rate_max: float = 1.0
    dt: float = 0.1
    spatial: bool = False

    def __post_init__(self) -> None:
        if isinstance(self.n_sections, bool) or not isinstance(self.n_sections, (int, np.integer)):
            raise ValueError(f"RobotSpec.n_sections must be an integer, got {self.n_sections!r}")
        if self.n_sections < 1:
            raise ValueError(f"RobotSpec.n_sections must be >= 1, got {self.n_sections}")
        object.__setattr__(self, "n_sections", int(self.n_sections))

        raw = np.atleast_1d(np.asarray(self.lengths, dtype=object))
        if raw.ndim != 1 or raw.size not in (1, self.n_sections):
            raise ValueError(
                f"RobotSpec.lengths must be one number or {self.n_sections} numbers "
                f"(one per section), got {self.lengths!r}"
            )
        if any(_is_bad_number(v) for v in raw):
            raise ValueError(f"RobotSpec.lengths must be finite numbers, got {self.lengths!r}")
        lengths = tuple(float(v) for v in np.broadcast_to(raw.astype(float), (self.n_sections,)))
        if any(v <= 0.0 for v in lengths):
            raise ValueError(f"RobotSpec.lengths must be positive, got {lengths}")
        object.__setattr__(self, "lengths", lengths)

        for name in ("kappa_min", "kappa_max", "kappa_rate_max", "dt"):
            value = getattr(self, name)
            if _is_bad_number(value):
                raise ValueError(f"RobotSpec.{name} must be a finite number, got {value!r}")
            object.__setattr__(self, name, float(value))
        if self.kappa_min >= self.kappa_max:
            raise ValueError(
                f"RobotSpec.kappa_min ({self.kappa_min}) must be below kappa_max ({self.kappa_max})"
            )
        if self.kappa_rate_max <= 0.0:
            raise ValueError(f"RobotSpec.kappa_rate_max must be positive, got {self.kappa_rate_max}")
        if self.dt <= 0.0:
            raise ValueError(f"RobotSpec.dt must be positive, got {self.dt}")
        if not isinstance(self.spatial, (bool, np.bool_)):
            raise ValueError(f"RobotSpec.spatial must be true or false, got {self.spatial!r}")
        object.__setattr__(self, "spatial", bool(self.spatial))

    # Derived values: computed, never configured.
    @property
    def lengths_array(self) -> np.ndarray:
        return np.asarray(self.lengths, dtype=np.float64)

    @property
    def total_length(self) -> float:
        return float(sum(self.lengths))

    @property
    def n_curvatures(self) -> int:
        """Entries of the curvature vector (and of the action): N planar, 2N spatial."""
        return self.n_sections * (2 if self.spatial else 1)

    @property
    def dims(self) -> int:
        """The tip's coordinates: 2 (x, y) planar, 3 (x, y, z) spatial."""
        return 3 if self.spatial else 2

    @property
    def curvature_lengths(self) -> np.ndarray:
        """The length of the section each curvature entry belongs to, shape (n_curvatures,)."""
        return np.tile(self.lengths_array, self.n_curvatures // self.n_sections)

    @property
    def kappa_low(self) -> np.ndarray:
        return np.full(self.n_curvatures, self.kappa_min)

    @property
    def kappa_high(self) -> np.ndarray:
        return np.full(self.n_curvatures, self.kappa_max)

    def to_dict(self) -> dict[str, Any]:
        return {f.name: (list(v) if isinstance(v := getattr(self, f.name), tuple) else v)
                for f in dataclasses.fields(self)}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "RobotSpec":
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = set(data) - known
        if unknown:
            raise ValueError(f"RobotSpec: unknown field(s) {sorted(unknown)}; known: {sorted(known)}")
        values = dict(data)
        if isinstance(values.get("lengths"), list):
            values["lengths"] = tuple(values["lengths"])
        return cls(**values)

    def check_kappa(self, kappa: Any, name: str = "kappa") -> np.ndarray:
        """Return ``kappa`` as a float array of shape (n_curvatures,), or raise ValueError."""
        arr = np.asarray(kappa, dtype=np.float64)
        if arr.shape != (self.n_curvatures,):
            raise ValueError(f"{name} must have shape ({self.n_curvatures},), got {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{name} must be finite, got {arr.tolist()}")
        if np.any(arr < self.kappa_min) or np.any(arr > self.kappa_max):
            raise ValueError(
                f"{name} {arr.tolist()} is outside the curvature limits "
                f"[{self.kappa_min}, {self.kappa_max}] 1/m"
            )
        return arr.copy()
