"""The natively vectorised env against N single envs, and the SB3 adapter."""

import gymnasium as gym
import numpy as np
import pytest

from continuum_mj.envs.vector import ContinuumReachVectorEnv
from continuum_mj.learning.sb3_vec import Sb3VecEnv

KEYS = ("tip", "goal", "kappa", "kappa_cmd", "distance", "is_success", "reward_distance")


def assert_same(batched, single):
    """Equal up to the 1 ulp between the batched sin/cos (SIMD) and the single env's (libm)."""
    batched, single = np.asarray(batched), np.asarray(single)
    if batched.dtype == bool or single.dtype == bool:
        np.testing.assert_array_equal(batched, single)
    elif batched.dtype == np.float32:  # observations: a float32 rounding apart at most
        np.testing.assert_allclose(batched, single, rtol=2e-7, atol=1e-7)
    else:
        np.testing.assert_allclose(batched, single, rtol=1e-12, atol=1e-15)


def test_make_vec_returns_the_native_env():
    envs = gym.make_vec("ContinuumReach-v0", num_envs=8, vectorization_mode="vector_entry_point")
    assert isinstance(envs.unwrapped, ContinuumReachVectorEnv)
    assert envs.unwrapped.max_episode_steps == 200
    obs, info = envs.reset(seed=0)
    assert obs.shape == (8, 9) and obs.dtype == np.float32 and obs.flags.c_contiguous
    assert envs.observation_space.shape == (8, 9) and envs.action_space.shape == (8, 3)


# Each task's own info keys, compared beside the common ones.
TASK_KEYS = {"ContinuumReach-v0": (), "ContinuumPose-v0": ("tip_angle", "angle_error", "reward_angle"),
             "ContinuumTrack-v0": ("target",),
             "ContinuumObstacles-v0": ("collision", "clearance", "reward_proximity", "reward_collision"),
             "ContinuumReach3D-v0": ()}


@pytest.mark.parametrize("env_id", sorted(TASK_KEYS))
@pytest.mark.parametrize("backend,horizon,steps", [("kinematic", 4, 14), ("mujoco", 4, 14),
                                                   ("kinematic", 1, 40)])  # 20 resets: past 16 drawn ahead
def test_matches_single_envs_step_by_step_with_autoreset(env_id, backend, horizon, steps):
    n = 3
    kwargs = dict(backend=backend, terminate_on_success=False)
    if backend == "mujoco":
        kwargs["rung"] = "default"
    vec = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", max_episode_steps=horizon,
                       **kwargs).unwrapped
    singles = [gym.make(env_id, max_episode_steps=horizon, **kwargs) for _ in range(n)]
    obs, info = vec.reset(seed=100)
    for i, env in enumerate(singles):
        single_obs, single_info = env.reset(seed=100 + i)
        assert_same(obs[i], single_obs)
        assert_same(info["goal"][i], single_info["goal"])
    rng = np.random.default_rng(0)
    ended = [False] * n
    for _ in range(steps):  # crosses autoresets
        actions = rng.uniform(-1.5, 1.5, (n,) + vec.single_action_space.shape).astype(np.float32)
        obs, reward, terminated, truncated, info = vec.step(actions)
        for i, env in enumerate(singles):
            if ended[i]:  # next-step autoreset: the sub-env resets, its action is ignored
                expected_obs, expected_info = env.reset()
                expected = (expected_obs, 0.0, False, False)
                ended[i] = False
            else:
                o, r, te, tr, expected_info = env.step(actions[i])
                expected = (o, r, te, tr)
                ended[i] = te or tr
            assert_same(obs[i], expected[0])
            assert_same(reward[i], expected[1])
            assert terminated[i] == expected[2] and truncated[i] == expected[3]
            for key in KEYS + TASK_KEYS[env_id]:
                assert_same(info[key][i], expected_info[key])


def test_costly_episodes_made_ahead_are_the_episodes_made_in_place():
    """The obstacle layouts are made ahead in a worker (`_EpisodesAhead`): the same episodes as
    made in place, and (once the worker has had time) used."""
    import concurrent.futures

    def run(ahead):
        env = ContinuumReachVectorEnv(3, task="obstacles", max_episode_steps=3)
        if not ahead:
            env._ahead = None
        observations = [env.reset(seed=4)[0]]
        for step in range(9):  # three episodes each
            if ahead:
                concurrent.futures.wait(list(env._ahead._pending.values()))
            observations.append(env.step(np.full((3, 3), 0.5, np.float32))[0])
        made = env._ahead.made_ahead if ahead else 0
        env.close()
        return np.array(observations), made

    (with_worker, made), (in_place, _) = run(True), run(False)
    np.testing.assert_array_equal(with_worker, in_place)
    assert made == 3 * 2  # every episode after the first of each sub-env


def test_same_step_autoreset_and_final_obs():
    vec = ContinuumReachVectorEnv(2, max_episode_steps=3, autoreset_mode="same_step")
    vec.reset(seed=0)
    for _ in range(2):
        vec.step(np.zeros((2, 3), np.float32))
    obs, _, _, truncated, info = vec.step(np.zeros((2, 3), np.float32))
    assert truncated.all() and info["_final_obs"].all()
    assert not np.array_equal(obs, info["final_obs"])  # obs is already the next episode's first
    obs2, _, _, truncated2, _ = vec.step(np.zeros((2, 3), np.float32))
    assert not truncated2.any()


