"""The gap ladder: the rungs of MuJoCo physics, in order of realism.

A rung (`Rung`) is a named set of `MujocoConfig` fields (the physics) plus sensing
options (`continuum_mj.envs.sensing.SensingConfig` fields: what the policy is
shown).  The gap report, the robustness sweeps and every command that takes
``--rung`` iterate over these names; ``LADDER`` is their order, easiest first.
Everywhere the API takes ``rung=`` it takes a name, a `Rung` (your own, built the
same way) or None (``default``); `as_rung` turns any of them into the one object
the env, its backend and its sensor share.
Each rung adds realism to the one before, so a policy should do no better on a
rung than on the rung before it (within noise).  The numbers and their sources
are in ``assets/README.md``.
"""

from __future__ import annotations

import dataclasses
import warnings
from typing import Any, Mapping


@dataclasses.dataclass(frozen=True)
class Rung:
    """One rung: ``physics`` (MujocoConfig fields, ``material=`` allowed) and ``sensing``
    (SensingConfig fields), with its ``name`` (what reports and result files call it) and a
    one-line ``doc``.  ``Rung("stiff", "default, twice as stiff", {"bending_stiffness": 0.02})``
    is a custom rung: pass it as ``rung=`` to any env, evaluation or report."""

    name: str
    doc: str
    physics: Mapping[str, Any]
    sensing: Mapping[str, Any] = dataclasses.field(default_factory=dict)


_GRAVITY = dict(gravity="vertical", settle_time=1.0)
# Open loop: the section input is the moment EI * kappa_cmd that holds the command in the
# unloaded robot; no shape feedback (and so no controller damping either).
_OPEN_LOOP = dict(_GRAVITY, feedback_gain=0.0, feedback_damping=0.0)
# Tendon-disk friction on each section's bending, and a first-order actuator lag.
_FRICTION = dict(_OPEN_LOOP, tendon_friction=0.06, actuator_lag=0.1)

LADDER: tuple[Rung, ...] = (
    Rung("ideal", "per-hinge position servos, no gravity: analytic static shape, stiff tracking",
         dict(actuation="joint")),
    Rung("default", "elastic backbone, one tendon actuator per section (per bending axis on the spatial robot) "
         "tracking the measured section curvature (K_p = 100 EI), no gravity", {}),
    Rung("gravity", "default, with gravity -9.81 m/s^2 along y (the planar robot's plane is vertical)", _GRAVITY),
    Rung("payload", "gravity, plus a 10 g tip mass", dict(_GRAVITY, tip_mass=0.010)),
    Rung("open_loop", "gravity, open-loop actuation: the moment that holds the command unloaded, "
         "no shape feedback", _OPEN_LOOP),
    Rung("friction", "open_loop, plus tendon friction (60 mN m per section: a hysteresis band of 6 1/m) "
         "and a 0.1 s actuator lag",
         _FRICTION),
    Rung("realistic", "friction (30 mN m, the same 6 1/m band) on a NiTi tendon-driven robot (Rao et al.) "
         "with a 5 g payload; tip sensed with 1 mm noise, 1 step (0.1 s) late; curvatures known only as commanded",
         dict(_FRICTION, material="niti_tdcr", tip_mass=0.005, tendon_friction=0.03),
         dict(tip_noise=1.0, latency=1, curvature="commanded")),
)

RUNGS: dict[str, Rung] = {rung.name: rung for rung in LADDER}

# The `realistic` rung's effects as ranges of the kinematic plant (`continuum_mj.backends.randomization`),
# each pinned to the rung's value: its 0.1 s lag, its 6 1/m friction band (half-width 3, measured
# 6.5-6.7 1/m on MuJoCo: assets/README.md), its sensing.  `scripts/plant_surrogate.py` checks
# how well this stands in for MuJoCo.
REALISTIC_PLANT = {"actuator_lag": [0.1, 0.1], "backlash": [3.0, 3.0], "tip_noise": [1.0, 1.0], "latency": [1, 1],
                   "commanded_curvature": 1.0}
