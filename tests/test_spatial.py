"""The spatial robot: its kinematics against closed forms, its MuJoCo chain against the
kinematics, the planar robot as its special case, and ContinuumReach3D-v0 on both models."""

from __future__ import annotations

import gymnasium as gym
import mujoco
import numpy as np
import pytest
import scipy.linalg

import continuum_mj  # noqa: F401  (registers the env ids)
from continuum_mj import RobotSpec, kinematics
from continuum_mj.backends.mujoco_backend import MujocoBackend
from continuum_mj.backends.mujoco_model import rung_config
from continuum_mj.kinematics import planar, spatial
from continuum_mj.ladder import NAMES as RUNG_NAMES

SPATIAL = RobotSpec(spatial=True)
LENGTHS = np.array([0.1, 0.12, 0.08])


def hat(u):
    return np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])


def expm_pose(kappa, lengths):
    """The tip frame as the product of 4 x 4 matrix exponentials exp(l_k xi_k), xi = (u, e_y)."""
    n = len(lengths)
    pose = np.eye(4)
    for k, length in enumerate(lengths):
        twist = np.zeros((4, 4))
        twist[:3, :3] = hat([kappa[n + k], 0.0, kappa[k]])
        twist[:3, 3] = [0.0, 1.0, 0.0]
        pose = pose @ scipy.linalg.expm(length * twist)
    return pose


def random_shapes(rng, count, low=-4.0, high=16.0):
    return rng.uniform(low, high, (count, 2 * len(LENGTHS)))


def test_forward_kinematics_is_the_product_of_matrix_exponentials(rng):
    shapes = np.concatenate([random_shapes(rng, 30), random_shapes(rng, 10, -1e-3, 1e-3), np.zeros((1, 6))])
    rotation, position = spatial.pose(shapes, LENGTHS)  # batched
    for kappa, R, p in zip(shapes, rotation, position):
        exact = expm_pose(kappa, LENGTHS)
        assert np.abs(R - exact[:3, :3]).max() < 1e-13
        assert np.abs(p - exact[:3, 3]).max() < 1e-14
        assert np.abs(np.array(spatial.forward_one(kappa.tolist(), LENGTHS.tolist())) - p).max() < 1e-15
    assert np.abs(spatial.forward_columns(shapes.T, LENGTHS).T - position).max() == 0.0


def test_straight_robot_and_the_series_switch_are_exact():
    np.testing.assert_allclose(spatial.forward(np.zeros(6), LENGTHS), [0.0, LENGTHS.sum(), 0.0], atol=0)
    # Each coefficient function is continuous across the series/closed-form switch and at 0.
    s = spatial._SERIES_BELOW
    below, above = spatial.coefficients(np.array([s * (1 - 1e-12)])), spatial.coefficients(np.array([s * (1 + 1e-12)]))
    for a, b in zip(below, above):
        assert abs(a[0] - b[0]) < 1e-13
    S, A, B, dA, dB = spatial.coefficients(np.array([0.0]))
    assert (S[0], A[0], B[0]) == (1.0, 0.5, 1.0 / 6.0)
    assert dA[0] == -1.0 / 24.0 and dB[0] == -1.0 / 120.0


def test_one_robot_s_fast_paths_give_the_batch_s_numbers_bit_for_bit(rng):
    """The planners call the kinematics one robot at a time: one s is computed on Python floats,
    and the Jacobian's cross products component by component; both the same numbers as the array
    paths, so a plan does not depend on how it was computed."""
    s = np.concatenate([rng.uniform(0.0, spatial._SERIES_BELOW, 500), rng.uniform(spatial._SERIES_BELOW, 60.0, 500),
                        [0.0, spatial._SERIES_BELOW, np.nextafter(spatial._SERIES_BELOW, 0.0)]])
    batch = spatial.coefficients(s)
    for i, value in enumerate(s):
        assert [float(c) for c in spatial.coefficients(value)] == [float(c[i]) for c in batch]
    a, b = rng.standard_normal((2, 40, 7, 3)) * 10.0 ** rng.uniform(-6, 3, (2, 40, 7, 1))
    assert np.array_equal(spatial._cross(a, b), np.cross(a, b))
    shapes = random_shapes(rng, 20)
    jac, tips = spatial.jacobian(shapes, LENGTHS), spatial.forward(shapes, LENGTHS)
    for kappa, one_jac, one_tip in zip(shapes, jac, tips):
        assert np.array_equal(spatial.jacobian(kappa, LENGTHS), one_jac)
        assert np.array_equal(spatial.forward(kappa, LENGTHS), one_tip)


