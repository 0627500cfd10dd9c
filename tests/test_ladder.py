"""The gap ladder: its rungs (and your own), sensing on both backends and both env kinds, reachability, CLI."""

import json

import gymnasium as gym
import numpy as np
import pytest
from conftest import cli_ok

from continuum_mj import RobotSpec
from continuum_mj.backends.mujoco_model import rung_config
from continuum_mj.control.baselines import JacobianController
from continuum_mj.control.reachability import physical_reach, protocol_reach
from continuum_mj.envs.sensing import SensingConfig
from continuum_mj.envs.vector import ContinuumReachVectorEnv
from continuum_mj.evaluation.protocol import EvalProtocol, evaluate_policy
from continuum_mj.ladder import LADDER, NAMES, Rung, as_rung, in_ladder_order
from continuum_mj.tasks import ReachTask

ROBOT = RobotSpec()
SENSING = dict(tip_noise=2.0, latency=2, curvature="commanded")


def test_ladder_keeps_the_first_four_and_ends_realistic():
    assert NAMES == ("ideal", "default", "gravity", "payload", "open_loop", "friction", "realistic")
    assert in_ladder_order(["realistic", "default", "friction", "default"]) == ["default", "friction", "realistic"]
    with pytest.raises(ValueError, match="unknown rung 'wobbly'"):
        in_ladder_order(["wobbly"])
    for rung in LADDER:
        rung_config(rung.name)  # every rung builds a valid config
        SensingConfig.from_fields(rung.sensing)
    # Each rung from open_loop on keeps the physics of the one before and adds to it.
    for lower, higher in zip(LADDER[4:], LADDER[5:]):
        assert rung_config(higher.name).feedback_gain == 0.0
        assert rung_config(higher.name).tendon_friction >= rung_config(lower.name).tendon_friction * 0.5
    realistic = rung_config("realistic")
    assert realistic.tendon_friction > 0 and realistic.actuator_lag > 0 and realistic.tip_mass > 0


STIFF = Rung("stiff", "default, twice as stiff, with 1 mm tip noise", {"bending_stiffness": 0.04},
             {"tip_noise": 1.0})


def test_a_custom_rung_goes_wherever_a_name_does():
    """Your own Rung is resolved once by the env and shared by its backend and its sensor, on
    both envs, the evaluation (whose records carry its name and physics) and the dm_env."""
    from continuum_mj.envs.dm_env import load

    env = gym.make("ContinuumReach-v0", backend="mujoco", rung=STIFF).unwrapped
    assert env.rung is STIFF and env.backend.config.bending_stiffness == 0.04 and env.sensing.tip_noise == 1.0
    vec = ContinuumReachVectorEnv(2, "mujoco", rung=STIFF)
    assert vec.rung is STIFF and vec.backend.config.bending_stiffness == 0.04 and vec.sensing.tip_noise == 1.0
    result = evaluate_policy(JacobianController(), EvalProtocol(episodes=2, horizon=20),
                             backend="mujoco", rung=STIFF)
    assert result.rung == "stiff" and result.label == "mujoco:stiff"
    assert result.summary()["physics"]["bending_stiffness"] == 0.04 and result.summary()["sensing"]["tip_noise"] == 1.0
    assert load(STIFF).physics.model.jnt_stiffness.sum() > 1.5 * load("default").physics.model.jnt_stiffness.sum()
    assert as_rung(None).name == "default" and as_rung("realistic") is LADDER[-1]
    assert as_rung({"tip_mass": 0.01}).physics == {"tip_mass": 0.01}
    assert gym.make("ContinuumReach-v0").unwrapped.rung is None  # the kinematic model has none


def test_preset_is_the_old_name_of_rung_for_one_version():
    with pytest.warns(DeprecationWarning, match="preset= is now rung="):
        env = gym.make("ContinuumReach-v0", backend="mujoco", preset="gravity").unwrapped
    assert env.rung.name == "gravity"
    with pytest.warns(DeprecationWarning, match="preset= is now rung="):
        result = evaluate_policy(JacobianController(), EvalProtocol(episodes=2, horizon=20),
                                 backend="mujoco", preset="payload")
    assert result.rung == "payload"
    with pytest.raises(ValueError, match="give rung= only"):
        gym.make("ContinuumReach-v0", backend="mujoco", rung="gravity", preset="gravity")


