"""Training wall time of a preset to its held-out target, and where the time goes.

    python scripts/bench_training.py [--algo ddpg] [--preset fast|precise] [--seed 0] [--steps N]
                                     [--check-every 10000] [--torch-threads 1]
    python scripts/bench_training.py --throughput 20000 [--preset fast]
    python scripts/bench_training.py --episodes-ahead 150000

``--throughput N``: N training steps of the preset on the kinematic model and on MuJoCo
(``realistic``, the batched vector env: one ``mujoco.rollout`` call per control step) side by
side, in one run: steps per second, the time in environment and gradient steps, and the
MuJoCo / kinematic ratio (issue 11: MuJoCo in the loop).

``--episodes-ahead N``: N steps of PPO's `fast` preset on the obstacle task, its coming
episodes (the layouts) made ahead in the vectorised env's worker thread, and made in place,
side by side: the wall times and their ratio.

Every --check-every steps the current policy runs the held-out protocol (1,000 episodes,
T = 200, 1 cm; its time is excluded from the training time). The time is split into the
environment (VecEnv steps), gradient steps (model.train) and the rest (action selection,
replay buffer, logging).  Targets, on 2 cores in <= 10 minutes: `fast` (issue 6) 95 %
success at 1 cm; `precise` (issue 13) 99 % at 1 cm, median final distance <= 1 mm and
90 % of the episodes ending within 2 mm.
"""

from __future__ import annotations

import argparse
import time

import torch
from benchmarking import machine_line, print_table
from stable_baselines3.common.callbacks import BaseCallback

from continuum_mj.evaluation.protocol import EvalProtocol, evaluate_policy
from continuum_mj.learning.algorithms import make_model
from continuum_mj.learning.config import TrainConfig
from continuum_mj.learning.training import make_vec_env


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


TARGETS = {
    "fast": ("95% at 1 cm", lambda s: s["success_final"]["value"] >= 0.95),
    "precise": ("99% at 1 cm, median <= 1 mm, 90% within 2 mm",
                lambda s: s["success_final"]["value"] >= 0.99 and s["final_distance_mm"]["median"] <= 1.0
                and s["success_final_at"]["2 mm"]["value"] >= 0.90),
}


class HeldOutCheck(BaseCallback):
    def __init__(self, every, timers, started, env_kwargs, target):
        super().__init__()
        self.every, self.timers, self.started, self.env_kwargs = every, timers, started, env_kwargs
        self.target = target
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
        within2 = summary["success_final_at"]["2 mm"]["value"]
        median = summary["final_distance_mm"]["median"]
        self.rows.append([f"{self.num_timesteps:,}", f"{wall:.0f}", f"{success * 100:.1f}%", f"{within2 * 100:.1f}%",
                          f"{median:.2f}"])
        print(f"  {self.num_timesteps:>8,} steps  {wall:6.0f} s  success {success * 100:5.1f}%  "
              f"within 2 mm {within2 * 100:5.1f}%  median {median:.2f} mm", flush=True)
        if self.target(summary) and self.reached_at is None:
            self.reached_at = (self.num_timesteps, wall)
            return False
        return True


def instrumented(config: TrainConfig):
    """(env, model, timers): the training env and model with their steps timed."""
    env = make_vec_env(config, None)
    model = make_model(config, env, None)
    timers = Timers()
    wrap(env, "step_wait", timers, "env")
    wrap(model, "train", timers, "grad")
    return env, model, timers


def throughput(config: TrainConfig, steps: int) -> tuple[float, float, float]:
    """(wall, environment, gradient) seconds of ``steps`` training steps of ``config``."""
    env, model, timers = instrumented(config)
    started = time.perf_counter()
    model.learn(steps)
    env.close()
    return time.perf_counter() - started, timers.env, timers.grad


