"""ContinuumReach-v0 on every backend: API conformance, determinism, bad input."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from continuum_mj import kinematics

BACKENDS = [("kinematic", None), ("mujoco", "default"), ("mujoco", "ideal")]
INFO_KEYS = {"tip", "goal", "kappa", "kappa_cmd", "distance", "is_success", "reward_distance"}


def make(backend, rung, **kwargs):
    if backend == "mujoco":
        kwargs["rung"] = rung
    return gym.make("ContinuumReach-v0", backend=backend, **kwargs)


@pytest.mark.parametrize("backend, rung", BACKENDS)
def test_checkers_pass(backend, rung):
    env = make(backend, rung)
    gym_check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(env.unwrapped, warn=True)
    env.close()


def test_registration_defaults():
    env = gym.make("ContinuumReach-v0")
    assert env.spec.max_episode_steps == 200
    assert env.unwrapped.backend.name == "kinematic"
    assert env.unwrapped.metadata["render_fps"] == 10
    long_env = gym.make("ContinuumReach-v0", max_episode_steps=1000)
    assert long_env.spec.max_episode_steps == 1000


def rollout(env, seed, steps=40):
    obs, info = env.reset(seed=seed)
    action_rng = np.random.default_rng(seed)
    frames = [obs]
    rewards = []
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(action_rng.uniform(-1, 1, 3).astype(np.float32))
        frames.append(obs)
        rewards.append(reward)
    return np.array(frames), np.array(rewards), info


@pytest.mark.parametrize("backend, rung", BACKENDS)
def test_same_seed_same_rollout(backend, rung):
    a = rollout(make(backend, rung), seed=7)
    b = rollout(make(backend, rung), seed=7)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    c = rollout(make(backend, rung), seed=8)
    assert not np.array_equal(a[0], c[0])


@pytest.mark.parametrize("backend, rung", BACKENDS)
def test_info_and_reward(backend, rung):
    env = make(backend, rung)
    obs, info = env.reset(seed=3)
    assert INFO_KEYS <= set(info)
    obs, reward, terminated, truncated, info = env.step(np.zeros(3, np.float32))
    assert INFO_KEYS <= set(info)
    distance = np.linalg.norm(info["goal"] - info["tip"])
    assert info["distance"] == pytest.approx(distance)
    # Reward on the state after the action, equal to its terms.
    assert reward == pytest.approx(-distance / 0.3)
    assert reward == pytest.approx(info["reward_distance"])
    assert obs.dtype == np.float32 and obs.shape == (9,)
    np.testing.assert_allclose(obs[:2], info["tip"] / 0.3, rtol=1e-6)
    np.testing.assert_allclose(obs[4:6], 10 * (info["goal"] - info["tip"]) / 0.3, rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(obs[6:], (info["kappa"] - 6.0) / 10.0, rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize("backend, rung", BACKENDS)
def test_observations_and_info_are_copies(backend, rung):
    env = make(backend, rung)
    obs, info = env.reset(seed=1)
    keep_obs, keep_tip = obs.copy(), info["tip"].copy()
    obs[:] = 99.0
    info["tip"][:] = 99.0
    info["goal"][:] = 99.0
    info["kappa"][:] = 99.0
    obs2, _, _, _, info2 = env.step(np.zeros(3, np.float32))
    np.testing.assert_allclose(info2["tip"], keep_tip, atol=1e-3)
    assert np.all(np.abs(obs2) < 5) and not np.allclose(info2["goal"], 99.0)
    assert np.abs(obs2 - keep_obs).max() < 0.1


def test_bonus_reward_terms_add_up():
    env = gym.make("ContinuumReach-v0", reward="bonus")
    _, info = env.reset(seed=0, options={"kappa": [1.0, 1.0, 1.0]})
    env.reset(seed=0, options={"kappa": [1.0, 1.0, 1.0], "goal": info["tip"] + [0.002, 0.0]})
    _, reward, _, _, info = env.step(np.zeros(3, np.float32))
    assert info["is_success"] and info["reward_success"] == 0.5
    assert reward == pytest.approx(info["reward_distance"] + info["reward_success"])
    assert reward == pytest.approx(0.5 - info["distance"] / 0.3)


def test_paper_mode():
    env = gym.make("ContinuumReach-v0", observation="paper", reward="paper")
    obs, info = env.reset(seed=0)
    assert obs.shape == (4,)
    np.testing.assert_allclose(obs, np.concatenate([info["tip"], info["goal"]]), rtol=1e-6)
    _, reward, _, _, info = env.step(np.zeros(3, np.float32))
    assert reward == pytest.approx(-info["distance"] ** 2)


def test_kinematic_step_is_exact_integration_and_shape():
    env = gym.make("ContinuumReach-v0").unwrapped
    env.reset(seed=0, options={"kappa": [0.0, 5.0, 15.95], "goal": [0.0, 0.3]})
    _, _, _, _, info = env.step(np.array([1.0, -0.5, 1.0], np.float32))
    np.testing.assert_allclose(info["kappa"], [0.1, 4.95, 16.0])  # clipped at the limit
    np.testing.assert_allclose(info["tip"], kinematics.forward(info["kappa"], 0.1)[:2], atol=1e-15)
    # Out-of-range finite actions are clipped to [-1, 1].
    _, _, _, _, big = env.step(np.array([5.0, -7.0, 0.0], np.float32))
    np.testing.assert_allclose(big["kappa"], [0.2, 4.85, 16.0])
    # No drift over a long episode: the tip is always FK of the curvature.
    for _ in range(300):
        _, _, _, _, info = env.step(np.array([0.3, 0.7, -0.2], np.float32))
    np.testing.assert_allclose(info["tip"], kinematics.forward(info["kappa"], 0.1)[:2], atol=1e-15)


def test_reset_options_set_state_exactly():
    env = gym.make("ContinuumReach-v0").unwrapped
    obs, info = env.reset(seed=0, options={"kappa": [1.0, 2.0, 3.0], "goal": [-0.1, 0.2]})
    np.testing.assert_array_equal(info["kappa"], [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(info["goal"], [-0.1, 0.2])


def test_sampled_goals_are_reachable_and_start_within_limits():
    env = gym.make("ContinuumReach-v0").unwrapped
    for seed in range(20):
        _, info = env.reset(seed=seed)
        assert np.all((info["kappa"] >= -4) & (info["kappa"] <= 16))
        env.task.check_goal(info["goal"])  # raises if unreachable


@pytest.mark.parametrize("options, message", [
    ({"kappa": [0.0, 0.0, 20.0]}, "outside the curvature limits"),
    ({"kappa": [0.0, 0.0]}, "shape"),
    ({"kappa": [0.0, np.nan, 0.0]}, "finite"),
    ({"goal": [0.25, 0.0]}, "outside the reachable task space"),
    ({"goal": [1.0, 1.0]}, "outside the reachable task space"),
    ({"goal": [0.0, np.inf]}, "finite"),
    ({"goal": [0.1, 0.1, 0.1]}, "shape"),
    ({"start": [0.0, 0.0, 0.0]}, "unknown reset option"),
])
def test_bad_reset_options(options, message):
    env = gym.make("ContinuumReach-v0")
    with pytest.raises(ValueError, match=message):
        env.reset(seed=0, options=options)


@pytest.mark.parametrize("backend, rung", BACKENDS[:2])
@pytest.mark.parametrize("action, message", [
    (np.array([np.nan, 0.0, 0.0]), "finite"),
    (np.array([np.inf, 0.0, 0.0]), "finite"),
    (np.zeros(2), "shape"),
    (np.zeros((3, 1)), "shape"),
])
def test_bad_actions(backend, rung, action, message):
    env = make(backend, rung).unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match=message):
        env.step(action)


def test_terminate_on_success_and_truncation():
    env = gym.make("ContinuumReach-v0", terminate_on_success=True)
    _, info = env.reset(seed=0, options={"kappa": [1.0, 1.0, 1.0]})
    goal = info["tip"] + np.array([0.001, 0.0])
    env.reset(seed=0, options={"kappa": [1.0, 1.0, 1.0], "goal": goal})
    _, _, terminated, truncated, info = env.step(np.zeros(3, np.float32))
    assert info["is_success"] and terminated and not truncated
    env = gym.make("ContinuumReach-v0", max_episode_steps=5)
    env.reset(seed=0)
    for _ in range(5):
        _, _, terminated, truncated, _ = env.step(np.zeros(3, np.float32))
    assert truncated and not terminated


def test_other_robot_specs():
    env = gym.make("ContinuumReach-v0", robot={"n_sections": 5, "lengths": 0.06})
    obs, _ = env.reset(seed=0)
    assert env.action_space.shape == (5,) and obs.shape == (11,)
    gym_check_env(env.unwrapped, skip_render_check=True)


def test_unknown_backend_and_misplaced_options():
    with pytest.raises(ValueError, match="unknown backend"):
        gym.make("ContinuumReach-v0", backend="bullet")
    with pytest.raises(ValueError, match="the kinematic backend takes none"):
        gym.make("ContinuumReach-v0", backend="kinematic", rung="gravity")
    with pytest.raises(ValueError, match="unknown rung 'wobbly'"):
        gym.make("ContinuumReach-v0", backend="mujoco", rung="wobbly")
    with pytest.raises(ValueError, match="observation"):
        gym.make("ContinuumReach-v0", observation="pixels")


def test_goals_are_checked_in_batches_like_one_by_one(rng):
    from continuum_mj.tasks import ReachTask

    task = ReachTask()
    goals = task.sample_goal(rng, (300,))
    np.testing.assert_array_equal(task.check_goals(goals), goals)
    # An unreachable goal inside a batch is named, whichever pass finds it.
    hole = np.array([0.0, 0.05])  # near the base: the curvature limits keep the tip away
    with pytest.raises(ValueError, match="outside the reachable task space") as batch_error:
        task.check_goals(np.vstack([goals[:5], hole, goals[5:10]]))
    with pytest.raises(ValueError, match="outside the reachable task space") as one_error:
        task.check_goal(hole)
    assert str(batch_error.value) == str(one_error.value)
    with pytest.raises(ValueError, match=r"shape \(G, 2\)"):
        task.check_goals(np.zeros(2))


def test_kappa_from_unit_draws_what_uniform_draws():
    from continuum_mj.tasks import ReachTask

    task = ReachTask()
    ours = task.sample_kappa(np.random.default_rng(11), (500,))
    theirs = np.random.default_rng(11).uniform(task.spec.kappa_min, task.spec.kappa_max, (500, 3))
    np.testing.assert_array_equal(ours, theirs)


def test_precise_reward_keeps_paying_near_the_goal():
    from continuum_mj.tasks import ReachTask

    task = ReachTask(reward="precise")
    d = np.array([0.0, 0.0005, 0.001, 0.002, 0.005, 0.01, 0.1, 0.3])
    reward, terms = task.reward_terms(d)
    assert reward[0] == 0.0 and reward[-1] == pytest.approx(-1.0)
    assert np.all(np.diff(reward) < 0)
    # Its slope between 1 and 2 mm is far steeper than the linear reward's (1 / L per m).
    slope = (reward[2] - reward[3]) / 0.001
    assert slope > 20 / 0.3
    np.testing.assert_array_equal(terms["reward_distance"], reward)


@pytest.mark.parametrize("backend", ["kinematic", "mujoco"])
def test_precise_observation_adds_a_log_scaled_error(backend):
    from continuum_mj.tasks import ReachTask

    env = gym.make("ContinuumReach-v0", backend=backend, observation="precise", reward="precise")
    obs, info = env.reset(seed=2)
    assert obs.shape == (11,) and env.observation_space.contains(obs)
    task = ReachTask(observation="precise")
    seen = task.decode(obs)
    np.testing.assert_allclose(seen["tip"], info["tip"], atol=1e-6)
    error = info["goal"] - info["tip"]
    expected = np.sign(error) * np.log1p(np.abs(error) / 5e-4) / np.log1p(0.3 / 5e-4)
    np.testing.assert_allclose(obs[9:], expected, rtol=1e-5, atol=1e-7)
    # The last millimetre spans a good part of the log scale: 1 mm is 17 % of the way to L.
    assert task._log_error(np.array([0.001]))[0] == pytest.approx(0.17, abs=0.01)


def boundary_shapes(rng, count):
    """Curvatures on the faces and edges of the limit box and just inside them."""
    kappa = rng.uniform(-4, 16, (count, 3))
    rows = np.arange(count)
    face = rng.integers(0, 3, count)
    kappa[rows, face] = np.where(rng.random(count) < 0.5, 16.0, -4.0)
    edge = rng.random(count) < 0.3
    kappa[edge, (face[edge] + 1) % 3] = np.where(rng.random(edge.sum()) < 0.5, 16.0, -4.0)
    near = rng.random(count) < 0.3
    kappa[near] = np.clip(kappa[near] - np.sign(kappa[near] - 6) * rng.uniform(0, 1e-3, (near.sum(), 3)), -4, 16)
    return kappa


def test_no_reachable_goal_is_refused_even_on_the_faces_of_the_box():
    from continuum_mj.tasks import ReachTask

    task = ReachTask()
    # Refused before the bound-aware search (issue 14): kappa = [16, 15.497, -0.638] reaches it to 1e-11 m.
    task.check_goal([-0.1293503750989335, -0.10250496577260557])
    goals = task.goal_of(boundary_shapes(np.random.default_rng(7), 10_000))
    np.testing.assert_array_equal(task.check_goals(goals), goals)  # none of the 10,000 refused


def test_truly_unreachable_goals_are_all_refused():
    from scipy.spatial import cKDTree

    from continuum_mj.tasks import ReachTask

    task = ReachTask()
    rng = np.random.default_rng(3)
    tips = task.goal_of(np.concatenate([rng.uniform(-4, 16, (400_000, 3)), boundary_shapes(rng, 200_000)]))
    candidates = rng.uniform(-0.3, 0.3, (20_000, 2))
    candidates = candidates[np.hypot(*candidates.T) < 0.3]
    far, _ = cKDTree(tips).query(candidates)
    outside = candidates[far > 0.01][:200]  # more than 1 cm from every sampled tip
    assert len(outside) >= 50
    for goal in outside:
        with pytest.raises(ValueError, match="outside the reachable task space"):
            task.check_goal(goal)


def test_goal_given_by_its_witness_curvatures():
    from continuum_mj.envs.vector import ContinuumReachVectorEnv

    witness = np.array([16.0, 15.497, -0.638])
    env = gym.make("ContinuumReach-v0").unwrapped
    _, info = env.reset(options={"kappa": [1, 2, 3], "goal_kappa": witness})
    np.testing.assert_allclose(info["goal"], kinematics.forward(witness, 0.1)[:2], atol=1e-15)
    with pytest.raises(ValueError, match="'goal' and 'goal_kappa' both give the goal"):
        env.reset(options={"goal": [0, 0.3], "goal_kappa": witness})
    with pytest.raises(ValueError, match="goal_kappa.*outside the curvature limits"):
        env.reset(options={"goal_kappa": [17, 0, 0]})
    vec = ContinuumReachVectorEnv(2)
    _, info = vec.reset(options={"goal_kappa": np.stack([witness, np.zeros(3)])})
    np.testing.assert_allclose(info["goal"][0], kinematics.forward(witness, 0.1)[:2], atol=1e-15)
