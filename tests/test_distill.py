"""Distillation from the privileged teacher (issue 11): the teacher against the band's closed form,
DAgger moving the student toward it, the ``distill:`` block in training, and its bad inputs."""

import numpy as np
import pytest
import torch
from conftest import PPO_TINY, tiny_config

from continuum_mj.envs.vector import ContinuumVectorEnv
from continuum_mj.evaluation.protocol import EvalProtocol
from continuum_mj.ladder import REALISTIC_PLANT
from continuum_mj.learning.algorithms import make_model
from continuum_mj.learning.config import SATURATED_CAP, DistillConfig, TrainConfig
from continuum_mj.learning.distill import (
    EXACT_PLANT,
    _labeller,
    action_error,
    distill,
    teacher_on_protocol,
)
from continuum_mj.learning.training import make_vec_env, train
from continuum_mj.policies.actions import EpisodeActions
from continuum_mj.policies.files import training_cost

RUNG = REALISTIC_PLANT  # the realistic rung's effects on the kinematic plant


def _teacher_episodes(randomize, episodes=60):
    """The teacher on the held-out protocol's first episodes: (final distances, final shapes, plans,
    the plans' tip distances from the goals)."""
    run = teacher_on_protocol(EvalProtocol(episodes=episodes), randomize)
    return run["distance"], run["kappa"], run["plans"], run["plan_residual"]


def test_the_teacher_plans_inside_what_the_band_leaves_reachable_and_gets_there():
    """A section driven up against a 3 1/m band bends to at most 16 - 3 = 13 1/m, down to -4 + 3:
    every plan keeps to that (or to where the section already is), and the shape ends on it — the
    command leading by the band, under the lag — so the tip is on the goal whenever the plan fits
    in the episode."""
    distance, shape, plans, residual = _teacher_episodes(RUNG)
    assert np.all((plans <= 13.0 + 1e-9) | np.isclose(plans, shape, atol=1e-3))
    assert np.all((plans >= -1.0 - 1e-9) | np.isclose(plans, shape, atol=1e-3))
    on_plan = np.abs(shape - plans).max(axis=1) < 1e-3
    assert on_plan.mean() > 0.8
    # On its plan the tip is where the plan's is: on the goal, or (a goal the band puts out of
    # reach) the nearest the box allows.
    assert np.all(np.abs(distance - residual)[on_plan] < 1e-4)
    assert np.mean(residual < 1e-6) > 0.7  # the band puts about a fifth of the goals out of exact reach
    assert np.mean(distance < 0.01) > 0.8     # measured: 88.8 % of 500 held-out episodes
    # Without friction the teacher is the time-optimal straight line: every goal, exactly.
    distance, *_ = _teacher_episodes({"backlash": [0.0, 0.0]}, episodes=20)
    assert np.all(distance < 1e-4)


def _labels_error(model, config, teacher, seed=123):
    """Mean squared gap between the student's and the teacher's actions on teacher rollouts."""
    env = ContinuumVectorEnv(16, "kinematic", autoreset_mode="disabled", **{
        k: v for k, v in config.env_kwargs().items() if k != "backend"})
    label, _ = _labeller(teacher, env, config.hyperparams["randomize"])
    obs, info = env.reset(seed=seed)
    student = EpisodeActions(model)  # its mean action, clipped (and a recurrent one's memory)
    errors = []
    for t in range(60):
        target = label(obs, info, t == 0)
        errors.append(np.mean((student(obs) - target) ** 2))
        obs, _, _, _, info = env.step(target.astype(np.float32))
    return float(np.mean(errors))


# The recurrent student learns more slowly from 64 episodes: 8 epochs at 3e-3 over batches of
# four whole episodes took its gap from 0.946 to 0.477 and 0.447 (seeds 0, 1), so it is asked
# for 0.6 of where it started, the feed-forward ones for half.
LSTM_SETTINGS = {"epochs": 8, "learning_rate": 3e-3, "batch_size": 800}


@pytest.mark.parametrize("teacher, loss, algo", [("privileged", "mse", "ppo"), ("hysteresis", "mse", "ppo"),
                                                 ("hysteresis", "saturated", "ppo"),
                                                 ("privileged", "saturated", "ppo_lstm")])