def test_planar_robot_is_the_special_case(rng):
    planar_kappa = rng.uniform(-4, 16, (50, 3))
    kappa = np.concatenate([planar_kappa, np.zeros_like(planar_kappa)], axis=1)
    tip = spatial.forward(kappa, LENGTHS)
    np.testing.assert_allclose(tip[:, :2], planar.forward(planar_kappa, LENGTHS)[:, :2], rtol=0, atol=1e-16)
    assert np.all(tip[:, 2] == 0.0)
    jac = spatial.jacobian(kappa, LENGTHS)
    np.testing.assert_allclose(jac[:, :2, :3], planar.jacobian(planar_kappa, LENGTHS), rtol=0, atol=1e-15)
    assert np.all(jac[:, 2, :3] == 0.0)  # in-plane bending never leaves the plane
    np.testing.assert_allclose(spatial.backbone(kappa, LENGTHS, 7)[..., :2], planar.backbone(planar_kappa, LENGTHS, 7),
                               rtol=0, atol=1e-16)


def test_jacobian_matches_central_differences(rng):
    shapes = np.concatenate([random_shapes(rng, 20), random_shapes(rng, 3, -1e-4, 1e-4), np.zeros((1, 6))])
    eps = 1e-6
    for kappa in shapes:
        jac = spatial.jacobian(kappa, LENGTHS)
        numeric = np.stack([(spatial.forward(kappa + eps * e, LENGTHS) - spatial.forward(kappa - eps * e, LENGTHS))
                            / (2 * eps) for e in np.eye(6)], axis=1)
        assert np.abs(jac - numeric).max() < 1e-9


def test_backbone_points_lie_on_the_arcs(rng):
    kappa = random_shapes(rng, 1)[0]
    points = spatial.backbone(kappa, LENGTHS, 4)
    assert points.shape == (13, 3)
    np.testing.assert_allclose(points[0], 0.0)
    np.testing.assert_allclose(points[-1], spatial.forward(kappa, LENGTHS), atol=1e-16)
    # A point a fraction f into section k is the tip of the robot cut there.
    for k in range(3):
        for j, f in enumerate((0.25, 0.5, 0.75, 1.0)):
            cut = np.concatenate([LENGTHS[:k], [f * LENGTHS[k]]])
            sub = np.concatenate([kappa[:k + 1], kappa[3:4 + k]])
            np.testing.assert_allclose(points[1 + 4 * k + j], expm_pose(sub, cut)[:3, 3], atol=1e-15)


def test_inverse_kinematics_solves_spatial_goals(rng):
    witnesses = random_shapes(rng, 20)
    goals = spatial.forward(witnesses, LENGTHS)
    found, residual = kinematics.inverse(goals, LENGTHS, -4.0, 16.0, model=spatial)
    assert residual.max() < 1e-9
    assert np.all((found >= -4.0) & (found <= 16.0))
    np.testing.assert_allclose(spatial.forward(found, LENGTHS), goals, atol=1e-9)


