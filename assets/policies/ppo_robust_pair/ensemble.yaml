rule: mean_action
members:
- path: members/0
  source: runs/expA/kin/ContinuumReach-v0__ppo__0__20261218-170901
  model_sha256: 88d743db1585d7844974c1fc3d09201e0c892b750cdf929bdab7faae37cf7c4a
  training_cost:
    wall_s: 798.9
    steps:
      kinematic: 2457600
      mujoco: 0
    chain:
    - runs/expA/kin/ContinuumReach-v0__ppo__0__20261218-170901
- path: members/1
  source: runs/expA/kin/ContinuumReach-v0__ppo__1__20261218-172602
  model_sha256: 38751e4b6b6870d437a05b59512796e082ae979c5152a4e313afa1631da5a750
  training_cost:
    wall_s: 790.9
    steps:
      kinematic: 2457600
      mujoco: 0
    chain:
    - runs/expA/kin/ContinuumReach-v0__ppo__1__20261218-172602
