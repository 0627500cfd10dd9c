"""The real robot on the ladder: a described tendon robot on every env and command, its kinematic
twin, the constant-curvature tendon map against the MuJoCo tendons' lengths, its rungs, the replay
of its recordings, and a robot made up for the test end to end with no code change."""

import csv
import json

import gymnasium as gym
import mujoco
import numpy as np
import pytest
import yaml

from continuum_mj.backends.mujoco_model import JointLayout
from continuum_mj.control.reachability import physical_reach
from continuum_mj.envs.env import ContinuumEnv, robot_of
from continuum_mj.envs.vector import ContinuumVectorEnv
from continuum_mj.evaluation.protocol import EvalProtocol
from continuum_mj.kinematics import spatial
from continuum_mj.policies.actions import EpisodeActions
from continuum_mj.policies.loading import load_policy
from continuum_mj.reports.leaderboard import (
    _equivalent_command,
    _train_config,
    baseline_policy,
    plan_trials,
)
from continuum_mj.reports.replay import replay_recording
from continuum_mj.robots.backend import rung_description, tendon_backend
from continuum_mj.robots.description import from_dict, load_robot
from continuum_mj.robots.tendon_map import TendonMap
from continuum_mj.robots.tendons import TendonRobot
from continuum_mj.tasks import make_task
from tests.conftest import run_cli_here
from tests.test_robots import MADE_UP

RECORDINGS = "assets/recordings/opencr_ftdcr_v4"


def test_the_kinematic_twin_has_the_robots_segments_and_a_box_the_servos_travel_allows():
    tendon_map = TendonMap("ftdcr_v4")
    twin, travel = tendon_map.twin, load_robot("ftdcr_v4").tendon_travel
    assert twin.spatial and twin.lengths == (0.060, 0.0625, 0.064)
    assert twin.kappa_min == -twin.kappa_max
    # Every corner of the curvature box asks at most the travel of every servo, one corner exactly it.
    corners = np.array(np.meshgrid(*[[-1.0, 1.0]] * 6)).reshape(6, -1).T * twin.kappa_max
    pulls = np.abs(corners @ tendon_map.matrix.T)
    assert pulls.max() == pytest.approx(travel, rel=1e-12)
    # The rate limit asks the servo speed (default the travel in 10 s) of the worst servo.
    assert twin.kappa_rate_max * np.abs(tendon_map.matrix).sum(axis=1).max() == pytest.approx(travel / 10.0)


def test_the_tendon_map_is_the_length_each_tendon_loses_on_the_chain_in_that_shape():
    """Closed form: a tendon at p through a segment of constant curvature u has the length
    l (1 + u_z p_x - u_x p_z).  The chain posed in the shape: one segment bent, the tendons' length
    changes agree to third order (< 1 um at 8 1/m); any shape, to the chain's own first-order term
    (a segment's tendon ends past the boundary hinge, which carries half a link of the next
    segment's bend: r |kappa| ds / 2 per boundary)."""
    description = load_robot("ftdcr_v4")
    robot, tendon_map = TendonRobot(description), TendonMap(description)
    layout = JointLayout.build(tendon_map.twin, robot.config.links_per_section, robot.config.spatial_joints)

    def lost(kappa):
        robot.data.qpos[:] = layout.joint_angles(kappa)
        mujoco.mj_forward(robot.model, robot.data)
        return robot.rest_lengths - robot.data.ten_length[robot._tendons]

    for entry in range(6):  # one segment, one component at a time
        kappa = np.zeros(6)
        kappa[entry] = 8.0
        if entry in (0, 3):  # the base segment: no boundary hinge before any tendon's end but its own
            assert np.abs(lost(kappa) - tendon_map.displacements(kappa)).max() < 1e-6
    ds = 0.0625 / 10
    rng = np.random.default_rng(0)
    for _ in range(10):
        kappa = rng.uniform(-tendon_map.limit, tendon_map.limit, 6)
        error = np.abs(lost(kappa) - tendon_map.matrix @ kappa).max()
        assert error < 2 * description.tendon_offset * tendon_map.limit * ds / 2 * np.sqrt(2)
    # The sign: bending toward +x (u_z < 0) pulls the tendon at +x (tendon 0, angle 0) the most.
    pulls = tendon_map.displacements(np.array([-6.0, 0, 0, 0, 0, 0]))
    assert np.argmax(pulls) == 0 and pulls[0] > 0 and pulls.sum() == pytest.approx(0.0, abs=1e-15)


