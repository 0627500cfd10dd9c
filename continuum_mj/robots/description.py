"""A robot description: what a lab knows about a tendon-driven robot's build, in a YAML file (SI
units), from which the MuJoCo model is built (`continuum_mj.robots.tendons`).

    from continuum_mj.robots.description import load_robot
    robot = load_robot("ftdcr_v4")            # a shipped description, or a path to a .yaml file

Keys (every other tool that writes a description writes these):

| key | unit | what |
| --- | --- | --- |
| ``segment_lengths`` | m | the segments' backbone lengths, base first (a list) |
| ``links_per_segment`` | | MuJoCo links per segment (a list, one per segment, all equal in this version) |
| ``backbone_radius`` | m | the backbone rod's outer radius (solid round rod) |
| ``youngs_modulus`` | Pa | the backbone's Young's modulus |
| ``backbone_density`` | kg/m^3 | the backbone's density |
| ``disk_radius`` | m | the spacer disks' radius |
| ``tendons_per_segment`` | | tendons ending at each segment's last disk, evenly spaced around the backbone |
| ``tendon_offset`` | m | each tendon's distance from the backbone |

Optional keys and their defaults (`DEFAULTS`): ``name`` (the file's stem), ``disks_per_segment``
(spacer disks per segment, evenly spaced, the last at the segment's end; a divisor of
``links_per_segment``; default one at every link boundary), ``disk_mass`` (kg per
disk, 0: the disks' mass is unknown), ``first_tendon_angle`` (rad, where segment 0's first tendon
sits around the backbone; 0), ``segment_twist`` (rad, how far each segment's tendons are turned
from the previous segment's; default 2 pi / (segments x tendons_per_segment), which spreads all
tendons evenly around the disks), ``servo_stiffness`` (N/m, the
tendon and servo in series, pulling the tendon to its commanded length; 2e4), ``max_tension``
(N, the most a servo pulls; 100: a hobby servo's 1 to 2 N m on a 10 to 20 mm pulley), ``marker_offset`` (m, a tip marker this far beyond the tip along
the tip's axis; 0), ``tendon_travel`` (m, the most a servo pulls a tendon or lets it out: the
servos' range, which bounds the curvatures a controller may command, `continuum_mj.robots.tendon_map`;
0.01), ``tendon_speed`` (m/s, the fastest a servo moves its tendon; default the travel in 10 s),
``calibrated`` (the robot's description calibrated on its motion capture, a shipped name or a
path relative to this file: the ``calibrated`` rung of the robot's ladder; default none), ``gravity`` (false: the robot in no gravity; true: -9.81 m/s^2 along the
straight robot's axis, the robot hanging down; or a vector in the robot frame).

What a calibration measures (`continuum_mj.calibration`; each optional, its default the ideal
robot): ``segment_stiffness`` (N m^2, each segment's bending stiffness EI, a list; default the
backbone's EI for every segment), ``tendon_slack`` (m, per tendon, a list: how far its servo
travels before the tendon pulls, negative for a pretensioned tendon; 0), ``tendon_play`` (m, per
tendon, a list: half the width of the play between its servo and the tendon: a tendon follows its
servo only once the servo has moved this far past it, so loading and unloading part, as the
tendons' friction through the disks makes them part on the hardware; 0), ``servos`` (the hardware's name of each tendon's servo, in tendon order, a list; default
none), ``base_rotation`` (rad, a rotation vector) and ``base_position`` (m): where the robot frame
sits in the motion-capture frame (default: the same frame).

The robot frame is the model's: the straight robot along +y from the base at the origin; a tendon
at angle a around the backbone passes each disk at (r cos a, 0, r sin a) in the disk's frame (r =
``tendon_offset``), so pulling it bends its segment toward that side.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any, Mapping

import yaml

from continuum_mj.assets_io import assets_dir
from continuum_mj.backends.materials import round_rod
from continuum_mj.validation import check_field, given

ROBOTS_DIR = assets_dir() / "robots"

REQUIRED = ("segment_lengths", "links_per_segment", "backbone_radius", "youngs_modulus", "backbone_density",
            "disk_radius", "tendons_per_segment", "tendon_offset")
DEFAULTS: dict[str, Any] = {"name": None, "disks_per_segment": None, "disk_mass": 0.0, "first_tendon_angle": 0.0, "segment_twist": None,
                            "servo_stiffness": 2.0e4, "max_tension": 100.0, "marker_offset": 0.0, "tendon_travel": 0.01,
                            "tendon_speed": None, "calibrated": None, "gravity": False,
                            "segment_stiffness": None, "tendon_slack": None, "tendon_play": None, "servos": None,
                            "base_rotation": (0.0, 0.0, 0.0), "base_position": (0.0, 0.0, 0.0)}
_RULES = {
    "backbone_radius": ("float", 0.0, False, 0.05, "m"),
    "youngs_modulus": ("float", 0.0, False, None, "Pa"),
    "backbone_density": ("float", 0.0, False, None, "kg/m^3"),
    "disk_radius": ("float", 0.0, False, 0.1, "m"),
    "tendons_per_segment": ("int", 1, True, 12, ""),
    "disks_per_segment": ("int", 1, True, 50, ""),
    "tendon_offset": ("float", 0.0, False, 0.1, "m"),
    "disk_mass": ("float", 0.0, True, 1.0, "kg"),
    "first_tendon_angle": ("float", -2 * math.pi, True, 2 * math.pi, "rad"),
    "segment_twist": ("float", -2 * math.pi, True, 2 * math.pi, "rad"),
    "servo_stiffness": ("float", 0.0, False, None, "N/m"),
    "max_tension": ("float", 0.0, False, None, "N"),
    "marker_offset": ("float", 0.0, True, 0.5, "m"),
    "tendon_travel": ("float", 0.0, False, 0.5, "m"),
    "tendon_speed": ("float", 0.0, False, 10.0, "m/s"),
}
# The list-valued keys: (each entry's rule, how many entries the robot needs).
_LISTS = {
    "segment_stiffness": (("float", 0.0, False, None, "N m^2"), "segments"),
    "tendon_slack": (("float", -0.05, True, 0.05, "m"), "tendons"),
    "tendon_play": (("float", 0.0, True, 0.05, "m"), "tendons"),
    "base_rotation": (("float", -2 * math.pi, True, 2 * math.pi, "rad"), 3),
    "base_position": (("float", -10.0, True, 10.0, "m"), 3),
}


@dataclasses.dataclass(frozen=True)
class RobotDescription:
    """A tendon-driven robot's build (module docstring: every key, its unit and default)."""

    name: str
    segment_lengths: tuple[float, ...]
    links_per_segment: tuple[int, ...]
    backbone_radius: float
    youngs_modulus: float
    backbone_density: float
    disk_radius: float
    tendons_per_segment: int
    tendon_offset: float
    disks_per_segment: int | None = None
    disk_mass: float = 0.0
    first_tendon_angle: float = 0.0
    segment_twist: float | None = None
    servo_stiffness: float = 2.0e4
    max_tension: float = 100.0
    marker_offset: float = 0.0
    tendon_travel: float = 0.01
    tendon_speed: float | None = None
    calibrated: str | None = None
    gravity: bool | tuple[float, float, float] = False
    segment_stiffness: tuple[float, ...] | None = None
    tendon_slack: tuple[float, ...] | None = None
    tendon_play: tuple[float, ...] | None = None
    servos: tuple[str, ...] | None = None
    base_rotation: tuple[float, float, float] = (0.0, 0.0, 0.0)
    base_position: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def segments(self) -> int:
        return len(self.segment_lengths)

    @property
    def tendons(self) -> int:
        return self.segments * self.tendons_per_segment

    @property
    def disks(self) -> int:
        """Spacer disks per segment: ``disks_per_segment``, or one at every link boundary."""
        return self.disks_per_segment or self.links_per_segment[0]

    @property
    def backbone(self) -> dict[str, float]:
        """The backbone's `MujocoConfig` fields (EI, line density, radius: `round_rod`)."""
        return round_rod(self.backbone_radius, self.youngs_modulus, self.backbone_density)

    @property
    def bending_stiffness(self) -> float:
        """EI (N m^2) of the solid round backbone."""
        return self.backbone["bending_stiffness"]

    @property
    def stiffnesses(self) -> tuple[float, ...]:
        """Each segment's EI (N m^2): ``segment_stiffness``, or the backbone's for every segment."""
        return self.segment_stiffness or (self.bending_stiffness,) * self.segments

    @property
    def slacks(self) -> tuple[float, ...]:
        """Each tendon's slack (m): ``tendon_slack``, or 0 for every tendon."""
        return self.tendon_slack or (0.0,) * self.tendons

    @property
    def plays(self) -> tuple[float, ...]:
        """Each tendon's play (m, half width): ``tendon_play``, or 0 for every tendon."""
        return self.tendon_play or (0.0,) * self.tendons

    @property
    def servo_speed(self) -> float:
        """The fastest a servo moves its tendon (m/s): ``tendon_speed``, or the travel in 10 s."""
        return self.tendon_speed or self.tendon_travel / 10.0

    @property
    def twist(self) -> float:
        """The turn (rad) of each segment's tendons from the previous segment's."""
        if self.segment_twist is not None:
            return self.segment_twist
        return 2 * math.pi / (self.segments * self.tendons_per_segment)

    def tendon_angles(self) -> list[tuple[int, float]]:
        """(segment, angle around the backbone) of every tendon, in order: segment 0's first."""
        step = 2 * math.pi / self.tendons_per_segment
        return [(k, self.first_tendon_angle + k * self.twist + j * step)
                for k in range(self.segments) for j in range(self.tendons_per_segment)]

    def gravity_vector(self) -> tuple[float, float, float]:
        """Gravity in the robot frame (m/s^2)."""
        if self.gravity is False:
            return (0.0, 0.0, 0.0)
        if self.gravity is True:
            return (0.0, -9.81, 0.0)
        return tuple(float(g) for g in self.gravity)

    def to_dict(self) -> dict[str, Any]:
        data = dataclasses.asdict(self)
        data["segment_lengths"] = list(self.segment_lengths)
        data["links_per_segment"] = list(self.links_per_segment)
        for key, value in data.items():
            if isinstance(value, tuple):
                data[key] = [float(v) if isinstance(v, (int, float)) else v for v in value]
        return data

    def replace(self, **changes: Any) -> "RobotDescription":
        return from_dict({**self.to_dict(), **changes}, self.name)

    def to_yaml(self) -> str:
        return yaml.safe_dump(self.to_dict(), sort_keys=False)


