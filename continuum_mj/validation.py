"""Reading and checking configuration values, with one clear line when one is wrong.

`parse_pairs` reads the ``key=value`` options of the command line (``--set``,
``--physics``, ``--sensing``); `check_field` checks a value against its rule.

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
