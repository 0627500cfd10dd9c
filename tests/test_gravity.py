"""Gravity's sag (`continuum_mj.backends.gravity`): against a quadrature of its integrals, against
MuJoCo's frictionless equilibrium under gravity, in the kinematic plant's band (the travel a
command needs before a section moves, in closed form), and as the randomisation and the
compensator take it."""

import numpy as np
import pytest
from scipy.integrate import quad

from continuum_mj.backends import gravity
from continuum_mj.backends.mujoco_model import config_from
from continuum_mj.backends.plant import Plant
from continuum_mj.backends.randomization import (
    Randomization,
    draw,
    uniforms_per_episode,
)
from continuum_mj.control.baselines import BASELINES, HysteresisController
from continuum_mj.envs.vector import ContinuumVectorEnv
from continuum_mj.evaluation.protocol import EvalProtocol, evaluate_policy
from continuum_mj.ladder import REALISTIC_PLANT
from continuum_mj.reports.leaderboard import check_baseline
from continuum_mj.spec import RobotSpec
from continuum_mj.tasks import make_task

SPEC = RobotSpec()
LOAD = gravity.load(config_from("realistic"), SPEC.lengths_array)


def _quadrature_sag(kappa, lengths, weight, payload):
    """The module docstring's integrals by adaptive quadrature, the backbone's x from its heading
    (x' = -sin theta, theta' = kappa): independent of the kinematic model's chord formulas."""
    ends = np.concatenate([[0.0], np.cumsum(lengths)])
    total = ends[-1]

    def heading(s):
        k = min(np.searchsorted(ends, s, side="right") - 1, len(lengths) - 1)
        return float(np.dot(kappa[:k], lengths[:k]) + kappa[k] * (s - ends[k]))

    def x(s):
        return -quad(lambda t: np.sin(heading(t)), 0.0, s, points=list(ends[1:-1]), limit=200)[0]

    def moment(s):
        xs = x(s)
        arm = quad(lambda t: x(t) - xs, s, total, limit=100)[0]
        return -(weight * arm + payload * (x(total) - xs))

    return np.array([quad(moment, ends[k], ends[k + 1], limit=50)[0] / lengths[k] for k in range(len(lengths))])


def test_the_sag_is_its_integrals():
    """Three shapes of a robot of unequal sections: the midpoint rule on 16 sub-arcs a section
    against adaptive quadrature, within 0.5 % of the largest sag."""
    lengths = np.array([0.12, 0.1, 0.07])
    shapes = np.array([[8.0, -3.0, 12.0], [14.0, 14.0, 14.0], [-4.0, 6.0, 0.0]])
    ours = gravity.sag(shapes, lengths, 20.0, 5.0)
    for shape, sag in zip(shapes, ours):
        reference = _quadrature_sag(shape, lengths, 20.0, 5.0)
        np.testing.assert_allclose(sag, reference, atol=5e-3 * np.abs(reference).max())
    assert ours.shape == shapes.shape
    np.testing.assert_allclose(gravity.sag(np.zeros(3), lengths, 20.0, 5.0), 0.0, atol=1e-15)  # straight up: no arm


def test_the_realistic_robot_sags_as_mujoco_does():
    """MuJoCo `realistic` without its tendon friction, holding seven commands under gravity: each
    section's mean curvature less its command is the sag of the shape it took (0.5-2.1 % larger
    measured, the disks being point masses), for sags from -1.3 to 1.8 1/m."""
    commands = np.array([[2.0, 6.0, 6.0], [8.0, 8.0, 8.0], [12.0, 4.0, 2.0], [-3.0, 10.0, 14.0],
                         [14.0, -2.0, 5.0], [-4.0, -4.0, -4.0], [16.0, 16.0, 16.0]])
    env = ContinuumVectorEnv(len(commands), backend="mujoco", rung="realistic", mujoco_options={"tendon_friction": 0.0})
    _, info = env.reset(seed=0, options={"kappa": commands})
    for _ in range(20):
        _, _, _, _, info = env.step(np.zeros(commands.shape, np.float32))
    env.close()
    measured = info["kappa"] - info["kappa_cmd"]
    predicted = gravity.sag(info["kappa"], SPEC.lengths_array, **LOAD)
    assert np.abs(predicted).max() > 1.5
    np.testing.assert_allclose(measured, predicted, rtol=0.03, atol=0.01)
    # With the stiffness off by 10 % (the whole load over EI), the model misses
    assert np.abs(gravity.sag(info["kappa"], SPEC.lengths_array, **{k: v / 0.9 for k, v in LOAD.items()})
                  - measured).max() > 0.1


def test_the_spatial_robot_sags_as_mujoco_does():
    """The spatial robot on MuJoCo `realistic` without its tendon friction: bent in its plane, out
    of it, and both, each bending component sags by its share of the moment about its hinge axis
    (the planar sag where the robot stays in its plane)."""
    planar = np.array([[2.0, 6.0, 6.0], [12.0, 4.0, 2.0]])
    commands = np.concatenate([np.concatenate([planar, np.zeros_like(planar)], axis=1),
                               [[0.0, 0.0, 0.0, 8.0, 8.0, 8.0], [5.0, -3.0, 2.0, -4.0, 4.0, 10.0],
                                [3.0, 12.0, -2.0, 12.0, -3.0, 6.0]]])
    env = ContinuumVectorEnv(len(commands), task="reach3d", backend="mujoco", rung="realistic",
                             mujoco_options={"tendon_friction": 0.0})
    _, info = env.reset(seed=0, options={"kappa": commands})
    for _ in range(20):
        _, _, _, _, info = env.step(np.zeros(commands.shape, np.float32))
    env.close()
    measured, kappa = info["kappa"] - info["kappa_cmd"], info["kappa"]
    predicted = gravity.sag(kappa, SPEC.lengths_array, **LOAD)
    assert np.abs(predicted[3:, 3:]).max() > 0.7                  # out of the plane, u_x sags
    np.testing.assert_allclose(measured, predicted, rtol=0.03, atol=0.01)
    np.testing.assert_allclose(predicted[:2, :3], gravity.sag(kappa[:2, :3], SPEC.lengths_array, **LOAD), atol=1e-12)


