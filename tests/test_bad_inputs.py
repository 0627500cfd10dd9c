"""The bad-input battery: every case is one clear line naming the problem, and nothing written.

One table, one parametrised test per layer: the Python API (env arguments, reset options,
actions, RobotSpec, MujocoConfig, sensing, result files) raises a one-line ValueError /
FileNotFoundError; every command exits 2 with one line on stderr and leaves no ``--out``.
"""

import shutil
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from conftest import run_cli, run_cli_here

import continuum_mj
from continuum_mj import RobotSpec
from continuum_mj.backends.mujoco_model import MujocoConfig, rung_config
from continuum_mj.envs.env import ContinuumReachEnv
from continuum_mj.envs.vector import ContinuumReachVectorEnv
from continuum_mj.evaluation.protocol import EvalProtocol, EvaluationResult
from continuum_mj.learning.config import TrainConfig
from continuum_mj.policies.ensemble import make_ensemble
from continuum_mj.policies.files import shipped_policy_dir
from continuum_mj.policies.loading import load_policy
from continuum_mj.reports.outputs import record_owner


def make(**kwargs):
    return gym.make("ContinuumReach-v0", **kwargs).unwrapped


def reset(options, **kwargs):
    return make(**kwargs).reset(seed=0, options=options)


def step(action):
    env = make()
    env.reset(seed=0)
    return env.step(action)


