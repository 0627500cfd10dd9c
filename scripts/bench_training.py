"""Training wall time of the `fast` preset to 95% held-out success, and where the time goes.

    python scripts/bench_training.py [--algo ddpg] [--seed 0] [--steps 150000] [--check-every 10000]

Every --check-every steps the current policy runs the held-out protocol (1,000 episodes,
T = 200, 1 cm; its time is excluded from the training time). The time is split into the
environment (VecEnv steps), gradient steps (model.train) and the rest (action selection,
replay buffer, logging).  Target (issue 6): 95% in <= 10 minutes on 2 cores.
"""

from __future__ import annotations

import argparse
import time

import torch
from stable_baselines3.common.callbacks import BaseCallback

from continuum_mj.benchmarking import machine_line, print_table
from continuum_mj.evaluation import EvalProtocol, evaluate_policy
from continuum_mj.training import TrainConfig, make_model, make_vec_env


class Timers:
    def __init__(self):
        self.env = 0.0
        self.grad = 0.0
        self.eval = 0.0


def wrap(obj, name, timers, field):
    original = getattr(obj, name)

    def timed(*args, **kwargs):
        start = time.perf_counter()
        try:
            return original(*args, **kwargs)
        finally:
            setattr(timers, field, getattr(timers, field) + time.perf_counter() - start)

    setattr(obj, name, timed)


class HeldOutCheck(BaseCallback):
    def __init__(self, every, timers, started, env_kwargs):
        super().__init__()
        self.every, self.timers, self.started, self.env_kwargs = every, timers, started, env_kwargs
        self.last, self.rows, self.reached_at = 0, [], None

    def _on_step(self) -> bool:
        if self.num_timesteps - self.last < self.every:
            return True
        self.last = self.num_timesteps
        start = time.perf_counter()
        kwargs = dict(self.env_kwargs)
        kwargs.pop("backend", None)
        summary = evaluate_policy(self.model, EvalProtocol(), **kwargs).summary()
        self.timers.eval += time.perf_counter() - start
        wall = time.perf_counter() - self.started - self.timers.eval
        success = summary["success_final"]["value"]
        self.rows.append([f"{self.num_timesteps:,}", f"{wall:.0f}", f"{success * 100:.1f}%",
                          f"{summary['final_distance_mm']['median']:.2f}"])
        print(f"  {self.num_timesteps:>8,} steps  {wall:6.0f} s  success {success * 100:5.1f}%", flush=True)
        if success >= 0.95 and self.reached_at is None:
            self.reached_at = (self.num_timesteps, wall)
            return False
        return True


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--algo", default="ddpg")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--steps", type=int, default=150_000)
    parser.add_argument("--check-every", type=int, default=10_000)
    parser.add_argument("--torch-threads", type=int, default=1)
    args = parser.parse_args()
    print(f"machine: {machine_line()}, torch threads {args.torch_threads}")
    torch.set_num_threads(args.torch_threads)
    config = TrainConfig.resolve(args.algo, "fast", seed=args.seed, total_timesteps=args.steps)
    env = make_vec_env(config, None)
    model = make_model(config, env, None)
    timers = Timers()
    wrap(env, "step_wait", timers, "env")
    wrap(model, "train", timers, "grad")
    started = time.perf_counter()
    check = HeldOutCheck(args.check_every, timers, started, config.env_kwargs())
    model.learn(args.steps, callback=check)
    total = time.perf_counter() - started - timers.eval
    print()
    print_table(["steps", "training wall time (s)", "held-out success", "median final distance (mm)"], check.rows)
    if check.reached_at:
        print(f"\n95% held-out success after {check.reached_at[0]:,} steps, {check.reached_at[1]:.0f} s of training")
    else:
        print(f"\n95% held-out success not reached within {args.steps:,} steps")
    other = total - timers.env - timers.grad
    print_table(["where the time goes", "seconds", "share"],
                [[name, f"{value:.1f}", f"{value / total * 100:.0f}%"] for name, value in
                 (("environment steps", timers.env), ("gradient steps", timers.grad),
                  ("action selection, replay buffer, logging", other), ("total (evaluation excluded)", total))])


if __name__ == "__main__":
    main()
