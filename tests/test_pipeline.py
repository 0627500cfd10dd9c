"""train -> evaluate -> gap -> figures, end to end on tiny budgets."""

import json
import subprocess
import sys
import zipfile

import numpy as np
import pytest
import yaml
from conftest import PPO_TINY, cli_ok, run_cli, tiny_config

from continuum_mj import RobotSpec
from continuum_mj.control.baselines import JacobianController
from continuum_mj.evaluation.protocol import (
    EvalProtocol,
    EvaluationResult,
    evaluate_policy,
)
from continuum_mj.learning.config import TrainConfig
from continuum_mj.learning.training import latest_checkpoint, train
from continuum_mj.policies.files import shipped_policy_dir
from continuum_mj.policies.loading import load_policy
from continuum_mj.reports.gap import run_gap, write_gap_report
from continuum_mj.tasks import make_task

PROTOCOL = EvalProtocol(episodes=6, horizon=15)


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    # 1000 steps over 4 envs: 4 finished episodes of 200 steps in monitor.csv.
    return train(tiny_config(1000), tmp_path_factory.mktemp("runs"), progress=False)


def test_run_directory_contents(run_dir):
    assert run_dir.name.startswith("ContinuumReach-v0__ddpg__0__")
    for name in ("config.yaml", "command.txt", "monitor.csv", "evaluations.csv", "model.zip"):
        assert (run_dir / name).is_file(), name
    config = yaml.safe_load((run_dir / "config.yaml").read_text())
    assert config["algo"] == "ddpg" and config["hyperparams"]["net_arch"] == [32, 32]
    assert latest_checkpoint(run_dir) is not None
    lines = (run_dir / "evaluations.csv").read_text().strip().splitlines()
    assert lines[0].startswith("timesteps,") and len(lines) >= 2


def test_training_is_reproducible(tmp_path):
    a = load_policy(train(tiny_config(300), tmp_path / "a", progress=False)).model
    b = load_policy(train(tiny_config(300), tmp_path / "b", progress=False)).model
    for pa, pb in zip(a.policy.parameters(), b.policy.parameters()):
        assert np.array_equal(pa.detach().numpy(), pb.detach().numpy())


def test_training_leaves_nothing_in_the_temp_folder(tmp_path, monkeypatch):
    # SB3's logger, unconfigured, makes an empty tempdir/SB3-<date> folder at every learn().
    import tempfile

    temp = tmp_path / "temp"
    temp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(temp))
    train(tiny_config(300), tmp_path / "runs", progress=False)
    assert list(temp.iterdir()) == []


@pytest.mark.parametrize("backend", ["kinematic", "mujoco"])
def test_batched_evaluation_equals_one_by_one(backend):
    # A policy whose arithmetic does not depend on the batch size, so any difference
    # would come from stepping the robots together.
    policy = JacobianController()
    batched = evaluate_policy(policy, PROTOCOL, backend=backend)
    serial = evaluate_policy(policy, PROTOCOL, backend=backend, batch_size=1, threads=1)
    for key in ("distance", "tip", "kappa", "kappa_cmd"):
        np.testing.assert_array_equal(getattr(batched, key), getattr(serial, key))


def test_evaluation_is_deterministic(run_dir):
    policy = load_policy(run_dir)
    a = evaluate_policy(policy.model, PROTOCOL, backend="mujoco")
    b = evaluate_policy(policy.model, PROTOCOL, backend="mujoco")
    np.testing.assert_array_equal(a.distance, b.distance)
    # torch's matrix products differ in the last bits between batch sizes, nothing more.
    c = evaluate_policy(policy.model, PROTOCOL, backend="mujoco", batch_size=1)
    np.testing.assert_allclose(a.distance, c.distance, atol=1e-6)
    summary = a.summary()
    assert summary["episodes"] == 6 and 0.0 <= summary["success_final"]["value"] <= 1.0
    lo, hi = summary["final_distance_mm"]["mean_ci95"]
    assert lo <= summary["final_distance_mm"]["mean"] <= hi


def test_jacobian_baseline_reaches_most_goals():
    result = evaluate_policy(JacobianController(), EvalProtocol(episodes=200))
    assert result.summary()["success_final"]["value"] > 0.7