API = [
    ("backend name", lambda: make(backend="quantum"), "unknown backend 'quantum'"),
    ("randomize key", lambda: make(randomize={"wobble": [0, 1]}), "unknown randomize key(s) ['wobble']"),
    ("history key", lambda: make(history={"frames": 2}), "unknown history key(s) ['frames']"),
    ("history first", lambda: make(history={"first": 2}), "history.first must be"),
    ("observation mode", lambda: make(observation="pixels"), "observation must be one of"),
    ("reward mode", lambda: make(reward="joy"), "reward must be one of"),
    ("tolerance", lambda: make(tolerance=-0.01), "tolerance must be a positive number"),
    ("rung on kinematic", lambda: make(rung="gravity"), "the kinematic backend takes none"),
    ("unknown rung", lambda: make(backend="mujoco", rung="wobbly"), "unknown rung 'wobbly'"),
    ("render mode", lambda: ContinuumReachEnv(render_mode="human"), "render_mode must be one of"),
    ("physics key", lambda: make(backend="mujoco", mujoco_options={"wobble": 1}), "unknown physics key(s)"),
    ("physics value", lambda: make(backend="mujoco", mujoco_options={"tip_mass": -1}), "tip_mass must be"),
    ("sensing key", lambda: make(sensing={"blur": 1}), "unknown sensing key(s) ['blur']"),
    ("sensing latency", lambda: make(sensing={"latency": -1}), "latency must be an integer >= 0"),
    ("sensing curvature", lambda: make(sensing={"curvature": "guessed"}), "curvature must be one of"),
    ("sensing noise", lambda: make(sensing={"tip_noise": float("nan")}), "tip_noise must be a number"),
    ("reset kappa limits", lambda: reset({"kappa": [99, 0, 0]}), "outside the curvature limits"),
    ("reset kappa shape", lambda: reset({"kappa": [1, 2]}), "must have shape (3,)"),
    ("reset goal unreachable", lambda: reset({"goal": [1.0, 1.0]}), "outside the reachable task space"),
    ("reset goal NaN", lambda: reset({"goal": [float("nan"), 0.1]}), "goal must be finite"),
    ("reset goal shape", lambda: reset({"goal": [0.1, 0.1, 0.1]}), "reset option 'goal' must have shape (2,)"),
    ("reset goal as text", lambda: reset({"goal": "0.1,0.2"}), "reset option 'goal' must be numbers, got '0.1,0.2'"),
    ("reset option name", lambda: reset({"wobble": 1}), "unknown reset option(s) ['wobble']"),
    ("goal twice", lambda: reset({"goal": [0, 0.3], "goal_kappa": [0, 0, 0]}), "both give the goal"),
    ("goal_kappa limits", lambda: reset({"goal_kappa": [0, 0, 30]}), "goal_kappa"),
    ("action NaN", lambda: step(np.array([np.nan, 0, 0], np.float32)), "action must be finite"),
    ("action shape", lambda: step(np.zeros(2, np.float32)), "action must have shape (3,)"),
    ("robot sections", lambda: RobotSpec(n_sections=0), "n_sections must be >= 1"),
    ("robot lengths", lambda: RobotSpec(lengths=-0.1), "lengths must be positive"),
    ("robot limits", lambda: RobotSpec(kappa_min=5, kappa_max=1), "must be below kappa_max"),
    ("robot dt", lambda: RobotSpec(dt=0), "dt must be positive"),
    ("robot field", lambda: make(robot={"colour": "red"}), "unknown field(s) ['colour']"),
    ("links", lambda: MujocoConfig(links_per_section=0), "links_per_section must be an integer >= 1"),
    ("integrator", lambda: MujocoConfig(integrator="verlet"), "integrator must be one of"),
    ("material", lambda: rung_config("default", material="unobtainium"), "unknown material"),
    ("vector num_envs", lambda: ContinuumReachVectorEnv(0), "num_envs must be >= 1"),
    ("vector seeds", lambda: ContinuumReachVectorEnv(2).reset(seed=[1, 2, 3]), "seed must be an int or 2 seeds"),
    ("vector goal shape", lambda: ContinuumReachVectorEnv(2).reset(options={"goal": np.zeros((3, 2))}),
     "reset option 'goal' must have shape"),
    # A newcomer's mistakes (issue 35): the argument, what it takes and the value given.
    ("robot as a number", lambda: make(robot=5), "robot must be a robot description (a shipped name, a .yaml path), a RobotSpec, a dict of its fields or None, got 5 (int)"),
    ("robot as a name", lambda: make(robot="something"), "unknown robot 'something'; shipped: ['ftdcr_v4'"),
    ("tolerance as text", lambda: make(tolerance="1cm"), "tolerance must be a number of metres (1 cm is 0.01), "
                                                          "got '1cm' (str)"),
    ("tolerance in cm", lambda: make(tolerance=1), "tolerance 1 m is not below the robot's length 0.3 m"),
    ("tolerance zero", lambda: make(tolerance=0.0), "tolerance must be a positive number of metres"),
    ("physics as a list", lambda: make(backend="mujoco", mujoco_options=[("tip_mass", 0.01)]),
     "mujoco_options must be a dict of MujocoConfig fields or None, got [('tip_mass', 0.01)] (list)"),
    ("sensing as a number", lambda: make(sensing=1.0), "sensing must be a dict of SensingConfig fields"),
    ("terminate flag as text", lambda: make(terminate_on_success="yes"), "terminate_on_success must be True or False"),
    ("render width zero", lambda: make(render_mode="rgb_array", width=0), "width must be a whole number of pixels"),
    ("observation as a number", lambda: make(observation=3), "observation must be a string, got 3 (int)"),
    ("rung as a number", lambda: make(backend="mujoco", rung=7), "rung must be the name of a rung"),
    ("vector robot", lambda: ContinuumReachVectorEnv(2, robot=5), "robot must be a robot description"),
    ("step before reset", lambda: ContinuumReachEnv().step(np.zeros(3)), "call reset() before step()"),
    ("vector step before reset", lambda: gym.make_vec("ContinuumReach-v0", num_envs=2,
                                                      vectorization_mode="vector_entry_point").step(np.zeros((2, 3))),
     "call reset() before step()"),
    ("protocol seed", lambda: EvalProtocol(seed=-1), "the protocol's seed (--eval-seed) must be a whole number >= 0"),
    ("protocol horizon", lambda: EvalProtocol(horizon=0), "the protocol's horizon (--horizon) must be"),
    ("train seed", lambda: TrainConfig.resolve("ddpg", "fast", seed=-3), "--seed must be a whole number from 0"),
]


