"""The friction band as a controller models it (`continuum_mj.backends.friction_band`) and the
`hysteresis` baseline built on it: the observer against the play operator's closed form and the
kinematic plant, the compensator against the privileged teacher and on MuJoCo `realistic`."""

import numpy as np
import pytest
from scipy.optimize import lsq_linear

from continuum_mj.backends.friction_band import PlayObserver, hold_action
from continuum_mj.backends.plant import Plant
from continuum_mj.backends.randomization import draw, uniforms_per_episode
from continuum_mj.control.baselines import (
    HysteresisController,
    JacobianController,
    _bounded_step,
)
from continuum_mj.control.routes import SETTLE, route_steps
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


def test_the_bounded_step_is_the_box_constrained_least_squares_minimum():
    """`_bounded_step` tries every active set; an independent solver (scipy's bounded least
    squares on the stacked damped system) finds the same minimum."""
    rng = np.random.default_rng(0)
    jac, error = rng.normal(size=(60, 2, 3)), rng.normal(size=(60, 2))
    lo, hi = -rng.random((60, 3)), rng.random((60, 3))
    lo[:20, 0], hi[20:40, 1] = 0.0, 0.0                     # one-sided, as a band leaves a section
    step = _bounded_step(jac, error, lo, hi, 1e-3)
    for i in range(60):
        ref = lsq_linear(np.vstack([jac[i], np.sqrt(1e-3) * np.eye(3)]), np.concatenate([error[i], np.zeros(3)]),
                         bounds=(lo[i], hi[i]), tol=1e-12).x
        np.testing.assert_allclose(step[i], ref, atol=1e-5)


def test_a_moving_target_is_one_episode_and_a_jump_is_the_next():
    """The tracking target moves every step; the compensator counts a new episode only where the
    target is not where the previous observation said it was going."""
    task = make_task("track", SPEC)
    env = ContinuumVectorEnv(3, task="track")
    obs, _ = env.reset(seed=1)
    controller = HysteresisController(task=task)
    controller.predict(obs)
    obs, *_ = env.step(np.zeros((3, 3), np.float32))
    goal, motion = task.observed_goal(obs), task.observed_motion(obs)
    assert not controller._new_episodes(goal, motion).any()
    moved = goal + motion
    moved[1] += 0.001
    assert controller._new_episodes(moved, motion).tolist() == [False, True, False]


def test_the_tracking_compensator_inverts_the_drive_and_halves_the_error_in_the_band():
    """Tracking (`HysteresisController._follow`): with a lag but no band its one-step inverse of the
    drive is exact, so after the warm-up the tip stays on the moving target (the only error the
    target's motion within one step: measured 0.009 mm); with realistic's 3 1/m half-band, where a
    reversal costs 6 s of dead time, it keeps less than two thirds of the resolved-rate
    controller's error (measured 12.3 against 22.5 mm over these 30 episodes, 10.2 against 18.5
    over 100)."""
    task = make_task("track", SPEC)
    lagged = {"actuator_lag": [0.1, 0.1], "commanded_curvature": 1.0}
    result = evaluate_policy(HysteresisController(task=task, plant=lagged), EvalProtocol(episodes=20), task="track",
                             randomize=lagged)
    assert result.summary()["tracking_error_mm"]["mean"] < 0.1
    plant = {key: value for key, value in REALISTIC_PLANT.items() if key not in ("tip_noise", "latency")}
    errors = [evaluate_policy(controller, EvalProtocol(episodes=30), task="track", randomize=plant
                              ).summary()["tracking_error_mm"]["mean"]
              for controller in (HysteresisController(task=task, plant=plant), JacobianController(task=task))]
    assert errors[0] < 0.67 * errors[1]


def test_a_controller_run_again_on_another_model_starts_afresh():
    """A board evaluates one controller on model after model with the same held-out episodes: the
    second run's first step has every slot's old goal, so the controller must take the protocol's
    episode starts, not only a changed goal, as new episodes; then it scores what a fresh one does."""
    plant = {key: value for key, value in REALISTIC_PLANT.items() if key not in ("tip_noise", "latency")}
    protocol = EvalProtocol(episodes=12)
    controller = HysteresisController(plant=plant)
    evaluate_policy(controller, protocol)
    again = evaluate_policy(controller, protocol, randomize=plant)
    fresh = evaluate_policy(HysteresisController(plant=plant), protocol, randomize=plant)
    np.testing.assert_array_equal(again.kappa_cmd, fresh.kappa_cmd)


