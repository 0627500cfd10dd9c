"""Atomic output: complete or absent, never half-written; ordinary permissions."""

import os

import pytest

from continuum_mj.io import atomic_output, atomic_write_text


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
