rule: mean_action
members:
- path: members/0
  source: runs/expC/kin/ContinuumReach-v0__ppo__0__20261218-202634
  model_sha256: 46750b9c15755631f6d09096c3a6f8244e2630667dbf624b5be8792c70542148
  training_cost:
    wall_s: 1301.4
    steps:
      kinematic: 4915200
      mujoco: 0
    chain:
    - runs/expC/kin/ContinuumReach-v0__ppo__0__20261218-202634
- path: members/1
  source: runs/expC/kin/ContinuumReach-v0__ppo__1__20261218-202634
  model_sha256: 7234e07d1b033cb47f3d9685abb676893e8a6bc370c049c29c12b1c1774f6359
  training_cost:
    wall_s: 1314.3
    steps:
      kinematic: 4915200
      mujoco: 0
    chain:
    - runs/expC/kin/ContinuumReach-v0__ppo__1__20261218-202634