def test_protocol_episodes_are_fixed_and_held_out():
    """The same episodes every time, and none of them among training's validation episodes or the
    episodes a training env (seeded as training seeds it, seeds 0-4) draws."""
    from continuum_mj import RobotSpec
    from continuum_mj.envs.vector import ContinuumReachVectorEnv
    from continuum_mj.learning.config import VALIDATION_SEED

    robot = RobotSpec()
    starts, goals = EvalProtocol(episodes=200).episodes_for(robot)
    again = EvalProtocol(episodes=200).episodes_for(robot)
    np.testing.assert_array_equal(starts, again[0])
    np.testing.assert_array_equal(goals, again[1])
    _, validation = EvalProtocol(episodes=200, seed=VALIDATION_SEED).episodes_for(robot)
    trained = []
    for seed in range(5):
        env = ContinuumReachVectorEnv(16, autoreset_mode="disabled")
        for reset in range(4):
            _, info = env.reset(seed=seed if reset == 0 else None)
            trained.append(info["goal"])
    seen = np.concatenate([validation, *trained])
    assert len(seen) == 200 + 5 * 4 * 16
    nearest = np.linalg.norm(goals[:, None, :] - seen[None, :, :], axis=-1).min(axis=1)
    assert nearest.min() > 1e-9, "a held-out goal is also a training or validation goal"


def test_evaluation_files_round_trip(run_dir, tmp_path):
    result = evaluate_policy(load_policy(run_dir).model, PROTOCOL)
    paths = result.save(tmp_path)
    loaded = EvaluationResult.load(paths["npz"])
    np.testing.assert_array_equal(loaded.distance, result.distance)
    assert json.loads(paths["json"].read_text())["episodes"] == 6
    assert len(paths["csv"].read_text().strip().splitlines()) == 7
    paths["npz"].write_bytes(b"garbage")
    with pytest.raises(ValueError, match="from different saves"):  # the JSON records the NPZ's digest
        EvaluationResult.load(paths["npz"])
    paths["json"].unlink()
    with pytest.raises(ValueError, match="not a continuum_mj evaluation file"):
        EvaluationResult.load(paths["npz"])


def test_gap_report_and_figures(run_dir, tmp_path):
    policy = load_policy(run_dir)
    results = run_gap(policy.model, ("ideal", "default"), PROTOCOL, policy.env_kwargs)
    assert [r.label for r in results] == ["kinematic", "mujoco:ideal", "mujoco:default"]
    paths = write_gap_report([results, results], tmp_path, ["seed0", "seed1"])
    report = json.loads(paths["json"].read_text())
    diff = report["reports"][0]["differences"][0]
    assert diff["model"] == "mujoco:ideal"
    assert sum(diff["pairs"].values()) == 6
    assert report["aggregate"]["runs"] == 2
    assert "Sim-to-sim gap" in paths["md"].read_text()
    for name in ("gap", "error_vs_step", "trajectories", "episode_detail", "task_space"):
        for suffix in (".png", ".pdf"):
            figure = tmp_path / "figures" / f"{name}{suffix}"
            assert figure.stat().st_size > 5000, figure


def test_training_curve_figure(run_dir, tmp_path):
    from continuum_mj.reports import plots

    written = plots.training_curve(run_dir / "monitor.csv", tmp_path / "curve",
                                   validation_csv=run_dir / "evaluations.csv")
    assert [p.suffix for p in written] == [".png", ".pdf"]  # (so the sizes below are of two files)
    assert min(p.stat().st_size for p in written) > 5000


def _drawn(monkeypatch, draw):
    """The matplotlib figure ``draw`` makes, kept instead of saved."""
    from continuum_mj.reports import plots

    figures = []
    monkeypatch.setattr(plots, "save_figure", lambda fig, out: figures.append(fig) or [])
    draw(plots)
    return figures[0]


def test_a_short_run_draws_no_empty_panel_and_no_legend_for_an_undrawn_line(monkeypatch, tmp_path):
    """One finished episode: a reward panel with the episode and no moving average; a shipped
    policy (validation log, no monitor log): its validation curve alone."""
    (tmp_path / "monitor.csv").write_text('#{"t_start": 0}\nr,l,t\n-3.5,200,1.0\n')
    fig = _drawn(monkeypatch, lambda plots: plots.training_curve(tmp_path / "monitor.csv", tmp_path / "c"))
    (axis,) = fig.axes
    labels = [line.get_label() for line in axis.get_lines()]
    assert labels == ["training episode (1)"] and [t.get_text() for t in axis.get_legend().get_texts()] == labels
    shipped = shipped_policy_dir()
    fig = _drawn(monkeypatch, lambda plots: plots.training_curve(
        shipped / "monitor.csv", tmp_path / "s", validation_csv=shipped / "evaluations.csv"))
    (axis,) = fig.axes
    assert [line.get_label() for line in axis.get_lines()] == ["validation episodes (final step)"]
    assert len(axis.get_lines()[0].get_xdata()) >= 2


