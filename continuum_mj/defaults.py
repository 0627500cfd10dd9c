"""The benchmark's defaults, each written once: the success tolerance, the episode horizon, and
the held-out protocol's size and seed.  Whatever has a default for one of them reads it here:
the envs and their registration, the tasks, the dm_control environment, the evaluation protocol
and so the command line (`continuum_mj.evaluation.protocol.EvalProtocol`)."""

TOLERANCE = 0.01  # m: success is the tip within 1 cm of the goal
HORIZON = 200  # control steps per episode (20 s at dt = 0.1 s): max_episode_steps and the protocol's T
PROTOCOL_EPISODES = 1000  # held-out episodes
PROTOCOL_SEED = 20240901  # the held-out episodes' seed (training validates on others)