def test_dagger_moves_the_student_toward_the_teacher(teacher, loss, algo):
    """Either teacher: the one that reads the plant, or the hysteresis baseline that reads only
    the observations; either loss (the gap is measured on the clipped action, which both fit);
    a feed-forward student or a recurrent one (learning whole episodes from their start)."""
    lstm = {"lstm_hidden_size": 32} if algo == "ppo_lstm" else {}
    settings, ratio = (LSTM_SETTINGS, 0.6) if lstm else ({"epochs": 4}, 0.5)
    config = TrainConfig.resolve(algo, "fast", {"n_envs": 2, "batch_size": 256, "net_arch": [64, 64], "randomize": RUNG,
                                                "env_kwargs": {"history": {"travel": 64}}, **lstm}, seed=0)
    torch.manual_seed(0)
    model = make_model(config, make_vec_env(config, None), None)
    before = _labels_error(model, config, teacher)
    rounds = []
    steps = distill(model, config, DistillConfig(rounds=2, episodes=32, log_std=-1.5, teacher=teacher, loss=loss,
                                                 **settings),
                    rounds.append)
    assert steps == 2 * 32 * 200 and rounds == [32 * 200, 2 * 32 * 200]
    after = _labels_error(model, config, teacher)
    assert after < ratio * before, (before, after)
    assert np.allclose(model.policy.log_std.detach().numpy(), -1.5)


def test_an_exact_share_runs_on_the_exact_model_taught_by_the_teacher_made_for_it(monkeypatch):
    """``exact_share``: that share of each round's episodes on the exact kinematic model (the
    training robots without their randomisation), labelled by the hysteresis baseline designed
    for it (`EXACT_PLANT`), the rest on the training robots by the one designed for theirs."""
    import continuum_mj.learning.distill as module

    made = []

    def spy(name, env, randomize, workers):
        made.append((env.num_envs, env.randomization is not None, randomize))
        return _labeller(name, env, randomize, workers)

    monkeypatch.setattr(module, "_labeller", spy)
    config = TrainConfig.resolve("ppo", "fast", {"n_envs": 2, "batch_size": 256, "net_arch": [64, 64], "randomize": RUNG,
                                                 "env_kwargs": {"history": {"travel": 64}}}, seed=0)
    model = make_model(config, make_vec_env(config, None), None)
    rounds = []
    steps = distill(model, config, DistillConfig(rounds=2, episodes=8, epochs=1, teacher="hysteresis",
                                                 exact_share=0.75), rounds.append)
    assert steps == 2 * 8 * 200 and rounds == [8 * 200, 2 * 8 * 200]  # both models' episodes counted
    assert made == [(2, True, RUNG), (6, False, EXACT_PLANT)]
    with pytest.raises(ValueError, match="exact_share .* needs teacher: hysteresis"):
        TrainConfig.resolve("ppo", "fast", {"randomize": RUNG, "distill": {"exact_share": 0.5}})
    with pytest.raises(ValueError, match=r"distill.exact_share must be a number >= 0 and <= 0.9"):
        TrainConfig.resolve("ppo", "fast", {"randomize": RUNG, "distill": {"exact_share": 1.0, "teacher": "hysteresis"}})
    with pytest.raises(ValueError, match="leaves no episode on one of the two models"):
        distill(model, config, DistillConfig(rounds=1, episodes=1, teacher="hysteresis", exact_share=0.75))


def test_the_pose_compensator_made_for_the_exact_model_reaches_its_goals_where_the_band_s_misses():
    """Why ``exact_share``: the pose compensator designed for the friction band misses on the
    exact kinematic model (its band offsets turn the unsensed tip angle: 49.7 % of 1,000 held-out
    episodes); designed for that model (`EXACT_PLANT`) it reaches them."""
    from continuum_mj.control.baselines import HysteresisController
    from continuum_mj.evaluation.protocol import evaluate_policy
    from continuum_mj.spec import RobotSpec
    from continuum_mj.tasks import make_task

    success = {}
    for name, plant in (("band", None), ("exact", EXACT_PLANT)):
        controller = HysteresisController(plant=plant, task=make_task("pose", RobotSpec()))
        success[name] = evaluate_policy(controller, EvalProtocol(episodes=24), task="pose").success_final.mean()
    assert success["exact"] >= 0.95 and success["band"] <= 0.75, success


def test_the_saturated_loss_counts_a_mean_beyond_a_saturated_label_as_on_it():
    """A label at +1 or -1 is met by any mean from the bound to SATURATED_CAP beyond it (the env
    clips there), missed by the shortfall inside and by the overshoot past the cap; a label inside
    the bounds is plain least squares, as with ``mse``."""
    labels = torch.tensor([1.0, 1.0, 1.0, 1.0, -1.0, -1.0, 0.2, 0.2])
    mean = torch.tensor([0.5, 1.0, 1.4, 2.0, -1.3, 0.0, 0.5, 1.4])
    assert SATURATED_CAP == 1.5
    assert torch.allclose(action_error(mean, labels, "saturated"),
                          torch.tensor([-0.5, 0.0, 0.0, 0.5, 0.0, 1.0, 0.3, 1.2]))
    assert torch.allclose(action_error(mean, labels, "mse"), mean - labels)