def test_gap_figure_whiskers_show_and_the_tolerance_is_named(monkeypatch):
    from matplotlib.colors import to_rgb

    result = evaluate_policy(load_policy("shipped").model, EvalProtocol(episodes=20, horizon=50))
    fig = _drawn(monkeypatch, lambda plots: plots.gap_bars([result], "unused"))
    bar = fig.axes[0].patches[0]
    assert max(to_rgb(bar.get_facecolor())) > 0.3  # not black: the black whisker shows on it
    assert any("tolerance 10 mm" in t.get_text() for t in fig.axes[1].get_legend().get_texts())


def test_mismatched_policy_is_a_clear_error(tmp_path):
    from stable_baselines3 import DDPG

    from continuum_mj.learning.sb3_vec import Sb3VecEnv

    paper_policy = DDPG("MlpPolicy", Sb3VecEnv(1, observation="paper"), policy_kwargs={"net_arch": [8]})
    paper_policy.save(tmp_path / "paper.zip")
    loaded = load_policy(tmp_path / "paper.zip", trust_pickle=True)  # a bare zip: our own file here
    with pytest.raises(ValueError, match=r"policy/env mismatch.*\(4,\).*\(9,\)"):
        evaluate_policy(loaded.model, PROTOCOL)
    out = subprocess.run([sys.executable, "-m", "continuum_mj.cli", "evaluate", str(tmp_path / "paper.zip"),
                          "--episodes", "2", "--trust-pickle"], capture_output=True, text=True)
    assert out.returncode == 2 and "policy/env mismatch" in out.stderr and "Traceback" not in out.stderr


def test_missing_and_corrupt_policy_files(tmp_path):
    with pytest.raises(FileNotFoundError, match="no policy at"):
        load_policy(tmp_path / "nothing.zip")
    (tmp_path / "bad.zip").write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="not a stable-baselines3 model file"):
        load_policy(tmp_path / "bad.zip")
    with zipfile.ZipFile(tmp_path / "empty.zip", "w") as archive:
        archive.writestr("x.txt", "x")
    with pytest.raises(ValueError, match="no config.yaml beside it"):
        load_policy(tmp_path / "empty.zip")
    with pytest.raises(ValueError, match="could not load"):
        load_policy(tmp_path / "empty.zip", trust_pickle=True)


@pytest.mark.slow
def test_cli_train_evaluate_gap(tmp_path):
    def cli(*args):
        return cli_ok(*args, cwd=tmp_path)

    cli("train", "--steps", "300", "--set", "n_envs=4", "--set", "learning_starts=100", "--set", "net_arch=[16]",
        "--out", "runs", "--no-progress", "--eval-episodes", "2")
    (run,) = (tmp_path / "runs").iterdir()
    text = cli("evaluate", str(run), "--backend", "kinematic", "--episodes", "3", "--horizon", "5")
    assert "| kinematic | 3 |" in text
    text = cli("gap", str(run), "--rungs", "default", "--episodes", "3", "--horizon", "5")
    assert "mujoco:default" in text and (run / "gap" / "gap.md").is_file()


def test_model_error_is_zero_on_kinematic_and_grows_with_gravity():
    policy = JacobianController()
    errors = {}
    for backend, rung in (("kinematic", None), ("mujoco", "default"), ("mujoco", "gravity")):
        summary = evaluate_policy(policy, PROTOCOL, backend=backend, rung=rung).summary()
        errors[rung] = summary["model_error_mm"]["mean"]
    assert errors[None] < 1e-9
    assert errors["default"] < errors["gravity"]


def test_success_is_reported_at_every_precision_tolerance():
    from continuum_mj.evaluation.protocol import format_summary_table

    protocol = EvalProtocol(episodes=40, horizon=60)
    result = evaluate_policy(JacobianController(RobotSpec()), protocol)
    summary = result.summary()
    assert list(summary["success_final_at"]) == ["10 mm", "5 mm", "2 mm", "1 mm"]
    values = [summary["success_final_at"][k]["value"] for k in summary["success_final_at"]]
    assert values[0] == summary["success_final"]["value"] and values == sorted(values, reverse=True)
    final = result.final_distance
    assert values[2] == pytest.approx(np.mean(final < 0.002))
    header = format_summary_table([summary]).splitlines()[0]
    assert "final ≤ 5 mm" in header and "final ≤ 1 mm" in header and "final ≤ 10 mm" not in header
    # Another headline tolerance joins the list.
    assert EvalProtocol(tolerance=0.003).tolerances == (0.01, 0.005, 0.003, 0.002, 0.001)


