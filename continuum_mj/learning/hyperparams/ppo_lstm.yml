# PPO with an LSTM policy (sb3-contrib's RecurrentPPO; rl-zoo3's `ppo_lstm`), one block per env
# id, one entry per preset.  Every value can be overridden on the command line: --set key=value.
# The policy keeps a memory through the episode (the LSTM's state, reset at each episode's
# start), for robots whose state the observation does not show: what a feed-forward policy gets
# only from the `history:` option's fixed window.  The student of distillation
# (`continuum_mj.learning.distill`) learns its whole episodes at once (backpropagation through time).
ContinuumReach-v0:
  # PPO's `fast` preset with the observation going through a 128-unit LSTM before the same
  # [256, 256] tanh layers (actor and critic each their own LSTM, sb3-contrib's default).
  fast: &ppo_lstm_fast
    env_kwargs: {observation: default, reward: bonus}
    n_envs: 32
    n_timesteps: 1000000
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
    lstm_hidden_size: 128
  # PPO's `fast_dr` robots (the friction band's travel and the previous observation in the
  # observation too: the LSTM starts from what the feed-forward policy sees); measured: docs/pages/research-log.md.
  fast_dr:
    <<: *ppo_lstm_fast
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
