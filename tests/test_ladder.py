"""The gap ladder: sensing on both backends and both env kinds, reachability, presets, CLI."""

import json
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

from continuum_mj import RobotSpec
from continuum_mj.backends.mujoco_model import PRESETS, preset_config
from continuum_mj.evaluation import EvalProtocol, evaluate_policy
from continuum_mj.ladder import LADDER, NAMES, in_ladder_order
from continuum_mj.reachability import physical_reach, protocol_reach
from continuum_mj.sensing import SensingConfig
from continuum_mj.tasks import ReachTask
from continuum_mj.vector_env import ContinuumReachVectorEnv

ROBOT = RobotSpec()
SENSING = dict(tip_noise=2.0, latency=2, curvature="commanded")


def test_ladder_keeps_the_first_four_and_ends_realistic():
    assert NAMES == ("ideal", "default", "gravity", "payload", "open_loop", "friction", "realistic")
    assert list(PRESETS) == list(NAMES)
    assert in_ladder_order(["realistic", "default", "friction", "default"]) == ["default", "friction", "realistic"]
    with pytest.raises(ValueError, match="unknown MuJoCo preset 'wobbly'"):
        in_ladder_order(["wobbly"])
    for rung in LADDER:
        preset_config(rung.name)  # every rung builds a valid config
        SensingConfig.from_fields(rung.sensing)
    # Each rung from open_loop on keeps the physics of the one before and adds to it.
    for lower, higher in zip(LADDER[4:], LADDER[5:]):
        assert preset_config(higher.name).feedback_gain == 0.0
        assert preset_config(higher.name).tendon_friction >= preset_config(lower.name).tendon_friction * 0.5
    realistic = preset_config("realistic")
    assert realistic.tendon_friction > 0 and realistic.actuator_lag > 0 and realistic.tip_mass > 0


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
        kwargs["preset"] = "open_loop"  # the measured curvature differs from the command there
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
                                             ("mujoco", dict(preset="realistic"))])
def test_gymnasium_checker_passes_with_a_sensor(backend, kwargs):
    from gymnasium.utils.env_checker import check_env

    check_env(gym.make("ContinuumReach-v0", backend=backend, **kwargs).unwrapped, skip_render_check=True)


def test_measured_curvature_is_shown_with_the_latency():
    env = gym.make("ContinuumReach-v0", backend="mujoco", preset="open_loop",
                   sensing=dict(latency=1, curvature="measured")).unwrapped
    task = ReachTask(ROBOT)
    steps = rollout(env, seed=0)
    for t in range(1, len(steps)):
        np.testing.assert_allclose(task.decode(steps[t][0])["kappa"], steps[t - 1][1]["kappa"], atol=2e-6)


def test_realistic_preset_brings_its_sensing_and_it_can_be_changed():
    env = gym.make("ContinuumReach-v0", backend="mujoco", preset="realistic").unwrapped
    assert env.sensing == SensingConfig(tip_noise=1.0, latency=1, curvature="commanded")
    env = gym.make("ContinuumReach-v0", backend="mujoco", preset="realistic", sensing={"latency": 0}).unwrapped
    assert env.sensing == SensingConfig(tip_noise=1.0, latency=0, curvature="commanded")
    assert gym.make("ContinuumReach-v0", backend="kinematic").unwrapped.sensing.ideal


@pytest.mark.parametrize("backend, autoreset", [("kinematic", "next_step"), ("kinematic", "same_step"),
                                                 ("mujoco", "next_step")])
def test_vector_env_with_a_sensor_matches_single_envs(backend, autoreset):
    n, horizon = 3, 5
    kwargs = dict(backend=backend, sensing=SENSING)
    if backend == "mujoco":
        kwargs["preset"] = "realistic"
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
    protocol = EvalProtocol(episodes=24, seed=3)
    result = protocol_reach(ROBOT, preset_config("realistic"), protocol)
    assert result.fraction >= 0.95
    assert np.all(result.residual[result.reachable] < 1e-3)
    # The soft silicone arm without shape feedback cannot hold itself up: most goals are out of reach.
    limp = protocol_reach(ROBOT, preset_config("open_loop", material="silicone_br2"), protocol)
    assert limp.fraction < 0.5
    # A goal the kinematic model reaches only through a shape the loaded robot sags away from:
    _, goals, witnesses = protocol.episodes_with_witnesses(ROBOT)
    heavy = physical_reach(ROBOT, preset_config("open_loop", tip_mass=0.2), goals[:6], witnesses[:6])
    assert heavy.fraction < 1.0