def test_shipped_policies_load_by_name_and_the_precise_one_ends_on_the_goal():
    from continuum_mj.policies.files import shipped_names

    assert {"ddpg_fast", "ddpg_precise"} <= set(shipped_names())
    fast, precise = load_policy("shipped"), load_policy("shipped:ddpg_precise")
    assert fast.name == "ddpg_fast" and precise.name == "ddpg_precise"
    assert precise.env_kwargs == {"task": "reach", "observation": "precise", "reward": "precise"}
    protocol = EvalProtocol(episodes=30)
    summary = evaluate_policy(precise.model, protocol, **precise.env_kwargs).summary()
    # 30 held-out episodes: the shipped precise policy ends within 2 mm on most of them.
    assert summary["success_final_at"]["2 mm"]["value"] >= 0.8
    assert summary["final_distance_mm"]["median"] < 1.0
    with pytest.raises(FileNotFoundError, match="no shipped policy 'nope'"):
        load_policy("shipped:nope")


def test_the_shipped_ppo_policy_loads_without_pickle_and_reaches_its_goals():
    ppo = load_policy("shipped:ppo_fast")
    assert ppo.config["algo"] == "ppo" and ppo.env_kwargs == {"task": "reach", "observation": "default", "reward": "bonus"}
    summary = evaluate_policy(ppo.model, EvalProtocol(episodes=50)).summary()
    assert summary["success_final"]["value"] >= 0.95  # 99.0 % on the 1,000 held-out episodes


def test_the_shipped_robust_policy_brings_its_history_and_meets_the_realistic_rung():
    """ppo_robust (PPO's `fast_dr` history with the precise observation, distilled by DAgger from
    the hysteresis baseline on the kinematic plant pinned to the realistic rung with the saturated
    loss, then PPO on narrow randomisation around that plant): its config's observation and
    history (the travel, the previous observation) applied on load, on the kinematic model and on
    MuJoCo `realistic` (measured on 500 held-out episodes: 95.8 % and 83.6 %; on these 50 and 40:
    98 % and 82.5 %)."""
    robust = load_policy("shipped:ppo_robust")
    assert robust.env_kwargs["history"] == {"observations": 1, "travel": 64}
    assert robust.env_kwargs["observation"] == "precise"
    assert "randomize" not in robust.env_kwargs  # evaluation runs the nominal models
    kinematic = evaluate_policy(robust.model, EvalProtocol(episodes=50), **robust.env_kwargs).summary()
    assert kinematic["success_final"]["value"] >= 0.85
    realistic = evaluate_policy(robust.model, EvalProtocol(episodes=40), backend="mujoco", rung="realistic",
                                **robust.env_kwargs).summary()
    assert realistic["success_final"]["value"] >= 0.75  # where the kinematic-only DDPG scores about 64 %


def test_the_shipped_robust_pair_is_two_students_acting_as_one_and_meets_the_realistic_rung():
    """ppo_robust_pair (`continuum-mj ensemble` of two students of the eighth round's DAgger, 4096
    episodes a round, seeds 0 and 1): it loads by name as an ensemble of its two copied members,
    with their observation and history, and acts as their mean (measured on 500 held-out
    episodes: 94.0 % kinematic and 88.0 % on `realistic`; on these 50 and 40: 98 % and 85 %)."""
    from continuum_mj.policies.loading import Ensemble

    pair = load_policy("shipped:ppo_robust_pair")
    assert isinstance(pair.model, Ensemble) and len(pair.model.members) == 2
    assert pair.env_kwargs["history"] == {"observations": 1, "travel": 64} and pair.env_kwargs["observation"] == "precise"
    kinematic = evaluate_policy(pair.model, EvalProtocol(episodes=50), **pair.env_kwargs).summary()
    assert kinematic["success_final"]["value"] >= 0.9
    realistic = evaluate_policy(pair.model, EvalProtocol(episodes=40), backend="mujoco", rung="realistic",
                                **pair.env_kwargs).summary()
    assert realistic["success_final"]["value"] >= 0.75


@pytest.mark.parametrize("override, message", [
    ("learning_rate=abc", "hyperparameter.learning_rate must be a number > 0"),
    ("foo=1", "unknown hyperparameter 'foo' for ddpg"),
    ("batch_size=-3", "hyperparameter.batch_size must be an integer >= 1"),
    ("net_arch=[0]", "hyperparameter.net_arch width must be an integer >= 1"),
    ("gamma=2", "hyperparameter.gamma must be a number > 0 and <= 1"),
    ("env_kwargs={reward: magic}", "reward must be one of"),
    ("learning_rate_schedule=cosine", "hyperparameter.learning_rate_schedule must be one of"),
])
def test_train_overrides_are_checked_before_a_run_directory_exists(tmp_path, override, message):
    result = run_cli(["train", "--set", override, "--out", tmp_path / "runs"])
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], result.stderr
    assert not (tmp_path / "runs").exists()


