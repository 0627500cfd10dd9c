"""Domain randomisation: a different robot every episode, for robust policies.

What the exact kinematic model can be made to express of a real robot, each a range
drawn per episode (and per section where it says so)::

    randomize = {"actuator_lag": [0.0, 0.15],      # s, first-order lag of the bending
                 "rate_gain": [0.85, 1.15],        # per section: how fast it bends per unit command
                 "kappa_offset": [-1.0, 1.0],      # 1/m per section: a calibration offset
                 "backlash": [0.0, 4.0],           # 1/m per section: half-width of a hysteresis band
                 "length_error": [-0.03, 0.03],    # per section: relative error of the section length
                 "tip_noise": [0.0, 1.5],          # mm, the tip sensor's noise
                 "latency": [0, 2],                # control steps, the tip sensor's delay
                 "commanded_curvature": 0.5,       # probability that only the command is known
                 "weight": [15.0, 25.0],           # 1/m^3: the backbone's weight per length over EI
                 "payload": [0.0, 10.0]}           # 1/m^2: a tip load's weight over EI

Leave a key out to keep that effect off.  On the spatial robot ``rate_gain``,
``kappa_offset`` and ``backlash`` are drawn per curvature component (u_z and u_x of every
section), ``length_error`` per section.  The plant, per section and control step
(`continuum_mj.backends.plant.Plant`): the command the policy integrates (``kappa_cmd``)
drives a plant command integrating ``rate_gain`` times the rate; that plus the offset is
followed with the lag; the shape moves only when this (plus gravity's sag of the shape,
where ``weight`` or ``payload`` is set: `continuum_mj.backends.gravity`)
pushes it past the backlash band (the play operator: the quasi-static shape of Coulomb
friction in the tendons, the `friction` rung's effect); the tip is the exact kinematics of that shape with the
section lengths off by ``length_error``.  The sensor (`continuum_mj.envs.sensing.Sensor`)
shows the tip with this episode's noise and latency, and the command or the measured
curvature.  Reward and success are judged on the true tip.

Reproducible: every reset draws `uniforms_per_episode` numbers from the env's
``np_random`` (after the start, goal and noise-seed draws), whichever keys are set, so
a seeded env gives the same robots and a vectorised sub-env the same as a single env.
The two weight effects draw theirs last and only in a block that sets one of them: a block
without them draws what it drew before they existed (runs trained then reproduce).
In training it is the ``randomize:`` block of a hyperparameter preset (``fast_dr``),
applied to the training (and validation) env only: evaluation runs the nominal models.
"""

from __future__ import annotations

import dataclasses
from typing import Any, Mapping

import numpy as np

from continuum_mj.validation import check_block, check_field

# key: (lowest, lowest inclusive, highest, unit, drawn per: None (the robot), "curvature" (each
# curvature entry: one per section planar, two spatial) or "section")
_RANGES = {
    "actuator_lag": (0.0, True, 10.0, "s", None),
    "rate_gain": (0.0, False, 10.0, "", "curvature"),
    "kappa_offset": (-20.0, True, 20.0, "1/m", "curvature"),
    "backlash": (0.0, True, 20.0, "1/m", "curvature"),
    "length_error": (-0.5, False, 0.5, "", "section"),
    "tip_noise": (0.0, True, 1000.0, "mm", None),
    "latency": (0, True, 100, "control steps", None),
}
# Gravity's sag (`continuum_mj.backends.gravity`), per robot; drawn only by a block that sets one.
_LOADS = {
    "weight": (0.0, True, 1e4, "1/m^3", None),
    "payload": (0.0, True, 1e4, "1/m^2", None),
}
_NEUTRAL = {"actuator_lag": 0.0, "rate_gain": 1.0, "kappa_offset": 0.0, "backlash": 0.0, "length_error": 0.0,
            "tip_noise": 0.0, "latency": 0, "weight": 0.0, "payload": 0.0}
KEYS = (*_RANGES, "commanded_curvature", *_LOADS)