def test_spec_sizes_and_bad_input():
    assert (SPATIAL.n_curvatures, SPATIAL.dims) == (6, 3)
    assert SPATIAL.check_kappa(np.zeros(6)).shape == (6,)
    with pytest.raises(ValueError, match=r"shape \(6,\)"):
        SPATIAL.check_kappa(np.zeros(3))
    with pytest.raises(ValueError, match="spatial must be true or false"):
        RobotSpec(spatial="yes")
    with pytest.raises(ValueError, match="2N entries"):
        spatial.forward(np.zeros(5), LENGTHS[:2])
    with pytest.raises(ValueError, match="planar robot only"):
        MujocoBackend(SPATIAL).tip_angle


# -- the MuJoCo chain ------------------------------------------------------------------
def static_tip_errors(links: int, shapes: np.ndarray, joints: str = "alternating") -> np.ndarray:
    backend = MujocoBackend(SPATIAL, rung_config("default", links_per_section=links, spatial_joints=joints))
    errors = []
    for kappa in shapes:
        backend.reset(kappa)
        np.testing.assert_allclose(backend.kappa, kappa, atol=1e-12)  # what the tendons measure
        errors.append(np.linalg.norm(backend.tip_position - spatial.forward(kappa, SPATIAL.lengths_array)))
    return np.array(errors)


def test_mujoco_static_shapes_match_the_kinematics(rng):
    """The hinge-pair chain against the exact arcs over the whole curvature box: measured 1.12 mm
    worst (0.31 mm mean) at 10 links, 0.21 mm worst at 20, converging as ds^2 (`assets/README.md`)."""
    shapes = random_shapes(rng, 60)
    ten, twenty, forty = (static_tip_errors(links, shapes) for links in (10, 20, 40))
    print(f"\nstatic tip error, 60 random shapes: 10 links max {ten.max() * 1e3:.2f} mm mean {ten.mean() * 1e3:.2f}; "
          f"20 links max {twenty.max() * 1e3:.2f}; 40 links max {forty.max() * 1e3:.3f}")
    assert ten.max() < 1.2e-3 and ten.mean() < 0.4e-3
    assert twenty.max() < 0.3e-3
    ratio = ten.mean() / twenty.mean(), twenty.mean() / forty.mean()
    assert all(3.0 < r < 5.0 for r in ratio), ratio  # second order in ds


def test_hinge_arrangements_trade_accuracy_for_joints(rng):
    """Measured on 200 shapes at 10 links: fixed order 18.0 mm worst (the twist accumulates),
    alternating 1.12 mm, symmetric (z/2, x, z/2) 0.47 mm with half as many joints again."""
    shapes = random_shapes(rng, 60)
    fixed, alternating, symmetric = (static_tip_errors(10, shapes, joints)
                                     for joints in ("fixed", "alternating", "symmetric"))
    assert fixed.max() > 5 * alternating.max()
    assert symmetric.max() < 0.5e-3 and symmetric.mean() < 0.6 * alternating.mean()
    assert MujocoBackend(SPATIAL, rung_config("default", spatial_joints="symmetric")).model.nv == 99


def test_mujoco_holds_a_commanded_shape(rng):
    backend = MujocoBackend(SPATIAL, "default")
    for kappa in random_shapes(rng, 5):
        backend.reset(kappa)
        start = backend.tip_position
        for _ in range(20):
            backend.step(np.zeros(6))
        assert np.linalg.norm(backend.tip_position - start) < 1e-6
        np.testing.assert_allclose(backend.kappa, kappa, atol=1e-6)


def test_mujoco_jacobian_agrees_with_closed_form(rng):
    backend = MujocoBackend(SPATIAL, rung_config("default", links_per_section=40))
    m, d = backend.model, backend.data
    jacp = np.zeros((3, m.nv))
    for kappa in random_shapes(rng, 10):
        backend.reset(kappa)
        mujoco.mj_jacSite(m, d, jacp, None, m.site("tip").id)
        chain = jacp @ backend.layout.share  # d tip / d q . d q / d kappa
        exact = spatial.jacobian(kappa, SPATIAL.lengths_array)
        assert np.linalg.norm(chain - exact) / np.linalg.norm(exact) < 0.02


