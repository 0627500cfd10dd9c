"""The learning algorithms: stable-baselines3's (and sb3-contrib's) classes as this package
trains them, and how a model is built from a run's config.

``ALGO_CLASSES`` maps each ``--algo`` to its class: DDPG and TD3 with separate actor and
critic learning rates and an optional critic warm-up, SAC, PPO, and ``ppo_lstm`` (RecurrentPPO);
`make_model` builds one from a `continuum_mj.learning.config.TrainConfig` (its hyperparameters:
network, activation, action noise, rate schedule) for an env.
"""

from __future__ import annotations

import inspect
from pathlib import Path
from typing import Any

import numpy as np
import torch
from sb3_contrib import RecurrentPPO
from stable_baselines3 import DDPG, PPO, SAC, TD3
from stable_baselines3.common.logger import Logger
from stable_baselines3.common.noise import (
    NormalActionNoise,
    OrnsteinUhlenbeckActionNoise,
    VectorizedActionNoise,
)
from stable_baselines3.common.utils import LinearSchedule

ALGOS = ("ddpg", "td3", "sac", "ppo", "ppo_lstm")



OFF_POLICY = ("ddpg", "td3", "sac")  # with a replay buffer; PPO learns from its own rollouts



ON_POLICY = ("ppo", "ppo_lstm")  # PPO, and PPO with an LSTM policy (sb3-contrib's RecurrentPPO)



# The policy class of each algorithm (rl-zoo3's names): ppo_lstm's keeps an LSTM state per episode.
POLICY = {"ppo_lstm": "MlpLstmPolicy"}



_WITH_NOISE = ("ddpg", "td3")  # deterministic actors explored with action noise



# Keys of a config that are ours; everything else goes to the SB3 algorithm.
_OWN_KEYS = {"env_kwargs", "n_envs", "n_timesteps", "policy", "noise_type", "noise_std", "noise_theta",
             "net_arch", "activation_fn", "actor_learning_rate", "critic_learning_rate", "randomize",
             "critic_warmup", "learning_rate_schedule", "distill", "lstm_hidden_size"}



def policy_class(algo: str) -> str:
    """The SB3 policy class name ``algo`` trains (`POLICY`, else ``MlpPolicy``)."""
    return POLICY.get(algo, "MlpPolicy")



class _SplitLearningRate:
    """DDPG/TD3 with separate actor and critic learning rates (the paper's 1e-4 / 3e-4).

    SB3 sets one rate on both optimisers each update; this keeps the critic on
    ``learning_rate`` and puts the actor on ``actor_learning_rate``.  For the first
    ``critic_warmup`` steps the actor's rate is 0: only the critic learns (fine-tuning: the
    critic first learns the new model's values, before it steers the policy).
    """

    actor_learning_rate: float | None = None
    critic_warmup: int = 0

    def _update_learning_rate(self, optimizers) -> None:
        super()._update_learning_rate(optimizers)
        if self.num_timesteps < self.critic_warmup:
            rate = 0.0
        elif self.actor_learning_rate is not None:
            rate = self.actor_learning_rate
        else:
            return  # both on the schedule's rate
        for group in self.actor.optimizer.param_groups:
            group["lr"] = rate



class _WarmupWithPolicy:
    """Fine-tuning: the first ``learning_starts`` steps act with the policy (and its exploration
    noise), not uniformly at random, so the buffer starts with what the trained policy does on
    the new model instead of noise that would drag it away from where it was."""

    warmup_with_policy: bool = False

    def _sample_action(self, learning_starts, action_noise=None, n_envs=1):
        return super()._sample_action(0 if self.warmup_with_policy else learning_starts, action_noise, n_envs)



class SplitDDPG(_WarmupWithPolicy, _SplitLearningRate, DDPG):
    pass



class SplitTD3(_WarmupWithPolicy, _SplitLearningRate, TD3):
    pass



class WarmSAC(_WarmupWithPolicy, SAC):
    pass



ALGO_CLASSES = {"ddpg": SplitDDPG, "td3": SplitTD3, "sac": WarmSAC, "ppo": PPO, "ppo_lstm": RecurrentPPO}



def _action_noise(hyper: dict[str, Any], n_actions: int, n_envs: int):
    kind = hyper.get("noise_type")
    if kind is None:
        return None
    std = float(hyper.get("noise_std", 0.1)) * np.ones(n_actions)
    if kind == "normal":
        noise = NormalActionNoise(np.zeros(n_actions), std)
    elif kind == "ornstein-uhlenbeck":
        # The paper's OU process: theta 0.15, sigma 0.2, unit time step (one control step).
        noise = OrnsteinUhlenbeckActionNoise(np.zeros(n_actions), std, theta=float(hyper.get("noise_theta", 0.15)),
                                             dt=1.0)
    else:
        raise ValueError(f"unknown noise_type {kind!r}; choose 'normal' or 'ornstein-uhlenbeck'")
    return VectorizedActionNoise(noise, n_envs) if n_envs > 1 else noise



def make_model(config, env, run_dir: Path | None):
    """The algorithm of ``config`` (a `continuum_mj.learning.config.TrainConfig`) for ``env``,
    logging to ``run_dir``'s TensorBoard folder when TensorBoard is installed."""
    hyper = config.hyperparams
    algo_kwargs = {k: v for k, v in hyper.items() if k not in _OWN_KEYS}
    activation = {"relu": torch.nn.ReLU, "tanh": torch.nn.Tanh}[hyper.get("activation_fn", "relu")]
    policy_kwargs = {"net_arch": list(hyper.get("net_arch", [256, 256])), "activation_fn": activation}
    if "lstm_hidden_size" in hyper:
        policy_kwargs["lstm_hidden_size"] = int(hyper["lstm_hidden_size"])
    if config.algo in _WITH_NOISE:
        algo_kwargs["action_noise"] = _action_noise(hyper, env.action_space.shape[0], env.num_envs)
        if "critic_learning_rate" in hyper:
            algo_kwargs["learning_rate"] = float(hyper["critic_learning_rate"])
    if hyper.get("learning_rate_schedule", "constant") == "linear":
        # rl-zoo3's "lin_" rates: from the rate at the start to 0 at the run's last step.
        start = algo_kwargs.get("learning_rate",
                                inspect.signature(ALGO_CLASSES[config.algo]).parameters["learning_rate"].default)
        algo_kwargs["learning_rate"] = LinearSchedule(float(start), 0.0, 1.0)
    tb = None
    if run_dir is not None:
        try:
            import tensorboard  # noqa: F401  (here: TensorBoard logs only if it is installed)

            tb = str(run_dir / "tb")
        except ImportError:
            tb = None
    model = ALGO_CLASSES[config.algo](policy_class(config.algo), env, seed=config.seed,
                                      policy_kwargs=policy_kwargs, tensorboard_log=tb, verbose=0,
                                      **algo_kwargs)
    if tb is None:
        # Without TensorBoard nothing is logged; SB3 would still make an empty tempdir/SB3-<date>
        # folder at every learn() (its logger's default), so the model gets one with no outputs.
        model.set_logger(Logger(folder=None, output_formats=[]))
    if config.algo in _WITH_NOISE:
        if "actor_learning_rate" in hyper:
            model.actor_learning_rate = float(hyper["actor_learning_rate"])
        model.critic_warmup = int(hyper.get("critic_warmup", 0))
    return model
