import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
import pytest

import continuum_mj  # noqa: F401  (registers the env ids)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


class _Payload:
    """Unpickling this runs a shell command that leaves a marker file."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


class Crafted:
    """Hostile files for the safe-loading tests: anything that unpickles one touches ``marker``."""

    def __init__(self, marker):
        self.marker = marker

    def pickle(self, key=None) -> bytes:
        """A pickle whose loading runs the payload (inside a dict under ``key``, if given)."""
        import pickle

        payload = _Payload(self.marker)
        return pickle.dumps(payload if key is None else {key: payload})

    @staticmethod
    def copy_zip(source, target, replace):
        """``source`` zip copied to ``target`` with the members in ``replace`` swapped."""
        import zipfile

        with zipfile.ZipFile(source) as src, zipfile.ZipFile(target, "w") as dst:
            for name in src.namelist():
                dst.writestr(name, replace.get(name, src.read(name)))


@pytest.fixture
def crafted(tmp_path):
    return Crafted(tmp_path / "pwned")