@pytest.mark.parametrize("call, message", [c[1:] for c in API], ids=[c[0] for c in API])
def test_api_bad_input_is_one_clear_line(call, message):
    with pytest.raises((ValueError, FileNotFoundError, gym.error.ResetNeeded)) as caught:
        call()
    text = str(caught.value)
    assert message in text and "\n" not in text, text


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """Broken inputs on disk: model zips, run configs, result files."""
    root = tmp_path_factory.mktemp("bad")
    shipped = shipped_policy_dir()
    (root / "notzip.zip").write_bytes(b"definitely not a zip")
    (root / "truncated.zip").write_bytes((shipped / "model.zip").read_bytes()[:100_000])
    (root / "bare").mkdir()
    shutil.copy(shipped / "model.zip", root / "bare" / "model.zip")  # no config.yaml beside it
    for name, config in (("corrupt_config", "algo: [unclosed"), ("config_no_algo", "seed: 0\n"),
                         ("mismatched", None)):
        run = root / name
        run.mkdir()
        shutil.copy(shipped / "model.zip", run / "model.zip")
        if config is None:  # a config for the 11-number observation beside 9-number weights
            text = (shipped / "config.yaml").read_text().replace("observation: default", "observation: precise")
            assert "observation: precise" in text
            (run / "config.yaml").write_text(text)
        else:
            (run / "config.yaml").write_text(config)
    make_ensemble(["shipped:ddpg_fast", "shipped:ppo_fast"], root / "tampered_ensemble")
    shutil.copy(shipped / "model.zip", root / "tampered_ensemble" / "members" / "1" / "model.zip")
    (root / "a_file").write_text("in the way")
    (root / "no_monitor").mkdir()
    (root / "cut_monitor").mkdir()
    (root / "cut_monitor" / "monitor.csv").write_text('#{"t_start": 0}\nr,l,t,is_success\n1.0,200')
    (root / "cut.npz").write_bytes(b"PK\x03\x04 cut short")
    (root / "owned").mkdir()  # a results folder of the shipped ddpg_fast
    record_owner(root / "owned", [load_policy("shipped")], "continuum-mj evaluate shipped")
    return root


