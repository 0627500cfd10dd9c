"""Atomic output: complete or absent, never half-written; ordinary permissions."""

import os

import pytest

from continuum_mj.io import atomic_output, atomic_write_text, folder_lock


def test_written_files_get_the_usual_permissions(tmp_path):
    mask = os.umask(0o022)
    try:
        path = atomic_write_text(tmp_path / "report.md", "hello\n")
    finally:
        os.umask(mask)
    assert path.read_text() == "hello\n"
    assert (path.stat().st_mode & 0o777) == 0o644  # as open() would create it, not mkstemp's 0600


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    path = atomic_write_text(tmp_path / "result.json", "old")
    with pytest.raises(RuntimeError):
        with atomic_output(path) as tmp:
            tmp.write_text("half")
            raise RuntimeError("interrupted")
    assert path.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result.json"]


def test_progress_in_a_log_prints_a_line_now_and_then_not_every_refresh():
    import io

    from continuum_mj.progress import progress_bar

    log = io.StringIO()  # not a terminal
    bar = progress_bar(total=100_000, desc="train", file=log)
    for _ in range(100_000):
        bar.update(1)
    bar.close()
    lines = log.getvalue().splitlines()
    assert 1 <= len(lines) <= 3 and "\r" not in log.getvalue()
    assert "100000/100000" in lines[-1]


def test_two_writers_into_one_folder_never_mix_their_files(tmp_path):
    """Two processes saving different results into the same folder, many times at once: every
    time, the JSON, CSV and NPZ on disk come from one and the same result."""
    import json
    import subprocess
    import sys

    import numpy as np

    script = f"""
import sys
from continuum_mj.control.baselines import JacobianController
from continuum_mj.evaluation.protocol import EvalProtocol, evaluate_policy
seed = int(sys.argv[1])
result = evaluate_policy(JacobianController(), EvalProtocol(episodes=3, horizon=4, seed=seed))
for _ in range(15):
    result.save({str(tmp_path)!r}, name="same")
"""
    writers = [subprocess.Popen([sys.executable, "-c", script, str(seed)]) for seed in (1, 2)]

    def consistent() -> bool:
        with folder_lock(tmp_path):  # a reader takes the lock too: a snapshot between two saves
            summary = json.loads((tmp_path / "same.json").read_text())
            goal_x = float((tmp_path / "same.csv").read_text().splitlines()[1].split(",")[2])
            npz = np.load(tmp_path / "same.npz")
            return (summary["protocol_seed"] == json.loads(str(npz["protocol"]))["seed"]
                    and abs(goal_x - float(npz["goal"][0, 0])) < 1e-6)

    checked = 0
    while any(w.poll() is None for w in writers):
        if (tmp_path / "same.npz").exists():
            assert consistent()
            checked += 1
    assert all(w.returncode == 0 for w in writers)
    assert consistent() and checked > 0


def test_a_writer_killed_mid_write_leaves_no_file_and_its_temporary_is_swept(tmp_path):
    """SIGKILL inside atomic_output: the target never appears half-written; the dead writer's
    hidden temporary is deleted by the next write into the folder (a live writer's is kept)."""
    import subprocess
    import sys

    script = f"""
import os, signal
from continuum_mj.io import atomic_output
with atomic_output({str(tmp_path / 'result.json')!r}) as tmp:
    tmp.write_text('{{"half": ')
    os.kill(os.getpid(), signal.SIGKILL)
"""
    assert subprocess.run([sys.executable, "-c", script]).returncode == -9
    leftovers = sorted(p.name for p in tmp_path.iterdir())
    assert len(leftovers) == 1 and leftovers[0].startswith(".result.json.tmp-")  # hidden, and named for its pid
    with atomic_output(tmp_path / "other.json") as tmp:  # a live writer's temporary survives the sweep
        tmp.write_text("{}")
        atomic_write_text(tmp_path / "third.json", "{}")
        assert tmp.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["other.json", "third.json"]
