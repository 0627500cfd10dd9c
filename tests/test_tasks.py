"""The task suite: the Task contract, the pose and tracking tasks, checked against closed forms."""

import math

import gymnasium as gym
import numpy as np
import pytest
from conftest import cli_ok
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import continuum_mj
from continuum_mj import kinematics
from continuum_mj.control.baselines import JacobianController
from continuum_mj.envs.vector import ContinuumVectorEnv
from continuum_mj.evaluation.protocol import (
    EvalProtocol,
    EvaluationResult,
    evaluate_policy,
)
from continuum_mj.tasks import ENV_IDS, ObstaclesTask, PoseTask, TrackTask, make_task
from continuum_mj.tasks.obstacles import (
    COLLISION_PENALTY,
    WITNESS_SHARE,
    segment_distance,
)
from continuum_mj.tasks.track import RATE_MARGIN, SPEED, START_SPREAD, WARMUP_STEPS

LENGTHS = np.full(3, 0.1)


def test_every_task_is_registered_on_the_one_generic_env():
    assert set(continuum_mj.ENV_IDS) == {"ContinuumReach-v0", "ContinuumPose-v0", "ContinuumTrack-v0",
                                         "ContinuumObstacles-v0", "ContinuumReach3D-v0"}
    for env_id, task in ENV_IDS.items():
        spec = gym.spec(env_id)
        assert spec.entry_point == "continuum_mj.envs.env:ContinuumEnv" and spec.kwargs["task"] == task
        assert spec.max_episode_steps == 200


@pytest.mark.parametrize("backend", ["kinematic", "mujoco"])
@pytest.mark.parametrize("env_id", ["ContinuumPose-v0", "ContinuumTrack-v0", "ContinuumObstacles-v0",
                                    "ContinuumReach3D-v0"])
def test_checkers_pass_for_every_task(env_id, backend):
    env = gym.make(env_id, backend=backend)
    gym_check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(env.unwrapped, warn=True)
    obs, info = env.reset(seed=3)
    for _ in range(30):  # the observation stays inside its bounds under random actions
        obs, *_ = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs)


def test_unknown_task_and_task_options_are_one_line():
    with pytest.raises(ValueError, match="unknown task 'grasp'"):
        make_task("grasp")
    with pytest.raises(ValueError, match=r"unknown task option\(s\) \['speed'\] for ContinuumPose-v0"):
        gym.make("ContinuumPose-v0", task_options={"speed": 1})
    with pytest.raises(ValueError, match="paths must be a non-empty subset"):
        gym.make("ContinuumTrack-v0", task_options={"paths": ["spiral"]})
    with pytest.raises(ValueError, match="angle_tolerance must be a positive"):
        gym.make("ContinuumPose-v0", task_options={"angle_tolerance": -1})


# -- pose -----------------------------------------------------------------------------------------
def test_pose_goals_are_tip_poses_of_their_witnesses_and_the_ik_recovers_them(rng):
    task = PoseTask()
    witness = task.kappa_from_unit(rng.random((200, 3)))
    goals = task.goals_from_option("goal_kappa", witness)
    np.testing.assert_allclose(goals[:, 2], witness @ LENGTHS, rtol=0, atol=1e-12)  # theta = sum l_k kappa_k
    np.testing.assert_array_equal(task.check_goals(goals), goals)  # every one reachable
    found, residual = kinematics.inverse(goals, LENGTHS, -4, 16, starts=16)
    assert residual.max() < 1e-9
    np.testing.assert_allclose(kinematics.forward(found, LENGTHS), goals, atol=1e-9)


def test_unreachable_poses_are_refused():
    task = PoseTask()
    x, y, theta = kinematics.forward(np.array([2.0, 3.0, 4.0]), LENGTHS)
    with pytest.raises(ValueError, match="not reachable"):  # a reachable point with the wrong angle
        task.check_goals([[x, y, theta + 1.0]])
    with pytest.raises(ValueError, match="outside the tip angles"):
        task.check_goals([[x, y, 6.0]])
    env = gym.make("ContinuumPose-v0")
    with pytest.raises(ValueError, match=r"reset option 'goal' must have shape \(3,\)"):
        env.reset(options={"goal": [x, y]})
    obs, info = env.reset(options={"goal": [x, y, theta]})
    np.testing.assert_array_equal(info["goal"], [x, y, theta])