def rollout(env, seed, steps=12):
    rng = np.random.default_rng(1)
    obs, info = env.reset(seed=seed)
    out = [(obs, info)]
    for _ in range(steps):
        obs, _, _, _, info = env.step(rng.uniform(-1, 1, 3).astype(np.float32))
        out.append((obs, info))
    return out


@pytest.mark.parametrize("backend", ["kinematic", "mujoco"])
def test_sensor_latency_noise_and_commanded_curvature(backend):
    kwargs = dict(backend=backend, sensing=SENSING)
    if backend == "mujoco":
        kwargs["rung"] = "open_loop"  # the measured curvature differs from the command there
    env = gym.make("ContinuumReach-v0", **kwargs).unwrapped
    task = ReachTask(ROBOT)
    steps = rollout(env, seed=3, steps=40)
    noise = []
    for t, (obs, info) in enumerate(steps):
        seen = task.decode(obs)
        # The tip shown is the true tip of 2 steps before (the start's at first), plus noise.
        earlier = steps[max(0, t - 2)][1]["tip"]
        noise.append(seen["tip"] - earlier)
        np.testing.assert_allclose(seen["error"], seen["goal"] - seen["tip"], atol=1e-5)
        np.testing.assert_allclose(seen["kappa"], info["kappa_cmd"], atol=1e-5)  # only the command is known
        # info stays the truth.
        assert info["distance"] == pytest.approx(np.linalg.norm(info["goal"] - info["tip"]))
    noise = np.array(noise) * 1000
    assert 1.2 < noise.std() < 2.8 and abs(noise.mean()) < 1.0  # sigma = 2 mm per axis
    # Same seed, same noise; another seed, other noise.
    again = rollout(gym.make("ContinuumReach-v0", **kwargs).unwrapped, seed=3, steps=40)
    np.testing.assert_array_equal(np.array([o for o, _ in steps]), np.array([o for o, _ in again]))
    other = rollout(gym.make("ContinuumReach-v0", **kwargs).unwrapped, seed=4, steps=40)
    assert not np.array_equal(steps[1][0], other[1][0])


@pytest.mark.parametrize("backend, kwargs", [("kinematic", dict(sensing=SENSING)),
                                             ("mujoco", dict(rung="realistic"))])
def test_gymnasium_checker_passes_with_a_sensor(backend, kwargs):
    from gymnasium.utils.env_checker import check_env

    check_env(gym.make("ContinuumReach-v0", backend=backend, **kwargs).unwrapped, skip_render_check=True)


def test_measured_curvature_is_shown_with_the_latency():
    env = gym.make("ContinuumReach-v0", backend="mujoco", rung="open_loop",
                   sensing=dict(latency=1, curvature="measured")).unwrapped
    task = ReachTask(ROBOT)
    steps = rollout(env, seed=0)
    for t in range(1, len(steps)):
        np.testing.assert_allclose(task.decode(steps[t][0])["kappa"], steps[t - 1][1]["kappa"], atol=2e-6)


def test_realistic_rung_brings_its_sensing_and_it_can_be_changed():
    env = gym.make("ContinuumReach-v0", backend="mujoco", rung="realistic").unwrapped
    assert env.sensing == SensingConfig(tip_noise=1.0, latency=1, curvature="commanded")
    env = gym.make("ContinuumReach-v0", backend="mujoco", rung="realistic", sensing={"latency": 0}).unwrapped
    assert env.sensing == SensingConfig(tip_noise=1.0, latency=0, curvature="commanded")
    assert gym.make("ContinuumReach-v0", backend="kinematic").unwrapped.sensing.ideal


@pytest.mark.parametrize("backend, autoreset", [("kinematic", "next_step"), ("kinematic", "same_step"),
                                                 ("mujoco", "next_step")])
