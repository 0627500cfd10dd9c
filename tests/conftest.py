import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
import pytest

import continuum_mj  # noqa: F401  (registers the env ids)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