def from_dict(data: Mapping[str, Any], name: str = "robot") -> RobotDescription:
    """A description from its keys, each checked: a missing, unknown or bad key is one ValueError
    line naming it, what it takes and the value given."""
    if not isinstance(data, Mapping):
        raise ValueError(f"robot description {name}: must be a mapping of keys, got {given(data)}")
    data = dict(data)
    missing = [key for key in REQUIRED if key not in data]
    if missing:
        raise ValueError(f"robot description {name}: missing key(s) {missing}")
    unknown = sorted(set(data) - set(REQUIRED) - set(DEFAULTS))
    if unknown:
        raise ValueError(f"robot description {name}: unknown key(s) {unknown}; known: {sorted([*REQUIRED, *DEFAULTS])}")
    owner = f"robot description {name}"
    fields = {**DEFAULTS, **data}
    fields["name"] = str(fields["name"] or name)
    lengths = _list_of(owner, "segment_lengths", fields["segment_lengths"], ("float", 0.0, False, 2.0, "m"))
    links = _list_of(owner, "links_per_segment", fields["links_per_segment"], ("int", 1, True, 50, ""))
    if len(links) != len(lengths):
        raise ValueError(f"{owner}: links_per_segment has {len(links)} entries for {len(lengths)} segment_lengths")
    if len(set(links)) > 1:
        raise ValueError(f"{owner}: links_per_segment must be the same for every segment in this version, got {links}")
    fields["segment_lengths"], fields["links_per_segment"] = tuple(lengths), tuple(links)
    for key, rule in _RULES.items():
        if fields[key] is not None:
            fields[key] = check_field(owner, key, _number(fields[key]), rule)
    if fields["disks_per_segment"] is not None and links[0] % fields["disks_per_segment"]:
        raise ValueError(f"{owner}: disks_per_segment {fields['disks_per_segment']} must divide links_per_segment "
                         f"{links[0]} (a disk sits on a link boundary)")
    if fields["tendon_offset"] >= fields["disk_radius"] + 1e-12:
        raise ValueError(f"{owner}: tendon_offset {fields['tendon_offset']:g} m must lie within disk_radius "
                         f"{fields['disk_radius']:g} m (the tendons run through the disks)")
    gravity = fields["gravity"]
    if not isinstance(gravity, bool):
        vector = _list_of(owner, "gravity", gravity, ("float", -100.0, True, 100.0, "m/s^2"))
        if len(vector) != 3:
            raise ValueError(f"{owner}: gravity must be true, false or a vector of 3 numbers, got {given(gravity)}")
        fields["gravity"] = tuple(vector)
    counts = {"segments": len(lengths), "tendons": len(lengths) * fields["tendons_per_segment"]}
    for key, (rule, count) in _LISTS.items():
        if fields[key] is None:
            continue
        values = _list_of(owner, key, fields[key], rule)
        needed = counts.get(count, count)
        if len(values) != needed:
            raise ValueError(f"{owner}: {key} needs {needed} entries ({count if isinstance(count, str) else 'x, y, z'}), "
                             f"got {len(values)}")
        fields[key] = tuple(float(v) for v in values)
    if fields["calibrated"] is not None and (not isinstance(fields["calibrated"], str) or not fields["calibrated"]):
        raise ValueError(f"{owner}: calibrated must be a robot description's name or path, got {given(fields['calibrated'])}")
    if fields["servos"] is not None:
        servos = fields["servos"]
        if (not isinstance(servos, (list, tuple)) or len(servos) != counts["tendons"]
                or not all(isinstance(name, str) and name for name in servos) or len(set(servos)) != len(servos)):
            raise ValueError(f"{owner}: servos must be {counts['tendons']} different names (one per tendon), "
                             f"got {given(servos)}")
        fields["servos"] = tuple(servos)
    return RobotDescription(**fields)


