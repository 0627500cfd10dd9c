"""Domain randomisation (issue 11): draws, the plant against closed forms, single = vectorised."""

import numpy as np
import pytest

from continuum_mj import RobotSpec, kinematics
from continuum_mj.backends.batched import KinematicBatch
from continuum_mj.backends.randomization import (
    Randomization,
    draw,
    uniforms_per_episode,
)
from continuum_mj.envs.env import ContinuumReachEnv
from continuum_mj.envs.vector import ContinuumReachVectorEnv

FULL = {"actuator_lag": [0.0, 0.15], "rate_gain": [0.8, 1.2], "kappa_offset": [-1.0, 1.0], "backlash": [0.0, 4.0],
        "length_error": [-0.02, 0.02], "tip_noise": [0.0, 1.5], "latency": [0, 2], "commanded_curvature": 0.5}
ROBOT = RobotSpec()


def _plant_of(env):
    return env.backend.plant if hasattr(env.backend, "plant") else env.backend.batch.plant


def test_draws_are_within_their_ranges_vary_and_repeat_under_a_seed():
    randomization = Randomization.from_fields(FULL)
    unit = np.random.default_rng(0).random((5000, uniforms_per_episode(3)))
    params = draw(randomization, unit, 3)
    for key, (low, high) in ((k, v) for k, v in FULL.items() if isinstance(v, list)):
        values = params[key]
        assert values.min() >= low and values.max() <= high, key
        assert values.std() > 0, key
    assert set(np.unique(params["latency"])) == {0, 1, 2}  # every whole step, each about a third
    assert abs(np.mean(params["latency"] == 2) - 1 / 3) < 0.03
    assert abs(params["commanded_curvature"].mean() - 0.5) < 0.03
    # Through the env: the same seed, the same robots; the next episode, another robot.
    a, b = ContinuumReachEnv(randomize=FULL), ContinuumReachEnv(randomize=FULL)
    a.reset(seed=3), b.reset(seed=3)
    np.testing.assert_array_equal(_plant_of(a).band, _plant_of(b).band)
    first = _plant_of(a).band.copy()
    a.reset()
    assert not np.array_equal(first, _plant_of(a).band)


def test_keys_left_out_stay_off_and_the_stream_keeps_its_length():
    params = draw(Randomization.from_fields({"backlash": [1.0, 2.0]}), np.full((4, uniforms_per_episode(3)), 0.5), 3)
    np.testing.assert_array_equal(params["backlash"], 1.5)
    np.testing.assert_array_equal(params["rate_gain"], 1.0)
    np.testing.assert_array_equal(params["actuator_lag"], 0.0)
    assert not params["commanded_curvature"].any()


@pytest.mark.parametrize("fields, message", [
    ({"backlash": [2.0, 1.0]}, "low 2.0 is above high 1.0"),
    ({"backlash": 3.0}, "must be a range"),
    ({"rate_gain": [0.0, 1.0]}, "rate_gain must be a number > 0"),
    ({"latency": [0, 1.5]}, "latency must be an integer"),
    ({"commanded_curvature": 2}, "commanded_curvature must be a number >= 0 and <= 1"),
    ({"friction": [0, 1]}, "unknown randomize key"),
])
def test_bad_ranges_are_one_line_errors(fields, message):
    with pytest.raises(ValueError, match=message):
        Randomization.from_fields(fields)


def test_randomize_is_for_the_kinematic_model():
    with pytest.raises(ValueError, match="randomize applies to the kinematic backend"):
        ContinuumReachEnv("mujoco", randomize=FULL)


def _one_robot(**params):
    """A KinematicBatch of one randomised robot with the given parameters (the rest neutral)."""
    neutral = draw(Randomization(), np.zeros((1, uniforms_per_episode(3))), 3)
    neutral.update({k: np.asarray(v, dtype=np.float64) for k, v in params.items()})
    batch = KinematicBatch(ROBOT, 1, plant=True)
    batch.reset(np.array([0]), np.array([[2.0, 2.0, 2.0]]), neutral)
    return batch


def test_backlash_is_a_play_operator():
    """Against the closed form: a ramp up moves the shape only after the band, a reversal waits
    the whole band (2 b) before the shape comes back."""
    b = 1.5
    batch = _one_robot(backlash=np.full((1, 3), b))
    rate = np.full((1, 3), 1.0)  # 1/m/s: 0.1 1/m per step
    for step in range(1, 41):
        batch.step(rate)
        expected = 2.0 + max(0.0, 0.1 * step - b)
        np.testing.assert_allclose(batch.kappa[0], expected, atol=1e-12)
    np.testing.assert_allclose(batch.kappa_cmd[0], 6.0, atol=1e-12)
    for step in range(1, 41):  # back down: stuck at 4.5 until the command is 3.0 below... then follows
        batch.step(-rate)
        command = 6.0 - 0.1 * step
        np.testing.assert_allclose(batch.kappa[0], min(4.5, command + b), atol=1e-12)