@dataclasses.dataclass(frozen=True)
class Randomization:
    """Ranges (lo, hi) per effect, None for off; ``commanded_curvature`` a probability."""

    actuator_lag: tuple[float, float] | None = None
    rate_gain: tuple[float, float] | None = None
    kappa_offset: tuple[float, float] | None = None
    backlash: tuple[float, float] | None = None
    length_error: tuple[float, float] | None = None
    tip_noise: tuple[float, float] | None = None
    latency: tuple[int, int] | None = None
    commanded_curvature: float = 0.0
    weight: tuple[float, float] | None = None
    payload: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        for name, (low, inclusive, high, unit, _) in {**_RANGES, **_LOADS}.items():
            value = getattr(self, name)
            if value is None:
                continue
            if isinstance(value, (str, bytes)) or np.ndim(value) != 1 or len(value) != 2:
                raise ValueError(f"randomize.{name} must be a range [low, high], got {value!r}")
            kind = "int" if name == "latency" else "float"
            low_value, high_value = (check_field("randomize", name, v, (kind, low, inclusive, high, unit))
                                     for v in value)
            if low_value > high_value:
                raise ValueError(f"randomize.{name}: low {low_value} is above high {high_value}")
            object.__setattr__(self, name, (low_value, high_value))
        object.__setattr__(self, "commanded_curvature", check_field(
            "randomize", "commanded_curvature", self.commanded_curvature, ("float", 0.0, True, 1.0, "probability")))

    @classmethod
    def from_fields(cls, fields: Mapping[str, Any] | "Randomization" | None) -> "Randomization | None":
        """From a ``randomize:`` block; None for no block (or an empty one)."""
        if fields is None or isinstance(fields, Randomization):
            return fields
        check_block("randomize", fields, KEYS, "of effect: [low, high]")
        return cls(**fields) if fields else None

    def to_dict(self) -> dict[str, Any]:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in dataclasses.asdict(self).items()
                if v is not None and not (k == "commanded_curvature" and v == 0.0)}

    # -- what it asks of the env ----------------------------------------------------------
    @property
    def max_tip_noise(self) -> float:
        return self.tip_noise[1] if self.tip_noise else 0.0

    @property
    def max_latency(self) -> int:
        return self.latency[1] if self.latency else 0

    @property
    def weighs(self) -> bool:
        """Whether its robots have weight (``weight`` or ``payload`` set): gravity's sag."""
        return self.weight is not None or self.payload is not None

    @property
    def senses(self) -> bool:
        """Whether it needs a sensor model (noise, latency or commanded curvatures)."""
        return self.max_tip_noise > 0 or self.max_latency > 0 or self.commanded_curvature > 0


def _widths(n_sections: int, n_curvatures: int | None) -> dict[str, int]:
    per = {None: 1, "section": n_sections, "curvature": n_sections if n_curvatures is None else n_curvatures}
    return {name: per[over] for name, (*_, over) in _RANGES.items()}


def uniforms_per_episode(n_sections: int, n_curvatures: int | None = None,
                         randomization: Randomization | None = None) -> int:
    """How many uniforms a reset draws for the randomisation ``randomization``: the same for every
    block, and `_LOADS`' more for one with weight (``n_curvatures``: the robot's curvature
    entries, N planar (the default), 2N spatial)."""
    loads = len(_LOADS) if randomization is not None and randomization.weighs else 0
    return sum(_widths(n_sections, n_curvatures).values()) + 1 + loads  # + 1: commanded or measured


def draw(randomization: Randomization, unit: np.ndarray, n_sections: int,
         n_curvatures: int | None = None) -> dict[str, np.ndarray]:
    """Per-robot parameters from uniforms ``unit`` of shape (B, uniforms_per_episode(N, n_curvatures,
    randomization)): each effect (B,), (B, n_curvatures) or (B, N) (see `_RANGES`); off effects at
    their neutral value."""
    unit = np.asarray(unit, dtype=np.float64)
    batch, column, out = unit.shape[0], 0, {}
    widths = _widths(n_sections, n_curvatures)
    for name, (*_, per_section) in _RANGES.items():
        width = widths[name]
        u = unit[:, column:column + width]
        column += width
        span = getattr(randomization, name)
        if span is None:
            value = np.full((batch, width), _NEUTRAL[name], dtype=np.int64 if name == "latency" else np.float64)
        elif name == "latency":  # every whole step in [low, high] equally likely
            value = np.minimum(span[0] + np.floor(u * (span[1] - span[0] + 1)), span[1]).astype(np.int64)
        else:
            value = span[0] + u * (span[1] - span[0])
        out[name] = value if per_section else value[:, 0]
    out["commanded_curvature"] = unit[:, column] < randomization.commanded_curvature
    for name in _LOADS:  # (their uniforms only in a block with weight: `uniforms_per_episode`)
        span = getattr(randomization, name)
        if randomization.weighs:
            column += 1
        out[name] = np.full(batch, _NEUTRAL[name]) if span is None else span[0] + unit[:, column] * (span[1] - span[0])
    return out
