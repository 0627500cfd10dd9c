algo: ddpg
preset: precise
seed: 0
backend: kinematic
mujoco_preset: null
total_timesteps: 150000
eval_freq: 25000
eval_episodes: 200
checkpoint_freq: 25000
torch_threads: 1
hyperparams:
  env_kwargs:
    observation: precise
    reward: precise
  n_envs: 16
  n_timesteps: 150000
  policy: MlpPolicy
  learning_rate: 0.001
  gamma: 0.99
  batch_size: 256
  buffer_size: 300000
  tau: 0.005
  learning_starts: 5000
  train_freq: 1
  gradient_steps: 4
  noise_type: normal
  noise_std: 0.2
  net_arch:
  - 256
  - 256
  activation_fn: relu
