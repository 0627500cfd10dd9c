algo: ppo
preset: fast
seed: 0
env_id: ContinuumReach3D-v0
backend: kinematic
rung: null
total_timesteps: 3006464
eval_freq: 25000
eval_episodes: 200
checkpoint_freq: 25000
torch_threads: 1
hyperparams:
  env_kwargs:
    observation: default
    reward: bonus
    robot: ftdcr_v4
  n_envs: 64
  n_timesteps: 3000000
  policy: MlpPolicy
  learning_rate: 0.0003
  n_steps: 128
  batch_size: 1024
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  net_arch:
  - 256
  - 256
  activation_fn: tanh
init: null
init_model: null
init_buffer: false