def test_reset_options_broadcast_and_mask():
    vec = ContinuumReachVectorEnv(3, autoreset_mode="disabled")
    _, info = vec.reset(seed=0, options={"kappa": [1.0, 2.0, 3.0], "goal": np.tile([-0.1, 0.2], (3, 1))})
    np.testing.assert_array_equal(info["kappa"], np.tile([1.0, 2.0, 3.0], (3, 1)))
    before = info["goal"].copy()
    _, info = vec.reset(options={"reset_mask": np.array([False, True, False])})
    assert np.array_equal(info["goal"][0], before[0]) and not np.array_equal(info["goal"][1], before[1])
    with pytest.raises(ValueError, match="outside the curvature limits"):
        vec.reset(options={"kappa": [0.0, 0.0, 99.0]})
    with pytest.raises(ValueError, match="shape"):
        vec.reset(options={"goal": np.zeros((2, 2))})


def test_bad_actions_raise():
    vec = ContinuumReachVectorEnv(2)
    vec.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        vec.step(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="finite"):
        vec.step(np.full((2, 3), np.nan))


def test_sb3_adapter_semantics():
    from stable_baselines3.common.vec_env import VecMonitor

    env = VecMonitor(Sb3VecEnv(4, max_episode_steps=5), info_keywords=("is_success",))
    env.seed(3)
    obs = env.reset()
    assert obs.shape == (4, 9)
    for _ in range(5):
        obs, reward, dones, infos = env.step(np.zeros((4, 3), np.float32))
    assert dones.all()
    assert all(info["TimeLimit.truncated"] for info in infos)
    assert all(info["terminal_observation"].shape == (9,) for info in infos)
    assert all("episode" in info and info["episode"]["l"] == 5 for info in infos)


def test_sb3_trains_on_the_adapter():
    from stable_baselines3 import DDPG
    from stable_baselines3.common.logger import Logger

    model = DDPG("MlpPolicy", Sb3VecEnv(4), learning_starts=50, seed=0, verbose=0,
                 policy_kwargs={"net_arch": [16, 16]})
    model.set_logger(Logger(folder=None, output_formats=[]))  # (SB3's default logger leaves a tempdir/SB3-<date>)
    model.learn(200)
    assert model.num_timesteps >= 200


def test_returned_arrays_are_not_changed_by_later_steps():
    """Readouts are handed out without copies, so later steps and resets must never write into them."""
    vec = ContinuumReachVectorEnv(5, max_episode_steps=2)
    obs, info = vec.reset(seed=1)
    kept = [(obs, obs.copy())] + [(info[key], np.array(info[key])) for key in KEYS]
    actions = np.full((5, 3), 0.7, np.float32)
    for _ in range(5):  # through two autoresets
        obs, reward, _, _, info = vec.step(actions)
        kept += [(obs, obs.copy()), (reward, reward.copy())] + [(info[key], np.array(info[key])) for key in KEYS]
    for _ in range(2):
        vec.step(-actions)
    for given, copy in kept:
        np.testing.assert_array_equal(given, copy)


def test_batched_mujoco_reports_blow_ups_like_the_single_env():
    # An explicit integrator with a huge step cannot hold the stiff chain: MuJoCo resets the
    # diverged data inside the batched rollout, which must still count as a failure.
    options = {"integrator": "euler", "timestep": 0.02}
    vec = ContinuumReachVectorEnv(2, backend="mujoco", mujoco_options=options, autoreset_mode="disabled")
    vec.reset(seed=0)
    for _ in range(50):
        _, _, _, truncated, info = vec.step(np.ones((2, 3), np.float32))
        if truncated.all():
            break
    assert truncated.all() and info["_physics_failure"].all()
    assert all("diverged" in message for message in info["physics_failure"])
    frozen = vec.backend.tip_position
    vec.step(np.ones((2, 3), np.float32))  # failed robots stay frozen until reset
    np.testing.assert_array_equal(vec.backend.tip_position, frozen)


def test_batched_mujoco_steps_the_healthy_robots_exactly_as_alone():
    from continuum_mj.backends.batched import MujocoBatch
    from continuum_mj.backends.mujoco_backend import MujocoBackend
    from continuum_mj.spec import RobotSpec

    spec, rng = RobotSpec(), np.random.default_rng(3)
    starts = rng.uniform(-4, 16, (3, 3))
    batch = MujocoBatch(spec, 3, "default", threads=2)
    batch.reset(np.arange(3), starts)
    alone = [MujocoBackend(spec, "default") for _ in range(3)]
    for robot, start in zip(alone, starts):
        robot.reset(start)
    batch.robots[1]._failure = "marked failed by the test"  # frozen: the rollout runs robots 0 and 2
    frozen = batch.robots[1].tip_position
    for _ in range(3):
        rates = rng.uniform(-1, 1, (3, 3))
        batch.step(rates)
        for i in (0, 2):
            alone[i].step(rates[i])
    for i in (0, 2):
        np.testing.assert_array_equal(batch.robots[i].tip_position, alone[i].tip_position)
        np.testing.assert_array_equal(batch.robots[i].kappa, alone[i].kappa)
    np.testing.assert_array_equal(batch.robots[1].tip_position, frozen)
    assert batch.failed.tolist() == [False, True, False]
    batch.close()