def test_a_linear_learning_rate_falls_from_its_start_to_zero_over_the_run(tmp_path):
    config = tiny_config(256, "ppo", {**PPO_TINY, "learning_rate_schedule": "linear"}, eval_freq=10_000,
                         eval_episodes=2, checkpoint_freq=25_000)
    model = load_policy(train(config, tmp_path, progress=False)).model
    rate = model.lr_schedule
    assert rate(1.0) == pytest.approx(1e-3) and rate(0.5) == pytest.approx(5e-4) and rate(0.0) == 0.0
    # The optimiser's rate is set before each update, from the steps taken so far: after the last
    # rollout (4 of 64 steps) it is the schedule's end, where a constant rate would still be 1e-3.
    assert model.policy.optimizer.param_groups[0]["lr"] == 0.0


def test_a_run_that_cannot_start_leaves_no_directory(tmp_path):
    config = tiny_config(200)
    config.hyperparams["replay_buffer_kwargs"] = 5  # accepted by name, refused by SB3 when building
    with pytest.raises(ValueError, match="training could not start"):
        train(config, tmp_path, progress=False)
    assert list(tmp_path.iterdir()) == []


def test_loading_a_policy_runs_no_code_from_the_file(tmp_path, crafted):
    import base64
    import shutil

    from continuum_mj.policies.files import shipped_policy_dir

    marker = crafted.marker
    payload = base64.b64encode(crafted.pickle()).decode()
    shipped = shipped_policy_dir()
    data = json.loads(zipfile.ZipFile(shipped / "model.zip").read("data"))
    for field in data.values():  # a payload in every deserialised field
        if isinstance(field, dict) and ":serialized:" in field:
            field[":serialized:"] = payload
    run = tmp_path / "run"
    run.mkdir()
    shutil.copy(shipped / "config.yaml", run / "config.yaml")
    crafted.copy_zip(shipped / "model.zip", run / "model.zip", {"data": json.dumps(data)})
    policy = load_policy(run)  # the weights and the config are all it reads
    assert not marker.exists()
    reference = load_policy("shipped")
    obs = np.zeros((4, 9), np.float32)
    np.testing.assert_array_equal(policy.model.predict(obs, deterministic=True)[0],
                                  reference.model.predict(obs, deterministic=True)[0])
    # A payload in policy.pth: torch's weights-only loader refuses it.
    crafted.copy_zip(shipped / "model.zip", run / "model.zip",
                     {"policy.pth": crafted.pickle(key="actor.mu.0.weight")})
    with pytest.raises(ValueError, match="policy.pth holds more than plain tensors"):
        load_policy(run)
    assert not marker.exists()
    # A bare zip (no config beside it) is refused unless trusted, from the command line too.
    bare = tmp_path / "bare.zip"
    crafted.copy_zip(shipped / "model.zip", bare, {"data": json.dumps(data)})
    out = subprocess.run([sys.executable, "-m", "continuum_mj.cli", "evaluate", str(bare), "--episodes", "2",
                          "--out", str(tmp_path / "out")], capture_output=True, text=True)
    assert out.returncode == 2 and "--trust-pickle" in out.stderr and len(out.stderr.strip().splitlines()) == 1
    assert not marker.exists() and not (tmp_path / "out").exists()


def test_corrupt_config_and_an_existing_file_as_out_are_one_line_errors(tmp_path):
    import shutil

    from continuum_mj.policies.files import shipped_policy_dir

    run = tmp_path / "run"
    run.mkdir()
    shutil.copy(shipped_policy_dir() / "model.zip", run / "model.zip")
    (run / "config.yaml").write_text("algo: [unclosed")
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    for args, message in ((["evaluate", str(run)], "config.yaml is not a valid run config"),
                          (["evaluate", "shipped", "--out", str(blocker)], "File exists")):
        out = subprocess.run([sys.executable, "-m", "continuum_mj.cli", *args, "--episodes", "2"],
                             capture_output=True, text=True)
        lines = out.stderr.strip().splitlines()
        assert out.returncode == 2 and len(lines) == 1 and message in lines[0], out.stderr


def test_runs_started_together_get_their_own_directories(tmp_path):
    from concurrent.futures import ThreadPoolExecutor

    from continuum_mj.learning.training import new_run_dir

    with ThreadPoolExecutor(8) as pool:
        dirs = list(pool.map(lambda _: new_run_dir(tmp_path, "ContinuumReach-v0__ddpg__0__same-second"), range(16)))
    assert len(set(dirs)) == 16 and all(d.is_dir() for d in dirs)


