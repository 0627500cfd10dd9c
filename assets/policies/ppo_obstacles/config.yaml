algo: ppo
preset: fast
seed: 0
env_id: ContinuumObstacles-v0
backend: kinematic
mujoco_preset: null
total_timesteps: 2000000
eval_freq: 25000
eval_episodes: 200
checkpoint_freq: 25000
torch_threads: 1
hyperparams:
  env_kwargs:
    observation: default
    reward: bonus
  n_envs: 32
  n_timesteps: 2000000
  policy: MlpPolicy
  learning_rate: 0.001
  n_steps: 128
  batch_size: 512
  n_epochs: 10
  gamma: 0.98
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  net_arch:
  - 256
  - 256
  activation_fn: tanh
  learning_rate_schedule: linear
init: null
init_model: null
init_buffer: false
