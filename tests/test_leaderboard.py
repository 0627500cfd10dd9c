"""The benchmark leaderboard on Ray (issue 12): a tiny sweep end to end, a trial killed
mid-run that resumes, and the classical baselines and the oracle against closed forms."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from continuum_mj import kinematics
from continuum_mj.control.baselines import (
    JacobianController,
    NullspaceController,
    OracleController,
    nearest_solution,
)
from continuum_mj.evaluation.protocol import EvalProtocol, evaluate_policy
from continuum_mj.reports.leaderboard import Trial, plan_trials, run_trial
from continuum_mj.spec import RobotSpec

TINY = ["--set", "learning_starts=300", "--set", "gradient_steps=1", "--set", "net_arch=[32, 32]",
        "--set", "n_envs=4", "--set", "buffer_size=10000"]


def _benchmark(out, *extra, **popen):
    command = [sys.executable, "-m", "continuum_mj.cli", "benchmark", "--algos", "ddpg", "--out", str(out),
               "--episodes", "20", "--rungs", "default", "--workers", "2", *TINY, *extra]
    return subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **popen)


@pytest.mark.slow  # it starts a Ray cluster
def test_a_tiny_sweep_writes_the_leaderboard_and_a_rerun_skips_what_is_done(tmp_path):
    out = tmp_path / "bench"
    first = _benchmark(out, "--seeds", "2", "--steps", "1500", "--baselines", "jacobian", "oracle")
    log = first.communicate(timeout=300)[0]
    assert first.returncode == 0, log
    table = json.loads((out / "leaderboard.json").read_text())
    assert list(table["rows"]) == ["ddpg", "jacobian", "oracle"]
    assert table["models"] == ["kinematic", "mujoco:default"]
    ddpg = table["rows"]["ddpg"]
    assert ddpg["seeds"] == [0, 1] and ddpg["steps"]["kinematic"] == 1500 and ddpg["wall_s"] > 0
    for label in table["models"]:
        cell = ddpg["models"][label]
        assert len(cell["per_seed"]) == 2 and cell["success_final"]["mean"] == pytest.approx(np.mean(cell["per_seed"]))
    # The oracle is its own reference (1.00) and succeeds everywhere on the kinematic model.
    oracle = table["rows"]["oracle"]["models"]["kinematic"]
    assert oracle["steps_over_oracle"] == pytest.approx(1.0) and oracle["success_final"]["mean"] == 1.0
    assert table["rows"]["jacobian"]["models"]["kinematic"]["steps_over_oracle"] >= 1.0
    text = (out / "leaderboard.md").read_text()
    assert "| ddpg | 2 |" in text and "| oracle | kinematic |" in text
    assert (out / "figures" / "leaderboard.png").stat().st_size > 10_000
    for name in ("ddpg__seed0", "ddpg__seed1", "jacobian", "oracle"):
        assert (out / "trials" / name / "trial.json").is_file()
    # The same command again runs nothing and writes the same table.
    again = _benchmark(out, "--seeds", "2", "--steps", "1500", "--baselines", "jacobian", "oracle")
    log = again.communicate(timeout=120)[0]
    assert again.returncode == 0, log
    assert "4 done already, 0 to run" in log
    assert json.loads((out / "leaderboard.json").read_text()) == table
    # A third seed runs only that trial; other training settings in the same folder are refused.
    more = _benchmark(out, "--seeds", "3", "--steps", "1500", "--baselines", "jacobian", "oracle")
    assert more.wait(timeout=300) == 0 and "4 done already, 1 to run" in more.stdout.read()
    other = _benchmark(out, "--seeds", "1", "--steps", "1600", "--no-baselines")
    log = other.communicate(timeout=120)[0]
    assert other.returncode == 2 and "holds a training run with other settings" in log and "Traceback" not in log


@pytest.mark.slow  # it starts a Ray cluster
def test_a_trial_killed_mid_run_is_retried_from_its_checkpoint_and_the_sweep_completes(tmp_path):
    out = tmp_path / "bench"
    sweep = _benchmark(out, "--seeds", "1", "--steps", "6000", "--no-baselines")
    folder = out / "trials" / "ddpg__seed0"
    deadline = time.time() + 240
    while not list(folder.glob("runs/*/checkpoints/state_*.json")):
        assert sweep.poll() is None and time.time() < deadline, "no checkpoint before the run ended"
        time.sleep(0.05)
    victim = json.loads((folder / "attempts.jsonl").read_text().splitlines()[0])["pid"]
    os.kill(victim, signal.SIGKILL)
    log = sweep.communicate(timeout=300)[0]
    assert sweep.returncode == 0, log
    attempts = [json.loads(line) for line in (folder / "attempts.jsonl").read_text().splitlines()]
    starts = [a for a in attempts if a["stage"] == "training"]
    assert len(starts) == 2 and starts[0]["pid"] == victim != starts[1]["pid"]
    (trained,) = [a for a in attempts if a["stage"] == "trained"]
    assert trained["resumed_from_steps"] > 0  # it went on from a checkpoint, not from scratch
    # ... and ended where an uninterrupted trial ends (exact resume).
    record = json.loads((folder / "trial.json").read_text())
    overrides = {"learning_starts": 300, "gradient_steps": 1, "net_arch": [32, 32], "n_envs": 4, "buffer_size": 10000}
    whole = run_trial(Trial("train", "ddpg", 0, "fast", 6000, overrides).to_dict(), ["default"],
                      {"episodes": 20, "horizon": 200, "tolerance": 0.01, "seed": 20240901}, str(tmp_path / "whole"))
    assert json.loads(json.dumps(whole["summaries"])) == record["summaries"]


@pytest.mark.parametrize("bad,message", [
    (dict(algos=["dqn"], seeds=1), "unknown algorithm 'dqn'"),
    (dict(algos=["ddpg"], seeds=-1), "--seeds must be a number of seeds"),
    (dict(algos=["ddpg"], seeds=0, baselines=()), "nothing to run: --seeds 0"),
    (dict(algos=["ppo"], seeds=1, train_preset="paper"), "unknown training preset 'paper' for ppo"),
    (dict(algos=["ppo"], seeds=1, overrides={"learning_starts": 10}), "unknown hyperparameter 'learning_starts'"),
    (dict(algos=["ddpg"], seeds=1, baselines=["pid"]), "unknown baseline 'pid'"),
])
def test_a_sweep_that_cannot_run_is_one_line_before_anything_starts(bad, message):
    with pytest.raises(ValueError, match=message):
        plan_trials(**bad)


# -- baselines ---------------------------------------------------------------------------------
def test_the_oracle_plan_is_the_nearest_exact_solution_in_the_max_norm():
    robot = RobotSpec()
    protocol = EvalProtocol(episodes=12, seed=3)
    starts, goals = protocol.episodes_for(robot)
    plans = nearest_solution(starts, goals, robot)
    tips = kinematics.forward(plans, robot.lengths_array)[:, :2]
    np.testing.assert_allclose(tips, goals, atol=1e-6)
    assert np.all((plans >= robot.kappa_min) & (plans <= robot.kappa_max))
    # No exact solution among 2,000 others, found from anywhere in the box, is nearer.
    points = np.random.default_rng(1).uniform(robot.kappa_min, robot.kappa_max, (len(goals), 2000, 3))
    found, cost = kinematics.refine(goals[:, None, :], points, robot.lengths_array, robot.kappa_min, robot.kappa_max)
    others = np.where(cost < 1e-12, np.max(np.abs(found - starts[:, None, :]), axis=-1), np.inf)
    assert np.all(np.max(np.abs(plans - starts), axis=-1) <= others.min(axis=1) + 1e-6)


def test_a_pose_goal_is_planned_to_its_pose():
    """Three numbers on the planar robot are a pose (x, y, theta): the plan's tip pose is the goal's
    (its angle to 1e-5 rad), nearest the start among the goal's isolated solutions."""
    robot = RobotSpec()
    rng = np.random.default_rng(3)
    witnesses = rng.uniform(robot.kappa_min, robot.kappa_max, (8, 3))
    goals = kinematics.forward(witnesses, robot.lengths_array)                    # (x, y, theta)
    starts = rng.uniform(robot.kappa_min, robot.kappa_max, (8, 3))
    plans = nearest_solution(starts, goals, robot)
    np.testing.assert_allclose(kinematics.forward(plans, robot.lengths_array), goals, atol=1e-5)
    assert np.all(np.max(np.abs(plans - starts), axis=-1) <= np.max(np.abs(witnesses - starts), axis=-1) + 1e-6)


