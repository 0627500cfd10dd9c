"""Distillation from a teacher that knows the friction: a policy that learns what the friction hides.

On a robot with tendon friction (the `realistic` rung, or the kinematic plant of domain
randomisation) reinforcement learning from scratch stalls at about three quarters of the
episodes: a section that reverses must first cross its friction band (60 steps of dead
time for a 6 1/m band at the paper's rate), and a section driven up against a band of
half-width b can bend at most to kappa_max - b, so a goal is reached in time only if the
first direction of every section is right and the path stays inside what the band leaves
reachable — decided at step 0, paid for 100 steps later.  A teacher that sees the robot's
hidden state can plan it; the policy (the student) learns to act like it from its own
observation, then reinforcement learning goes on from there.

The teacher (`BandTeacher`) sees what the policy does not: the true shape and each
section's band, lag-free command, offset, rate gain and length (the plant's state,
`continuum_mj.backends.plant`).  At the start of an episode it plans the curvatures nearest
the start in the max norm (`baselines.nearest_solution`, the time-optimal straight line)
whose tip is the goal (or nearest it), inside what the band leaves reachable
(`friction_band.reachable_box`); then each step it drives every section at up to the full
rate toward the command that holds the shape there (`friction_band.hold_action`).  The
`hysteresis` baseline (`baselines.HysteresisController`) is the same plan and drive without
the privilege: the shape estimated from the commands, the tip's error fed back.
`teacher_on_protocol` runs it on the held-out protocol (`scripts/band_reach.py`).

Distillation is DAgger (Ross, Gordon and Bagnell 2011): round 0 rolls out the teacher,
every later round the student (its mean action plus Gaussian noise, for coverage); every
visited state is labelled with the teacher's action there, and the student's mean action is
fit by least squares to all the labels so far, its value function to the discounted returns
of the rollouts.  In training it is the ``distill:`` block of a PPO preset (or ``--set
distill={…}``): the rounds run before PPO's first rollout, in the training env's own robots
(its randomisation), their env steps counted in the run's steps and their validation in
``evaluations.csv`` like PPO's own::

    distill: {rounds: 4, episodes: 512, epochs: 5, batch_size: 1024, learning_rate: 1.0e-3,
              noise: 0.1, log_std: -1.0}

``episodes`` per round (run in one batch), ``epochs`` over the aggregate after each round,
``log_std`` the policy's exploration (log standard deviation) for PPO afterwards, ``workers``
(with the ``hysteresis`` teacher, default 1) the processes the teacher runs in, each round's
robots split among them (`control.pool`: the same labels bit for bit, so the same student, in
about half the time on two cores where the teacher's plans dominate, as on the spatial
robot: ``python scripts/bench_teacher.py --task reach3d``), ``exact_share``
(with the ``hysteresis`` teacher, default 0) the share of each round's episodes run on the exact
kinematic model instead (no ``randomize``: no band, lag, noise or latency), labelled by the
`hysteresis` baseline designed for it (`EXACT_PLANT`), so that a student of a teacher made for
the friction band keeps the robot without it (a teacher made for the band misses there: the pose
compensator reaches 49.7 % of the kinematic model's episodes; the rounds' validation stays on the
training robots), ``loss``
(`LOSSES`) ``mse`` or ``saturated`` (`action_error`: a label at a bound of the action space is
met by any mean beyond it, as the env clips).  A recurrent student (``--algo ppo_lstm``: an LSTM before the layers) learns whole episodes, from
a fresh memory at their first step as every command runs it, in batches of about
``batch_size`` steps (``batch_size // 200`` episodes).  What each loss, round size and student
scored is in the research log (docs/pages/research-log.md, "Distillation").
``teacher`` (`TEACHERS`): ``privileged`` (the default), `BandTeacher`; or ``hysteresis``,
the `hysteresis` baseline designed for the training robots' plant (the ``randomize`` block
at the middle of its ranges), which labels every state from the observations the student
sees too (its shape estimate, its tip-fed bias and its plans are its own memory), so what
it teaches is what a policy can know.  The rounds run on the run's backend and robots: with
the privileged teacher the kinematic backend (it has the plant that teacher reads) and its
``randomize`` block; with ``hysteresis`` also MuJoCo, where the teacher is the baseline as the
leaderboard runs it (designed for `realistic`, `ladder.REALISTIC_PLANT`), so a kinematic
student can go on learning from the teacher on the MuJoCo rung itself (``--init``; round 0
is the teacher's again, its MuJoCo states, then the student's)::

    continuum-mj train --init RUN --backend mujoco --rung realistic --steps 204800 \
        --set "distill={rounds: 4, episodes: 256, teacher: hysteresis, learning_rate: 3.0e-4}"
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
from typing import Any, Mapping

import numpy as np
import torch

from continuum_mj import kinematics
from continuum_mj.backends.friction_band import hold_action, reachable_box
from continuum_mj.control.baselines import HysteresisController, nearest_solution
from continuum_mj.control.pool import ControllerPool
from continuum_mj.envs.env import robot_from
from continuum_mj.envs.vector import ContinuumVectorEnv
from continuum_mj.evaluation.protocol import protocol_task
from continuum_mj.learning.config import SATURATED_CAP, DistillConfig, check_distill_run
from continuum_mj.policies.actions import EpisodeActions
from continuum_mj.spec import RobotSpec


class BandTeacher:
    """The privileged teacher of the module docstring, for the B robots of one kinematic plant."""

    def __init__(self, spec: RobotSpec, plant):
        if spec.spatial:
            raise ValueError("distillation's teacher plans for the planar robot only")
        self.spec, self.plant = spec, plant
        self.plans = np.zeros((plant.command.shape[1], spec.n_curvatures))
        self.side = np.zeros_like(plant.command)  # (N, B): `friction_band.hold_action`'s

    def plan(self, rows: np.ndarray, goals: np.ndarray) -> None:
        """New episodes in ``rows``: plan from their true shapes to ``goals`` (len(rows), 2)."""
        plant, spec = self.plant, self.spec
        for row, goal in zip(np.asarray(rows), np.asarray(goals)):
            shape = plant.shape[:, row]
            robot = dataclasses.replace(spec, lengths=tuple(plant.lengths[:, row]))
            bounds = reachable_box(shape, plant.band[:, row], spec)
            self.plans[row] = nearest_solution(shape[None], goal[None], robot, bounds=bounds)[0]
            self.side[:, row] = 0.0

    def act(self) -> np.ndarray:
        """Every robot's action (B, N) in [-1, 1] now."""
        plant = self.plant
        action, self.side = hold_action(self.plans.T, plant.shape, self.side, plant.band, plant.command,
                                        self.spec, plant.offset, plant.gain)
        return action.T


