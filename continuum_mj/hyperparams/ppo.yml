# PPO hyperparameters, one block per env id (rl-zoo3 style), one entry per preset.
# Every value can be overridden on the command line: --set learning_rate=3e-4.
# The paper names PPO as future work and gives it no table, so there is no `paper` preset.
ContinuumReach-v0:
  # Ours, in the style of rl-zoo3's PPO presets for continuous control: many parallel envs on
  # the natively vectorised env (32 x 128 = 4,096 steps per rollout), several epochs per
  # rollout, a constant learning rate.  Of the two variants tried (seed 0, 2 M steps, 1,000
  # held-out episodes), this one reached 98.5 % on the validation episodes after 225,000 steps
  # and 99.0 % held-out at the end; 16 envs x 256 steps, lr 3e-4, gamma 0.98, batch 256 learned
  # more slowly (95 % success on its training episodes at 0.68 M steps, this one 99 %).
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
  # Domain randomisation (issue 11): the `fast` preset on DDPG's `fast_dr` robots, with the
  # friction band's memory in the observation (history.travel: the command travel since each
  # section's last reversal), the previous observation (the tip is sensed late) and a linear
  # rate, for 3 M steps: 92.3 % kinematic, 69.3 % on MuJoCo `realistic` over three seeds (500
  # held-out episodes: the README's second methods table).  Variants, seed 0, validation on 200
  # episodes of the kinematic plant pinned to the `realistic` rung's effects: without the travel
  # PPO reached 56 % at 1.4 M steps and 73 % at 3 M (gamma 0.98), with it 69.5 % at 1.4 M and
  # 73.5 % at 3 M; gamma 0.99 (80 % at 3 M) beat 0.98 and 0.995 (74.5 %); gSDE exploration was far
  # slower (9.5 % at 0.7 M); the episode's first observation in the history slowed it (66 % at
  # 2.4 M against 77 %); DAgger from the privileged teacher (`distill:`) got 75 % in 0.6 M steps
  # and PPO after it stayed at 70-74 % for the next 0.85 M.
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
  # collision terms to the bonus reward.  Seed 0, validation on 200 held-out episodes, with the
  # task's first proximity term (-0.2 within 1 cm): the reach preset itself plateaued at 62-74 %
  # from 0.9 M to 1.3 M steps; gamma 0.98 learned faster (78 % at 0.83 M) but swung between 66
  # and 85 % to 1.7 M; gamma 0.95 was slower (30 % at 0.65 M against 47 %); gamma 0.98 with the
  # rate falling linearly to 0 over the run: 71 % at 0.9 M.  The same with the task's proximity
  # term as it now is (-0.5 within 2 cm): 82 % at 0.9 M, 88.5 % at 2 M.
  fast:
    <<: *ppo_fast
    gamma: 0.98
    learning_rate_schedule: linear
    n_timesteps: 2000000
ContinuumReach3D-v0:
  # The spatial robot: twice the actuated curvatures (6) and a third coordinate.  Of three
  # variants (seed 0, validation on 200 held-out episodes), the reach preset itself plateaued
  # at 90-93 % from 1 M to 2 M steps, with the `precise_bonus` reward at 91 % (median 0.8 mm)
  # at 1.7 M; this one (twice the envs and the batch, lr 3e-4) rose steadily: 96.5 % at 2 M,
  # 97.5 % at 3 M.
  fast:
    <<: *ppo_fast
    n_envs: 64
    batch_size: 1024
    learning_rate: 3.0e-4
    n_timesteps: 3000000
