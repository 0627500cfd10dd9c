"""sin and cos of float64 arrays on the CPU's vector units.

NumPy evaluates float64 sin/cos element by element with the C library
(about 5-8 ns per value here); PyTorch's CPU kernels evaluate them on SIMD
lanes (SLEEF, within 1 ulp, about 1.5 ns per value).  Trigonometry is most of
the cost of batched kinematics, so every batched path goes through this
module.  Results do not depend on an element's position in the array or on
the batch size (tested), so batched rollouts are reproducible whatever the
batching.  torch is a dependency anyway (stable-baselines3); it is imported
on first use so that importing the package stays cheap.

One-robot code uses ``math.sin``/``math.cos`` instead (no per-call overhead);
the two agree to 1 ulp.
"""

from __future__ import annotations

import numpy as np

_torch = None


def _lib():
    global _torch
    if _torch is None:
        import torch  # here, not at the top: the kinematic model imports this module, torch costs seconds

        _torch = torch
    return _torch


def _tensor(angle):
    angle = np.asarray(angle, dtype=np.float64)
    return _lib().from_numpy(np.ascontiguousarray(angle)), angle.shape  # (ascontiguousarray makes 0-d 1-d)


def sin_cos(angle: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(sin(angle), cos(angle)) as new float64 arrays of angle's shape."""
    values, shape = _tensor(angle)
    return _torch.sin(values).numpy().reshape(shape), _torch.cos(values).numpy().reshape(shape)


def sin(angle: np.ndarray) -> np.ndarray:
    """sin(angle) as a new float64 array of angle's shape."""
    values, shape = _tensor(angle)
    return _torch.sin(values).numpy().reshape(shape)
