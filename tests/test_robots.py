"""Robots from their hardware: the description file (every key checked, every mistake one line)
and the MuJoCo model it builds, with pull-only tendons driven by displacements, against the
closed form of a pulled tendon."""

import math

import numpy as np
import pytest

from continuum_mj.backends.mujoco_model import link_name
from continuum_mj.robots.description import from_dict, load_robot, shipped_robots
from continuum_mj.robots.tendons import TendonRobot

# A robot made up for the test, in the same keys: two segments of four tendons each.
MADE_UP = {"name": "made_up", "segment_lengths": [0.08, 0.05], "links_per_segment": [6, 6],
           "backbone_radius": 0.0006, "youngs_modulus": 6.0e10, "backbone_density": 6450.0, "disk_radius": 0.006,
           "tendons_per_segment": 4, "tendon_offset": 0.005}


def test_the_shipped_v4_description_is_its_publishers_build():
    assert "ftdcr_v4" in shipped_robots()
    robot = load_robot("ftdcr_v4")
    assert robot.segments == 3 and robot.tendons == 9 and sum(robot.segment_lengths) == pytest.approx(0.1865)
    assert robot.bending_stiffness == pytest.approx(5e10 * math.pi * 0.0005 ** 4 / 4)
    angles = [a for _, a in robot.tendon_angles()]
    assert np.allclose(np.diff(angles[:3]), 2 * math.pi / 3)  # 120 degrees apart in a segment
    assert len({round(a % (2 * math.pi), 6) for a in angles}) == 9  # no two tendons share a place
    assert load_robot(robot.replace()) == robot  # its own YAML (to_yaml) loads back the same
    again = from_dict(__import__("yaml").safe_load(robot.to_yaml()), "ftdcr_v4")
    assert again == robot


@pytest.mark.parametrize("change, message", [
    ({"youngs_modulus": None}, "missing key(s) ['youngs_modulus']"),
    ({"colour": "red"}, "unknown key(s) ['colour']"),
    ({"backbone_radius": -0.001}, "backbone_radius must be a number > 0"),
    ({"tendon_offset": 0.01}, "must lie within disk_radius"),
    ({"links_per_segment": [6]}, "links_per_segment has 1 entries for 2 segment_lengths"),
    ({"links_per_segment": [6, 8]}, "the same for every segment in this version"),
    ({"segment_lengths": 0.1}, "segment_lengths must be a non-empty list"),
    ({"tendons_per_segment": 2.5}, "tendons_per_segment must be an integer"),
    ({"gravity": [0, 1]}, "gravity must be true, false or a vector of 3 numbers"),
    ({"disks_per_segment": 4}, "disks_per_segment 4 must divide links_per_segment 6"),
    ({"tendon_slack": [0.0]}, "tendon_slack needs 8 entries (tendons), got 1"),
    ({"segment_stiffness": [0.001, -0.001]}, "segment_stiffness[1] must be a number > 0"),
    ({"servos": ["a"] * 8}, "servos must be 8 different names"),
])
def test_a_bad_description_is_one_line_naming_the_key(change, message):
    data = {**MADE_UP, **change}
    data = {key: value for key, value in data.items() if value is not None}
    with pytest.raises(ValueError) as caught:
        from_dict(data, "made_up")
    assert message in str(caught.value) and "\n" not in str(caught.value)


def test_unknown_names_missing_files_and_bad_yaml_are_one_line(tmp_path):
    with pytest.raises(ValueError, match=r"unknown robot 'ftdcr_v9'; shipped: \['ftdcr_v4'"):
        load_robot("ftdcr_v9")
    with pytest.raises(FileNotFoundError, match="no robot description at"):
        load_robot(tmp_path / "nothing.yaml")
    (tmp_path / "bad.yaml").write_text("segment_lengths: [0.1\n")
    with pytest.raises(ValueError, match="not valid YAML"):
        load_robot(tmp_path / "bad.yaml")
    with pytest.raises(ValueError, match="robot must be a shipped robot's name"):
        load_robot(5)
    (tmp_path / "exp.yaml").write_text("\n".join(f"{k}: {v}" for k, v in {**MADE_UP, "youngs_modulus": "6.0e10"}.items()))
    assert load_robot(tmp_path / "exp.yaml").youngs_modulus == 6.0e10  # YAML 1.1 reads 6.0e10 as text


def _bending(robot: TendonRobot, segment: int) -> float:
    """The angle (rad) between the base's axis and the tangent after ``segment``'s last disk."""
    body = link_name(segment + 1, 0) if segment + 1 < robot.description.segments else "tip"
    rotation = robot.data.xmat[robot.model.body(body).id].reshape(3, 3)
    return float(np.arccos(np.clip(rotation[1, 1], -1.0, 1.0)))


