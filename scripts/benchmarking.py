"""Small helpers shared by the ``scripts/bench_*.py`` benchmarks."""

from __future__ import annotations

import os
import platform
import time
from typing import Callable, Sequence


def rate(fn: Callable[[], object], items_per_call: float, min_seconds: float = 0.5, repeats: int = 3) -> float:
    """Items per second of ``fn``: the best of ``repeats`` runs of at least ``min_seconds`` each.

    Best-of-k, because a shared machine only ever makes a run slower.
    """
    fn()  # warm up (imports, caches, allocations)
    best = 0.0
    for _ in range(repeats):
        calls, start = 0, time.perf_counter()
        while True:
            fn()
            calls += 1
            elapsed = time.perf_counter() - start
            if elapsed >= min_seconds:
                break
        best = max(best, calls * items_per_call / elapsed)
    return best


def machine_line() -> str:
    return (f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
            f"Python {platform.python_version()}, {platform.system()}")


def print_table(headers: Sequence[str], rows: Sequence[Sequence[object]]) -> None:
    """A markdown table on stdout."""
    cells = [[str(h) for h in headers]] + [[str(c) for c in row] for row in rows]
    widths = [max(len(row[i]) for row in cells) for i in range(len(headers))]
    for index, row in enumerate(cells):
        print("| " + " | ".join(c.rjust(w) for c, w in zip(row, widths)) + " |")
        if index == 0:
            print("|" + "|".join("-" * (w + 2) for w in widths) + "|")
