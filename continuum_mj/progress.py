"""Progress bars that suit both a terminal and a log file.

On a terminal: an ordinary tqdm bar.  Written to a log (stderr is not a
terminal): one plain line at most every ``LOG_INTERVAL`` seconds, and the
last state on closing, instead of a carriage-return refresh many times a
second (a main-job log reached 300 KB of them).
"""

from __future__ import annotations

import sys

from tqdm import tqdm

LOG_INTERVAL = 30.0  # s between lines in a log


class _LineWriter:
    """A file for tqdm that turns each refresh into one line and drops the blank-outs."""

    def __init__(self, stream):
        self.stream = stream

    def write(self, text: str) -> None:
        text = text.replace("\r", "").strip()
        if text:
            self.stream.write(text + "\n")

    def flush(self) -> None:
        self.stream.flush()


def progress_bar(iterable=None, **kwargs):
    """``tqdm(iterable, **kwargs)``, in line mode when stderr is not a terminal."""
    stream = kwargs.pop("file", sys.stderr)
    if not (hasattr(stream, "isatty") and stream.isatty()):
        kwargs.update(file=_LineWriter(stream), mininterval=LOG_INTERVAL, maxinterval=LOG_INTERVAL,
                      dynamic_ncols=False, ncols=100, ascii=True, leave=True)
    return tqdm(iterable, **kwargs)