def test_pose_success_needs_both_tolerances_and_five_degrees_weigh_as_one_centimetre():
    task = PoseTask()
    assert task.success_of(0.009, math.radians(4.9)) and not task.success_of(0.011, 0.0)
    assert not task.success_of(0.0, math.radians(5.1))
    _, terms = task.reward_terms(0.01, False, math.radians(5.0))
    assert terms["reward_angle"] == pytest.approx(terms["reward_distance"], rel=1e-12)
    reward, terms = PoseTask(reward="bonus").reward_terms(0.001, True, 0.01)
    assert reward == pytest.approx(sum(terms.values())) and terms["reward_success"] == 0.5


def test_pose_observation_shows_the_angles_and_the_controller_reads_them_back():
    env = gym.make("ContinuumPose-v0")
    obs, info = env.reset(seed=5)
    task = env.unwrapped.task
    assert obs.shape == (12,)
    assert info["angle_error"] == pytest.approx(info["goal"][2] - info["tip_angle"])
    assert info["tip_angle"] == pytest.approx(float(info["kappa"] @ LENGTHS))
    kappa, error, jac = task.servo(obs)
    np.testing.assert_allclose(kappa, info["kappa"], atol=1e-5)
    np.testing.assert_allclose(error[:2], info["goal"][:2] - info["tip"], atol=1e-6)
    assert error[2] == pytest.approx(task.metres_per_radian * info["angle_error"], rel=1e-5)
    # The pose Jacobian against central differences of (x, y, w theta).
    w, h = task.metres_per_radian, 1e-6
    numeric = np.stack([(np.array([*kinematics.forward(kappa + h * e, LENGTHS)[:2],
                                   w * kinematics.forward(kappa + h * e, LENGTHS)[2]])
                         - np.array([*kinematics.forward(kappa - h * e, LENGTHS)[:2],
                                     w * kinematics.forward(kappa - h * e, LENGTHS)[2]])) / (2 * h)
                        for e in np.eye(3)], axis=1)
    np.testing.assert_allclose(jac, numeric, atol=1e-8)


def test_the_square_pose_jacobian_controller_reaches_an_interior_pose_exactly():
    """Away from the limits, resolved rate on the 3 x 3 pose Jacobian is Newton's method on
    the pose: it ends on the goal's unique solution."""
    task = PoseTask()
    controller = JacobianController(task=task)
    env = gym.make("ContinuumPose-v0")
    goal_kappa = np.array([5.0, 7.0, 9.0])
    obs, _ = env.reset(options={"kappa": [6.0, 6.0, 8.0], "goal_kappa": goal_kappa})
    for _ in range(60):
        obs, _, _, _, info = env.step(controller.predict(obs)[0])
    np.testing.assert_allclose(info["kappa"], goal_kappa, atol=1e-4)
    assert info["is_success"] and abs(info["angle_error"]) < 1e-5


# -- tracking -------------------------------------------------------------------------------------
def test_path_shapes_are_their_closed_forms():
    task = TrackTask()
    times = np.linspace(0.0, 20.0, 201)
    circle = np.zeros(task.goal_size)
    circle[:7] = [0, -0.1, 0.2, 0.02, 0.02, 0.3, 0.5]
    points = task.target(np.broadcast_to(circle, (len(times), task.goal_size)), times)
    np.testing.assert_allclose(np.hypot(points[:, 0] + 0.1, points[:, 1] - 0.2), 0.02, atol=1e-15)
    eight = circle.copy()
    eight[[0, 3, 4]] = [1, 0.03, 0.01]
    points = task.target(np.broadcast_to(eight, (len(times), task.goal_size)), times)
    u = 0.3 * times + 0.5
    np.testing.assert_allclose(points, np.stack([-0.1 + 0.03 * np.sin(u), 0.2 + 0.01 * np.sin(2 * u)], -1),
                               atol=1e-15)
    curve = np.zeros(task.goal_size)
    curve[0] = 2
    curve[7:10], curve[10:13], curve[13:16], curve[16:19] = [2, 5, 8], [1, 2, 3], [0.2, 0.1, 0.3], [0, 1, 2]
    shapes = np.array([2, 5, 8]) + np.array([1, 2, 3]) * np.sin(np.outer(times, [0.2, 0.1, 0.3]) + [0, 1, 2])
    np.testing.assert_allclose(task.target(np.broadcast_to(curve, (len(times), task.goal_size)), times),
                               kinematics.forward(shapes, LENGTHS)[:, :2], atol=1e-15)