def test_a_batch_of_plans_each_in_its_own_box_equals_the_plans_made_one_by_one():
    """The hysteresis teacher plans every new episode at once, each in the box its band leaves
    reachable: the same plans, bit for bit, as one call per episode (its earlier loop)."""
    robot = RobotSpec()
    starts, goals = EvalProtocol(episodes=24, seed=5).episodes_for(robot)
    rng = np.random.default_rng(2)
    lo = np.minimum(starts, rng.uniform(robot.kappa_min, robot.kappa_min + 6, starts.shape))
    hi = np.maximum(starts, rng.uniform(robot.kappa_max - 6, robot.kappa_max, starts.shape))
    together = nearest_solution(starts, goals, robot, bounds=(lo, hi))
    alone = np.concatenate([nearest_solution(starts[i][None], goals[i][None], robot, bounds=(lo[i], hi[i]))
                            for i in range(len(goals))])
    assert np.array_equal(together, alone)
    assert np.all((together >= lo - 1e-12) & (together <= hi + 1e-12))
    assert not np.array_equal(together, nearest_solution(starts, goals, robot))  # the boxes matter


def test_the_oracle_takes_the_closed_form_number_of_steps_and_no_controller_reaches_sooner():
    robot = RobotSpec()
    protocol = EvalProtocol(episodes=100)
    starts, goals = protocol.episodes_for(robot)
    exact = evaluate_policy(OracleController(robot), protocol)
    # The straight line at the rate limit: ceil(max |Δκ| / (rate · dt)) steps to the exact solution.
    need = np.ceil(np.max(np.abs(nearest_solution(starts, goals, robot) - starts), axis=-1)
                   / (robot.kappa_rate_max * robot.dt) - 1e-9).astype(int)
    at_goal = (exact.distance[:, 1:] < 1e-6)
    assert np.array_equal(np.where(at_goal.any(axis=1), at_goal.argmax(axis=1) + 1, -1), np.maximum(need, 1))
    assert exact.success_final.all()
    fastest = evaluate_policy(OracleController(robot, within=0.0099), protocol)
    assert fastest.success_final.all()
    for other in (exact, evaluate_policy(JacobianController(robot), protocol),
                  evaluate_policy(NullspaceController(robot), protocol)):
        reached = other.first_reach_step > 0
        assert np.all(fastest.first_reach_step[reached] <= other.first_reach_step[reached])