def teacher_on_protocol(protocol, randomize: Mapping[str, Any], robot: RobotSpec | None = None) -> dict:
    """The teacher on the protocol's reach episodes on the plant ``randomize``: per episode the
    final ``distance`` and ``kappa`` (true shape), its ``plans`` and their tips' distance from the
    goal, ``plan_residual`` (0 where the band leaves the goal reachable)."""

    robot = robot or robot_from(None, "reach")
    task, kwargs = protocol_task(protocol, {}, robot)
    starts, _, options = protocol.draw(task)
    env = ContinuumVectorEnv(protocol.episodes, "kinematic", robot=robot, autoreset_mode="disabled",
                             randomize=randomize, max_episode_steps=protocol.horizon, **kwargs)
    _, info = env.reset(seed=protocol.seed, options={"kappa": starts, **options})
    teacher = BandTeacher(robot, env.backend.plant)
    teacher.plan(np.arange(protocol.episodes), info["goal"])
    for _ in range(protocol.horizon):
        _, _, _, _, info = env.step(teacher.act().astype(np.float32))
    env.close()
    tips = kinematics.model_of(robot).tip(teacher.plans, robot.lengths_array)
    return {"distance": info["distance"], "kappa": info["kappa"], "plans": teacher.plans.copy(),
            "plan_residual": np.linalg.norm(tips - info["goal"], axis=-1)}


