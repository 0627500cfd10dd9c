# DDPG hyperparameters, one block per env id (rl-zoo3 style), one entry per preset.
# Every value can be overridden on the command line: --set learning_rate=3e-4.
ContinuumReach-v0:
  # Exactly the paper's Tables 1-2 (Kargin & Kolota): 4 hidden layers 128-256-256-128, ReLU,
  # tanh actor output, Adam 1e-4 / 3e-4, gamma 0.99, batch 128, buffer 1e6, tau 0.001,
  # Ornstein-Uhlenbeck noise (mu 0, theta 0.15, sigma 0.2), the paper's observation and -d^2 reward.
  paper:
    env_kwargs: {observation: paper, reward: paper}
    n_envs: 1
    n_timesteps: 5000000
    policy: MlpPolicy
    actor_learning_rate: 1.0e-4
    critic_learning_rate: 3.0e-4
    gamma: 0.99
    batch_size: 128
    buffer_size: 1000000
    tau: 0.001
    learning_starts: 128
    train_freq: 1
    gradient_steps: 1
    noise_type: ornstein-uhlenbeck
    noise_std: 0.2
    noise_theta: 0.15
    net_arch: [128, 256, 256, 128]
    activation_fn: relu
  # Ours: tuned to learn the task on a 2-core CPU in minutes.
  fast: &ddpg_fast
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
    noise_type: normal
    noise_std: 0.2
    net_arch: [256, 256]
    activation_fn: relu
  # `fast` that keeps paying for precision (issue 13): the log-scaled error in the observation
  # and the log-distance reward ("precise" in ReachTask, no success bonus), with gamma 0.99.
  # The variants tried and their held-out numbers: docs/pages/research-log.md, "Precision".
  precise:
    env_kwargs: {observation: precise, reward: precise}
    n_envs: 16
    n_timesteps: 150000
    policy: MlpPolicy
    learning_rate: 1.0e-3
    gamma: 0.99
    batch_size: 256
    buffer_size: 300000
    tau: 0.005
    learning_starts: 5000
    train_freq: 1
    gradient_steps: 4
    noise_type: normal
    noise_std: 0.2
    net_arch: [256, 256]
    activation_fn: relu
  # `fast` on a different imperfect robot every episode (issue 11): domain randomisation of
  # what the kinematic model can express (`continuum_mj.randomization`), ranges around the
  # realistic rung's (a 0.1 s lag, a 6 1/m friction band, 1 mm noise one step late, commanded
  # curvatures only). Evaluation stays nominal; the methods table: docs/pages/results.md.
  fast_dr:
    env_kwargs: {observation: default, reward: bonus}
    randomize:
      actuator_lag: [0.0, 0.15]
      rate_gain: [0.8, 1.2]
      kappa_offset: [-1.0, 1.0]
      backlash: [0.0, 4.0]
      length_error: [-0.02, 0.02]
      tip_noise: [0.0, 1.5]
      latency: [0, 2]
      commanded_curvature: 0.5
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
    noise_type: normal
    noise_std: 0.2
    net_arch: [256, 256]
    activation_fn: relu
# The other tasks of the suite start from the reach task's `fast` preset (one definition, YAML
# anchors); each keeps its own block, so a task's tuning is one edit here.
ContinuumPose-v0:
  fast: *ddpg_fast
ContinuumTrack-v0:
  # Tracking is scored in millimetres: the log-scaled reward keeps paying for each one.
  fast:
    <<: *ddpg_fast
    env_kwargs: {observation: default, reward: precise}
ContinuumObstacles-v0:
  # The reach preset; the task adds its proximity and collision terms to the bonus reward.
  fast: *ddpg_fast
ContinuumReach3D-v0:
  # The spatial robot: the reach preset (one definition, the anchor above).
  fast: *ddpg_fast