NAMES: tuple[str, ...] = tuple(RUNGS)

# The ladder of a robot built from its description (`continuum_mj.robots`: a tendon robot, driven
# by tendon displacements).  Its physics is the description: ``calibrated`` picks the robot's
# calibrated description (fitted to its motion capture by ``continuum-mj calibrate``) or its
# nominal one, any other key changes a description key (``--physics max_tension=30``); the chain
# rungs' effects (the section actuators' feedback, their friction and lag) are not this robot's,
# its own are in the description (play, slack, stiffness).  Its sensing is the ladder's.
_REAL_SENSING = dict(tip_noise=1.0, latency=1, curvature="commanded")
TENDON_LADDER: tuple[Rung, ...] = (
    Rung("nominal", "the robot's description as built (its nominal stiffness and geometry, no slack, no play), "
         "its servos given the constant-curvature tendon map's displacements", {"calibrated": False}),
    Rung("calibrated", "the description calibrated on the robot's motion capture (stiffness per segment, slack "
         "and play per tendon, tendon geometry, disks)", {"calibrated": True}),
    Rung("sensed", "calibrated, sensed as the hardware is: tip from motion capture with 1 mm noise, 1 step "
         "(0.1 s) late; curvatures known only as commanded (no shape sensing)", {"calibrated": True}, _REAL_SENSING),
)
TENDON_NAMES: tuple[str, ...] = tuple(r.name for r in TENDON_LADDER)
DOCS: dict[str, str] = {r.name: r.doc for r in LADDER + TENDON_LADDER}




def rung(name: str, ladder: tuple[Rung, ...] = LADDER) -> Rung:
    """The rung of that name in ``ladder``; an unknown name is one ValueError line listing its rungs."""
    for candidate in ladder:
        if candidate.name == name:
            return candidate
    which = "" if ladder is LADDER else " of a tendon robot"
    raise ValueError(f"unknown rung {name!r}{which}; choose one of {[r.name for r in ladder]}")


def as_rung(value: Rung | str | Mapping[str, Any] | None, ladder: tuple[Rung, ...] = LADDER,
            default: str = "default") -> Rung:
    """A `Rung` from what ``rung=`` takes: None (``default``), a name of ``ladder``'s, a `Rung`, or
    physics fields (a mapping, or a config with ``to_dict()``: a rung named ``custom`` with no sensing)."""
    if value is None:
        return rung(default, ladder)
    if isinstance(value, Rung):
        return value
    if isinstance(value, str):
        return rung(value, ladder)
    if hasattr(value, "to_dict"):
        value = value.to_dict()
    if isinstance(value, Mapping):
        return Rung("custom", "custom physics", dict(value))
    names = [r.name for r in ladder]
    raise ValueError(f"rung must be a rung's name {names}, a Rung or None, got {type(value).__name__} {value!r}")


def rung_argument(rung: Any = None, preset: Any = None, *, stacklevel: int = 3) -> Any:
    """``rung=`` of an API that took ``preset=`` until this version: the old keyword still works, with a
    one-line DeprecationWarning, for one version; giving both is refused."""
    if preset is None:
        return rung
    if rung is not None:
        raise ValueError("preset= is the old name of rung=: give rung= only")
    warnings.warn("preset= is now rung= (the physics rung; preset means hyperparameters only); "
                  "preset= goes in the next version", DeprecationWarning, stacklevel=stacklevel)
    return preset


def in_ladder_order(names) -> list[str]:
    """``names`` (each a rung of the chain's ladder or of the tendon robot's) sorted easiest first,
    duplicates removed.  The two ladders' names differ, so one order serves both."""
    names = list(dict.fromkeys(names))
    order = [r.name for r in LADDER + TENDON_LADDER]
    for name in names:
        if name not in order:
            raise ValueError(f"unknown rung {name!r}; choose one of {list(NAMES)} (a tendon robot's: {list(TENDON_NAMES)})")
    return sorted(names, key=order.index)