def test_in_plane_commands_move_the_spatial_chain_as_the_planar_one(rng):
    flat, bent = MujocoBackend(RobotSpec(), "default"), MujocoBackend(SPATIAL, "default")
    start = rng.uniform(-4, 16, 3)
    flat.reset(start)
    bent.reset(np.concatenate([start, np.zeros(3)]))
    for action in rng.uniform(-1, 1, (30, 3)):
        flat.step(action)
        bent.step(np.concatenate([action, np.zeros(3)]))
    np.testing.assert_allclose(bent.tip_position[:2], flat.tip_position, atol=1e-9)
    assert abs(bent.tip_position[2]) < 1e-12


@pytest.mark.parametrize("rung", RUNG_NAMES)
def test_every_ladder_rung_builds_and_runs_on_the_spatial_robot(rung, rng):
    backend = MujocoBackend(SPATIAL, rung, raise_on_failure=True)
    backend.reset(rng.uniform(-4, 16, 6))
    for action in rng.uniform(-1, 1, (20, 6)):
        backend.step(action)
    assert backend.failure is None and np.isfinite(backend.tip_position).all()
    assert backend.model.nu == (6 if backend.config.actuation == "section" else backend.model.nv)


# -- the task ----------------------------------------------------------------------------
@pytest.mark.parametrize("backend", ["kinematic", "mujoco"])
def test_reach3d_env_observes_and_rewards_in_3d(backend):
    env = gym.make("ContinuumReach3D-v0", backend=backend)
    obs, info = env.reset(seed=0, options={"kappa": np.zeros(6), "goal_kappa": [2, 4, 6, 3, -2, 5]})
    assert env.observation_space.shape == (15,) and env.action_space.shape == (6,)
    goal = spatial.forward(np.array([2, 4, 6, 3, -2, 5.0]), SPATIAL.lengths_array)
    np.testing.assert_allclose(info["goal"], goal)
    np.testing.assert_allclose(info["tip"], [0, 0.3, 0], atol=1e-9)
    assert info["distance"] == pytest.approx(np.linalg.norm(goal - info["tip"]))
    np.testing.assert_allclose(obs[6:9], 10 * (goal - info["tip"]) / 0.3, rtol=1e-6)  # 10 (goal - tip) / L
    with pytest.raises(ValueError, match="outside the reachable task space"):
        env.reset(options={"goal": [0.0, -0.25, 0.0]})
    env.close()


def test_reach3d_refuses_the_planar_robot():
    with pytest.raises(ValueError, match="for the spatial robot"):
        gym.make("ContinuumReach3D-v0", robot={"spatial": False})


def test_randomised_spatial_robots_are_the_same_on_the_single_and_the_vectorised_env():
    from continuum_mj.backends.randomization import draw, uniforms_per_episode
    from continuum_mj.envs.vector import ContinuumVectorEnv

    randomize = {"rate_gain": [0.8, 1.2], "kappa_offset": [-1, 1], "backlash": [0, 2], "length_error": [-0.03, 0.03],
                 "actuator_lag": [0, 0.1], "tip_noise": [0, 1], "latency": [0, 1]}
    params = draw(gym.make("ContinuumReach3D-v0", randomize=randomize).unwrapped.randomization,
                  np.full((2, uniforms_per_episode(3, 6)), 0.5), 3, 6)
    assert params["rate_gain"].shape == (2, 6) and params["length_error"].shape == (2, 3)
    vec = ContinuumVectorEnv(3, task="reach3d", randomize=randomize, max_episode_steps=5)
    singles = [gym.make("ContinuumReach3D-v0", randomize=randomize, max_episode_steps=5) for _ in range(3)]
    obs, _ = vec.reset(seed=4)
    rng = np.random.default_rng(0)
    for i, env in enumerate(singles):
        np.testing.assert_allclose(env.reset(seed=4 + i)[0], obs[i], rtol=1e-6, atol=1e-7)
    for _ in range(4):
        actions = rng.uniform(-1, 1, (3, 6)).astype(np.float32)
        obs, reward, *_ , info = vec.step(actions)
        for i, env in enumerate(singles):
            o, r, *_, single = env.step(actions[i])
            np.testing.assert_allclose(o, obs[i], rtol=1e-6, atol=1e-7)
            np.testing.assert_allclose(single["tip"], info["tip"][i], rtol=0, atol=1e-12)
            assert np.linalg.norm(single["tip"] - spatial.forward(single["kappa_cmd"], SPATIAL.lengths_array)) > 0