def test_lag_gain_offset_and_lengths_against_closed_forms():
    tau, gain, offset = 0.15, 1.2, 0.7
    batch = _one_robot(actuator_lag=np.array([tau]), rate_gain=np.full((1, 3), gain),
                       kappa_offset=np.full((1, 3), offset), length_error=np.array([[0.02, -0.01, 0.0]]))
    np.testing.assert_allclose(batch.kappa[0], 2.7)  # at rest: the command plus the offset
    for _ in range(10):  # half the rate limit: gain x that is still within it
        batch.step(np.full((1, 3), 0.5))
    np.testing.assert_allclose(batch.kappa_cmd[0], 2.5, atol=1e-12)  # what the policy integrated
    target = 2.0 + gain * 0.5 + offset  # the plant's command moved gain x as far
    gap = batch.kappa[0] - target
    for k in range(1, 20):  # held: the lag closes the gap by exp(-dt / tau) per step
        batch.step(np.zeros((1, 3)))
        np.testing.assert_allclose(batch.kappa[0] - target, gap * np.exp(-0.1 / tau) ** k, atol=1e-12)
    lengths = ROBOT.lengths_array * np.array([1.02, 0.99, 1.0])
    np.testing.assert_allclose(batch.tip_position[0], kinematics.forward(batch.kappa[0], lengths)[:2], atol=1e-15)


def test_single_and_vectorised_envs_see_the_same_randomised_robots():
    vector = ContinuumReachVectorEnv(4, randomize=FULL, autoreset_mode="disabled")
    singles = [ContinuumReachEnv(randomize=FULL) for _ in range(4)]
    obs, _ = vector.reset(seed=21)
    np.testing.assert_array_equal(obs, [env.reset(seed=21 + i)[0] for i, env in enumerate(singles)])
    rng = np.random.default_rng(1)
    for _ in range(60):
        actions = rng.uniform(-1, 1, (4, 3)).astype(np.float32)
        obs, reward, *_ = vector.step(actions)
        steps = [env.step(a) for env, a in zip(singles, actions)]
        np.testing.assert_array_equal(obs, [s[0] for s in steps])
        np.testing.assert_array_equal(reward, [s[1] for s in steps])
    np.testing.assert_array_equal(vector.backend.plant.band, np.hstack([_plant_of(e).band for e in singles]))


@pytest.mark.parametrize("mode", ["next_step", "same_step"])
def test_history_is_the_same_on_the_single_and_the_vectorised_env(mode):
    """History {observations: 2, actions: 3}: the previous observations and actions, newest first,
    restarted at each sub-env's own reset under either autoreset mode."""
    history = {"observations": 2, "actions": 3}
    vector = ContinuumReachVectorEnv(3, history=history, max_episode_steps=5, autoreset_mode=mode)
    singles = [ContinuumReachEnv(history=history) for _ in range(3)]
    plain = ContinuumReachEnv()
    d = plain.observation_space.shape[0]
    assert vector.single_observation_space.shape == (3 * d + 3 * 3,)
    obs, _ = vector.reset(seed=4)
    expected = [env.reset(seed=4 + i)[0] for i, env in enumerate(singles)]
    np.testing.assert_array_equal(obs, expected)
    np.testing.assert_array_equal(obs[:, d:2 * d], obs[:, :d])  # at reset: copies of the first, no actions
    assert not obs[:, 3 * d:].any()
    rng = np.random.default_rng(2)
    previous = obs
    for t in range(12):
        actions = rng.uniform(-1, 1, (3, 3)).astype(np.float32)
        obs, _, terminated, truncated, info = vector.step(actions)
        ended = (t + 1) % (5 if mode == "same_step" else 6) == 0
        restarted = (mode == "same_step" and ended) or (mode == "next_step" and t % 6 == 5)
        if not restarted:
            np.testing.assert_array_equal(obs[:, d:2 * d], previous[:, :d])
            np.testing.assert_array_equal(obs[:, 3 * d:3 * d + 3], actions)
            np.testing.assert_array_equal(obs[:, 3 * d + 3:3 * d + 6], previous[:, 3 * d:3 * d + 3])
        else:
            assert not obs[:, 3 * d:].any()
        previous = obs
    vector.close()


