algo: ppo
preset: fast_dr
seed: 0
env_id: ContinuumReach-v0
backend: kinematic
mujoco_preset: null
total_timesteps: 3000000
eval_freq: 25000
eval_episodes: 200
checkpoint_freq: 25000
torch_threads: 1
hyperparams:
  env_kwargs:
    observation: default
    reward: bonus
    history:
      observations: 1
      travel: 64
  n_envs: 32
  n_timesteps: 3000000
  policy: MlpPolicy
  learning_rate: 0.001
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
    - 0.0
    - 0.15
    rate_gain:
    - 0.8
    - 1.2
    kappa_offset:
    - -1.0
    - 1.0
    backlash:
    - 0.0
    - 4.0
    length_error:
    - -0.02
    - 0.02
    tip_noise:
    - 0.0
    - 1.5
    latency:
    - 0
    - 2
    commanded_curvature: 0.5
  learning_rate_schedule: linear
init: null
init_model: null
init_buffer: false