def compare_backends(args) -> None:
    rows, walls = [], {}
    for backend, rung in (("kinematic", None), ("mujoco", "realistic")):
        config = TrainConfig.resolve(args.algo, args.preset, seed=args.seed, total_timesteps=args.throughput,
                                     backend=backend, rung=rung)
        wall, env, grad = throughput(config, args.throughput)
        label = backend + (f":{rung}" if rung else "")
        walls[label] = wall
        rows.append([label, f"{args.throughput:,}", f"{wall:.1f}", f"{args.throughput / wall:,.0f}",
                     f"{env:.1f}", f"{grad:.1f}"])
    print_table(["training env", "steps", "wall time (s)", "steps/s", "environment (s)", "gradient steps (s)"], rows)
    print(f"\nMuJoCo realistic / kinematic training wall time: {walls['mujoco:realistic'] / walls['kinematic']:.2f}x")


def compare_episodes_ahead(steps: int) -> None:
    config = TrainConfig.resolve("ppo", "fast", env_id="ContinuumObstacles-v0", seed=0, total_timesteps=steps)
    walls = {}
    for ahead in (True, False):
        env = make_vec_env(config, None)
        if not ahead:
            env.venv.venv._ahead = None  # VecMonitor -> Sb3VecEnv -> ContinuumVectorEnv
        model = make_model(config, env, None)
        started = time.perf_counter()
        model.learn(steps)
        walls[ahead] = time.perf_counter() - started
        env.close()
    print_table(["obstacle episodes", "steps", "wall time (s)", "steps/s"],
                [[name, f"{steps:,}", f"{walls[ahead]:.1f}", f"{steps / walls[ahead]:,.0f}"]
                 for name, ahead in (("made ahead (worker thread)", True), ("made in place", False))])
    print(f"\nin place / ahead training wall time: {walls[False] / walls[True]:.2f}x")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--algo", default="ddpg")
    parser.add_argument("--preset", default="fast", choices=sorted(TARGETS))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--steps", type=int, default=None, help="at most this many steps (default: the preset's)")
    parser.add_argument("--check-every", type=int, default=10_000)
    parser.add_argument("--torch-threads", type=int, default=1)
    parser.add_argument("--throughput", type=int, default=None, metavar="N",
                        help="compare N training steps on the kinematic model and on MuJoCo realistic")
    parser.add_argument("--episodes-ahead", type=int, default=None, metavar="N",
                        help="compare N PPO steps on the obstacle task with its episodes made ahead and in place")
    args = parser.parse_args()
    print(f"machine: {machine_line()}, torch threads {args.torch_threads}")
    torch.set_num_threads(args.torch_threads)
    if args.throughput:
        compare_backends(args)
        return
    if args.episodes_ahead:
        compare_episodes_ahead(args.episodes_ahead)
        return
    config = TrainConfig.resolve(args.algo, args.preset, seed=args.seed, total_timesteps=args.steps)
    steps = config.total_timesteps
    label, target = TARGETS[args.preset]
    env, model, timers = instrumented(config)
    started = time.perf_counter()
    check = HeldOutCheck(args.check_every, timers, started, config.env_kwargs(), target)
    model.learn(steps, callback=check)
    total = time.perf_counter() - started - timers.eval
    print()
    print_table(["steps", "training wall time (s)", "held-out success (1 cm)", "within 2 mm",
                 "median final distance (mm)"], check.rows)
    if check.reached_at:
        print(f"\n{args.algo} {args.preset}: target ({label}) reached after {check.reached_at[0]:,} steps, "
              f"{check.reached_at[1]:.0f} s of training")
    else:
        print(f"\n{args.algo} {args.preset}: target ({label}) not reached within {steps:,} steps")
    other = total - timers.env - timers.grad
    print_table(["where the time goes", "seconds", "share"],
                [[name, f"{value:.1f}", f"{value / total * 100:.0f}%"] for name, value in
                 (("environment steps", timers.env), ("gradient steps", timers.grad),
                  ("action selection, replay buffer, logging", other), ("total (evaluation excluded)", total))])


if __name__ == "__main__":
    main()