def test_drawn_paths_are_feasible_within_the_rate_limit_and_batch_independent():
    task = TrackTask()
    seeds = np.arange(60) * 7919
    paths, first = task.sample_paths(seeds)
    kinds = paths[:, 0]
    assert {0, 1, 2} <= set(kinds.tolist())
    feasible, again = task.witness(paths)
    assert feasible.all()
    np.testing.assert_allclose(kinematics.forward(first, LENGTHS)[:, :2], task.target(paths, np.zeros(60)),
                               atol=1e-4)
    # Circles and figure-eights move no faster than the top speed (finite differences along the path).
    times = np.arange(201) * 0.1
    for row in paths[kinds < 2]:
        points = task.target(np.broadcast_to(row, (len(times), task.goal_size)), times)
        assert np.linalg.norm(np.diff(points, axis=0), axis=1).max() / 0.1 <= SPEED[1] * 1.001
    # Curve witnesses stay within the limits and RATE_MARGIN of the rate limit.
    for row in paths[kinds == 2]:
        shapes = task.curve_shape(np.broadcast_to(row, (len(times), task.goal_size)), times)
        assert shapes.min() >= -4 - 1e-9 and shapes.max() <= 16 + 1e-9
        assert np.abs(np.diff(shapes, axis=0)).max() <= RATE_MARGIN * 0.1 + 1e-9
    # A path is its seed's, whichever batch draws it.
    alone, _ = task.sample_paths(seeds[[5]])
    np.testing.assert_array_equal(alone[0], paths[5])


def test_every_drawn_path_is_followed_by_its_witness_through_the_env():
    """Feasibility checked on the env itself: the witness shapes, replayed as actions, stay within
    RATE_MARGIN of the rate limit and keep the tip on the target (within 0.1 mm) at every step."""
    task = TrackTask()
    paths, _ = task.sample_paths(np.arange(24) * 104729)
    feasible, shapes = task.witness_shapes(paths)
    assert feasible.all() and shapes.shape == (24, 201, 3)
    env = gym.make("ContinuumTrack-v0").unwrapped
    for path, witness in zip(paths, shapes):
        env.reset(options={"kappa": witness[0], "goal": path})
        for k in range(1, 201):
            action = (witness[k] - env.backend.kappa) / 0.1
            assert np.abs(action).max() <= RATE_MARGIN + 1e-6
            *_, info = env.step(action)
            assert info["distance"] < 1e-4


def test_the_feed_forward_jacobian_baseline_tracks_most_paths_to_a_millimetre():
    """The greedy baseline does not use the redundancy: on some paths it runs into a curvature
    limit the witness avoids.  On the others it tracks within 1 mm after the warm-up."""
    result = evaluate_policy(JacobianController(task=TrackTask()), EvalProtocol(episodes=60), task="track")
    tracked = result.distance[:, 1 + WARMUP_STEPS:].max(axis=1) < 1e-3
    assert tracked.mean() >= 0.9
    lost = np.flatnonzero(~tracked)
    assert np.all((result.kappa[lost] <= -4 + 1e-9).any(axis=(1, 2)) | (result.kappa[lost] >= 16 - 1e-9).any(axis=(1, 2)))
    assert result.summary()["tracking_error_mm"]["mean"] < 1.0


