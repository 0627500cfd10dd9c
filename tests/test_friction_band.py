"""The friction band as a controller models it (`continuum_mj.backends.friction_band`) and the
`hysteresis` baseline built on it: the observer against the play operator's closed form and the
kinematic plant, the compensator against the privileged teacher and on MuJoCo `realistic`."""

import numpy as np
import pytest

from continuum_mj.backends.friction_band import PlayObserver, hold_action
from continuum_mj.backends.plant import Plant
from continuum_mj.backends.randomization import draw, uniforms_per_episode
from continuum_mj.control.baselines import HysteresisController
from continuum_mj.envs.vector import ContinuumVectorEnv
from continuum_mj.evaluation.protocol import EvalProtocol, evaluate_policy
from continuum_mj.ladder import REALISTIC_PLANT
from continuum_mj.learning.distill import teacher_on_protocol
from continuum_mj.reports.leaderboard import BASELINES_FOR, plan_trials
from continuum_mj.spec import RobotSpec
from continuum_mj.tasks import make_task

SPEC = RobotSpec()


def test_the_observer_is_the_play_operator_closed_form():
    """No lag, a 3 1/m half-band, at rest at 5 1/m: driven up at 0.1 1/m per step the shape stays
    for the 30 steps the command needs to cross the half-band, then follows 3 below it; reversed,
    it stays for the 60 steps across the whole band, then follows 3 above."""
    observer = PlayObserver(SPEC, band=3.0, lag=0.0)
    new = np.array([True])
    shapes = []
    commands = np.concatenate([5.0 + 0.1 * np.arange(0, 81), 13.0 - 0.1 * np.arange(1, 101)])
    for command in commands:
        shapes.append(observer.update(np.full((1, 3), command), new)[0, 0])
        new = np.array([False])
    shapes = np.array(shapes)
    up, down = commands[:81], commands[81:]
    np.testing.assert_allclose(shapes[:31], 5.0, atol=1e-12)
    np.testing.assert_allclose(shapes[31:81], up[31:] - 3.0, atol=1e-9)
    np.testing.assert_allclose(shapes[81:81 + 60], 10.0, atol=1e-9)      # 13 - 3 held across the band
    np.testing.assert_allclose(shapes[81 + 60:], down[60:] + 3.0, atol=1e-9)


def test_the_observer_follows_the_kinematic_plant_from_its_commands_alone():
    """The plant with a lag, a band and an offset, driven by random actions: the observer, shown
    only the plant's commands, knows its shape at every step (one `play_step` drives both: this
    checks the observer's own part, its rest at reset, its lag factor and its offset)."""
    rng = np.random.default_rng(3)
    b = 5
    plant = Plant(SPEC, b)
    params = draw(_pinned(actuator_lag=[0.1, 0.1], backlash=[2.5, 2.5], kappa_offset=[0.4, 0.4]),
                  rng.uniform(size=(b, uniforms_per_episode(SPEC.n_sections))), SPEC.n_sections)
    start = rng.uniform(0.0, 10.0, (3, b))
    plant.reset(np.arange(b), start, params)
    observer = PlayObserver(SPEC, band=2.5, lag=0.1, offset=0.4)
    estimate = observer.update(plant.command.T, np.ones(b, bool))
    np.testing.assert_allclose(estimate, plant.shape.T, atol=1e-12)
    for _ in range(300):
        plant.step(rng.choice([-1.0, -0.3, 0.0, 1.0], size=(3, b)) * SPEC.kappa_rate_max)
        estimate = observer.update(plant.command.T, np.zeros(b, bool))
        np.testing.assert_allclose(estimate, plant.shape.T, atol=1e-9)


def _pinned(**ranges):
    from continuum_mj.backends.randomization import Randomization

    return Randomization.from_fields(ranges)


def test_the_hold_rule_leads_by_the_band_and_stays_on_arrival():
    """Toward a curvature above the shape the command goes to it plus the band (at the full
    rate), and once the shape is there the command stays at that edge: no reversal."""
    args = dict(band=3.0, spec=SPEC)
    action, side = hold_action(np.array([8.0]), np.array([5.0]), np.array([0.0]), command=np.array([5.0]), **args)
    assert action[0] == 1.0 and side[0] == 1.0
    action, side = hold_action(np.array([8.0]), np.array([8.0]), side, command=np.array([10.95]), **args)
    assert side[0] == 1.0 and action[0] == pytest.approx(0.5)  # 0.05 1/m to go to 11 = 8 + 3
    action, side = hold_action(np.array([8.0]), np.array([8.0]), side, command=np.array([11.0]), **args)
    assert action[0] == pytest.approx(0.0) and side[0] == 1.0


