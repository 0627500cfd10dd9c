"""`continuum_mj.envs.dm_env` by the name it first had: ``continuum_mj.dm_env.load("default")``."""

from continuum_mj.envs.dm_env import load  # noqa: F401
