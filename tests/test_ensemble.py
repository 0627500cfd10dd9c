"""Ensembles: several trained policies acting as one (the mean of their actions)."""

import shutil

import numpy as np
import pytest
from conftest import TINY, tiny_config

from continuum_mj.evaluation.protocol import EvalProtocol, evaluate_policy
from continuum_mj.learning.training import train
from continuum_mj.policies.actions import EpisodeActions
from continuum_mj.policies.ensemble import make_ensemble
from continuum_mj.policies.files import training_cost
from continuum_mj.policies.loading import Ensemble, load_policy
from continuum_mj.reports.methods import run_methods

# Smaller still than the shared TINY: two members are trained per module.
MEMBER = {**TINY, "n_envs": 2, "learning_starts": 50, "net_arch": [16, 16], "buffer_size": 2000, "batch_size": 16}


@pytest.fixture(scope="module")
def members(tmp_path_factory):
    root = tmp_path_factory.mktemp("members")
    return [train(tiny_config(200, "ddpg", MEMBER, seed=seed, eval_freq=100, eval_episodes=2,
                              checkpoint_freq=10_000), root, progress=False)
            for seed in (0, 1)]


def test_an_ensemble_acts_as_the_mean_of_its_members_wherever_its_folder_goes(members, tmp_path):
    made = make_ensemble([str(m) for m in members], tmp_path / "pair")
    moved = tmp_path / "elsewhere" / "pair"
    shutil.copytree(made.parent, moved)
    shutil.rmtree(made.parent)  # self-contained: the copy loads without the original
    policy = load_policy(moved)
    singles = [load_policy(m).model for m in members]
    assert isinstance(policy.model, Ensemble) and policy.env_kwargs == load_policy(members[0]).env_kwargs
    assert policy.name == "pair"
    observation = np.random.default_rng(0).uniform(-1, 1, (5, *singles[0].observation_space.shape)).astype(np.float32)
    action, state = policy.model.predict(observation, deterministic=True)
    each = [model.predict(observation, deterministic=True)[0] for model in singles]
    np.testing.assert_allclose(action, (each[0] + each[1]) / 2, rtol=1e-6)
    assert state is None and np.abs(each[0] - each[1]).max() > 1e-3  # the members differ: a real mean

    protocol = EvalProtocol(episodes=4, horizon=20)
    together = evaluate_policy(policy.model, protocol, **policy.env_kwargs)
    alone = [evaluate_policy(model, protocol, **policy.env_kwargs) for model in singles]
    np.testing.assert_allclose(together.kappa_cmd[:, 1], (alone[0].kappa_cmd[:, 1] + alone[1].kappa_cmd[:, 1]) / 2,
                               atol=1e-5)  # the first move is the mean move (later states differ)


def test_an_ensembles_cost_is_its_members_trained_one_per_core(members, tmp_path):
    three = make_ensemble([str(members[0]), str(members[1]), str(members[0] / "model.zip")], tmp_path / "three")
    walls = [training_cost(m)["wall_s"] for m in (members[0], members[1], members[0])]
    cost = training_cost(three.parent)
    assert cost["steps"] == {"kinematic": 600, "mujoco": 0}
    assert cost["member_wall_s"] == pytest.approx(walls, abs=0.05)
    # Longest first onto the least loaded of 2 cores: the two shorter members share a core.
    shortest, middle, longest = sorted(walls)
    assert cost["wall_s"] == pytest.approx(max(longest, shortest + middle), abs=0.1)
    row = run_methods({"pair": [str(three.parent)]}, ("default",), EvalProtocol(episodes=2, horizon=5))["methods"]
    assert row["pair"]["steps"]["kinematic"] == 600 and row["pair"]["wall_s"] == cost["wall_s"]


def test_a_bad_ensemble_is_one_clear_line(members, tmp_path):
    pair = make_ensemble([str(m) for m in members], tmp_path / "pair").parent
    cases = [(lambda: make_ensemble([str(pair), str(members[0])], tmp_path / "nested"), "is an ensemble itself"),
             (lambda: make_ensemble([str(members[0]), str(members[0] / "best_model.zip")], tmp_path / "twice"),
              "twice"),
             (lambda: make_ensemble([str(m) for m in members], pair), "exists")]
    broken = tmp_path / "broken"
    shutil.copytree(pair, broken)
    (broken / "ensemble.yaml").write_text("rule: median\nmembers: []\n")
    cases.append((lambda: load_policy(broken), "is not a continuum_mj ensemble"))
    for call, message in cases:
        with pytest.raises(ValueError) as caught:
            call()
        assert message in str(caught.value) and "\n" not in str(caught.value), caught.value
    assert sorted(p.name for p in tmp_path.iterdir()) == ["broken", "pair"]  # nothing half-written


def test_a_killed_writers_staging_directory_is_swept_by_the_next_ensemble(members, tmp_path):
    import subprocess
    import sys

    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                          text=True).stdout.strip()  # a process id no longer running
    stale = tmp_path / f".pair.tmp-{dead}-x1y2"
    (stale / "members" / "0").mkdir(parents=True)
    (stale / "members" / "0" / "model.zip").write_bytes(b"half")
    make_ensemble([str(m) for m in members], tmp_path / "pair")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["pair"]


class _Counting:
    """A stand-in recurrent policy: its action is the number of steps since the episode began,
    plus ``offset``; its state is that count."""

    def __init__(self, offset, recurrent=True):
        self.offset, self.recurrent = offset, recurrent
        self.observation_space = self.action_space = None

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        count = np.zeros(len(observation)) if state is None or np.all(episode_start) else state + 1
        action = (count + self.offset)[:, None].astype(np.float32)
        return action, (count if self.recurrent else None)


def test_each_member_keeps_its_own_memory_through_an_episode():
    ensemble = Ensemble([_Counting(0.0), _Counting(10.0), _Counting(2.0, recurrent=False)])
    actions = EpisodeActions(ensemble)
    observation = np.zeros((3, 1))
    # A memoryless member always counts 0; the recurrent ones count the steps.
    for step in range(4):
        np.testing.assert_allclose(actions(observation), (step + step + 10 + 2) / 3)
    np.testing.assert_allclose(EpisodeActions(ensemble)(observation), 12 / 3)  # a new episode starts afresh