@pytest.mark.parametrize("backend", ["kinematic", "mujoco"])
def test_evaluation_is_bit_identical_whatever_the_batch_and_thread_count(backend):
    policy = JacobianController()
    rung = "realistic" if backend == "mujoco" else None  # noise, latency, friction: all seeded
    kwargs = {} if backend == "mujoco" else {"sensing": {"tip_noise": 1.0, "latency": 1}}
    runs = [evaluate_policy(policy, PROTOCOL, backend=backend, rung=rung, batch_size=b, threads=t, **kwargs)
            for b, t in ((None, 2), (None, 1), (4, 2), (1, 1))]
    for other in runs[1:]:
        for key in ("distance", "tip", "kappa", "kappa_cmd"):
            np.testing.assert_array_equal(getattr(runs[0], key), getattr(other, key))


class _Memoryless:
    """A policy's predict with its state dropped at every step: what a recurrent policy would do
    if the evaluation did not thread its memory through the episode."""

    def __init__(self, model):
        self.model, self.observation_space, self.action_space = model, model.observation_space, model.action_space

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        return self.model.predict(observation, deterministic=deterministic)[0], None


def test_a_recurrent_policy_keeps_its_memory_through_each_evaluated_episode(tmp_path):
    """ppo_lstm: every episode starts from a fresh memory and keeps it to its end, whatever the
    batching (each batch's episodes start together); without the memory it acts otherwise."""
    config = tiny_config(64, "ppo_lstm", {**PPO_TINY, "lstm_hidden_size": 8}, eval_freq=10_000, eval_episodes=2,
                         checkpoint_freq=25_000)
    policy = load_policy(train(config, tmp_path, progress=False))
    protocol = EvalProtocol(episodes=6, horizon=30)
    whole, ones = (evaluate_policy(policy.model, protocol, batch_size=b, **policy.env_kwargs) for b in (None, 1))
    np.testing.assert_allclose(whole.tip, ones.tip, atol=1e-6)
    again = evaluate_policy(policy.model, protocol, **policy.env_kwargs)
    np.testing.assert_array_equal(whole.tip, again.tip)
    forgetful = evaluate_policy(_Memoryless(policy.model), protocol, **policy.env_kwargs)
    assert np.abs(forgetful.kappa_cmd[:, 2:] - whole.kappa_cmd[:, 2:]).max() > 1e-3


def test_init_starts_from_the_policy_and_goes_on(run_dir, tmp_path):
    """--init: the weights (and optimiser states) of the run it starts from; with no update yet
    the policy is that run's best; its algorithm and hyperparameters carry over, --set on top."""

    config = TrainConfig.resolve_from(run_dir, {"learning_starts": 10_000}, total_timesteps=80, backend="mujoco",
                                      rung="friction", eval_freq=10_000, eval_episodes=2)
    assert config.algo == "ddpg" and config.hyperparams["net_arch"] == [32, 32]
    assert config.init_model.endswith("best_model.zip")
    tuned = train(config, tmp_path, progress=False)
    before = load_policy(run_dir).model.policy.state_dict()
    after = load_policy(tuned / "model.zip").model.policy.state_dict()
    for key in before:
        assert np.array_equal(before[key].numpy(), after[key].numpy()), key
    saved = yaml.safe_load((tuned / "config.yaml").read_text())
    assert saved["init"] == str(run_dir) and saved["backend"] == "mujoco"
    # and it learns from there: with updates, the weights move
    config = TrainConfig.resolve_from(run_dir, {"learning_starts": 40}, total_timesteps=120, eval_freq=10_000,
                                      eval_episodes=2, init_buffer=True)
    moved = load_policy(train(config, tmp_path, progress=False) / "model.zip").model.policy.state_dict()
    assert any(not np.array_equal(before[k].numpy(), moved[k].numpy()) for k in before)


def test_init_refuses_what_does_not_fit(run_dir, tmp_path):

    with pytest.raises(ValueError, match="no config.yaml beside"):
        bare = tmp_path / "bare.zip"
        bare.write_bytes((run_dir / "model.zip").read_bytes())
        TrainConfig.resolve_from(bare)
    with pytest.raises(ValueError, match="net_arch width"):
        TrainConfig.resolve_from(run_dir, {"net_arch": [0]})
    out = subprocess.run([sys.executable, "-m", "continuum_mj.cli", "train", "--init", str(run_dir), "--algo", "td3",
                          "--out", str(tmp_path)], capture_output=True, text=True)
    assert out.returncode == 2 and "--init takes the algorithm" in out.stderr and not list(tmp_path.glob("Cont*"))


