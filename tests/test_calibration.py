"""``continuum-mj calibrate``: bad recordings refused in one line with nothing written; the servo
mapping found from the pulls of a simulated robot whose servos were shuffled; a robot with known
parameters calibrates to itself; the play gives the hysteresis its closed form says; the shipped
calibration of FTDCR v4 replays to its report and meets its targets."""

import json
import math

import numpy as np
import pytest
from conftest import run_cli_here

from continuum_mj.assets_io import assets_dir
from continuum_mj.calibration.fit import replay, simulate
from continuum_mj.calibration.geometry import identify
from continuum_mj.calibration.metrics import loop_width, rmse
from continuum_mj.calibration.recordings import (
    Recording,
    load_recording,
    load_recordings,
    save_recording,
)
from continuum_mj.robots.description import load_robot
from continuum_mj.robots.tendons import TendonRobot, rotation_matrix

SHIPPED = assets_dir() / "reports" / "calibration" / "ftdcr_v4"
DATA = assets_dir() / "recordings" / "opencr_ftdcr_v4"
SLACK = -0.01  # m: a released tendon, as the recordings have them
# A small, fast robot in the v4's keys: 4 links per segment.
SMALL = load_robot("ftdcr_v4").replace(name="small", links_per_segment=[4, 4, 4])
HARDWARE = tuple(f"servo_{i}" for i in range(1, 10))
SHUFFLED = ("servo_5", "servo_9", "servo_1", "servo_7", "servo_3", "servo_8", "servo_2", "servo_6", "servo_4")


def recording(name: str, labels: list[str], commands: np.ndarray, servos=HARDWARE) -> Recording:
    return Recording(name=name, servos=tuple(servos), labels=tuple(labels), timestamps=np.arange(len(labels)) * 0.57,
                     commands=np.asarray(commands, dtype=float), tips=np.zeros((len(labels), 3)))


def pull_commands(robot, peak: float = 0.003, steps: int = 7):
    """Each servo in hardware order pulled up to ``peak`` and released, the others slack."""
    labels, rows = [], []
    profile = np.r_[np.linspace(0.0, peak, steps), np.linspace(peak, 0.0, steps)[1:]]
    for i, name in enumerate(HARDWARE[:robot.tendons]):
        for value in profile:
            row = np.full(robot.tendons, SLACK)
            row[i] = value
            rows.append(row)
            labels.append(f"rep1_tendon{i}_{name}_pull")
    return labels, np.array(rows)