def test_vector_env_with_a_sensor_matches_single_envs(backend, autoreset):
    n, horizon = 3, 5
    kwargs = dict(backend=backend, sensing=SENSING)
    if backend == "mujoco":
        kwargs["rung"] = "realistic"
        kwargs["sensing"] = {}
    vec = ContinuumReachVectorEnv(n, max_episode_steps=horizon, autoreset_mode=autoreset, **kwargs)
    singles = [gym.make("ContinuumReach-v0", max_episode_steps=horizon, **kwargs) for _ in range(n)]
    obs, _ = vec.reset(seed=11)
    expected = [env.reset(seed=11 + i)[0] for i, env in enumerate(singles)]
    np.testing.assert_allclose(obs, np.array(expected), rtol=2e-7, atol=1e-6)
    rng = np.random.default_rng(2)
    ended = [False] * n
    for _ in range(13):  # two autoresets each
        actions = rng.uniform(-1, 1, (n, 3)).astype(np.float32)
        obs, *_ = vec.step(actions)
        for i, env in enumerate(singles):
            if autoreset == "next_step" and ended[i]:
                single_obs, _ = env.reset()
                ended[i] = False
            else:
                single_obs, _, te, tr, _ = env.step(actions[i])
                if autoreset == "same_step" and (te or tr):
                    single_obs, _ = env.reset()
                ended[i] = te or tr
            np.testing.assert_allclose(obs[i], single_obs, rtol=2e-7, atol=1e-6)


@pytest.mark.parametrize("fields, message", [
    (dict(tip_noise=-1), r"tip_noise must be a number >= 0"),
    (dict(latency=1.5), "latency must be an integer"),
    (dict(latency=-1), "latency must be an integer >= 0"),
    (dict(curvature="guessed"), "curvature must be one of"),
    (dict(blur=1), r"unknown sensing key\(s\) \['blur'\]"),
])
def test_bad_sensing_options(fields, message):
    with pytest.raises(ValueError, match=message):
        gym.make("ContinuumReach-v0", backend="kinematic", sensing=fields)


def test_reachability_finds_loaded_goals_and_rejects_what_a_limp_robot_cannot_reach():
    protocol, task = EvalProtocol(episodes=24, seed=3), ReachTask(ROBOT)
    result = protocol_reach(task, rung_config("realistic"), protocol)
    assert result.fraction >= 0.95
    assert np.all(result.residual[result.reachable] < 1e-3)
    # The soft silicone arm without shape feedback cannot hold itself up: most goals are out of reach.
    limp = protocol_reach(task, rung_config("open_loop", material="silicone_br2"), protocol)
    assert limp.fraction < 0.5
    # A goal the kinematic model reaches only through a shape the loaded robot sags away from:
    _, goals, options = protocol.draw(task)
    witnesses = options["goal_kappa"]
    heavy = physical_reach(ROBOT, rung_config("open_loop", tip_mass=0.2), goals[:6], witnesses[:6])
    assert heavy.fraction < 1.0


def test_static_search_holds_pose_goals_and_each_task_says_what_it_looks_for():
    from continuum_mj.backends.batched import MujocoBatch
    from continuum_mj.control.reachability import static_config
    from continuum_mj.tasks import make_task

    protocol, physics = EvalProtocol(episodes=8, seed=3), rung_config("realistic")
    pose = protocol_reach(make_task("pose", ROBOT), physics, protocol)
    _, goals, _ = protocol.draw(make_task("pose", ROBOT))
    assert pose.fraction == 1.0
    # The commands found hold the tip pose itself, its angle too (1 mm as L theta: 0.19 degrees).
    batch = MujocoBatch(ROBOT, len(goals), static_config(physics))
    try:
        batch.reset(np.arange(len(goals)), pose.kappa)
        for _ in range(30):
            batch.step(np.zeros_like(pose.kappa))
        assert np.linalg.norm(batch.tip_position - goals[:, :2], axis=1).max() < 1e-3
        assert np.abs(batch.tip_angle - goals[:, 2]).max() * ROBOT.total_length < 1e-3
    finally:
        batch.close()
    # A loaded arm without shape feedback holds a few of the tip points (7 of 24) and fewer of
    # the poses (5): the angle is searched too.
    heavy = rung_config("open_loop", tip_mass=0.1)
    point = protocol_reach(ReachTask(ROBOT), heavy, EvalProtocol(episodes=24, seed=3))
    posed = protocol_reach(make_task("pose", ROBOT), heavy, EvalProtocol(episodes=24, seed=3))
    assert 0.0 < posed.fraction < point.fraction
    # Obstacles: their goal points (the obstacles left out, said in the table's row); tracking: none.
    obstacles = make_task("obstacles", ROBOT)
    found = protocol_reach(obstacles, physics, EvalProtocol(episodes=4, seed=3))
    assert found.fraction == 1.0 and obstacles.static_reach_note
    assert static_config(rung_config("default").replace(obstacles=3, obstacle_radius=0.015)).obstacles == 0
    assert protocol_reach(make_task("track", ROBOT), physics, protocol) is None
    with pytest.raises(ValueError, match="static-search goals must have 2 numbers"):
        physical_reach(ROBOT, physics, np.zeros((2, 4)), np.zeros((2, 3)))


