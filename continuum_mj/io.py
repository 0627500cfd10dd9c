"""Atomic file output: a result is either complete on disk or not there at all.

`atomic_output` makes one file appear whole or not at all; `folder_lock` makes a set of
files (a result's JSON, CSV and NPZ, a report and its figures) appear together: two
commands writing into the same ``--out`` take turns, so the folder never mixes their files.

A writer killed outright (SIGKILL, a power cut) cannot clean up; its temporary file is
hidden and carries its process id (``.result.json.tmp-4242-x8f3.json``), and the next
write into that folder deletes the temporaries of writers no longer running.  A set of
files is written with its index last (a result's JSON, a report's ``gap.json``), so the
index exists only once everything it describes does.
"""

from __future__ import annotations

import base64
import contextlib
import fcntl
import json
import os
import re
import shutil
import tempfile
from pathlib import Path
from typing import Any, Iterator

import numpy as np


def current_umask() -> int:
    mask = os.umask(0)  # the only way to read it is to set it
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_output(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path`` (same suffix); on success it replaces ``path``.

    On any error the temporary file is removed and ``path`` is left as it was.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(path.parent)
    # The suffix is kept: some writers (SB3's save, numpy's savez) append theirs otherwise.
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.tmp-{os.getpid()}-", suffix=path.suffix or ".tmp",
                               dir=path.parent)
    os.close(fd)
    # mkstemp creates the file private (0600); give it the permissions open() would
    # (0666 less the umask), so results on a shared machine are readable as usual.
    os.chmod(tmp, 0o666 & ~current_umask())
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


_TEMPORARY = re.compile(r"^\..+\.tmp-(\d+)-[^/]+$")


def _running(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    return True


def remove_stale_temporaries(folder: str | os.PathLike) -> list[Path]:
    """Delete the temporary files in ``folder`` left by writers that are no longer running
    (killed before they could clean up), and their staging directories (an ensemble is
    staged whole, then renamed); returns what was deleted."""
    removed = []
    try:
        names = os.listdir(folder)
    except OSError:
        return removed
    for name in names:
        match = _TEMPORARY.match(name)
        if match and int(match.group(1)) != os.getpid() and not _running(int(match.group(1))):
            path = Path(folder) / name
            try:
                shutil.rmtree(path) if path.is_dir() and not path.is_symlink() else path.unlink()
                removed.append(path)
            except OSError:  # a concurrent cleaner got it first, or it is not ours to delete
                pass
    return removed


LOCK_NAME = ".continuum-mj.lock"


@contextlib.contextmanager
def folder_lock(folder: str | os.PathLike) -> Iterator[Path]:
    """Hold an exclusive lock on ``folder`` (created if needed) while writing a set of files into it.

    An advisory ``flock`` on a hidden file in the folder: another continuum-mj process writing
    there waits; the lock goes with the process, so a killed writer never leaves it held."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / LOCK_NAME, "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield folder
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    """Write ``data`` to ``path`` through a temporary file in the same folder and a rename."""
    with atomic_output(path) as tmp:
        with open(tmp, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
    return Path(path)


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    return atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write_json(path: str | os.PathLike, obj: Any) -> Path:
    return atomic_write_text(path, json.dumps(obj, indent=2, sort_keys=False) + "\n")


# -- state files: nested dicts of arrays and plain values, as JSON, no pickle ----------------
def _to_plain(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        if value.dtype.hasobject:
            raise TypeError("a state file holds numeric and string arrays only, not object arrays")
        data = np.ascontiguousarray(value)
        return {"__ndarray__": base64.b64encode(data.tobytes()).decode("ascii"), "dtype": data.dtype.str,
                "shape": list(data.shape)}
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return {str(k): _to_plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_to_plain(v) for v in value]
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    raise TypeError(f"cannot store a {type(value).__name__} in a state file")


def _from_plain(value: Any) -> Any:
    if isinstance(value, dict):
        if "__ndarray__" in value:
            dtype = np.dtype(value["dtype"])
            if dtype.hasobject:
                raise ValueError("object arrays are refused")
            raw = base64.b64decode(value["__ndarray__"], validate=True)
            return np.frombuffer(raw, dtype=dtype).reshape(value["shape"]).copy()
        return {k: _from_plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_from_plain(v) for v in value]
    return value


def write_state(path: str | os.PathLike, state: dict[str, Any]) -> Path:
    """``state`` (nested dicts/lists of numpy arrays, numbers, strings, None) as JSON, bit-exact:
    arrays as base64 of their bytes with dtype and shape.  Read back with `read_state`; nothing
    in the file is ever executed (unlike a pickle)."""
    return atomic_write_text(path, json.dumps(_to_plain(state)) + "\n")


def read_state(path: str | os.PathLike) -> dict[str, Any]:
    """What `write_state` wrote; one ValueError line for a cut or foreign file."""
    try:
        return _from_plain(json.loads(Path(path).read_text()))
    except (ValueError, TypeError, KeyError, UnicodeDecodeError) as error:
        raise ValueError(f"{path} is not a continuum_mj state file (corrupt or incomplete): "
                         f"{str(error).splitlines()[0] if str(error) else type(error).__name__}") from None


_BIT_GENERATORS = ("PCG64", "PCG64DXSM", "MT19937", "Philox", "SFC64")


def generator_state(rng) -> dict[str, Any] | None:
    """A numpy Generator's full state (plain values, for `write_state`), None for None."""
    return None if rng is None else dict(rng.bit_generator.state)


def generator_from_state(state: dict[str, Any] | None):
    """The Generator `generator_state` described, continuing exactly where it was."""
    if state is None:
        return None
    name = state.get("bit_generator")
    if name not in _BIT_GENERATORS:
        raise ValueError(f"unknown bit generator {name!r} in a state file")
    bit_generator = getattr(np.random, name)()
    bit_generator.state = state
    return np.random.Generator(bit_generator)
