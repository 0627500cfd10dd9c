"""Where a distilled student loses against its teacher, episode by episode.

    python scripts/student_vs_teacher.py RUN [RUN ...] [--episodes 500] [--gains 1.5 3]
    python scripts/student_vs_teacher.py RUN RUN [RUN ...] --ensemble

The `hysteresis` baseline (the teacher of `distill: {teacher: hysteresis}`) and each student run
(its ``best_model.zip``) on the held-out protocol's episodes, on two robots: the kinematic plant
pinned to the `realistic` rung (`ladder.REALISTIC_PLANT`, the plant the students are taught
on) and MuJoCo `realistic` (where they are scored).  Printed per run and robot:

* success (final distance under the tolerance) of teacher and student, and the episodes only
  one of them ends inside: "lost" (the teacher's, not the student's) and "won";
* on the lost episodes and on those both end inside, the teacher's median first step inside the
  tolerance, and on the lost ones the student's median final distance;
* on the training plant, the student's actions against the teacher's labels of the states it
  visits (the teacher run beside it on the same observations, as DAgger labels them): per window
  of steps, how often the student is at the full rate (|a| > 0.95) where the teacher is, and how
  often it drives against the teacher's sign where the teacher drives (|a| > 0.5);
* with ``--gains``, the student's mean action scaled by each gain (then clipped) on both robots:
  whether it is slow or wrong.

``--ensemble``: instead, the runs' students together (`continuum_mj.policies.ensemble.Ensemble`: each
step the mean of their deterministic actions, for PPO their clipped mean actions), on both
robots: whether the students' errors are their own (an average of independent errors shrinks)
or shared.
"""

from __future__ import annotations

import argparse

import numpy as np
import torch

from continuum_mj.control.baselines import HysteresisController
from continuum_mj.envs.env import robot_from
from continuum_mj.evaluation.protocol import (
    EvalProtocol,
    evaluate_policy,
    protocol_task,
)
from continuum_mj.ladder import REALISTIC_PLANT
from continuum_mj.policies.loading import Ensemble, load_policy
from continuum_mj.tasks import make_task

ROBOTS = {"training plant": {"backend": "kinematic", "randomize": REALISTIC_PLANT},
          "MuJoCo realistic": {"backend": "mujoco", "rung": "realistic"}}
LABELLED = "training plant"  # where the teacher labels the student's states
WINDOWS = ((0, 25), (25, 50), (50, 100), (100, 200))


class Scaled:
    """A feed-forward policy's mean action times ``gain``, clipped to [-1, 1]."""

    def __init__(self, model, gain: float):
        self.model, self.gain = model, gain
        self.observation_space, self.action_space = model.observation_space, model.action_space

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        with torch.no_grad():
            mean = self.model.policy.get_distribution(torch.as_tensor(observation)).distribution.mean.numpy()
        return np.clip(self.gain * mean, -1.0, 1.0), None


def median(values: np.ndarray) -> float:
    return float(np.median(values)) if len(values) else float("nan")


def first_inside(distance: np.ndarray, tolerance: float) -> np.ndarray:
    inside = distance < tolerance
    return np.where(inside.any(axis=1), inside.argmax(axis=1), distance.shape[1])


class Labelled:
    """A student acting, with the teacher labelling every state it visits (as DAgger labels them):
    its ``actions`` and the teacher's ``labels``, a (E, N) array per step."""

    def __init__(self, model, teacher):
        self.model, self.teacher = model, teacher
        self.observation_space, self.action_space = model.observation_space, model.action_space
        self.actions, self.labels = [], []

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        self.labels.append(self.teacher.predict(observation)[0])
        action, state = self.model.predict(observation, state=state, episode_start=episode_start,
                                           deterministic=deterministic)
        self.actions.append(action)
        return action, state


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", nargs="+", help="student run directories")
    parser.add_argument("--episodes", type=int, default=500)
    parser.add_argument("--gains", type=float, nargs="*", default=[])
    parser.add_argument("--ensemble", action="store_true", help="the runs' students together (see above)")
    args = parser.parse_args()
    protocol = EvalProtocol(episodes=args.episodes)
    tol = protocol.tolerance
    if args.ensemble:
        policies = [load_policy(run) for run in args.runs]
        if any(policy.env_kwargs != policies[0].env_kwargs for policy in policies):
            parser.error("--ensemble: the runs' students see different observations (env_kwargs)")
        together = Ensemble([policy.model for policy in policies])
        for name, robot in ROBOTS.items():
            result = evaluate_policy(together, protocol, **robot, **policies[0].env_kwargs)
            print(f"{len(policies)} students together on {name}: {np.mean(result.distance[:, -1] < tol):.1%}, "
                  f"median final distance {1000 * np.median(result.distance[:, -1]):.2f} mm")
        return
    teacher = {name: evaluate_policy(HysteresisController(task=make_task("reach", tolerance=tol)), protocol, **robot)
               for name, robot in ROBOTS.items()}
    for name, result in teacher.items():
        print(f"teacher on {name}: {np.mean(result.distance[:, -1] < tol):.1%}")
    for run in args.runs:
        policy = load_policy(run)
        print(f"\n{run}")
        # On the training plant the teacher labels the student's states as it goes (its own task:
        # the student's observation layout).
        task, _ = protocol_task(protocol, policy.env_kwargs, robot_from(None, "reach"))
        labelled = Labelled(policy.model, HysteresisController(plant=REALISTIC_PLANT, task=task))
        for name, robot in ROBOTS.items():
            acting = labelled if name == LABELLED else policy.model
            t, s = teacher[name].distance, evaluate_policy(acting, protocol, **robot, **policy.env_kwargs).distance
            t_in, s_in = t[:, -1] < tol, s[:, -1] < tol
            lost, both = t_in & ~s_in, t_in & s_in
            print(f"  {name}: student {s_in.mean():.1%}; lost {lost.sum()}, won {(~t_in & s_in).sum()}; teacher's "
                  f"first step inside: {median(first_inside(t[lost], tol)):.0f} on the lost, "
                  f"{median(first_inside(t[both], tol)):.0f} on both; the student's final distance on the lost "
                  f"{1000 * median(s[lost, -1]):.1f} mm (median)")
            for gain in args.gains:
                scaled = evaluate_policy(Scaled(policy.model, gain), protocol, **robot, **policy.env_kwargs)
                print(f"    mean action x {gain:g}: {np.mean(scaled.distance[:, -1] < tol):.1%}")
        actions, labels = np.array(labelled.actions), np.array(labelled.labels)
        for lo, hi in WINDOWS:
            a, y = actions[lo:hi], labels[lo:hi]
            full = np.abs(y) >= 0.999
            drives = np.abs(y) > 0.5
            print(f"  steps {lo}-{hi} on the training plant: full rate where the teacher is "
                  f"{np.mean(np.abs(a[full]) > 0.95):.0%} (teacher at it {full.mean():.0%}); against its sign "
                  f"{np.mean(np.sign(a[drives]) != np.sign(y[drives])):.0%}")


if __name__ == "__main__":
    main()