def test_gap_report_lists_the_ladder_in_order_with_reachability(tmp_path):
    from continuum_mj.control.baselines import JacobianController
    from continuum_mj.reports.gap import run_gap, write_gap_report

    protocol = EvalProtocol(episodes=4, horizon=10)
    results = run_gap(JacobianController(ROBOT), ["realistic", "default", "open_loop"], protocol)
    assert [r.label for r in results] == ["kinematic", "mujoco:default", "mujoco:open_loop", "mujoco:realistic"]
    paths = write_gap_report([results], tmp_path, ["jacobian"])
    report = json.loads(paths["json"].read_text())
    summaries = report["reports"][0]["summaries"]
    assert summaries[0]["goals_reachable"] is None
    assert all(s["goals_reachable"]["value"] >= 0.75 for s in summaries[1:])
    assert summaries[3]["sensing"]["latency"] == 1 and summaries[3]["physics"]["tendon_friction"] > 0
    assert "goals reachable" in paths["md"].read_text()


def test_evaluation_with_noise_is_paired_and_independent_of_batching():
    from continuum_mj.control.baselines import JacobianController

    protocol = EvalProtocol(episodes=5, horizon=8)
    policy = JacobianController(ROBOT)
    kwargs = dict(backend="kinematic", sensing=dict(tip_noise=3.0))
    a = evaluate_policy(policy, protocol, **kwargs)
    b = evaluate_policy(policy, protocol, batch_size=2, **kwargs)
    np.testing.assert_array_equal(a.distance, b.distance)
    clean = evaluate_policy(policy, protocol, backend="kinematic")
    assert not np.array_equal(a.distance, clean.distance)  # the policy saw the noise




def test_cli_sweep_writes_table_figure_and_pairs_values(tmp_path):
    cli_ok("sweep", "shipped", "shipped:ddpg_precise", "--param", "latency", "--values", "0", "3",
           "--rung", "default", "--episodes", "4", "--horizon", "20", "--out", tmp_path)
    document = json.loads((tmp_path / "sweep.json").read_text())
    assert document["values"] == [0, 3] and len(document["rows"]) == 4  # two runs overlaid
    assert [r["run"] for r in document["rows"]] == ["ddpg_fast"] * 2 + ["ddpg_precise"] * 2
    assert document["rows"][0]["success_diff_vs_first"] == 0.0
    assert (tmp_path / "figures" / "sweep_latency.png").is_file()
    header, *lines = (tmp_path / "sweep.csv").read_text().splitlines()
    assert header.startswith("run,param,value,success") and len(lines) == 4 and ",latency,3," in lines[1]


def test_info_lists_every_rung_on_one_line():
    stdout = cli_ok("info")
    for name in NAMES:
        assert sum(line.strip().startswith(name + " ") for line in stdout.splitlines()) == 1


def test_training_env_takes_the_sensor_and_the_policy_keeps_it(tmp_path):
    from continuum_mj.cli import _train_config, build_parser
    from continuum_mj.learning.training import make_vec_env

    args = build_parser().parse_args(["train", "--sensing", "latency=1", "--sensing", "tip_noise=0.5"])
    config = _train_config(args)
    assert config.hyperparams["env_kwargs"]["sensing"] == {"latency": 1, "tip_noise": 0.5}
    assert config.hyperparams["env_kwargs"]["reward"] == "bonus"  # the preset's keys are kept
    env = make_vec_env(config, None)
    assert env.venv.venv.sensing == SensingConfig(tip_noise=0.5, latency=1)  # VecMonitor > Sb3VecEnv > ours
    with pytest.raises(ValueError, match="latency must be an integer"):
        _train_config(build_parser().parse_args(["train", "--sensing", "latency=x"]))