def test_the_nullspace_motion_leaves_the_tip_still_and_limits_are_not_pushed():
    robot = RobotSpec()
    controller = NullspaceController(robot, centering=0.5)
    task = controller._task
    kappa = np.array([[15.0, -3.0, 6.0], [16.0, 2.0, -4.0]])
    tips = kinematics.forward(kappa, robot.lengths_array)[:, :2]
    # With the goal at the tip there is no task step: only null-space motion, which keeps the tip.
    obs, _, _ = task.readout(tips, tips.copy(), kappa, kappa)
    action, _ = controller.predict(obs)
    moved = np.clip(kappa + action * robot.kappa_rate_max * robot.dt, robot.kappa_min, robot.kappa_max)
    assert np.abs(action).max() > 0.1  # it does move, toward mid-range
    # The projected gradient of the distance from mid-range (6 1/m) is a descent direction.
    assert np.all(np.sum((moved - 6.0) ** 2, axis=-1) < np.sum((kappa - 6.0) ** 2, axis=-1))
    shift = np.linalg.norm(kinematics.forward(moved, robot.lengths_array)[:, :2] - tips, axis=-1)
    assert np.all(shift < 0.05 * np.linalg.norm(moved - kappa, axis=-1) * robot.total_length)
    # A goal beyond the limit of section 1 (at 16): that section is held, the others move.
    goal = kinematics.forward(np.array([[17.0, 2.0, -4.0]]), robot.lengths_array)[:, :2]
    obs, _, _ = task.readout(tips[1:], goal, kappa[1:], kappa[1:])
    action, _ = NullspaceController(robot, centering=0.0).predict(obs)
    assert action[0, 0] <= 0 and np.abs(action[0, 1:]).max() > 0
