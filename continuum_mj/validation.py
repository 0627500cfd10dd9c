"""Reading and checking configuration values, with one clear line when one is wrong.

`parse_pairs` reads the ``key=value`` options of the command line (``--set``,
``--physics``, ``--sensing``); `check_field` checks a value against its rule;
`check_kind` checks an argument's type, naming the argument, what it takes and what was
given; `check_tolerance` and `unit_warnings` catch the plausible unit mistakes (a tolerance
in cm, a horizon too short to move, a payload heavier than the robot).

A rule is ``(kind, low, low_inclusive, high, unit)`` with kind ``"int"`` or
``"float"`` (``high`` may be None), or ``(choices,)``, a tuple of allowed
strings.  `MujocoConfig`, `SensingConfig` and the training hyperparameters
each keep one table of rules and check every field through `check_field`.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Mapping

import numpy as np


def parse_value(text: str):
    """A command-line value: an integer, a number, or else the string itself."""
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def parse_pairs(pairs: list[str] | None, option: str, parse: Callable[[str], Any] = parse_value) -> dict:
    """``key=value`` strings of a repeatable option into a dict, each value through ``parse``."""
    out = {}
    for pair in pairs or []:
        key, sep, value = pair.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"{option} takes key=value, got {pair!r}")
        out[key.strip()] = parse(value.strip())
    return out


def check_block(owner: str, fields: Any, known, like: str) -> None:
    """An option given as a mapping (``owner``'s block) whose keys are all ``known``; otherwise a
    one-line ValueError (``like`` shows the form, e.g. "like {rounds: 4}")."""
    if not isinstance(fields, Mapping):
        raise ValueError(f"{owner} must be a mapping {like}, got {fields!r}")
    unknown = sorted(set(fields) - set(known))
    if unknown:
        raise ValueError(f"unknown {owner} key(s) {unknown}; known: {list(known)}")


def check_field(owner: str, name: str, value: Any, rule: tuple) -> Any:
    """``value`` checked against ``rule`` (see the module docstring), or a one-line ValueError naming the field."""
    if len(rule) == 1:
        if not isinstance(value, str) or value not in rule[0]:
            raise ValueError(f"{owner}.{name} must be one of {list(rule[0])}, got {value!r}")
        return value
    kind, low, low_inclusive, high, unit = rule
    unit = f" ({unit})" if unit else ""
    bound = f"{'>=' if low_inclusive else '>'} {low:g}" + (f" and <= {high:g}" if high is not None else "")
    wanted = "an integer" if kind == "int" else "a number"
    integral = isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))
    number = integral or (isinstance(value, (float, np.floating)) and kind == "float")
    if not number or (kind == "float" and not math.isfinite(value)):
        raise ValueError(f"{owner}.{name} must be {wanted} {bound}{unit}, got {value!r}")
    if (value < low or (value == low and not low_inclusive)) or (high is not None and value > high):
        raise ValueError(f"{owner}.{name} must be {wanted} {bound}{unit}, got {value!r}")
    return int(value) if kind == "int" else float(value)


def given(value: Any) -> str:
    """A value as an error message shows it: its repr and its type."""
    text = repr(value)
    return f"{text if len(text) <= 60 else text[:57] + '...'} ({type(value).__name__})"


def check_kind(name: str, value: Any, kinds: type | tuple[type, ...], wanted: str) -> Any:
    """``value`` if it is one of ``kinds``, else a one-line ValueError: "``name`` must be
    ``wanted``, got VALUE (TYPE)".  Booleans are not numbers here."""
    kinds = kinds if isinstance(kinds, tuple) else (kinds,)
    if not isinstance(value, kinds) or (isinstance(value, (bool, np.bool_)) and bool not in kinds):
        raise ValueError(f"{name} must be {wanted}, got {given(value)}")
    return value


def is_number(value: Any) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))


def check_tolerance(tolerance: Any, robot) -> float:
    """The success tolerance in metres: a finite number > 0 and below the robot's length (one
    longer than the robot is a tolerance given in cm, or a task with nothing to do)."""
    length = robot.total_length
    if not is_number(tolerance) or not math.isfinite(tolerance) or tolerance <= 0:
        raise ValueError(f"tolerance must be a positive number of metres (1 cm is 0.01), got {given(tolerance)}")
    if tolerance >= length:
        raise ValueError(f"tolerance {tolerance:g} m is not below the robot's length {length:g} m: the tolerance "
                         f"is in metres (1 cm is 0.01)")
    return float(tolerance)


# A tolerance above this share of the robot's length, or a horizon in which no curvature can
# cross this share of its range, is most likely a unit mistake: warned about, not refused.
LARGE_TOLERANCE_SHARE = 0.1
SHORT_HORIZON_SHARE = 0.1


SMALL_TIP_NOISE = 0.01  # mm: below a hundredth of a millimetre, tip noise given in metres


def unit_warnings(robot=None, *, tolerance: float | None = None, horizon: int | None = None,
                  robot_mass: float | None = None, tip_mass: float | None = None,
                  tip_noise: float | None = None) -> list[str]:
    """One line for each value that is allowed but most likely a unit mistake (``robot``: the
    `RobotSpec` the tolerance and horizon are for)."""
    lines = []
    if tip_noise is not None and 0 < tip_noise < SMALL_TIP_NOISE:
        lines.append(f"tip_noise {tip_noise:g} mm is {1000 * tip_noise:.2g} micrometres (tip_noise is in mm: "
                     "1 mm is 1)")
    if robot is None:
        return lines
    length = robot.total_length
    if tolerance is not None and tolerance > LARGE_TOLERANCE_SHARE * length:
        lines.append(f"tolerance {tolerance:g} m is {100 * tolerance / length:.0f} % of the robot's length "
                     f"{length:g} m (the tolerance is in metres: 1 cm is 0.01)")
    if horizon is not None:
        span = robot.kappa_max - robot.kappa_min
        steps = math.ceil(SHORT_HORIZON_SHARE * span / (robot.kappa_rate_max * robot.dt))
        if horizon < steps:
            lines.append(f"horizon {horizon} control steps ({horizon * robot.dt:g} s) lets a curvature move "
                         f"{horizon * robot.dt * robot.kappa_rate_max:g} 1/m of its {span:g} 1/m range; "
                         f"{steps} steps move it {100 * SHORT_HORIZON_SHARE:.0f} % (the horizon is in control steps "
                         f"of {robot.dt:g} s)")
    if tip_mass and robot_mass is not None and tip_mass > robot_mass:
        lines.append(f"tip_mass {tip_mass:g} kg is {tip_mass / robot_mass:.0f} times the robot's own mass "
                     f"{robot_mass:.3g} kg (tip_mass is in kg: 10 g is 0.01)")
    return lines
