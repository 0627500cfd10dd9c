"""The shipped policies score as they did before the package was rearranged into wings: the final
distances of a few held-out episodes of each, on the kinematic model and on MuJoCo `realistic`,
measured with the flat layout of commit 74a0c50 (`continuum_mj.policies.load_policy`,
`continuum_mj.evaluation.evaluate_policy`, ``preset="realistic"``), when the spatial chain's
hinges were "alternating" (its default since is "symmetric")."""

import numpy as np
import pytest

from continuum_mj.evaluation.protocol import EvalProtocol, evaluate_policy
from continuum_mj.policies.loading import load_policy

PROTOCOL = EvalProtocol(episodes=4, horizon=60)
BEFORE = {  # m, final distance of held-out episodes 0-3
    "ddpg_fast/kinematic": [0.008198698, 0.075626282, 0.004146167, 0.086323384],
    "ddpg_fast/mujoco": [0.016736845, 0.143071055, 0.039028432, 0.154377615],
    "ppo_pose/kinematic": [0.00062165, 0.075989053, 0.019960802, 0.086323384],
    "ppo_pose/mujoco": [0.031508009, 0.143069232, 0.05091527, 0.154377961],
    "ppo_track/kinematic": [0.060346108, 0.04095806, 3.8662e-05, 7.6185e-05],
    "ppo_track/mujoco": [0.020183414, 0.008514459, 0.020546092, 0.004218333],
    "ppo_obstacles/kinematic": [0.020392097, 0.001795677, 0.013511051, 0.01648845],
    "ppo_obstacles/mujoco": [0.028043943, 0.012876853, 0.016827388, 0.030858762],
    "ppo_reach3d/kinematic": [0.001282918, 0.007893839, 0.031263206, 0.010898631],
    "ppo_reach3d/mujoco": [0.037337583, 0.063205886, 0.062521945, 0.076631499],
}


@pytest.mark.parametrize("case", sorted(BEFORE))
def test_shipped_policies_score_as_before_the_move(case):
    name, backend = case.split("/")
    policy = load_policy(f"shipped:{name}")
    rung = "realistic" if backend == "mujoco" else None
    kwargs = dict(policy.env_kwargs)
    if backend == "mujoco" and name == "ppo_reach3d":  # the spatial chain's hinges as they were then
        kwargs["mujoco_options"] = {"spatial_joints": "alternating"}
    result = evaluate_policy(policy.model, PROTOCOL, backend=backend, rung=rung, **kwargs)
    np.testing.assert_allclose(result.final_distance, BEFORE[case], atol=1e-6)