CLI = [
    ("gap negative tip mass", ["gap", "shipped", "--physics", "tip_mass=-1"], 'tip_mass must be a number >= 0 (kg)'),
    ("gap physics syntax", ["gap", "shipped", "--physics", "tip_mass"], '--physics takes key=value'),
    ("evaluate friction nan", ['evaluate', 'shipped', '--backend', 'mujoco', '--physics', 'tendon_friction=nan'], 'tendon_friction'),
    ("sweep unknown parameter", ['sweep', 'shipped', '--param', 'wobble', '--values', '1'], "unknown sweep parameter 'wobble'"),
    ("sweep bad value", ['sweep', 'shipped', '--param', 'tip_mass', '--values', '0', 'abc'], 'tip_mass must be a number'),
    ("sweep physics on kinematic", ['sweep', 'shipped', '--param', 'tip_mass', '--values', '0.01', '--backend', 'kinematic'], 'sweep it with --backend mujoco'),
    ("train unknown key", ["train", "--set", "foo=1"], "unknown hyperparameter 'foo'"),
    ("train gamma", ["train", "--set", "gamma=2"], "gamma must be a number > 0 and <= 1"),
    ("train rate type", ["train", "--set", "learning_rate=abc"], "learning_rate must be a number"),
    ("train layer width", ["train", "--set", "net_arch=[0]"], "net_arch width must be an integer >= 1"),
    ("train set syntax", ["train", "--set", "gamma"], "--set takes key=value"),
    ("train sensing", ["train", "--sensing", "latency=x"], "latency must be an integer"),
    ("train resume", ["train", "--resume", "{root}/nothing_here"], "cannot resume"),
    ("train randomize range", ["train", "--preset", "fast_dr", "--set", "randomize={{backlash: [3, 1]}}"],
     "randomize.backlash: low 3.0 is above high 1.0"),
    ("train randomize on MuJoCo", ["train", "--preset", "fast_dr", "--backend", "mujoco"],
     "randomize applies to the kinematic backend"),
    ("train history", ["train", "--set", "env_kwargs={{history: {{actions: -1}}}}"], "history.actions must be"),
    ("train lstm width on ppo", ["train", "--algo", "ppo", "--set", "lstm_hidden_size=64"],
     "lstm_hidden_size is the width of ppo_lstm's LSTM; ppo has none"),
    ("train lstm width", ["train", "--algo", "ppo_lstm", "--set", "lstm_hidden_size=0"],
     "lstm_hidden_size must be an integer >= 1"),
    ("train policy class", ["train", "--algo", "ppo_lstm", "--set", "policy=MlpPolicy"],
     "policy of ppo_lstm is 'MlpLstmPolicy', got 'MlpPolicy'"),
    ("train init and algo", ["train", "--init", "shipped", "--algo", "sac"], "--init takes the algorithm"),
    ("train init buffer alone", ["train", "--init-buffer"], "--init-buffer needs --init"),
    ("train init buffer, no checkpoint", ["train", "--init", "shipped", "--init-buffer"],
     "has no checkpoint with a replay buffer"),
    ("benchmark algorithm", ["benchmark", "--algos", "ddpg", "ddpg"], "lists an algorithm twice"),
    ("benchmark seeds", ["benchmark", "--seeds", "-1"], "--seeds must be a number of seeds"),
    ("benchmark nothing", ["benchmark", "--seeds", "0", "--no-baselines"], "nothing to run: --seeds 0"),
    ("benchmark steps", ["benchmark", "--steps", "-5"], "--steps must be a positive"),
    ("benchmark preset", ["benchmark", "--algos", "ppo", "--preset", "paper"],
     "unknown training preset 'paper' for ppo"),
    ("benchmark override", ["benchmark", "--algos", "ppo", "--set", "learning_starts=10"],
     "unknown hyperparameter 'learning_starts' for ppo"),
    ("benchmark workers", ["benchmark", "--workers", "0"], "--workers must be a positive"),
    ("benchmark address syntax", ["benchmark", "--address", "somewhere"], "--address takes HOST:PORT"),
    ("benchmark no cluster", ["benchmark", "--address", "127.0.0.1:9"], "no Ray cluster answers at 127.0.0.1:9"),
    ("methods syntax", ["methods", "--method", "shipped"], "--method takes NAME=RUN"),
    ("methods missing run", ["methods", "--method", "a={root}/nothing_here"], "no policy at"),
    ("methods add to nothing", ["methods", "--method", "a=shipped", "--add", "--out", "{root}/no_table"],
     "--add: no table at"),
    ("ensemble one member", ["ensemble", "shipped", "--out", "{root}/ens"], "at least two policies"),
    ("ensemble member twice", ["ensemble", "shipped", "shipped:ddpg_fast", "--out", "{root}/ens"], "twice"),
    ("ensemble observations", ["ensemble", "shipped:ddpg_fast", "shipped:ddpg_precise", "--out", "{root}/ens"],
     "must see the same observation"),
    ("ensemble of an ensemble", ["ensemble", "{root}/tampered_ensemble", "shipped", "--out", "{root}/ens"],
     "not the model the ensemble was made with"),
    ("ensemble existing out", ["ensemble", "shipped:ddpg_fast", "shipped:ppo_fast", "--out", "{root}/bare"],
     "exists; an ensemble is written to a new directory"),
    ("ensemble tampered member", ["evaluate", "{root}/tampered_ensemble"], "not the model the ensemble was made"),
    ("train init ensemble", ["train", "--init", "{root}/tampered_ensemble"], "is an ensemble of several policies"),
    ("evaluate no policy", ["evaluate", "{root}/nothing.zip"], "no policy at"),
    ("evaluate not a zip", ["evaluate", "{root}/notzip.zip"], "not a stable-baselines3 model file"),
    ("evaluate truncated zip", ["evaluate", "{root}/truncated.zip"], "not a stable-baselines3 model file"),
    ("evaluate bare zip", ["evaluate", "{root}/bare/model.zip"], "no config.yaml beside it"),
    ("evaluate corrupt config", ["evaluate", "{root}/corrupt_config"], "is not a valid run config"),
    ("evaluate config without algo", ["evaluate", "{root}/config_no_algo"], "not a continuum_mj run config"),
    ("evaluate mismatched model", ["evaluate", "{root}/mismatched"], "could not load the weights"),
    ("evaluate unknown shipped", ["evaluate", "shipped:nope"], "no shipped policy 'nope'"),
    ("evaluate existing file as out", ["evaluate", "shipped", "--out", "{root}/a_file"], "File exists"),
    ("evaluate out under a file", ["evaluate", "shipped", "--out", "{root}/a_file/sub"], "Not a directory"),
    ("evaluate physics on kinematic", ["evaluate", "shipped", "--physics", "tip_mass=0.01"],
     "apply to the MuJoCo backend"),
    ("evaluate physics NaN", ["evaluate", "shipped", "--backend", "mujoco", "--physics", "damping_time=nan"],
     "damping_time must be a number"),
    ("gap physics key", ["gap", "shipped", "--physics", "wobble=1"], "unknown physics key(s) ['wobble']"),
    ("gap sensing key", ["gap", "shipped", "--sensing", "blur=1"], "unknown sensing key(s) ['blur']"),
    ("sweep parameter", ["sweep", "shipped", "--param", "wobble", "--values", "1"], "unknown sweep parameter"),
    ("sweep value", ["sweep", "shipped", "--param", "tip_mass", "--values", "-1"], "tip_mass must be"),
    ("sweep the swept one set twice", ["sweep", "shipped", "--param", "tip_mass", "--values", "0",
                                       "--physics", "tip_mass=0.01"], "the swept parameter"),
    ("render sensing", ["render", "shipped", "--backend", "mujoco", "--sensing", "latency=-2"],
     "latency must be an integer >= 0"),
    ("render no GL", ["render", "shipped", "--horizon", "20"], "MUJOCO_GL", {"MUJOCO_GL": "nonsense"}),
    ("main sensing", ["main", "--use-shipped", "--sensing", "blur=2"], "unknown sensing key(s) ['blur']"),
    ("figures no monitor", ["figures", "{root}/no_monitor"], "no monitor log"),
    ("figures cut monitor", ["figures", "{root}/cut_monitor"], "not a complete monitor log"),
    ("export-mjcf links", ["export-mjcf", "--links", "99"], "links_per_section must be an integer"),
    # A newcomer's mistakes (issue 35).
    ("render width zero", ["render", "shipped", "--width", "0", "--horizon", "10"],
     "--width must be a whole number >= 1, got 0"),
    ("render width zero, gif", ["render", "shipped", "--width", "0", "--format", "gif"], "--width must be"),
    ("render width negative", ["render", "shipped", "--width", "-5"], "--width must be a whole number >= 1, got -5"),
    ("render height zero", ["render", "shipped", "--height", "0"], "--height must be"),
    ("render frames per step", ["render", "shipped", "--frames-per-step", "0"], "--frames-per-step must be"),
    ("render more videos than episodes", ["render", "shipped", "--episodes", "5", "--protocol-episodes", "3"],
     "the held-out set has 3 episodes"),
    ("evaluate tolerance in cm", ["evaluate", "shipped", "--tolerance", "1"], "is not below the robot's length 0.3 m"),
    ("evaluate tolerance zero", ["evaluate", "shipped", "--tolerance", "0"], "(--tolerance) must be a positive number"),
    ("evaluate seed negative", ["evaluate", "shipped", "--eval-seed", "-1"], "(--eval-seed) must be a whole number"),
    ("evaluate episodes zero", ["evaluate", "shipped", "--episodes", "0"], "(--episodes) must be a whole number >= 1"),
    ("evaluate another policy's out", ["evaluate", "shipped:ppo_fast", "--out", "{root}/owned"],
     "holds the results of ddpg_fast; results of ppo_fast would replace them"),
    ("gap another policy's out", ["gap", "shipped:ppo_fast", "--out", "{root}/owned"], "holds the results of"),
    ("render another policy's out", ["render", "shipped:ppo_fast", "--out", "{root}/owned"], "holds the results of"),
    ("export-mjcf into the package", ["export-mjcf", "--out", "{package}/model.xml"], "inside the installed package"),
    ("export-mjcf over another file", ["export-mjcf", "--out", "{root}/a_file"], "exists and differs"),
    ("figures of nothing", ["figures", "{root}/nothing_here"], "no policy at"),
    ("train seed negative", ["train", "--seed", "-3"], "--seed must be a whole number from 0"),
    ("an argparse error", ["gap", "shipped", "--rungs", "wobble"], "invalid choice: 'wobble'"),
    ("a missing argument", ["evaluate"], "the following arguments are required: model"),
    ("a misspelt backend", ["evaluate", "shipped", "--backend", "MuJoCo"], "invalid choice: 'MuJoCo'"),
]