def test_gym_make_takes_a_robot_by_name_and_runs_both_models():
    kinematic = gym.make("ContinuumReach3D-v0", robot="ftdcr_v4")
    physical = gym.make("ContinuumReach3D-v0", robot="ftdcr_v4", backend="mujoco")
    assert physical.unwrapped.rung.name == "calibrated"  # the robot names its calibration
    assert physical.unwrapped.backend.description.name == "ftdcr_v4_calibrated"
    assert kinematic.observation_space == physical.observation_space and kinematic.action_space.shape == (6,)
    results = []
    for env in (kinematic, physical):
        obs, info = env.reset(seed=3)
        for _ in range(5):
            obs, reward, terminated, truncated, info = env.step(np.full(6, 0.5, np.float32))
        assert np.isfinite(obs).all() and info["tip"].shape == (3,)
        results.append(info["tip"])
    assert 1e-4 < np.linalg.norm(results[0] - results[1]) < 0.03  # the same robot, not the same model
    again = gym.make("ContinuumReach3D-v0", robot="ftdcr_v4", backend="mujoco")
    again.reset(seed=3)
    for _ in range(5):
        *_, info = again.step(np.full(6, 0.5, np.float32))
    assert np.array_equal(info["tip"], results[1])  # same seed, same result


@pytest.mark.parametrize("kwargs, message", [
    (dict(robot="ftdcr_v9"), "unknown robot 'ftdcr_v9'; shipped:"),
    (dict(robot="nowhere.yaml"), "no robot description at nowhere.yaml"),
    (dict(robot="ftdcr_v4", rung="friction"), "unknown rung 'friction' of a tendon robot; choose one of ['nominal'"),
    (dict(robot="ftdcr_v4", mujoco_options={"max_tension": -1}), "max_tension must be a number > 0"),
    (dict(robot="ftdcr_v4", mujoco_options={"links_per_section": 4}), "unknown key(s) ['links_per_section']"),
    (dict(robot=3), "robot must be a robot description"),
])
def test_a_bad_robot_is_one_line_naming_it(kwargs, message):
    with pytest.raises((ValueError, FileNotFoundError)) as caught:
        ContinuumEnv("mujoco", task="reach3d", **kwargs)
    assert message in str(caught.value) and "\n" not in str(caught.value)


def test_a_tendon_robot_on_a_planar_task_and_a_missing_calibration_are_refused(tmp_path):
    with pytest.raises(ValueError, match="is a tendon robot, which bends in 3-D: it runs the spatial tasks"):
        ContinuumEnv("kinematic", task="reach", robot="ftdcr_v4")
    path = tmp_path / "made_up.yaml"
    path.write_text(yaml.safe_dump(MADE_UP))
    with pytest.raises(ValueError, match="has no calibrated description"):
        ContinuumEnv("mujoco", task="reach3d", robot=str(path), rung="calibrated")
    assert ContinuumEnv("mujoco", task="reach3d", robot=str(path)).rung.name == "nominal"


def test_the_rungs_pick_the_description_and_change_its_keys():
    assert rung_description("ftdcr_v4", "nominal") == load_robot("ftdcr_v4")
    calibrated = rung_description("ftdcr_v4", "sensed", max_tension=30.0)
    assert calibrated.name == "ftdcr_v4_calibrated" and calibrated.max_tension == 30.0
    env = ContinuumEnv("mujoco", task="reach3d", robot="ftdcr_v4", rung="sensed")
    assert env.sensing.latency == 1 and env.sensing.curvature == "commanded" and env.sensing.tip_noise == 1.0


def test_the_servos_drive_the_chain_and_the_backend_state_continues_bit_for_bit():
    backend = tendon_backend("ftdcr_v4", "nominal")
    twin = backend.spec
    kappa = np.array([4.0, -3.0, 5.0, 2.0, 6.0, -4.0])
    backend.reset(kappa)
    # The nominal robot held by the map's displacements settles near the constant-curvature shape.
    assert np.linalg.norm(backend.tip_position - spatial.tip(kappa, twin.lengths_array)) < 0.008
    for _ in range(3):
        backend.step(np.full(6, 1.0))
    state = backend.get_state()
    rates = np.random.default_rng(1).uniform(-1, 1, (6, 6))
    for rate in rates:
        backend.step(rate)
    first = backend.tip_position
    backend.set_state(state)
    for rate in rates:
        backend.step(rate)
    assert np.array_equal(backend.tip_position, first)
    # A tendon that cannot pull (a servo of 1 mN) leaves the robot straight whatever is commanded.
    weak = tendon_backend("ftdcr_v4", "nominal", max_tension=1e-3)
    weak.reset(np.zeros(6))
    for _ in range(20):
        weak.step(np.ones(6))
    assert abs(weak.tip_position[0]) < 1e-3 and weak.kappa_cmd[0] == pytest.approx(20 * twin.dt * 1.0)