def test_a_route_takes_its_preloads_and_its_longest_changes():
    """`route_steps` in closed form: from rest half the band (b / rate steps) before the first leg,
    the whole band (2 b / rate) for a section that reverses, and each leg its largest change;
    `routes.SETTLE` per phase."""
    band, rate = 3.0, 0.1
    straight = np.array([[0.0, 0.0, 0.0], [2.0, -1.0, 0.0]])
    assert route_steps(straight, band, rate) == pytest.approx(30 + 20 + 2 * SETTLE)
    back = np.array([[0.0, 0.0, 0.0], [2.0, -1.0, 0.0], [1.0, -2.0, 0.0]])   # section 1 reverses, 2 keeps on
    assert route_steps(back, band, rate) == pytest.approx(30 + 20 + 2 * SETTLE + 60 + 10 + 2 * SETTLE)


def test_among_obstacles_the_compensator_drives_collision_free_routes_on_its_plant():
    """The obstacle task: the plan is a route around the discs (`routes.choose_route`) driven leg by
    leg so the shape stays on each straight segment (`routes.RouteFollower`).  On its own plant
    (realistic's, noise-free) no episode collides, and every shape of a leg's motion lies on the
    leg (within 0.05 1/m); the resolved-rate controller, which goes straight at the goal,
    collides in about half (14 of these 30; measured 0 of 30 and 20 successes against 7)."""
    task = make_task("obstacles", SPEC)
    plant = {key: value for key, value in REALISTIC_PLANT.items() if key not in ("tip_noise", "latency")}
    controller = HysteresisController(task=task, plant=plant)
    routes = {}
    start = controller._routes.start

    def remember(count, rows, planned):
        routes.update(zip(rows.tolist(), planned))
        return start(count, rows, planned)

    controller._routes.start = remember
    result = evaluate_policy(controller, EvalProtocol(episodes=30), task="obstacles", randomize=plant)
    collided = np.asarray(result.extras["collision"], bool)[:, 1:].any(axis=1)
    assert not collided.any()
    checked = 0
    for row, route in routes.items():
        a, b = route[0], route[1]
        there = np.abs(result.kappa[row] - b).max(axis=1) < 0.05
        if not there.any():
            continue                                                       # (a route that stays put)
        shapes = result.kappa[row, :np.argmax(there)]                      # the first leg, until its end
        along = np.clip((shapes - a) @ (b - a) / max(np.dot(b - a, b - a), 1e-12), 0.0, 1.0)
        off = np.abs(shapes - (a + along[:, None] * (b - a))).max(axis=1)
        assert (off < 0.05).all(), row
        checked += np.abs(b - a).max() > 0.5
    assert checked >= 15                                                   # (measured 24 of the 30)
    straight = evaluate_policy(JacobianController(task=task), EvalProtocol(episodes=30), task="obstacles",
                               randomize=plant)
    assert np.asarray(straight.extras["collision"], bool)[:, 1:].any(axis=1).sum() >= 8
    assert result.success_final.sum() >= straight.success_final.sum() + 6


@pytest.mark.parametrize("kwargs, message", [
    (dict(plant={"friction": [1, 2]}), r"unknown randomize key\(s\) \['friction'\]"),
    (dict(bias_gain=1.5), "bias_gain"),
    (dict(replan_every=0), "replan_every"),
])
def test_bad_compensator_settings_are_refused_by_name(kwargs, message):
    with pytest.raises(ValueError, match=message):
        HysteresisController(**kwargs)


def test_the_hysteresis_row_is_every_tasks_baseline_and_a_board_of_baselines_runs_alone():
    assert all("hysteresis" in rows for rows in BASELINES_FOR.values()), BASELINES_FOR
    trials = plan_trials(["ppo"], 0, baselines=["hysteresis", "oracle"])
    assert [(t.kind, t.name) for t in trials] == [("baseline", "hysteresis"), ("baseline", "oracle")]