def test_gap_report_lists_the_ladder_in_order_with_reachability(tmp_path):
    from continuum_mj.baselines import JacobianController
    from continuum_mj.gap import run_gap, write_gap_report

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
    from continuum_mj.baselines import JacobianController

    protocol = EvalProtocol(episodes=5, horizon=8)
    policy = JacobianController(ROBOT)
    kwargs = dict(backend="kinematic", sensing=dict(tip_noise=3.0))
    a = evaluate_policy(policy, protocol, **kwargs)
    b = evaluate_policy(policy, protocol, batch_size=2, **kwargs)
    np.testing.assert_array_equal(a.distance, b.distance)
    clean = evaluate_policy(policy, protocol, backend="kinematic")
    assert not np.array_equal(a.distance, clean.distance)  # the policy saw the noise


def cli(*args):
    return subprocess.run([sys.executable, "-m", "continuum_mj.cli", *args], capture_output=True, text=True)


@pytest.mark.parametrize("args, message", [
    (["gap", "shipped", "--physics", "tip_mass=-1"], "tip_mass must be a number >= 0 (kg)"),
    (["gap", "shipped", "--physics", "wobble=1"], "unknown physics key(s) ['wobble']"),
    (["gap", "shipped", "--physics", "tip_mass"], "--physics takes key=value"),
    (["evaluate", "shipped", "--backend", "mujoco", "--physics", "tendon_friction=nan"], "tendon_friction"),
    (["evaluate", "shipped", "--physics", "tip_mass=0.01"], "apply to the MuJoCo backend"),
    (["render", "shipped", "--backend", "mujoco", "--sensing", "latency=-2"], "latency must be an integer >= 0"),
    (["main", "--use-shipped", "--sensing", "blur=2"], "unknown sensing key(s) ['blur']"),
    (["sweep", "shipped", "--param", "wobble", "--values", "1"], "unknown sweep parameter 'wobble'"),
    (["sweep", "shipped", "--param", "tip_mass", "--values", "0", "abc"], "tip_mass must be a number"),
    (["sweep", "shipped", "--param", "tip_mass", "--values", "0.01", "--backend", "kinematic"],
     "sweep it with --backend mujoco"),
])
def test_cli_bad_physics_and_sensing_exit_2_with_one_line_and_write_nothing(tmp_path, args, message):
    out = tmp_path / "out"
    result = cli(*args, "--out", str(out))
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], result.stderr
    assert not out.exists()


def test_cli_sweep_writes_table_figure_and_pairs_values(tmp_path):
    result = cli("sweep", "shipped", "shipped:ddpg_precise", "--param", "latency", "--values", "0", "3",
                 "--rung", "default", "--episodes", "4", "--horizon", "20", "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    document = json.loads((tmp_path / "sweep.json").read_text())
    assert document["values"] == [0, 3] and len(document["rows"]) == 4  # two runs overlaid
    assert [r["run"] for r in document["rows"]] == ["ddpg_fast"] * 2 + ["ddpg_precise"] * 2
    assert document["rows"][0]["success_diff_vs_first"] == 0.0
    assert (tmp_path / "figures" / "sweep_latency.png").is_file()
    header, *lines = (tmp_path / "sweep.csv").read_text().splitlines()
    assert header.startswith("run,param,value,success") and len(lines) == 4 and ",latency,3," in lines[1]


def test_info_lists_every_preset_on_one_line():
    result = cli("info")
    assert result.returncode == 0
    for name in NAMES:
        assert sum(line.strip().startswith(name + " ") for line in result.stdout.splitlines()) == 1


def test_training_env_takes_the_sensor_and_the_policy_keeps_it(tmp_path):
    from continuum_mj.cli import _train_config, build_parser
    from continuum_mj.training import make_vec_env

    args = build_parser().parse_args(["train", "--sensing", "latency=1", "--sensing", "tip_noise=0.5"])
    config = _train_config(args)
    assert config.hyperparams["env_kwargs"]["sensing"] == {"latency": 1, "tip_noise": 0.5}
    assert config.hyperparams["env_kwargs"]["reward"] == "bonus"  # the preset's keys are kept
    env = make_vec_env(config, None)
    assert env.venv.venv.sensing == SensingConfig(tip_noise=0.5, latency=1)  # VecMonitor > Sb3VecEnv > ours
    with pytest.raises(ValueError, match="latency must be an integer"):
        _train_config(build_parser().parse_args(["train", "--sensing", "latency=x"]))