def test_methods_table_aggregates_runs_and_counts_the_training_cost(run_dir, tmp_path):
    from continuum_mj.policies.files import training_cost
    from continuum_mj.reports.methods import run_methods, write_methods

    tuned = train(TrainConfig.resolve_from(run_dir, {"learning_starts": 40}, total_timesteps=80, backend="mujoco",
                                           eval_freq=40, eval_episodes=2), tmp_path / "runs", progress=False)
    cost = training_cost(tuned)  # the fine-tuned run and the run it started from
    assert cost["steps"] == {"kinematic": 1000, "mujoco": 80} and cost["chain"] == [str(tuned), str(run_dir)]
    protocol = EvalProtocol(episodes=4, horizon=10)
    methods = {"kinematic": [str(run_dir), str(run_dir)], "tuned": [str(tuned)]}
    table = run_methods(methods, ("default",), protocol, cache=tmp_path / "cache")
    assert len(list((tmp_path / "cache").iterdir())) == 2  # one report per model file
    again = run_methods(methods, ("default",), protocol, cache=tmp_path / "cache",
                        progress=lambda m: pytest.fail(f"re-evaluated {m}"))
    assert json.loads(json.dumps(again)) == json.loads(json.dumps(table))
    row = table["methods"]["kinematic"]
    assert list(row["success_final"]) == ["kinematic", "mujoco:default"]
    same = row["success_final"]["mujoco:default"]
    assert same["runs"] == 2 and same["ci95"][0] == same["ci95"][1] == same["mean"]  # identical runs: no spread
    assert row["per_run"][0] == row["per_run"][1]
    text = write_methods(table, tmp_path / "methods")["md"].read_text()
    assert "| kinematic | 2 |" in text and "| tuned | 1 |" in text and "80" in text