def bending_commands(robot, rows: int, seed: int):
    """Random constant-curvature bends of every segment (the tendon map a controller uses), smooth."""
    rng = np.random.default_rng(seed)
    knots = rng.uniform(-1, 1, size=(rows // 10 + 2, robot.segments, 2)) * 6.0  # 1/m, per segment (x, z)
    t = np.linspace(0, len(knots) - 1, rows)
    curvature = np.stack([[np.interp(t, np.arange(len(knots)), knots[:, k, a]) for a in (0, 1)]
                          for k in range(robot.segments)])  # (segments, 2, rows)
    commands = np.zeros((rows, robot.tendons))
    for number, (segment, angle) in enumerate(robot.tendon_angles()):
        for k in range(segment + 1):  # a tendon spans every segment up to its own
            kx, kz = curvature[k]
            commands[:, number] += robot.tendon_offset * robot.segment_lengths[k] * (kx * math.cos(angle) + kz * math.sin(angle))
    return [f"rep1_bend_{i // 10}" for i in range(rows)], commands


def shuffled(commands_in_tendon_order: np.ndarray) -> np.ndarray:
    """The columns in hardware order when tendon j is driven by servo SHUFFLED[j]."""
    out = np.empty_like(commands_in_tendon_order)
    for tendon, name in enumerate(SHUFFLED):
        out[:, HARDWARE.index(name)] = commands_in_tendon_order[:, tendon]
    return out


TRUE = SMALL.replace(servos=list(SHUFFLED), segment_twist=-0.45, base_rotation=[0.05, -0.03, 1.2],
                     base_position=[0.01, -0.02, 0.005], marker_offset=0.006,
                     segment_stiffness=[2.5 * SMALL.bending_stiffness, 1.8 * SMALL.bending_stiffness,
                                        1.3 * SMALL.bending_stiffness],
                     tendon_slack=[0.0004] * 3 + [0.0002] * 3 + [0.0003] * 3, tendon_play=[0.00015] * 9)


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    """Three recordings of TRUE (a robot with known parameters), saved as the hardware's CSVs."""
    folder = tmp_path_factory.mktemp("recordings")
    labels, pulls = pull_commands(SMALL)
    parts = {"tendon_pull": recording("sim_tendon_pull.csv", labels, pulls)}
    for part, seed in (("train", 1), ("val", 2)):
        labels, bends = bending_commands(SMALL, 60, seed)
        parts[part] = recording(f"sim_{part}.csv", labels, shuffled(bends))
    parts["train"] = recording("sim_train.csv", list(parts["tendon_pull"].labels) + list(parts["train"].labels),
                               np.vstack([parts["tendon_pull"].commands, parts["train"].commands]))
    for part, made in parts.items():
        save_recording(simulate(TRUE, made), folder / f"sim_{part}.csv")
    return folder


def test_the_servo_mapping_twist_and_base_are_recovered_from_the_pulls_of_a_shuffled_robot(simulated):
    pulls = load_recording(simulated / "sim_tendon_pull.csv")
    found = identify(SMALL, pulls)  # the nominal physics: the true robot is stiffer, slacker, with play
    # Each servo's tendon in the same segment and pointing the same way in the capture frame. (A
    # robot turned by a third of a turn with its tendons renamed round each segment is the same
    # robot: the servos' order may differ from SHUFFLED by that, never the robot.)
    true_rotation = rotation_matrix(TRUE.base_rotation)

    def pointing(description, rotation, servo):
        segment, angle = description.tendon_angles()[list(description.servos).index(servo)]
        return segment, rotation @ [math.cos(angle), 0.0, math.sin(angle)]

    recovered = SMALL.replace(servos=list(found.servos), segment_twist=found.twist)
    for servo in SHUFFLED:
        (segment, found_way), (true_segment, true_way) = (pointing(recovered, found.rotation, servo),
                                                          pointing(TRUE, true_rotation, servo))
        assert segment == true_segment, servo
        assert math.degrees(math.acos(min(1.0, float(found_way @ true_way)))) < 3.0, servo
    assert math.degrees(abs(found.twist - TRUE.twist)) < 1.5
    true_axis = rotation_matrix(TRUE.base_rotation) @ [0.0, 1.0, 0.0]
    assert math.degrees(math.acos(min(1.0, float(found.axis @ true_axis)))) < 2.0
    assert found.runner_up > found.mismatch + 0.05  # decided, not by a hair


def test_a_robot_with_known_parameters_calibrates_to_itself(simulated, tmp_path, capsys):
    out = tmp_path / "out"
    # Its build sheet states its disks (4 per segment), as a lab's would: the fit takes them at their word.
    # (Left to choose, the disk search picks 2 for this 4-link robot: 3.09 against 3.70 mm after its two
    # iterations on different coarse chains; on FTDCR v4 its margin is 4.43 against 5.01 and 5.06 mm.)
    sheet = _save(SMALL.replace(disks_per_segment=4), tmp_path / "small.yaml")
    done = run_cli_here(["calibrate", "--robot", sheet, "--data", simulated, "--out", out, "--no-progress"], capsys)
    assert done.returncode == 0, done.stderr
    report = json.loads((out / "report.json").read_text())
    for name in ("nominal", "calibrated"):
        for part in ("train", "val"):
            assert {"rmse_mm", "rmse_unaligned_mm"} <= set(report[name][part])
    assert sorted(report["geometry"]["servos"][:3]) == sorted(SHUFFLED[:3])  # the first segment's servos
    assert report["calibrated"]["val"]["rmse_mm"] < min(1.0, report["nominal"]["val"]["rmse_mm"] / 5)
    fitted = load_robot(out / "robot_calibrated.yaml")
    # The physics it was made with (the nominal robot is 1.3 to 2.5 times too soft, has no slack, no play).
    assert np.allclose(fitted.stiffnesses, TRUE.stiffnesses, rtol=0.1)
    assert np.allclose(fitted.slacks, TRUE.slacks, atol=5e-5)
    assert np.allclose(fitted.plays, TRUE.plays, atol=2e-5)
    assert abs(fitted.twist - TRUE.twist) < math.radians(0.5)
    # The marker's offset, the tendons' offset and the base's position along the axis trade against each
    # other on these moderate bends (measured: 0.2 mm for 6 mm of marker, the base 12 mm lower): only
    # the base's place across the axis is pinned down.
    axis = rotation_matrix(TRUE.base_rotation) @ [0.0, 1.0, 0.0]
    miss = np.subtract(fitted.base_position, TRUE.base_position)
    assert np.linalg.norm(miss - (miss @ axis) * axis) < 0.001
    for name in ("report.md", "robot_nominal.yaml", "figures/paths.png", "figures/loops.png", "figures/patterns.png"):
        assert (out / name).stat().st_size > 0


def _save(description, path):
    path.write_text(description.to_yaml())
    return path


def test_the_play_parts_loading_and_unloading_by_twice_its_width():
    """Pull one tendon to u and back: on the way back the tendon stays put until the servo has come
    back 2 w, so the loop's width at a command is the tip's travel for 2 w of pull."""
    w = 0.0002
    robot = TendonRobot(SMALL.replace(tendon_play=[w] * 9))
    command = np.full(9, SLACK)
    up = np.linspace(0.0, 0.003, 16)
    down = up[::-1]
    rows = [np.r_[c, command[1:]] for c in np.r_[up, down[1:]]]
    tips = robot.replay(np.array(rows))
    free = TendonRobot(SMALL).replay(np.array(rows))
    top = len(up) - 1  # then back by 0.2 and 0.4 mm: less than 2 w, the tendon stays
    held = np.linalg.norm(tips[top:top + 3] - tips[top], axis=1).max()
    assert held < 0.05 * np.linalg.norm(free[top + 2] - free[top])
    expected = np.linalg.norm(free[8] - free[8 - round(2 * w / (up[1] - up[0]))]) * 1000
    width = loop_width(np.array(rows)[:, 0], tips)
    assert width == pytest.approx(expected, rel=0.25)
    assert loop_width(np.array(rows)[:, 0], free) < 0.1 * width  # without the play: settling's residue only


def with_field(text: str, line: int, field: int, value: str) -> str:
    lines = text.splitlines()
    cells = lines[line].split(",")
    cells[field] = value
    lines[line] = ",".join(cells)
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("change, message", [
    (lambda text: text.replace("tip_z", "tip_w"), "missing column(s) ['tip_z']"),
    (lambda text: "\n".join(text.splitlines()[:5]), "4 rows, at least 10 needed"),
    (lambda text: with_field(text, 3, 2, "nan"), "not finite (NaN or inf), the first at row 4"),
    (lambda text: with_field(text, 3, 2, "abc"), "row 4, column servo_1_mm: 'abc' is not a number"),
])
def test_bad_recordings_are_refused_in_one_line_with_nothing_written(simulated, tmp_path, change, message, capsys):
    data = tmp_path / "data"
    data.mkdir()
    for source in simulated.glob("*.csv"):
        text = source.read_text()
        (data / source.name).write_text(change(text) if source.name.endswith("_val.csv") else text)
    out = tmp_path / "out"
    done = run_cli_here(["calibrate", "--robot", _save(SMALL, tmp_path / "small.yaml"), "--data", data,
                         "--out", out, "--no-progress"], capsys)
    assert done.returncode == 2 and message in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1, done.stderr
    assert not out.exists()


def test_a_servo_count_that_is_not_the_descriptions_and_a_missing_file_are_refused(simulated, tmp_path, capsys):
    two_segments = SMALL.replace(segment_lengths=[0.06, 0.0625], links_per_segment=[4, 4])
    done = run_cli_here(["calibrate", "--robot", _save(two_segments, tmp_path / "two.yaml"), "--data", simulated,
                         "--out", tmp_path / "out", "--no-progress"], capsys)
    assert done.returncode == 2 and "9 servos" in done.stderr and "6 tendons" in done.stderr
    assert not (tmp_path / "out").exists()
    (tmp_path / "partial").mkdir()
    for source in simulated.glob("*_t*.csv"):  # the pulls and train, no val
        (tmp_path / "partial" / source.name).write_text(source.read_text())
    with pytest.raises(ValueError, match=r"0 files named \*_val.csv"):
        load_recordings(tmp_path / "partial")


def test_the_shipped_calibration_replays_to_its_report_and_says_which_targets_it_meets():
    report = json.loads((SHIPPED / "report.json").read_text())
    calibrated = load_robot("ftdcr_v4_calibrated")
    val = load_recordings(DATA)["val"]
    replayed = replay(calibrated, val)
    assert rmse(replayed.markers, val.tips)["rmse_mm"] == pytest.approx(report["calibrated"]["val"]["rmse_mm"], abs=0.05)
    # Better than OpenCR-MuJoCo's own calibration on this recording (9.39 mm held out), and better
    # than the nominal robot on both recordings.
    assert report["calibrated"]["val"]["rmse_mm"] < 9.39
    for part in ("train", "val"):
        assert report["calibrated"][part]["rmse_mm"] < 0.7 * report["nominal"][part]["rmse_mm"]
    assert report["wall_s"] <= 15 * 60 and report["cores"] <= 2
    assert report["calibrated"]["val"]["seconds_per_pose"] <= 0.056 / 5
    # The report's targets table says what it meets, from its own numbers (6 mm held out: not met).
    table = (SHIPPED / "report.md").read_text()
    met = "yes" if report["calibrated"]["val"]["rmse_mm"] <= 6.0 else "no"
    assert f"| held-out tip RMSE, aligned (mm) | {report['calibrated']['val']['rmse_mm']:.4g} | <= 6 | {met} |" in table
