# SAC hyperparameters, one block per env id (rl-zoo3 style), one entry per preset.
ContinuumReach-v0:
  paper:
    env_kwargs: {observation: paper, reward: paper}
    n_envs: 1
    n_timesteps: 5000000
    policy: MlpPolicy
    learning_rate: 3.0e-4
    gamma: 0.99
    batch_size: 128
    buffer_size: 1000000
    tau: 0.001
    learning_starts: 128
    train_freq: 1
    gradient_steps: 1
    net_arch: [128, 256, 256, 128]
    activation_fn: relu
  fast: &sac_fast
    env_kwargs: {observation: default, reward: bonus}
    n_envs: 16
    n_timesteps: 150000
    policy: MlpPolicy
    learning_rate: 1.0e-3
    gamma: 0.98
    batch_size: 256
    buffer_size: 300000
    tau: 0.005
    learning_starts: 5000
    train_freq: 1
    gradient_steps: 4
    net_arch: [256, 256]
    activation_fn: relu
# The other tasks of the suite start from the reach task's `fast` preset (one definition, YAML
# anchors); each keeps its own block, so a task's tuning is one edit here.
ContinuumPose-v0:
  fast: *sac_fast
ContinuumTrack-v0:
  # Tracking is scored in millimetres: the log-scaled reward keeps paying for each one.
  fast:
    <<: *sac_fast
    env_kwargs: {observation: default, reward: precise}
ContinuumObstacles-v0:
  # The reach preset; the task adds its proximity and collision terms to the bonus reward.
  fast: *sac_fast
ContinuumReach3D-v0:
  # The spatial robot: the reach preset (one definition, the anchor above).
  fast: *sac_fast