@pytest.mark.parametrize("args, message, env", [(c[1], c[2], c[3] if len(c) > 3 else None) for c in CLI],
                         ids=[c[0] for c in CLI])
def test_cli_bad_input_exits_2_with_one_line_and_writes_nothing(files, tmp_path, capsys, args, message, env):
    package = Path(continuum_mj.__file__).parent
    args = [a.format(root=files, shipped=shipped_policy_dir(), package=package) for a in args]
    out = tmp_path / "out"
    if "--out" not in args and args[0] in ("evaluate", "gap", "sweep", "render", "main", "figures", "export-mjcf",
                                           "methods", "benchmark"):
        args += ["--out", str(out / "model.xml" if args[0] == "export-mjcf" else out)]
    if args[0] == "train":
        args += ["--out", str(out)]
    before = sorted(p.name for p in files.iterdir())
    owned = sorted(p.name for p in (files / "owned").iterdir())
    package_files = sorted(p.name for p in package.iterdir())
    # In this process, save where the environment differs or a command starts services (Ray).
    result = run_cli(args, env) if env or args[0] == "benchmark" else run_cli_here(args, capsys)
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2 and len(lines) == 1 and message in lines[0], result.stderr
    assert not out.exists()
    assert sorted(p.name for p in files.iterdir()) == before  # nothing written beside the inputs
    assert sorted(p.name for p in (files / "owned").iterdir()) == owned
    assert sorted(p.name for p in package.iterdir()) == package_files