def test_the_first_observation_stays_in_the_history_until_each_sub_env_restarts():
    """history.first: the episode's first observation after the past ones, the same all episode on
    the single and the vectorised env, and a sub-env's own new first one after its autoreset."""
    history = {"observations": 1, "first": 1, "actions": 1}
    vector = ContinuumReachVectorEnv(2, history=history, max_episode_steps=4, autoreset_mode="same_step")
    singles = [ContinuumReachEnv(history=history) for _ in range(2)]
    d = ContinuumReachEnv().observation_space.shape[0]
    assert vector.single_observation_space.shape == (3 * d + 3,)
    obs, _ = vector.reset(seed=5)
    np.testing.assert_array_equal(obs, [env.reset(seed=5 + i)[0] for i, env in enumerate(singles)])
    first = obs[:, :d].copy()
    rng = np.random.default_rng(1)
    for t in range(10):
        actions = rng.uniform(-1, 1, (2, 3)).astype(np.float32)
        obs, _, _, truncated, _ = vector.step(actions)
        if truncated.all():  # restarted in the same step: the new episode's first observation
            first = obs[:, :d].copy()
        elif t < 3:  # the first episode, step by step as on the single envs
            np.testing.assert_array_equal(obs, [env.step(a)[0] for env, a in zip(singles, actions)])
        np.testing.assert_array_equal(obs[:, 2 * d:3 * d], first)
        assert not np.array_equal(obs[:, :d], first) or truncated.all()
    vector.close()


def test_history_with_randomisation_single_equals_vectorised_step_by_step():
    kwargs = {"history": {"observations": 1, "actions": 2, "travel": 8}, "randomize": FULL}
    vector = ContinuumReachVectorEnv(2, autoreset_mode="disabled", **kwargs)
    singles = [ContinuumReachEnv(**kwargs) for _ in range(2)]
    obs, _ = vector.reset(seed=8)
    np.testing.assert_array_equal(obs, [env.reset(seed=8 + i)[0] for i, env in enumerate(singles)])
    rng = np.random.default_rng(3)
    for _ in range(30):
        actions = rng.uniform(-1.5, 1.5, (2, 3)).astype(np.float32)  # beyond [-1, 1]: recorded clipped
        obs, *_ = vector.step(actions)
        np.testing.assert_array_equal(obs, [env.step(a)[0] for env, a in zip(singles, actions)])
    assert np.abs(obs[:, -6:]).max() <= 1.0


def test_travel_counts_each_leg_and_tells_when_the_shape_leaves_the_friction_band():
    """history.travel: the signed full-rate steps since the last reversal (divided by c,
    clipped).  On a pinned 3 1/m play band at 0.1 1/m per full-rate step, a section at rest
    in the band's centre moves after 30 steps of travel, and after a reversal from the band's
    edge after 60: the travel tells where in the band it is."""
    env = ContinuumReachEnv(history={"travel": 64}, randomize={"backlash": [3.0, 3.0]})
    env.reset(seed=0, options={"kappa": [5.0, 5.0, 5.0]})
    shapes, travel = [], []
    for t in range(160):
        action = np.array([1.0 if t < 40 else -1.0, 0.5, 0.0], np.float32)
        obs, *_ = env.step(action)
        shapes.append(_plant_of(env).shape[:, 0].copy())
        travel.append(obs[-3:] * 64)
    shapes, travel = np.array(shapes), np.array(travel)
    np.testing.assert_allclose(travel[39], [40.0, 20.0, 0.0], atol=1e-5)
    np.testing.assert_allclose(travel[40:104, 0], -np.minimum(np.arange(1, 65), 64), atol=1e-5)  # clipped at c
    np.testing.assert_allclose(travel[:, 1], np.minimum(0.5 * np.arange(1, 161), 64), atol=1e-5)
    first = np.flatnonzero(np.abs(np.diff(shapes[:, 0], prepend=5.0)) > 1e-9)
    assert first[0] == 30  # the 31st step: 30 full-rate steps of travel used up the half band
    back = first[first > 40][0]  # after the reversal the shape moves once the travel crosses the band
    assert back - 39 == 61 and abs(travel[back, 0] + 61) < 1e-5
    assert np.flatnonzero(np.abs(np.diff(shapes[:, 1], prepend=5.0)) > 1e-9)[0] == 60  # half rate: 60 steps