def action_error(mean: torch.Tensor, labels: torch.Tensor, loss: str) -> torch.Tensor:
    """The student's error per action component, for the ``loss`` of `LOSSES`.

    ``saturated`` fits what the env applies, the mean clipped to [-1, 1]: a label at a bound
    (the teacher driving at the full rate, most of its labels) is met by any mean from the bound
    to `SATURATED_CAP` beyond it, so the student can switch between the bounds as sharply as
    the teacher does instead of rounding each switch off to a smooth least-squares ramp; the
    cap keeps the mean where PPO's exploration afterwards still reaches inside the bounds."""
    error = mean - labels
    if loss == "saturated":
        top, bottom = labels >= 1.0, labels <= -1.0
        over = torch.clamp(mean - SATURATED_CAP, min=0.0)
        under = torch.clamp(mean + SATURATED_CAP, max=0.0)
        error = torch.where(top, torch.clamp(error, max=0.0) + over, error)
        error = torch.where(bottom, torch.clamp(error, min=0.0) + under, error)
    return error


def _returns(rewards: np.ndarray, gamma: float) -> np.ndarray:
    """Discounted returns of (T, B) rewards, each episode cut at its last step."""
    out = np.zeros_like(rewards)
    running = np.zeros(rewards.shape[1])
    for t in range(len(rewards) - 1, -1, -1):
        running = rewards[t] + gamma * running
        out[t] = running
    return out


# The robot the exact kinematic model is, as a ``randomize:`` block says it: no band, no lag, no
# noise, no latency, the curvatures measured (the hysteresis teacher of ``exact_share``'s episodes).
EXACT_PLANT = {"latency": [0, 0]}


def _labeller(name: str, env, randomize: Mapping[str, Any] | None, workers: int = 1):
    """(``label(obs, info, start)`` -> the teacher ``name``'s actions (B, N) for every robot of
    ``env`` now, ``start`` at an episode batch's first step (its goals in ``info`` then); and
    ``close()``).  The ``hysteresis`` teacher runs in ``workers`` processes, the rows split
    among them (`control.pool`: the same labels)."""
    if name == "privileged":
        teacher = BandTeacher(env.task.spec, env.backend.plant)

        def label(obs, info, start):
            if start:
                teacher.plan(np.arange(env.num_envs), info["goal"])
            return teacher.act()
        return label, lambda: None
    pool = ControllerPool(functools.partial(HysteresisController, plant=randomize, task=env.task), workers)

    def label(obs, info, start):
        if start:  # a fresh controller per batch: it sees each episode from its first observation
            pool.renew()
        return pool.predict(obs)[0]
    return label, pool.close


def _rollout(env, label, policy, student: bool, noise: float, rng: np.random.Generator, seed: int):
    """One batch of episodes in lockstep: the observations, the teacher's labels and the rewards, (T, B, ...)."""
    obs, info = env.reset(seed=seed)
    observations, labels, rewards = [], [], []
    actions = EpisodeActions(policy)
    for t in range(env.max_episode_steps):
        target = label(obs, info, t == 0)
        if student:
            action = actions(obs)
            action = np.clip(action + noise * rng.standard_normal(action.shape), -1.0, 1.0)
        else:
            action = target
        observations.append(obs)
        labels.append(target)
        obs, reward, _, _, info = env.step(np.asarray(action, dtype=np.float32))
        rewards.append(reward)
    return np.stack(observations), np.stack(labels), np.stack(rewards)


def _recurrent(policy) -> bool:
    """Whether ``policy`` keeps a memory through the episode (``ppo_lstm``'s LSTM policy)."""
    return hasattr(policy, "lstm_actor")


def _student(policy, x: torch.Tensor, recurrent: bool) -> tuple[torch.Tensor, torch.Tensor]:
    """The student's mean actions and values at observations ``x``: single steps (n, D), or for
    a recurrent policy whole episodes (n, T, D), run from a fresh memory at their first step
    as `EpisodeActions` runs them."""
    if not recurrent:
        return policy.get_distribution(x).distribution.mean, policy.predict_values(x).squeeze(-1)
    n, steps = x.shape[:2]
    layers, _, width = policy.lstm_hidden_state_shape
    fresh = (torch.zeros(layers, n, width), torch.zeros(layers, n, width))
    flat, starts = x.flatten(0, 1), torch.zeros(n * steps)  # (a fresh memory needs no reset inside)
    distribution, _ = policy.get_distribution(flat, fresh, starts)
    value = policy.predict_values(flat, fresh, starts)
    return distribution.distribution.mean.reshape(n, steps, -1), value.reshape(n, steps)


