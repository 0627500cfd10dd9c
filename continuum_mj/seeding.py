"""Seeds of per-episode random streams, drawn from an env's own generator (the sensor's noise,
a task's own draws)."""

from __future__ import annotations

import numpy as np

SEED_RANGE = 2**53  # a uniform draw u in [0, 1) seeds the episode's noise as int(u * SEED_RANGE)



def noise_seed(unit: np.ndarray) -> np.ndarray:
    """Noise-stream seeds from uniform [0, 1) draws (one per episode)."""
    return (np.asarray(unit) * SEED_RANGE).astype(np.int64)