def _list_of(owner: str, key: str, value: Any, rule: tuple) -> list:
    if not isinstance(value, (list, tuple)) or not value:
        raise ValueError(f"{owner}: {key} must be a non-empty list, got {given(value)}")
    return [check_field(owner, f"{key}[{i}]", _number(v), rule) for i, v in enumerate(value)]


def _number(value: Any) -> Any:
    """YAML 1.1 reads ``5.0e10`` (no sign in the exponent) as a string: take it as the number it is."""
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return value
    return value


def shipped_robots() -> list[str]:
    return sorted(path.stem for path in ROBOTS_DIR.glob("*.yaml"))


def load_robot(robot: str | Path | RobotDescription) -> RobotDescription:
    """A description: a shipped one by name (`shipped_robots`), a path to a YAML file, or one
    already loaded; an unknown name, a missing file or bad YAML is one line naming it."""
    if isinstance(robot, RobotDescription):
        return robot
    if not isinstance(robot, (str, Path)):
        raise ValueError(f"robot must be a shipped robot's name {shipped_robots()}, a .yaml path or a "
                         f"RobotDescription, got {given(robot)}")
    path = Path(robot)
    if path.suffix not in (".yaml", ".yml"):
        if str(robot) not in shipped_robots():
            raise ValueError(f"unknown robot {str(robot)!r}; shipped: {shipped_robots()} (or give a .yaml path)")
        path = ROBOTS_DIR / f"{robot}.yaml"
    if not path.is_file():
        raise FileNotFoundError(f"no robot description at {path}")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as error:
        first = str(error).strip().splitlines()[0]
        raise ValueError(f"robot description {path}: not valid YAML ({first})") from None
    description = from_dict(data, path.stem)
    calibrated = description.calibrated
    if calibrated and Path(calibrated).suffix in (".yaml", ".yml") and not Path(calibrated).is_absolute():
        description = dataclasses.replace(description, calibrated=str(path.parent / calibrated))
    return description


def calibration_of(description: RobotDescription) -> RobotDescription | None:
    """The robot's calibrated description (its ``calibrated`` key), or None when it names none."""
    if description.calibrated is None:
        return None
    try:
        return load_robot(description.calibrated)
    except (ValueError, FileNotFoundError) as error:
        raise ValueError(f"robot description {description.name}: its calibrated description: {error}") from None