def test_tracking_starts_near_its_path_and_observes_the_coming_displacement():
    env = gym.make("ContinuumTrack-v0")
    obs, info = env.reset(seed=11)
    task = env.unwrapped.task
    assert info["distance"] < 3 * START_SPREAD * 0.3 * 0.3  # a few centimetres at most
    obs, _, _, _, info = env.step(np.zeros(3))
    ahead = task.target(info["goal"], 2 * 0.1) - info["target"]
    np.testing.assert_allclose(obs[-2:], ahead / (task.top_speed * 0.1), rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(info["target"], task.target(info["goal"], 0.1), atol=0)


def test_infeasible_or_malformed_paths_are_refused():
    env = gym.make("ContinuumTrack-v0")
    task = env.unwrapped.task
    path = np.zeros(task.goal_size)
    path[:7] = [0, -0.1, 0.2, 0.2, 0.2, 0.05, 0.0]  # a circle of 20 cm: outside the task space
    with pytest.raises(ValueError, match="path 0 is not feasible"):
        env.reset(options={"goal": path})
    path[0] = 7
    with pytest.raises(ValueError, match="path kind must be 0"):
        env.reset(options={"goal": path})


# -- obstacles ------------------------------------------------------------------------------------
def test_clearance_is_the_closed_form_distance_to_the_backbone():
    task = ObstaclesTask(obstacles=2)
    straight = np.zeros(3)  # the segment from (0, 0) to (0, 0.3)
    centres = np.array([[0.04, 0.15], [-0.03, 0.35]])
    clearance = task.shape_clearance(straight, centres)
    contact = task.obstacle_radius + task.robot_radius
    np.testing.assert_allclose(clearance, [0.04 - contact, math.hypot(0.03, 0.05) - contact], atol=1e-12)
    # On a bent shape: against the distance to 20,000 points on its arcs.
    kappa = np.array([6.0, -3.0, 12.0])
    dense = kinematics.backbone(kappa, LENGTHS, 20_000)
    centres = np.array([[-0.05, 0.2], [0.02, 0.1]])
    brute = np.sqrt(((dense[:, None, :] - centres) ** 2).sum(-1)).min(axis=0)
    np.testing.assert_allclose(segment_distance(kinematics.backbone(kappa, LENGTHS, 10), centres), brute, atol=2.5e-4)
    assert task.robot_radius == pytest.approx(0.005)  # the default MuJoCo rod's


def test_layouts_have_a_free_witness_path_and_block_the_straight_line():
    task = ObstaclesTask()
    rng = np.random.default_rng(5)
    blocked = 0
    for episode in range(40):
        start = task.kappa_from_unit(rng.random(3))
        row, corners = task.layout(start, np.random.default_rng(episode))
        centres = task.centres(row)[None]
        np.testing.assert_allclose(row[:2], task.tip_of(corners[2]), atol=0)
        for a, b in zip(corners[:-1], corners[1:]):
            assert task.segment_free(a[None], b[None], centres)[0]
        blocked += not task.segment_free(corners[None, 0], corners[None, 2], centres)[0]
        # Independently of the planner's bound: 50 times denser checks along the witness path.
        dense = np.concatenate([a + np.linspace(0, 1, 2000)[:, None] * (b - a) for a, b in zip(corners[:-1], corners[1:])])
        assert task.shape_clearance(dense, np.broadcast_to(centres[0], (len(dense),) + centres.shape[1:])).min() > 0
    assert blocked >= 30  # the obstacles stand on the oracle's straight line in most episodes
    again, _ = task.layout(start, np.random.default_rng(39))
    np.testing.assert_array_equal(again, row)


def test_every_witness_path_can_be_driven_to_success_within_the_episode():
    """The witness path replayed through the env as actions (each leg straight in curvature
    space at the rate limit, then holding still): no collision, and the goal reached at the
    final step of the protocol's horizon, with time to spare."""
    env = gym.make("ContinuumObstacles-v0").unwrapped
    task, spec = env.task, env.task.spec
    per_step = spec.kappa_rate_max * spec.dt
    rng = np.random.default_rng(11)
    for episode in range(8):
        start = task.kappa_from_unit(rng.random(3))
        row, corners = task.layout(start, np.random.default_rng(episode))
        env.reset(options={"kappa": start, "goal": row})
        steps = 0
        for a, b in zip(corners[:-1], corners[1:]):
            count = int(np.ceil(np.abs(b - a).max() / per_step - 1e-9))
            for _ in range(count):
                *_, terminated, _, info = env.step((b - a) / (count * per_step))
                steps += 1
                assert not terminated and not info["collision"]
        assert steps <= math.ceil(WITNESS_SHARE * task.horizon) + 2  # one step of rounding per leg
        for _ in range(task.horizon - steps):
            *_, terminated, _, info = env.step(np.zeros(3))
            assert not terminated
        assert info["is_success"] and info["distance"] < 1e-9


def test_a_collision_ends_the_episode_with_its_penalty():
    env = gym.make("ContinuumObstacles-v0")
    task = env.unwrapped.task
    goal = np.concatenate([task.tip_of(np.array([12.0, 12.0, 12.0])), [-0.03, 0.28, 0.5, 0.5, 0.5, -0.5]])
    obs, info = env.reset(options={"kappa": [0.0, 0.0, 0.0], "goal": goal})
    assert not info["collision"] and info["clearance"] > 0
    for step in range(100):  # bend toward -x, into the obstacle beside the tip
        obs, reward, terminated, truncated, info = env.step(np.ones(3))
        if terminated:
            break
    assert terminated and info["collision"] and info["clearance"] < 0
    assert info["reward_collision"] < -COLLISION_PENALTY and not info["is_success"]
    assert reward == pytest.approx(sum(v for k, v in info.items() if k.startswith("reward_")))


def test_mujoco_obstacles_push_the_robot_back():
    """The same commands into an obstacle: the exact model passes through it, the MuJoCo chain's
    links touch the obstacle's geom and are held outside (much less penetration)."""
    goal_row = None
    depth = {}
    for backend in ("kinematic", "mujoco"):
        env = gym.make("ContinuumObstacles-v0", backend=backend, max_episode_steps=400).unwrapped
        task = env.task
        if goal_row is None:
            goal_row = np.concatenate([task.tip_of(np.array([12.0, 12.0, 12.0])), [-0.035, 0.26, 0.5, 0.5, 0.5, -0.5]])
        env.reset(options={"kappa": [0.0, 0.0, 0.0], "goal": goal_row})
        clearances = []
        for _ in range(40):  # keep pushing after the contact
            *_, info = env.step(np.ones(3))
            clearances.append(info["clearance"])
        depth[backend] = -min(clearances)
    assert depth["kinematic"] > 0.015           # 1.5 cm deep into the obstacle
    assert depth["mujoco"] < 0.25 * depth["kinematic"]


# -- evaluation -----------------------------------------------------------------------------------
def test_evaluation_keeps_the_task_and_its_records(tmp_path):
    protocol = EvalProtocol(episodes=12)
    result = evaluate_policy(JacobianController(task=PoseTask()), protocol, task="pose")
    assert result.extras["angle_error"].shape == result.distance.shape
    # Success is the task's rule: both tolerances at the final step.
    expected = (result.distance[:, -1] < 0.01) & (np.abs(result.extras["angle_error"][:, -1]) < math.radians(5))
    np.testing.assert_array_equal(result.success_final, expected)
    paths = result.save(tmp_path)
    loaded = EvaluationResult.load(paths["npz"])
    assert loaded.task_name == "pose"
    np.testing.assert_array_equal(loaded.extras["angle_error"], result.extras["angle_error"])
    assert loaded.summary()["final_angle_error_deg"] == result.summary()["final_angle_error_deg"]
    # The same protocol draws the same episodes every time, per task.
    a, b = protocol.draw(TrackTask()), protocol.draw(TrackTask())
    np.testing.assert_array_equal(a[1], b[1])
    # ... drawn once and remembered, read-only so that no caller can change them for the next.
    assert a[1] is b[1] and not a[1].flags.writeable and not a[0].flags.writeable
    with pytest.raises(ValueError):
        a[1][0, 0] = 1.0


# -- every command per task id ----------------------------------------------------------------------
def _cli(cwd, *args):
    return cli_ok(*args, cwd=cwd)


PPO_TINY = ["--algo", "ppo", "--set", "n_envs=4", "--set", "n_steps=64", "--set", "batch_size=64",
            "--set", "net_arch=[16]", "--set", "n_epochs=1"]


@pytest.mark.slow
@pytest.mark.parametrize("env_id", ["ContinuumPose-v0", "ContinuumTrack-v0", "ContinuumReach3D-v0"])
def test_train_evaluate_gap_and_render_run_per_task_id(env_id, tmp_path):
    _cli(tmp_path, "train", "--env", env_id, "--steps", "256", *PPO_TINY, "--out", "runs", "--no-progress",
         "--eval-episodes", "2", "--eval-freq", "256")
    (run,) = (tmp_path / "runs").iterdir()
    assert run.name.startswith(env_id)
    import yaml

    assert yaml.safe_load((run / "config.yaml").read_text())["env_id"] == env_id
    task_column = {"ContinuumPose-v0": "final angle err.", "ContinuumTrack-v0": "tracking err. mean mm",
                   "ContinuumReach3D-v0": "final dist. mean mm"}[env_id]
    text = _cli(tmp_path, "evaluate", str(run), "--episodes", "3", "--horizon", "5")
    assert "| kinematic | 3 |" in text and task_column in text
    text = _cli(tmp_path, "gap", str(run), "--rungs", "default", "--episodes", "3", "--horizon", "5")
    assert "mujoco:default" in text and task_column in text
    _cli(tmp_path, "render", str(run), "--side-by-side", "--episodes", "1", "--horizon", "3", "--frames-per-step", "1",
         "--format", "gif", "--width", "160", "--height", "120", "--no-progress")
    assert len(list((run / "videos").glob("*.gif"))) == 1


@pytest.mark.slow
def test_the_benchmark_runs_on_another_task(tmp_path):
    text = _cli(tmp_path, "benchmark", "--env", "ContinuumTrack-v0", "--algos", "ppo", "--seeds", "1", "--steps", "256",
                *PPO_TINY[2:], "--episodes", "5", "--rungs", "default", "--workers", "2", "--out", "bench")
    assert "| jacobian |" in text and "| hysteresis |" in text and "tracking error mean mm" in text
    import json

    table = json.loads((tmp_path / "bench" / "leaderboard.json").read_text())
    assert set(table["rows"]) == {"ppo", "jacobian", "dls_nullspace", "hysteresis", "hysteresis_gravity"}
    record = json.loads((tmp_path / "bench" / "trials" / "ppo__seed0" / "trial.json").read_text())
    assert record["trial"]["env_id"] == "ContinuumTrack-v0" and record["summaries"][0]["task"] == "track"


def test_a_baseline_that_does_not_apply_to_the_task_is_one_line():
    from continuum_mj.reports.leaderboard import plan_trials

    with pytest.raises(ValueError, match="baseline 'oracle' does not apply to ContinuumPose-v0"):
        plan_trials(["ppo"], 1, baselines=["oracle"], env_id="ContinuumPose-v0")


@pytest.mark.parametrize("name, env_id", [("ppo_pose", "ContinuumPose-v0"), ("ppo_track", "ContinuumTrack-v0"),
                                          ("ppo_obstacles", "ContinuumObstacles-v0"),
                                          ("ppo_reach3d", "ContinuumReach3D-v0")])
def test_each_task_ships_a_policy_that_loads_without_pickle_and_does_its_task(name, env_id):
    from continuum_mj.policies.loading import load_policy

    policy = load_policy(f"shipped:{name}")
    assert policy.config["env_id"] == env_id and policy.env_kwargs["task"] == ENV_IDS[env_id]
    result = evaluate_policy(policy.model, EvalProtocol(episodes=50), **policy.env_kwargs)
    summary = result.summary()
    if env_id == "ContinuumTrack-v0":
        assert summary["tracking_error_mm"]["mean"] <= 5.0
    elif env_id == "ContinuumObstacles-v0":
        assert summary["success_final"]["value"] >= 0.8 and summary["collisions"]["value"] <= 0.1
    else:
        assert summary["success_final"]["value"] >= 0.85  # (the README's 1,000-episode figures are higher)


@pytest.mark.parametrize("name, key, statistic, title", [
    ("ppo_track", "tracking_error_mm", "mean", "tracking error mean mm"),
    ("ppo_obstacles", "collisions", "value", "episodes with a collision")])
def test_a_methods_table_of_a_task_with_its_own_headline_has_it_beside_success(name, key, statistic, title, tmp_path):
    from continuum_mj.policies.loading import load_policy
    from continuum_mj.reports.methods import run_methods, write_methods

    protocol = EvalProtocol(episodes=3, horizon=40)
    table = run_methods({"shipped": [f"shipped:{name}"] * 2}, ("default",), protocol)
    metric = table["methods"]["shipped"]["task_metric"]
    policy = load_policy(f"shipped:{name}")
    direct = evaluate_policy(policy.model, protocol, **policy.env_kwargs).summary()
    assert metric["title"] == title and list(metric["models"]) == ["kinematic", "mujoco:default"]
    assert metric["models"]["kinematic"]["mean"] == pytest.approx(direct[key][statistic])
    text = write_methods(table, tmp_path)["md"].read_text()
    assert f"headline, {title}:" in text and text.count("| shipped | 2 |") == 2


def test_the_obstacles_are_read_from_an_observation_with_a_history():
    """A controller reads the obstacles from the observation's own columns: with the friction
    band's memory and past observations appended (a student's observation, which its DAgger
    teacher reads) the centres are the layout's, as without."""
    for history in (None, {"observations": 1, "travel": 64}):
        env = ContinuumVectorEnv(3, task="obstacles", history=history)
        obs, info = env.reset(seed=4)
        centres = env.task.obstacle_centres(info["goal"])
        np.testing.assert_allclose(env.task.observed_obstacles(obs), centres, atol=1e-6)
        env.close()