def test_a_cut_result_file_is_one_clear_line(files):
    with pytest.raises(ValueError, match="not a continuum_mj evaluation file") as caught:
        EvaluationResult.load(files / "cut.npz")
    assert "\n" not in str(caught.value)


# -- A newcomer's first hour (issue 35): what a refused call leaves behind, and what a user is told.

def _rollout(env, steps=3):
    return [env.step(np.full(3, 0.5, np.float32))[0] for _ in range(steps)]


def test_a_refused_reset_leaves_the_env_as_it_was():
    """The first reset refused: the env (through gym.make) still resets and steps as a fresh one;
    a reset refused mid-episode leaves that episode and the random stream untouched."""
    fresh, twin = gym.make("ContinuumReach-v0"), gym.make("ContinuumReach-v0")
    with pytest.raises(ValueError, match="outside the reachable task space"):
        fresh.reset(options={"goal": [10, 10]})
    np.testing.assert_array_equal(fresh.reset(seed=0)[0], twin.reset(seed=0)[0])
    np.testing.assert_array_equal(_rollout(fresh), _rollout(twin))
    with pytest.raises(ValueError, match="outside the curvature limits"):
        fresh.reset(seed=5, options={"kappa": [99, 0, 0]})
    np.testing.assert_array_equal(_rollout(fresh), _rollout(twin))  # the same episode goes on
    np.testing.assert_array_equal(fresh.reset()[0], twin.reset()[0])  # and the same stream