def test_jacobian_baseline_reaches_in_3d():
    from continuum_mj.control.baselines import JacobianController
    from continuum_mj.evaluation.protocol import EvalProtocol, evaluate_policy

    result = evaluate_policy(JacobianController(SPATIAL), EvalProtocol(episodes=50), task="reach3d")
    assert result.tip.shape[-1] == 3
    assert result.summary()["success_final"]["value"] > 0.7  # measured 0.84 on 100 episodes


def test_render_draws_the_3d_scene_in_perspective():
    from continuum_mj.control.baselines import JacobianController
    from continuum_mj.render.episodes import episode_frames
    from continuum_mj.render.scene import GHOST_RGBA, GOAL_RGBA, SceneRenderer

    def pixels(image, rgba, tolerance=40):
        return int((np.abs(image.astype(int) - np.array(rgba[:3]) * 255).max(axis=-1) < tolerance).sum())

    renderer = SceneRenderer(SPATIAL, width=480, height=360)
    goal = spatial.forward(np.array([6, 2, 4, 3, 5, -2.0]), SPATIAL.lengths_array)
    frames = episode_frames(JacobianController(SPATIAL), renderer, np.zeros(6), goal, backend="mujoco",
                            rung="default", horizon=4, frames_per_step=2, env_kwargs={"task": "reach3d"})
    assert len(frames) == 9 and frames[0].shape == (360, 480, 3)
    assert all(not np.array_equal(a, b) for a, b in zip(frames[:-1], frames[1:]))  # the robot moves
    assert pixels(frames[-1], GOAL_RGBA) > 5 and pixels(frames[-1], GHOST_RGBA, 45) > 20
    # Perspective: the same (x, y) at another depth z lands elsewhere in the image.
    renderer.reset()
    still = renderer.layout.joint_angles(np.zeros(6))
    near = renderer.draw(still, goal)
    far = renderer.draw(still, goal * [1, 1, -1])
    assert not np.array_equal(near, far)
    renderer.close()


def test_site_routed_tendons_bend_a_section_as_the_two_moment_model_does():
    """scripts/tendon_routing.py: a pull-only tendon routed through sites gives its section a
    constant curvature r T / EI (what the chain's two moments apply), and bends the sections it
    passes through by the same amount (the tendon-to-section coupling of a real robot)."""
    import subprocess
    import sys
    from pathlib import Path

    script = Path(__file__).resolve().parents[1] / "scripts" / "tendon_routing.py"
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, check=True, timeout=300).stdout
    rows = [[c.strip() for c in line.strip("|").split("|")] for line in out.splitlines() if line.startswith("|  s")]
    assert len(rows) == 9
    for tendon, tension, ideal, kappa, ratio, spread, elsewhere in rows:
        assert float(spread) < 1e-3  # constant curvature: every full hinge alike
        if tendon.startswith("s2"):  # ends at the tip: exactly r T / EI, and the same on the sections it passes
            assert abs(float(ratio) - 1) < 0.005 and abs(float(elsewhere) - float(kappa)) < 0.01 * float(kappa)
        else:  # ends at a section boundary: 5 % of it lands on the next section's first half hinge
            assert 0.93 < float(ratio) < 0.97 and float(elsewhere) < 0.06 * float(kappa)