def test_the_batch_of_tendon_robots_equals_each_robot_alone():
    rng = np.random.default_rng(2)
    kappa = rng.uniform(-5, 5, (3, 6))
    rates = rng.uniform(-1, 1, (4, 3, 6))
    batch = tendon_backend("ftdcr_v4", "calibrated", batch=3, threads=2)
    batch.reset(np.arange(3), kappa)
    for rate in rates:
        batch.step(rate)
    for i in range(3):
        alone = tendon_backend("ftdcr_v4", "calibrated")
        alone.reset(kappa[i])
        for rate in rates:
            alone.step(rate[i])
        assert np.array_equal(alone.tip_position, batch.tip_position[i])


def test_the_vector_env_and_the_reachability_search_run_the_tendon_robot():
    env = ContinuumVectorEnv(2, "mujoco", task="reach3d", robot="ftdcr_v4", rung="nominal")
    obs, _ = env.reset(seed=0)
    obs, *_ = env.step(np.zeros((2, 6), np.float32))
    assert obs.shape == (2, 15)
    env.close()
    twin, _ = robot_of("ftdcr_v4", "reach3d")
    witnesses = np.array([[3.0, -2.0, 4.0, 1.0, 2.0, -3.0], [-4.0, 5.0, 1.0, -2.0, 0.0, 3.0]])
    goals = spatial.tip(witnesses, twin.lengths_array)
    nominal = physical_reach(twin, load_robot("ftdcr_v4"), goals, witnesses)
    assert nominal.reachable.all()  # the nominal robot reaches its twin's goals (by a command near the witness)
    weak = physical_reach(twin, load_robot("ftdcr_v4").replace(max_tension=1e-3), goals, witnesses)
    assert not weak.reachable.any()  # a robot whose tendons cannot pull reaches none


def test_replay_drives_the_env_with_the_recording_and_matches_the_calibration_report(tmp_path, capsys):
    done = run_cli_here(["replay", "--robot", "ftdcr_v4", "--data", RECORDINGS, "--out", tmp_path / "replay",
                         "--video", "--every", "60", "--width", "160", "--height", "120", "--no-progress"], capsys)
    assert done.returncode == 0 and "ftdcr_v4_calibrated (calibrated) replaying" in done.stdout, done.stderr
    report = json.loads((tmp_path / "replay" / "replay.json").read_text())
    shipped = json.loads(open("assets/reports/calibration/ftdcr_v4/report.json").read())
    assert report["rmse_mm"] == pytest.approx(shipped["calibrated"]["val"]["rmse_mm"], abs=0.05)
    assert report["rmse_unaligned_mm"] == pytest.approx(shipped["calibrated"]["val"]["rmse_unaligned_mm"], abs=0.05)
    for name in ("paths.csv", "figures/paths.png", "replay_val.mp4"):
        assert (tmp_path / "replay" / name).stat().st_size > 0


def test_replay_refuses_a_robot_without_its_servo_mapping():
    with pytest.raises(ValueError, match="names no servos"):
        replay_recording("ftdcr_v4", RECORDINGS, rung="nominal")