def distill(model, config, settings: DistillConfig, on_round=None) -> int:
    """DAgger rounds on ``model`` (an SB3 PPO) in ``config``'s training robots (a
    `training.TrainConfig`); ``on_round(steps)`` after each round.  Returns the env steps used."""

    check_distill_run(config, settings.teacher)
    kwargs = config.env_kwargs()
    backend, randomize = kwargs.pop("backend"), config.hyperparams.get("randomize")
    exact = int(round(settings.exact_share * settings.episodes))
    if settings.exact_share and not 0 < exact < settings.episodes:
        raise ValueError(f"distill.exact_share {settings.exact_share:g} of {settings.episodes} episodes leaves "
                         "no episode on one of the two models; give more episodes or another share")
    with contextlib.ExitStack() as stack:  # the envs and the teachers' workers closed whatever happens
        plants = []
        for share, exact_model in ((settings.episodes - exact, False), (exact, True)):
            if not share:
                continue
            # the exact model: the same robots without the randomisation, and the teacher designed for it
            env = ContinuumVectorEnv(share, backend, autoreset_mode="disabled",
                                     **{key: value for key, value in kwargs.items()
                                        if not (exact_model and key == "randomize")})
            stack.callback(env.close)
            label, close = _labeller(settings.teacher, env, EXACT_PLANT if exact_model else randomize,
                                     settings.workers)
            stack.callback(close)
            plants.append((env, label))
        return _rounds(model, config, settings, plants, on_round)


def _rounds(model, config, settings: DistillConfig, plants, on_round) -> int:
    """`distill`'s rounds on ``plants`` [(env, label)]; the env steps used."""
    policy, gamma = model.policy, float(model.gamma)
    recurrent = _recurrent(policy)
    optimizer = torch.optim.Adam(policy.parameters(), lr=settings.learning_rate)
    rng = np.random.default_rng(config.seed)
    data_obs, data_act, data_ret, steps = [], [], [], 0
    for round_ in range(settings.rounds):
        for k, (on, label) in enumerate(plants):  # (T, B, ...) each; the rounds' data side by side
            obs, labels, rewards = _rollout(on, label, model, round_ > 0, settings.noise, rng,
                                            seed=config.seed * 1000 + round_ + 500 * k)
            steps += rewards.size
            data_obs.append(obs)
            data_act.append(labels)
            data_ret.append(_returns(rewards, gamma))
        if recurrent:  # whole episodes (E, T, ...), in batches of about batch_size steps
            x, y, v = (torch.as_tensor(np.concatenate(data, axis=1).swapaxes(0, 1), dtype=torch.float32)
                       for data in (data_obs, data_act, data_ret))
            per_batch = max(1, settings.batch_size // x.shape[1])
        else:  # single steps (T * B per round, time-major), in batches of batch_size
            x, y, v = (torch.as_tensor(np.concatenate([d.reshape(-1, *d.shape[2:]) for d in data]), dtype=torch.float32)
                       for data in (data_obs, data_act, data_ret))
            per_batch = settings.batch_size
        generator = torch.Generator().manual_seed(config.seed + round_)
        policy.set_training_mode(True)
        for _ in range(settings.epochs):
            for batch in torch.randperm(len(x), generator=generator).split(per_batch):
                mean, value = _student(policy, x[batch], recurrent)
                error = action_error(mean, y[batch], settings.loss)
                loss = torch.mean(error ** 2) + 0.5 * torch.mean((value - v[batch]) ** 2)
                optimizer.zero_grad()
                loss.backward()
                optimizer.step()
        policy.set_training_mode(False)
        if on_round is not None:
            on_round(steps)
    with torch.no_grad():
        policy.log_std.fill_(settings.log_std)
    return steps
