algo: ppo
preset: fast_dr
seed: 0
env_id: ContinuumReach-v0
backend: kinematic
mujoco_preset: null
total_timesteps: 1500000
eval_freq: 100000
eval_episodes: 200
checkpoint_freq: 25000
torch_threads: 1
hyperparams:
  env_kwargs:
    observation: precise
    reward: bonus
    history:
      observations: 1
      travel: 64
  n_envs: 32
  n_timesteps: 1500000
  policy: MlpPolicy
  learning_rate: 0.0001
  n_steps: 128
  batch_size: 512
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  net_arch:
  - 256
  - 256
  activation_fn: tanh
  randomize:
    actuator_lag:
    - 0.05
    - 0.15
    backlash:
    - 2.5
    - 3.5
    rate_gain:
    - 0.9
    - 1.1
    kappa_offset:
    - -1.0
    - 1.0
    length_error:
    - -0.02
    - 0.02
    tip_noise:
    - 1.0
    - 1.0
    latency:
    - 1
    - 1
    commanded_curvature: 1.0
  learning_rate_schedule: linear
init: runs/sat/kin/ContinuumReach-v0__ppo__0__20261218-103511
init_model: runs/sat/kin/ContinuumReach-v0__ppo__0__20261218-103511/best_model.zip
init_buffer: false
