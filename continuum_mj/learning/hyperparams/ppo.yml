# PPO hyperparameters, one block per env id (rl-zoo3 style), one entry per preset.
# Every value can be overridden on the command line: --set learning_rate=3e-4.
# The paper names PPO as future work and gives it no table, so there is no `paper` preset.
ContinuumReach-v0:
  # Ours, in the style of rl-zoo3's PPO presets for continuous control: 32 envs x 128 steps per
  # rollout on the natively vectorised env, 10 epochs, a constant rate (tuning: docs/pages/research-log.md).
  fast: &ppo_fast
    env_kwargs: {observation: default, reward: bonus}
    n_envs: 32
    n_timesteps: 1000000
    policy: MlpPolicy
    learning_rate: 1.0e-3
    n_steps: 128
    batch_size: 512
    n_epochs: 10
    gamma: 0.99
    gae_lambda: 0.95
    clip_range: 0.2
    ent_coef: 0.0
    net_arch: [256, 256]
    activation_fn: tanh
  # Domain randomisation: `fast` on DDPG's `fast_dr` robots, with the friction band's memory
  # (history.travel) and the previous observation in the observation, a linear rate, 3 M steps.
  fast_dr:
    <<: *ppo_fast
    env_kwargs: {observation: default, reward: bonus, history: {observations: 1, travel: 64}}
    randomize:
      actuator_lag: [0.0, 0.15]
      rate_gain: [0.8, 1.2]
      kappa_offset: [-1.0, 1.0]
      backlash: [0.0, 4.0]
      length_error: [-0.02, 0.02]
      tip_noise: [0.0, 1.5]
      latency: [0, 2]
      commanded_curvature: 0.5
    learning_rate_schedule: linear
    n_timesteps: 3000000
# The other tasks of the suite start from the reach task's `fast` preset (one definition, YAML
# anchors); each keeps its own block, so a task's tuning is one edit here.
ContinuumPose-v0:
  fast: *ppo_fast
ContinuumTrack-v0:
  # Tracking is scored in millimetres: the log-scaled reward keeps paying for each one.
  fast:
    <<: *ppo_fast
    env_kwargs: {observation: default, reward: precise}
ContinuumObstacles-v0:
  # The reach preset with a shorter horizon and a falling rate; the task adds its proximity and
  # collision terms to the bonus reward (tuning: docs/pages/research-log.md).
  fast:
    <<: *ppo_fast
    gamma: 0.98
    learning_rate_schedule: linear
    n_timesteps: 2000000
ContinuumReach3D-v0:
  # The spatial robot: twice the actuated curvatures (6) and a third coordinate; twice the
  # envs and the batch, lr 3e-4 (tuning: docs/pages/research-log.md).
  fast:
    <<: *ppo_fast
    n_envs: 64
    batch_size: 1024
    learning_rate: 3.0e-4
    n_timesteps: 3000000
  # Domain randomisation for a tendon robot's physical rungs (--robot ftdcr_v4): `fast` on
  # robots whose bending lags, gains, is offset and holds a band, sensed late and noisily, with
  # the previous observation and the band's memory in the observation.  The offsets and the band
  # are a calibrated tendon robot's in curvature: a slack of 0.5 mm on a 4.5 mm offset over 60 mm
  # is 1.9 1/m; its play of 0.02-0.06 mm is 0.1-0.2 1/m (assets/README.md).
  fast_dr:
    <<: *ppo_fast
    n_envs: 64
    batch_size: 1024
    learning_rate: 3.0e-4
    n_timesteps: 3000000
    env_kwargs: {observation: default, reward: bonus, history: {observations: 1, travel: 64}}
    randomize:
      actuator_lag: [0.0, 0.15]
      rate_gain: [0.8, 1.2]
      kappa_offset: [-2.0, 2.0]
      backlash: [0.0, 1.0]
      length_error: [-0.02, 0.02]
      tip_noise: [0.0, 1.5]
      latency: [0, 2]
      commanded_curvature: 0.5
    learning_rate_schedule: linear