def test_methods_are_added_to_a_table_only_under_its_protocol_rungs_and_overrides(run_dir, tmp_path):
    from continuum_mj.reports.methods import (
        add_methods,
        check_addable,
        conditions,
        run_methods,
        write_methods,
    )

    protocol = EvalProtocol(episodes=4, horizon=10)
    first = run_methods({"a": [str(run_dir)], "b": [str(run_dir)]}, ("default",), protocol, cache=tmp_path / "light")
    heavy = run_methods({"b": [str(run_dir)], "c": [str(run_dir)]}, ("default",), protocol, cache=tmp_path / "heavy",
                        physics={"tip_mass": 0.5})  # a heavy tip: another table's numbers
    assert heavy["physics"] == {"tip_mass": 0.5} and heavy["rungs"] == ["kinematic", "mujoco:default"]
    (light_report,), (heavy_report,) = ([json.loads(f.read_text()) for f in (tmp_path / d).iterdir()]
                                        for d in ("light", "heavy"))  # one model, one report each, keyed apart
    assert (tmp_path / "light").iterdir().__next__().name != (tmp_path / "heavy").iterdir().__next__().name
    distance = [[s["final_distance_mm"]["mean"] for s in r["summaries"]] for r in (light_report, heavy_report)]
    assert distance[0][0] == distance[1][0] and distance[0][1] != distance[1][1]  # the payload reached MuJoCo only
    with pytest.raises(ValueError, match=r"^--add: T was made with physics \{\}, not \{'tip_mass': 0.5\}"):
        check_addable(first, conditions(("default",), protocol, {"tip_mass": 0.5}), "T")
    with pytest.raises(ValueError, match="tolerance 0.01, not 0.02"):
        check_addable(first, conditions(("default",), EvalProtocol(episodes=4, horizon=10, tolerance=0.02)), "T")
    with pytest.raises(ValueError, match="rungs"):
        check_addable(first, conditions(("default", "ideal"), protocol), "T")
    same = run_methods({"b": [str(run_dir)], "c": [str(run_dir)]}, ("default",), protocol)
    check_addable(first, conditions(("default",), protocol), "T")
    merged = add_methods(first, same)
    assert list(merged["methods"]) == ["a", "b", "c"] and merged["methods"]["c"] == same["methods"]["c"]
    old_format = {"protocol": {"episodes": 4, "seed": protocol.seed, "horizon": 10},  # written before round 8
                  "methods": first["methods"]}
    check_addable(old_format, conditions(("default",), protocol), "T")  # the defaults its command used
    assert "within 1 cm; physics tip_mass=0.5 on every MuJoCo rung" in write_methods(heavy, tmp_path)["md"].read_text()

    out = tmp_path / "table"
    write_methods(first, out)
    cli = [sys.executable, "-m", "continuum_mj.cli", "methods", "--method", f"c={run_dir}", "--rungs", "default",
           "--episodes", "4", "--horizon", "10", "--out", str(out), "--add"]
    refused = subprocess.run(cli + ["--physics", "tip_mass=0.5"], capture_output=True, text=True)
    assert refused.returncode == 2 and "--add:" in refused.stderr and "physics" in refused.stderr
    assert json.loads((out / "methods.json").read_text()) == json.loads(json.dumps(first))  # untouched
    done = subprocess.run(cli, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert list(json.loads((out / "methods.json").read_text())["methods"]) == ["a", "b", "c"]


def test_a_baseline_row_is_the_controller_on_the_learned_runs_task_with_the_rungs_reach(run_dir, tmp_path):
    from continuum_mj.control.baselines import HysteresisController
    from continuum_mj.reports.methods import add_methods, run_methods, write_methods

    protocol = EvalProtocol(episodes=4)
    table = run_methods({"learned": [str(run_dir)], "compensator": ["baseline:hysteresis"]}, ("default",), protocol,
                        cache=tmp_path / "cache")
    row = table["methods"]["compensator"]
    direct = evaluate_policy(HysteresisController(task=make_task("reach", RobotSpec())), protocol, backend="mujoco",
                             rung="default", reachability=True).summary()
    assert row["success_final"]["mujoco:default"]["mean"] == direct["success_final"]["value"] > 0
    assert row["wall_s"] == 0 and row["steps"] == {"kinematic": 0, "mujoco": 0}
    assert table["goals_reachable"] == {"mujoco:default": direct["goals_reachable"]["value"]}
    text = write_methods(table, tmp_path / "methods")["md"].read_text()
    assert "| compensator | — |" in text and "| — | — | — |" in text
    assert (f"| goals reachable at all (static search, with a baseline row) | — | 100% (exact) | "
            f"{direct['goals_reachable']['value']:.1%} |") in text
    again = run_methods({"compensator": ["baseline:hysteresis"], "learned": [str(run_dir)]}, ("default",), protocol,
                        cache=tmp_path / "cache", progress=lambda m: pytest.fail(f"re-evaluated {m}"))
    same = json.loads(json.dumps([again["methods"]["compensator"], row]))  # (json's one NaN: the intervals of one run)
    assert same[0] == same[1]  # cached by its name, task and robot
    learned_only = run_methods({"other": [str(run_dir)]}, ("default",), protocol, cache=tmp_path / "cache")
    assert "goals_reachable" not in learned_only  # (learned rows run no search)
    assert add_methods(table, learned_only)["goals_reachable"] == table["goals_reachable"]  # kept by --add
    # The obstacle task's search leaves its obstacles out, and its row says so.
    text = write_methods({**table, "task": "obstacles"}, tmp_path / "obstacles")["md"].read_text()
    assert "| goals reachable at all (static search, the obstacles ignored, with a baseline row) |" in text

    for methods, message in [({"c": ["baseline:hysteresis"]}, "there are none"),
                             ({"l": [str(run_dir)], "c": ["baseline:hysteresis", str(run_dir)]}, "one deterministic trial"),
                             ({"l": [str(run_dir)], "c": ["baseline:nothing"]}, "unknown baseline 'nothing'")]:
        with pytest.raises(ValueError, match=message):
            run_methods(methods, ("default",), protocol)
    cli = [sys.executable, "-m", "continuum_mj.cli", "methods", "--method", "c=baseline:jacobian", "--rungs", "default",
           "--episodes", "4", "--out"]
    out = subprocess.run(cli + [str(tmp_path / "refused")], capture_output=True, text=True)
    assert out.returncode == 2 and "a table's rows run on one task" in out.stderr and "there are none" in out.stderr
    assert not (tmp_path / "refused").exists()
    for env, refusal in [("ContinuumPose-v0", "is a table of the reach task, not pose"), ("ContinuumReach-v0", None)]:
        out = subprocess.run(cli + [str(tmp_path / "methods"), "--add", "--env", env], capture_output=True, text=True)
        assert (out.returncode, refusal is None or refusal in out.stderr) == (2 if refusal else 0, True), out.stderr
    assert list(json.loads((tmp_path / "methods" / "methods.json").read_text())["methods"]) == [
        "learned", "compensator", "c"]  # a baseline added by --env


def test_critic_warmup_keeps_the_actor_fixed_while_the_critic_learns(run_dir, tmp_path):

    config = TrainConfig.resolve_from(run_dir, {"learning_starts": 20, "critic_warmup": 10_000}, total_timesteps=120,
                                      eval_freq=10_000, eval_episodes=2)
    tuned = load_policy(train(config, tmp_path, progress=False) / "model.zip").model.policy
    before = load_policy(run_dir).model.policy
    for name in ("actor", "critic"):
        a, b = getattr(before, name).state_dict(), getattr(tuned, name).state_dict()
        same = all(np.array_equal(a[k].numpy(), b[k].numpy()) for k in a)
        assert same == (name == "actor"), name
