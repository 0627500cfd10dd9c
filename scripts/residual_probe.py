"""A residual policy on top of the `hysteresis` baseline, trained with MuJoCo `realistic` in the loop.

    python scripts/residual_probe.py [--scale 0.5] [--steps 300000] [--chunks 3] [--episodes 300]

The policy's action is a correction to the controller's: the env is driven with
clip(a_hysteresis + scale · a_policy, -1, 1) and the policy sees the observation with the
controller's action appended.  Its last layer starts at zero, so before any update it *is* the
controller; PPO (log std -1, clip 0.1, lr 3e-4, 16 envs x 256 steps, the env's ``bonus`` reward)
then trains it on MuJoCo `realistic` itself.  Printed after each chunk of steps: the training
episodes' success and the deterministic policy's success on ``--episodes`` validation episodes
(seed 7, never the held-out protocol's) of MuJoCo `realistic`, the controller's at step 0.

What it showed is in the research log ("Past the teacher").  It is a probe, not a method:
nothing here is saved as a run.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecEnvWrapper, VecMonitor

from continuum_mj.control.baselines import HysteresisController
from continuum_mj.evaluation.protocol import EvalProtocol, evaluate_policy
from continuum_mj.learning.sb3_vec import Sb3VecEnv


def with_base(observation: np.ndarray, base: np.ndarray) -> np.ndarray:
    return np.concatenate([observation, base], axis=-1).astype(np.float32)


class ResidualEnv(VecEnvWrapper):
    """The env as the residual policy sees it: the controller's action appended, its own added."""

    def __init__(self, venv, scale: float):
        n = venv.action_space.shape[0]
        low = np.concatenate([venv.observation_space.low, -np.ones(n)]).astype(np.float32)
        high = np.concatenate([venv.observation_space.high, np.ones(n)]).astype(np.float32)
        super().__init__(venv, observation_space=spaces.Box(low, high, dtype=np.float32))
        self.controller, self.scale, self.base = HysteresisController(), scale, None

    def _seen(self, observation):
        self.base, _ = self.controller.predict(observation)
        return with_base(observation, self.base)

    def reset(self):
        return self._seen(self.venv.reset())

    def step_async(self, actions):
        self.venv.step_async(np.clip(self.base + self.scale * np.clip(actions, -1, 1), -1, 1))

    def step_wait(self):
        observation, reward, done, infos = self.venv.step_wait()
        for k in np.flatnonzero(done):  # (its last action stands in for the controller's there)
            infos[k]["terminal_observation"] = with_base(infos[k]["terminal_observation"], self.base[k])
        return self._seen(observation), reward, done, infos


class ResidualPolicy:
    """The controller plus the model's deterministic correction (SB3's ``predict``)."""

    def __init__(self, model, scale: float, observation_space):
        self.model, self.scale, self.controller = model, scale, HysteresisController()
        self.observation_space = observation_space

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        base, _ = self.controller.predict(observation)
        correction, _ = self.model.predict(with_base(observation, base), deterministic=True)
        return np.clip(base + self.scale * correction, -1, 1).astype(np.float32), state


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scale", type=float, default=0.5)
    parser.add_argument("--steps", type=int, default=300_000)
    parser.add_argument("--chunks", type=int, default=3)
    parser.add_argument("--episodes", type=int, default=300)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.set_num_threads(1)
    inner = Sb3VecEnv(16, backend="mujoco", rung="realistic", reward="bonus")
    env = VecMonitor(ResidualEnv(inner, args.scale), info_keywords=("is_success",))
    env.seed(args.seed)
    model = PPO("MlpPolicy", env, learning_rate=3e-4, n_steps=256, batch_size=512, n_epochs=5, clip_range=0.1,
                policy_kwargs=dict(net_arch=[256, 256], activation_fn=torch.nn.Tanh, log_std_init=-1.0),
                seed=args.seed, verbose=0)
    with torch.no_grad():
        model.policy.action_net.weight.zero_()
        model.policy.action_net.bias.zero_()
    policy = ResidualPolicy(model, args.scale, inner.observation_space)
    protocol = EvalProtocol(episodes=args.episodes, seed=7)

    def validation() -> float:
        return float(evaluate_policy(policy, protocol, backend="mujoco", rung="realistic").success_final.mean())

    start = time.time()
    print(f"steps 0: validation {validation():.1%} (the controller)", flush=True)
    for chunk in range(1, args.chunks + 1):
        model.learn(args.steps // args.chunks, reset_num_timesteps=False)
        episodes = [info["is_success"] for info in model.ep_info_buffer]
        print(f"steps {model.num_timesteps}: training episodes {np.mean(episodes):.1%}, validation "
              f"{validation():.1%} ({time.time() - start:.0f} s)", flush=True)


if __name__ == "__main__":
    main()