def test_a_refused_vector_reset_leaves_the_env_as_it_was():
    def make_vec():
        return gym.make_vec("ContinuumReach-v0", num_envs=3, vectorization_mode="vector_entry_point")

    env, twin = make_vec(), make_vec()
    np.testing.assert_array_equal(env.reset(seed=1)[0], twin.reset(seed=1)[0])
    with pytest.raises(ValueError, match="outside the reachable task space"):
        env.reset(seed=9, options={"goal": [10, 10]})
    with pytest.raises(ValueError, match="seed must be an int or 3 seeds"):
        env.reset(seed=[1, 2], options={"goal_kappa": [1.0, 1.0, 1.0]})
    action = np.full((3, 3), 0.5, np.float32)
    for _ in range(3):
        np.testing.assert_array_equal(env.step(action)[0], twin.step(action)[0])
    np.testing.assert_array_equal(env.reset()[0], twin.reset()[0])


def test_plausible_unit_mistakes_are_warned_in_one_line():
    with pytest.warns(UserWarning, match=r"tolerance 0.05 m is 17 % of the robot's length 0.3 m") as caught:
        make(tolerance=0.05)
    with pytest.warns(UserWarning, match=r"tip_mass 1 kg is \d+ times the robot's own mass"):
        make(backend="mujoco", mujoco_options={"tip_mass": 1.0})
    with pytest.warns(UserWarning, match=r"tip_noise 0.001 mm is 1 micrometres"):
        make(sensing={"tip_noise": 0.001})
    assert all("\n" not in str(w.message) for w in caught)
    result = run_cli(["evaluate", "shipped", "--episodes", "3", "--horizon", "2", "--out", "/dev/null/x"])
    assert "[continuum-mj] warning: horizon 2 control steps (0.2 s) lets a curvature move 0.2 1/m" in result.stderr


def test_an_interrupted_command_says_what_to_do_next(monkeypatch, capsys, tmp_path):
    from continuum_mj import cli
    from continuum_mj.learning.training import TrainingInterrupted

    def interrupted(resumable):
        def command(args):
            raise TrainingInterrupted(tmp_path / "runs" / "r1", resumable)
        return command

    for resumable, words in ((True, f"continue it with: continuum-mj train --resume {tmp_path}/runs/r1"),
                             (False, "it has no checkpoint yet to resume from")):
        monkeypatch.setattr(cli, "_cmd_train", interrupted(resumable))
        assert cli.main(["train"]) == 130
        assert words in capsys.readouterr().err

    def evaluate(args):
        raise KeyboardInterrupt
    monkeypatch.setattr(cli, "_cmd_evaluate", evaluate)
    assert cli.main(["evaluate", "shipped"]) == 130
    text = capsys.readouterr().err
    assert "--resume" not in text and "every file written so far is complete" in text


def test_training_interrupted_names_its_run(tmp_path):
    from stable_baselines3.common.callbacks import BaseCallback

    from continuum_mj.learning.training import TrainingInterrupted, train

    class CtrlC(BaseCallback):
        def _on_step(self):
            raise KeyboardInterrupt

    config = TrainConfig.resolve("ddpg", "fast", {"n_envs": 2, "learning_starts": 4, "net_arch": [8]},
                                 total_timesteps=40, eval_freq=10_000, eval_episodes=2)
    with pytest.raises(TrainingInterrupted) as caught:
        train(config, tmp_path, progress=False, callbacks=[CtrlC()])
    assert caught.value.run_dir.parent == tmp_path and (caught.value.run_dir / "config.yaml").is_file()
    assert not caught.value.resumable  # stopped before its first checkpoint


def test_names_agree_across_commands():
    """The help names only shipped policies that exist; old spellings work with one line saying
    so; a training budget is rounded to whole rollouts in the config and on screen."""
    import re

    from continuum_mj.cli import build_parser
    from continuum_mj.policies.files import shipped_names

    text = build_parser().format_help()
    assert set(re.findall(r"shipped:([a-z0-9_]+)", text)) <= set(shipped_names())
    result = run_cli(["evaluate", "shipped", "--backend", "mujoco", "--preset", "default", "--episodes", "2",
                      "--horizon", "20", "--no-reachability", "--out", "/dev/null/x"])
    assert "--preset is deprecated and goes in the next version: use --rung" in result.stderr
    assert TrainConfig.resolve("ppo", "fast", total_timesteps=3000).total_timesteps == 4096
    assert TrainConfig.resolve("ddpg", "fast", total_timesteps=3000).total_timesteps == 3008  # 16 envs