def test_the_compensator_on_its_own_plant_does_what_the_privileged_teacher_does():
    """On the kinematic plant pinned to the realistic rung, without sensor noise: the estimate is
    the true shape, so the bias stays nil and it reaches every goal the privileged teacher (which
    reads the shape) reaches, with replanning to spare."""
    plant = {key: value for key, value in REALISTIC_PLANT.items() if key not in ("tip_noise", "latency")}
    protocol = EvalProtocol(episodes=40)
    controller = HysteresisController(plant=plant)
    result = evaluate_policy(controller, protocol, randomize=plant)
    # (the observation is float32: its rounding is all the bias there is to learn)
    assert np.abs(controller._state["bias"]).max() < 1e-4
    # (its last look was before the last step)
    np.testing.assert_allclose(controller._state["shape"], result.kappa[:, -2], atol=1e-5)
    teacher = teacher_on_protocol(protocol, plant)["distance"] < protocol.tolerance
    ours = result.success_final
    assert ours.mean() >= teacher.mean() and ours.mean() > 0.8
    assert np.all(ours[teacher])


def test_the_compensator_wins_back_the_realistic_rung():
    """On MuJoCo `realistic` (a friction band, a 5 g payload, a late noisy tip, no shape sensing)
    the kinematic-trained policies lose about 30 points; the compensator designed for the rung's
    model, with the tip's error fed back, keeps most: measured 94 % of 100 validation episodes
    and on the kinematic model 97 %."""
    protocol = EvalProtocol(episodes=40, seed=11)
    realistic = evaluate_policy(HysteresisController(), protocol, backend="mujoco", rung="realistic")
    assert realistic.success_final.mean() >= 0.8
    # Without its bias estimate (gain 0) the same plan misses: gravity and the payload bend the
    # sections by up to 1 1/m more than the band model says.
    blind = evaluate_policy(HysteresisController(bias_gain=0.0, replan_every=1000), protocol, backend="mujoco",
                            rung="realistic")
    assert blind.success_final.mean() < realistic.success_final.mean() - 0.3
    kinematic = evaluate_policy(HysteresisController(), EvalProtocol(episodes=30, seed=11))
    assert kinematic.success_final.mean() >= 0.9


def test_the_compensator_on_the_spatial_robot():
    """The same controller on the spatial robot (a band per bending axis, the 3 x 6 Jacobian): on
    its own kinematic plant (realistic's, noise-free) the estimate is the true shape and the bias
    stays nil (14 of these 16 goals reached in time, 39 of 40); on MuJoCo `realistic` it keeps
    most of the goals (measured 93 % of 200 held-out episodes, where the kinematic-trained PPO
    policy keeps 51 %)."""
    spatial = RobotSpec(spatial=True)
    plant = {key: value for key, value in REALISTIC_PLANT.items() if key not in ("tip_noise", "latency")}
    controller = HysteresisController(spatial, plant=plant)
    result = evaluate_policy(controller, EvalProtocol(episodes=16), task="reach3d", robot=spatial, randomize=plant)
    assert np.abs(controller._state["bias"]).max() < 1e-4
    np.testing.assert_allclose(controller._state["shape"], result.kappa[:, -2], atol=1e-5)
    assert result.success_final.mean() >= 0.8
    realistic = evaluate_policy(HysteresisController(spatial), EvalProtocol(episodes=16, seed=11), task="reach3d",
                                robot=spatial, backend="mujoco", rung="realistic")
    assert realistic.success_final.mean() >= 0.8


def test_the_compensator_plans_a_pose_and_keeps_most_of_realistic():
    """On the pose task the plan is the goal pose's solution (the observation's goal row, its angle
    unscaled: `PoseTask.observed_goal`), the drive and the tip-fed bias as on reach.  On MuJoCo
    `realistic` it keeps most goals, measured 66 % of 50 held-out episodes (1 cm and 5 degrees),
    where the kinematic-trained pose policy keeps 22 %."""
    task = make_task("pose", SPEC)
    env = ContinuumVectorEnv(4, task="pose")
    obs, info = env.reset(seed=3)
    np.testing.assert_allclose(task.observed_goal(obs), info["goal"], atol=1e-5)
    realistic = evaluate_policy(HysteresisController(task=task), EvalProtocol(episodes=16), task="pose",
                                backend="mujoco", rung="realistic")
    assert realistic.success_final.mean() >= 0.5


@pytest.mark.parametrize("kwargs, message", [
    (dict(plant={"friction": [1, 2]}), r"unknown randomize key\(s\) \['friction'\]"),
    (dict(bias_gain=1.5), "bias_gain"),
    (dict(replan_every=0), "replan_every"),
])
def test_bad_compensator_settings_are_refused_by_name(kwargs, message):
    with pytest.raises(ValueError, match=message):
        HysteresisController(**kwargs)


def test_the_hysteresis_row_is_a_reach_baseline_and_a_board_of_baselines_runs_alone():
    assert "hysteresis" in BASELINES_FOR["reach"] and "hysteresis" in BASELINES_FOR["reach3d"]
    trials = plan_trials(["ppo"], 0, baselines=["hysteresis", "oracle"])
    assert [(t.kind, t.name) for t in trials] == [("baseline", "hysteresis"), ("baseline", "oracle")]