def test_a_distill_block_runs_before_ppo_and_counts_in_the_run(tmp_path):
    config = tiny_config(1664, "ppo", {**PPO_TINY, "randomize": RUNG,
                                       "distill": {"rounds": 2, "episodes": 4, "epochs": 1}},
                         eval_freq=10_000, eval_episodes=2, checkpoint_freq=25_000)
    run = train(config, tmp_path, progress=False)
    rows = (run / "evaluations.csv").read_text().splitlines()[1:]
    steps = [int(row.split(",")[0]) for row in rows]
    # A validation after each round (800, 1600 steps), then the final one after PPO's 64 steps.
    assert steps == [800, 1600, 1664]
    walls = [float(row.split(",")[1]) for row in rows]
    assert walls == sorted(walls)  # PPO's clock goes on from the rounds'
    # Fine-tuning it starts from its weights: no second distillation, on any backend.
    tuned = TrainConfig.resolve_from(run, backend="mujoco", rung="realistic")
    assert "distill" not in tuned.hyperparams and "randomize" not in tuned.hyperparams


def test_the_hysteresis_teacher_distills_on_mujoco_too(tmp_path):
    """It labels from the observations alone, so DAgger runs on the MuJoCo rung itself (here a
    fine-tune: rounds of MuJoCo episodes before PPO's steps, counted as MuJoCo steps)."""
    source = tiny_config(64, "ppo", {**PPO_TINY, "env_kwargs": {"history": {"travel": 64}}}, eval_freq=10_000,
                         eval_episodes=2, checkpoint_freq=25_000)
    run = train(source, tmp_path / "kinematic", progress=False)
    tuned = TrainConfig.resolve_from(run, {"distill": {"rounds": 1, "episodes": 2, "epochs": 1, "teacher": "hysteresis"}},
                                     backend="mujoco", rung="realistic", total_timesteps=400,
                                     eval_freq=10_000, eval_episodes=2)
    tuned_run = train(tuned, tmp_path / "mujoco", progress=False)
    rows = (tuned_run / "evaluations.csv").read_text().splitlines()[1:]
    assert [int(row.split(",")[0]) for row in rows] == [400]  # 2 MuJoCo episodes of 200 steps, no PPO steps left
    assert training_cost(tuned_run)["steps"] == {"kinematic": 64, "mujoco": 400}  # the methods table's cost
    with pytest.raises(ValueError, match="the privileged teacher needs the kinematic backend"):
        TrainConfig.resolve_from(run, {"distill": {"teacher": "privileged"}}, backend="mujoco",
                                 rung="realistic")


@pytest.mark.parametrize("change, message", [
    ({"distill": {"rounds": 0}}, "distill.rounds"),
    ({"distill": {"teacher": "band"}}, r"distill.teacher must be one of \['privileged', 'hysteresis'\]"),
    ({"distill": {"student": "band"}}, "unknown distill key"),
    ({"distill": {"loss": "huber"}}, r"distill.loss must be one of \['mse', 'saturated'\]"),
    ({"distill": [4]}, "distill must be a mapping"),
])
def test_bad_distill_blocks_are_refused_by_name(change, message):
    with pytest.raises(ValueError, match=message):
        TrainConfig.resolve("ppo", "fast", {"randomize": RUNG, **change})


def test_distill_needs_ppo_and_a_plant_to_read():
    with pytest.raises(ValueError, match="distill pretrains a PPO policy, not ddpg"):
        TrainConfig.resolve("ddpg", "fast", {"distill": {}})
    with pytest.raises(ValueError, match="distill needs a randomize block"):
        TrainConfig.resolve("ppo", "fast", {"distill": {}})
    with pytest.raises(ValueError, match="applies to the kinematic backend"):
        TrainConfig.resolve("ppo", "fast", {"distill": {}, "randomize": RUNG}, backend="mujoco")
    with pytest.raises(ValueError, match="distill with the privileged teacher needs the kinematic backend"):
        TrainConfig.resolve("ppo", "fast", {"distill": {}}, backend="mujoco")


def test_the_teacher_in_worker_processes_teaches_the_same_student():
    """``workers``: the hysteresis teacher's rows split among processes (`control.pool`) label
    every state as the teacher alone does, so the student is the same, parameter for parameter;
    the privileged teacher, which reads the plant in this process, is refused."""
    config = TrainConfig.resolve("ppo", "fast", {"n_envs": 2, "batch_size": 256, "net_arch": [32, 32], "randomize": RUNG,
                                                 "env_kwargs": {"history": {"travel": 64}}}, seed=0)
    students = []
    for workers in (1, 2):
        torch.manual_seed(0)
        model = make_model(config, make_vec_env(config, None), None)
        distill(model, config, DistillConfig(rounds=2, episodes=10, epochs=1, teacher="hysteresis", loss="saturated",
                                             exact_share=0.5, workers=workers))
        students.append(torch.cat([p.detach().flatten() for p in model.policy.parameters()]))
    assert torch.equal(*students)
    with pytest.raises(ValueError, match="distill.workers runs the hysteresis teacher in processes"):
        TrainConfig.resolve("ppo", "fast", {"randomize": RUNG, "distill": {"workers": 2}})