@pytest.mark.parametrize("pulled", [0.0003, 0.0008])
def test_one_pulled_tendon_bends_its_segment_as_the_closed_form_says(pulled):
    """The others slack: tension T = kp (d - r theta) and the moment T r = EI theta / l give the
    segment's bending theta = kp d r / (EI / l + kp r^2), toward the tendon's side."""
    robot = TendonRobot("ftdcr_v4")
    d = robot.description
    command = np.full(robot.tendons, -0.01)  # slack (the recordings' released tendons sit near -10 mm)
    command[0] = pulled
    tip = robot.pose(command, settled=1e-7, most=20000)  # static to the closed form's precision
    kp, r, ei, length = d.servo_stiffness, d.tendon_offset, d.bending_stiffness, d.segment_lengths[0]
    expected = kp * pulled * r / (ei / length + kp * r * r)
    assert _bending(robot, 0) == pytest.approx(expected, rel=0.01)
    assert _bending(robot, 2) == pytest.approx(_bending(robot, 0), rel=0.002)  # the segments after it stay straight
    _, angle = d.tendon_angles()[0]
    side = np.array([math.cos(angle), math.sin(angle)])
    assert np.dot(tip[[0, 2]], side) > 0.9 * np.linalg.norm(tip[[0, 2]])  # bent toward the tendon
    assert robot.tensions()[0] > 0 and np.all(robot.tensions()[1:] == 0)


def test_tendons_only_pull():
    robot = TendonRobot("ftdcr_v4")
    straight = robot.marker().copy()
    tip = robot.pose(np.full(robot.tendons, -0.003))  # every tendon given slack: nothing pushes
    np.testing.assert_allclose(tip, straight, atol=1e-9)
    assert np.all(robot.tensions() == 0)
    assert straight[1] == pytest.approx(0.1865 + 0.008)  # the marker 8 mm beyond the tip
    with pytest.raises(ValueError, match="displacements must be 9 finite numbers"):
        robot.pose(np.zeros(3))


def test_a_robot_made_up_for_the_test_builds_and_bends_where_its_tendons_run():
    robot = TendonRobot(from_dict(MADE_UP, "made_up"))
    assert robot.tendons == 8 and len(robot.rest_lengths) == 8
    assert robot.rest_lengths[4] > robot.rest_lengths[0]  # segment 1's tendons run through segment 0
    command = np.full(8, -0.01)
    command[4] = 0.0005  # a tendon of the distal segment: it bends both, as it passes through both
    robot.pose(command)
    assert _bending(robot, 0) > 0.01 and _bending(robot, 1) > _bending(robot, 0)


@pytest.mark.parametrize("disks", [10, 5, 2])
def test_a_tendons_length_on_a_bent_segment_is_its_chords(disks):
    """Segment 0 bent to a constant curvature kappa toward tendon 0 (the others straight): between
    disks the tendon runs straight, so its path through the segment is n chords of the arc at
    radius 1/kappa - r, 2 n (1/kappa - r) sin(kappa l / 2 n) for n disks, against l straight.
    To within the chain's own second-order error: a disk sits on its link's frame, turned by the
    hinge at its point, half a hinge's bending from the arc's tangent there, which lengthens the
    path by 0.57 to 0.66 r (kappa ds)^2 whatever the disks (measured at 10 and 20 links: it
    quarters when ds halves), while the chords' own shortening grows as 1 / n^2 (0.47 mm at
    2 disks and 15 1/m, 19 um at 10)."""
    import mujoco

    from continuum_mj.backends.mujoco_model import JointLayout

    robot = TendonRobot(load_robot("ftdcr_v4").replace(disks_per_segment=disks))
    d, model, data = robot.description, robot.model, robot.data
    layout = JointLayout.build(robot.spec, d.links_per_segment[0], "symmetric")
    length = d.segment_lengths[0]
    straight = data.ten_length[robot._tendons[0]]
    for kappa in (4.0, 15.0):  # 1/m: 0.24 and 0.9 rad over the segment
        shortest = np.inf
        for sign in (1, -1):  # bent toward the tendon is the shorter of the two
            curvature = np.zeros(2 * d.segments)
            curvature[0] = sign * kappa
            data.qpos[:] = layout.share @ curvature
            mujoco.mj_forward(model, data)
            shortest = min(shortest, data.ten_length[robot._tendons[0]])
        radius = 1 / kappa - d.tendon_offset
        chords = 2 * disks * radius * math.sin(kappa * length / (2 * disks))
        ds = length / d.links_per_segment[0]
        assert shortest == pytest.approx(straight - length + chords, abs=0.7 * d.tendon_offset * (kappa * ds) ** 2)