@pytest.mark.slow
def test_a_made_up_robot_works_end_to_end_with_no_code_change(tmp_path, capsys, monkeypatch):
    """Train -> evaluate -> gap -> render on a robot written for the test in the description's keys
    (two segments of four tendons, 6 links each), and its calibration named in its file."""
    robot = from_dict(MADE_UP, "made_up")
    (tmp_path / "made_up_calibrated.yaml").write_text(
        robot.replace(name="made_up_calibrated", segment_stiffness=[2 * robot.bending_stiffness] * 2,
                      tendon_play=[2e-4] * robot.tendons).to_yaml())
    (tmp_path / "made_up.yaml").write_text(robot.replace(calibrated="made_up_calibrated.yaml").to_yaml())

    monkeypatch.chdir(tmp_path)

    def cli(*args):  # in this process (`cli.main`): the commands as the console script runs them
        done = run_cli_here(args, capsys)
        assert done.returncode == 0, done.stderr[-3000:]
        return done.stdout

    cli("train", "--algo", "ddpg", "--env", "ContinuumReach3D-v0", "--robot", "made_up.yaml", "--steps", "300",
        "--set", "n_envs=4", "--set", "learning_starts=100", "--set", "net_arch=[16]", "--out", "runs",
        "--no-progress", "--eval-episodes", "2")
    (run,) = (tmp_path / "runs").iterdir()
    assert yaml.safe_load((run / "config.yaml").read_text())["hyperparams"]["env_kwargs"]["robot"] == \
        str(tmp_path / "made_up.yaml")
    text = cli("evaluate", str(run), "--backend", "mujoco", "--episodes", "3", "--horizon", "5")
    assert "mujoco:calibrated" in text
    text = cli("gap", str(run), "--episodes", "3", "--horizon", "5")
    assert all(f"mujoco:{name}" in text for name in ("nominal", "calibrated", "sensed"))
    gap = json.loads((run / "gap" / "gap.json").read_text())
    assert all(s["goals_reachable"]["value"] is not None for s in gap["reports"][0]["summaries"][1:])
    text = cli("sweep", str(run), "--param", "max_tension", "--values", "0.001", "50", "--episodes", "3",
               "--horizon", "5", "--no-reachability")
    assert "| 0.001 |" in text and "| 50 |" in text
    cli("render", str(run), "--backend", "mujoco", "--rung", "nominal", "--episodes", "1", "--horizon", "4",
        "--frames-per-step", "1", "--width", "160", "--height", "120", "--no-progress")
    assert list((run / "videos").glob("episode0000_mujoco_nominal.mp4"))


@pytest.mark.slow
def test_the_main_job_runs_on_a_tendon_robot_with_its_shipped_policy(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    done = run_cli_here(["main", "--robot", "ftdcr_v4", "--use-shipped", "--episodes", "3", "--horizon", "5",
                         "--out", "main", "--no-progress"], capsys)
    assert done.returncode == 0, done.stderr[-3000:]
    text = done.stdout
    assert "shipped:ppo_reach3d_ftdcr_v4" in text or (tmp_path / "main" / "gap.md").is_file()
    assert all(f"mujoco:{name}" in text for name in ("nominal", "calibrated", "sensed"))
    assert list((tmp_path / "main" / "videos").glob("episode0000_side_by_side_calibrated.mp4"))


@pytest.mark.parametrize("backend, rung", [("kinematic", None), ("mujoco", "calibrated")])
def test_the_shipped_policy_scores_its_held_out_episodes_as_its_gap_report_says(backend, rung):
    """The first held-out episodes of the shipped twin policy, on its twin and on the calibrated rung,
    end where the shipped gap report's per-episode file says (the protocol's episodes and seeds,
    each episode run alone in the single env)."""
    policy = load_policy("shipped:ppo_reach3d_ftdcr_v4")
    assert policy.env_kwargs["robot"] == "ftdcr_v4"
    protocol = EvalProtocol()
    twin, _ = robot_of("ftdcr_v4", "reach3d")
    starts, _, options = protocol.draw(make_task("reach3d", twin, tolerance=protocol.tolerance))
    name = "kinematic" if rung is None else f"mujoco_{rung}"
    with open(f"assets/reports/robots/ftdcr_v4/gap/evaluations/{name}.csv") as handle:
        rows = list(csv.DictReader(handle))[:3]
    env = ContinuumEnv(backend, rung=rung, **policy.env_kwargs)
    for episode, row in enumerate(rows):
        obs, info = env.reset(seed=protocol.seed + episode,
                              options={"kappa": starts[episode], **{k: v[episode] for k, v in options.items()}})
        actions = EpisodeActions(policy.model)
        for _ in range(protocol.horizon):
            obs, _, _, _, info = env.step(actions(obs[None])[0])
        assert info["distance"] * 1000 == pytest.approx(float(row["final_distance_mm"]), abs=1e-3)


def test_a_benchmark_on_a_tendon_robot_trains_and_scores_every_row_on_its_twin():
    trials = plan_trials(["ppo"], 1, env_id="ContinuumReach3D-v0", robot="ftdcr_v4", baselines=["jacobian"])
    assert [t.robot for t in trials] == ["ftdcr_v4", "ftdcr_v4"]
    config = _train_config(trials[0])
    assert config.hyperparams["env_kwargs"]["robot"] == "ftdcr_v4"
    assert "--robot ftdcr_v4" in " ".join(_equivalent_command(trials[0], config))
    controller, env_kwargs = baseline_policy("jacobian", EvalProtocol(), "ContinuumReach3D-v0", "ftdcr_v4")
    assert env_kwargs["robot"] == "ftdcr_v4" and controller.robot == robot_of("ftdcr_v4", "reach3d")[0]
