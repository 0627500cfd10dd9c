algo: ppo
preset: fast
seed: 1
env_id: ContinuumPose-v0
backend: kinematic
rung: null
total_timesteps: 1638400
eval_freq: 25000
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
  n_timesteps: 1000000
  policy: MlpPolicy
  learning_rate: 0.0003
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
  distill:
    rounds: 4
    episodes: 2048
    epochs: 2
    teacher: hysteresis
    loss: saturated
    exact_share: 0.5
  randomize:
    actuator_lag:
    - 0.1
    - 0.1
    backlash:
    - 3.0
    - 3.0
    tip_noise:
    - 1.0
    - 1.0
    latency:
    - 1
    - 1
    commanded_curvature: 1.0
init: null
init_model: null
init_buffer: false