def test_the_load_comes_from_the_physics():
    """The realistic rung's NiTi rod (21.5 g/m with its disks, EI 0.0102 N m^2) and 5 g payload;
    a rung without gravity has none."""
    config = config_from("realistic")
    assert LOAD["weight"] == pytest.approx((0.0115 + 5 * 0.2e-3 / 0.1) * 9.81 / config.bending_stiffness)
    assert LOAD["payload"] == pytest.approx(0.005 * 9.81 / config.bending_stiffness)
    assert gravity.load(config_from("default"), SPEC.lengths_array) == {"weight": 0.0, "payload": 0.0}


def test_the_plant_moves_a_section_past_its_band_moved_by_the_sag():
    """From rest, a section's command moves b - g before the section does when driven up and b + g
    driven down (the sag g of the shape it holds): the plant's play with gravity in closed form."""
    plant, up = Plant(SPEC, 2), np.array([1.0, -1.0])
    block = Randomization.from_fields({"backlash": [3.0, 3.0], "weight": [LOAD["weight"]] * 2,
                                       "payload": [LOAD["payload"]] * 2})
    units = np.full((2, uniforms_per_episode(3, 3, block)), 0.5)
    start = np.array([[8.0, 8.0], [8.0, 8.0], [8.0, 8.0]])
    plant.reset(np.arange(2), start, draw(block, units, 3))
    g = gravity.sag(start.T, SPEC.lengths_array, **LOAD)[0, 0]
    assert g > 1.0
    rate = np.zeros((3, 2))
    rate[0] = up * SPEC.kappa_rate_max
    travel = np.full(2, np.nan)
    for step in range(1, 80):
        shape = plant.step(rate)
        moved = (np.abs(shape[0] - 8.0) > 1e-9) & np.isnan(travel)
        travel[moved] = step * SPEC.kappa_rate_max * SPEC.dt
    np.testing.assert_allclose(travel, [3.0 - g, 3.0 + g], atol=SPEC.kappa_rate_max * SPEC.dt + 1e-9)


def test_weight_draws_only_where_it_is_set():
    """A block without weight draws what it drew before the effect existed (runs trained then
    reproduce); with it, two more uniforms, last."""
    without = Randomization.from_fields({"backlash": [0.0, 3.0]})
    with_weight = Randomization.from_fields({"backlash": [0.0, 3.0], "weight": [10.0, 30.0]})
    assert uniforms_per_episode(3, 3, without) == uniforms_per_episode(3) == 4 * 3 + 3 + 1  # 4 per section, 3 per robot, sensing
    assert uniforms_per_episode(3, 3, with_weight) == uniforms_per_episode(3) + 2
    units = np.random.default_rng(0).random((4, uniforms_per_episode(3, 3, with_weight)))
    drawn = draw(with_weight, units, 3)
    np.testing.assert_allclose(drawn["weight"], 10.0 + 20.0 * units[:, -2])
    np.testing.assert_allclose(drawn["payload"], 0.0)
    np.testing.assert_array_equal(draw(without, units[:, :-2], 3)["backlash"], drawn["backlash"])


def test_the_compensator_knows_the_weight_of_its_own_plant():
    """On the kinematic plant pinned to `realistic` with the rung's weight and payload (noise-free),
    the compensator designed for it estimates the true shape, needs no bias, and reaches its goals;
    the one designed without the weight needs a bias of about 1 1/m to make up for it."""
    plant = {key: value for key, value in REALISTIC_PLANT.items() if key not in ("tip_noise", "latency")}
    heavy = {**plant, **{name: [value, value] for name, value in LOAD.items()}}
    protocol = EvalProtocol(episodes=30)
    controller = HysteresisController(plant=heavy)
    result = evaluate_policy(controller, protocol, randomize=heavy)
    assert np.abs(controller._state["bias"]).max() < 1e-4
    np.testing.assert_allclose(controller._state["shape"], result.kappa[:, -2], atol=1e-5)
    assert result.success_final.mean() > 0.8
    unaware = HysteresisController(plant=plant)
    evaluate_policy(unaware, protocol, randomize=heavy)
    assert np.abs(unaware._state["bias"]).max() > 0.5


def test_the_weighted_compensator_is_a_baseline_of_every_task():
    """`hysteresis_gravity` is a board's row on every task, designed with the rung's weight where
    `hysteresis` has none."""
    for env_id in ("ContinuumReach-v0", "ContinuumPose-v0", "ContinuumTrack-v0", "ContinuumObstacles-v0",
                   "ContinuumReach3D-v0"):
        check_baseline("hysteresis_gravity", env_id)
    controller = BASELINES["hysteresis_gravity"](task=make_task("pose", SPEC))
    assert controller._sag is not None and BASELINES["hysteresis"](task=make_task("pose", SPEC))._sag is None
