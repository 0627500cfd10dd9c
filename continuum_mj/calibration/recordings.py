"""A robot's recordings: tendon displacements in, the tip marker's position out, one settled pose per row.

    from continuum_mj.calibration.recordings import load_recordings
    recordings = load_recordings("assets/recordings/opencr_ftdcr_v4")   # pull, train and val
    train = recordings["train"]
    train.commands      # (T, servos) m, each servo's tendon displacement, pulled positive
    train.tips          # (T, 3) m, the marker in the motion-capture frame

The format (OpenCR-MuJoCo's, `assets/README.md`): one CSV per recording, with the columns
``timestamp`` (s), ``pattern_label`` (the motion and its phase; ``_hold`` rows hold the last
command), ``servo_<id>_mm`` (each servo's tendon displacement, mm, in the hardware's order) and
``tip_x``, ``tip_y``, ``tip_z`` (the marker, mm).  Rows are in command order: the history (and
with it the hysteresis) is in the order.  A folder holds one robot's three recordings, named
``*_tendon_pull.csv`` (one tendon at a time pulled and released), ``*_train.csv`` and
``*_val.csv`` (held out).

Every file is checked on loading and refused in one line naming the file and what is wrong:
missing columns, fewer than `MIN_ROWS` rows, a value that is not a finite number; a folder
without exactly one file of each kind; recordings whose servos differ.
"""

from __future__ import annotations

import csv
import dataclasses
from pathlib import Path

import numpy as np

from continuum_mj.io import atomic_write_text

PARTS = {"pull": "_tendon_pull.csv", "train": "_train.csv", "val": "_val.csv"}
TIP_COLUMNS = ("tip_x", "tip_y", "tip_z")
MIN_ROWS = 10
MM = 1e-3


@dataclasses.dataclass(frozen=True)
class Recording:
    """One recording, in SI units (module docstring)."""

    name: str
    servos: tuple[str, ...]       # the servo columns' names without "_mm", in the file's order
    labels: tuple[str, ...]       # each row's pattern label
    timestamps: np.ndarray        # (T,) s
    commands: np.ndarray          # (T, servos) m
    tips: np.ndarray              # (T, 3) m

    def __len__(self) -> int:
        return len(self.labels)

    @property
    def patterns(self) -> list[str]:
        """Each row's pattern: its label without the ``_hold`` phase and the leading repetition."""
        return [pattern_of(label) for label in self.labels]

    def reorder(self, servos) -> np.ndarray:
        """(T, len(servos)) the commands of the named servos, in that order."""
        missing = [name for name in servos if name not in self.servos]
        if missing:
            raise ValueError(f"recording {self.name}: no servo column(s) {missing}; it has {list(self.servos)}")
        return self.commands[:, [self.servos.index(name) for name in servos]]


def pattern_of(label: str) -> str:
    label = label.removesuffix("_hold")
    head, _, rest = label.partition("_")
    return rest if head.startswith("rep") and head[3:].isdigit() and rest else label


def load_recording(path: str | Path) -> Recording:
    """One CSV (module docstring), checked; any problem is one ValueError line naming the file."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no recording at {path}")
    with open(path, newline="") as handle:
        reader = csv.reader(handle)
        header = next(reader, None)
        rows = list(reader)
    if not header:
        raise ValueError(f"recording {path}: empty file")
    header = [column.strip() for column in header]
    servos = [column[:-3] for column in header if column.startswith("servo_") and column.endswith("_mm")]
    missing = [column for column in ("timestamp", "pattern_label", *TIP_COLUMNS) if column not in header]
    if missing or not servos:
        missing += [] if servos else ["servo_<id>_mm"]
        raise ValueError(f"recording {path}: missing column(s) {missing}; it has {header}")
    if len(rows) < MIN_ROWS:
        raise ValueError(f"recording {path}: {len(rows)} rows, at least {MIN_ROWS} needed")
    index = {column: header.index(column) for column in header}
    numeric = ["timestamp", *[f"{name}_mm" for name in servos], *TIP_COLUMNS]
    values = np.empty((len(rows), len(numeric)))
    for r, row in enumerate(rows):
        if len(row) != len(header):
            raise ValueError(f"recording {path}: row {r + 2} has {len(row)} fields for {len(header)} columns")
        for c, column in enumerate(numeric):
            try:
                values[r, c] = float(row[index[column]])
            except ValueError:
                raise ValueError(f"recording {path}: row {r + 2}, column {column}: "
                                 f"{row[index[column]]!r} is not a number") from None
    bad = ~np.isfinite(values)
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise ValueError(f"recording {path}: {int(bad.sum())} value(s) not finite (NaN or inf), the first at "
                         f"row {r + 2}, column {numeric[c]}")
    labels = tuple(row[index["pattern_label"]].strip() for row in rows)
    return Recording(name=path.name, servos=tuple(servos), labels=labels, timestamps=values[:, 0],
                     commands=values[:, 1:1 + len(servos)] * MM, tips=values[:, 1 + len(servos):] * MM)


def load_recordings(folder: str | Path) -> dict[str, Recording]:
    """The three recordings of one robot in ``folder`` ("pull", "train", "val"), with the same servos."""
    folder = Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"no recordings folder at {folder}")
    out = {}
    for part, suffix in PARTS.items():
        found = sorted(folder.glob(f"*{suffix}"))
        if len(found) != 1:
            raise ValueError(f"recordings {folder}: {len(found)} files named *{suffix}, exactly 1 needed "
                             f"(a folder holds one robot's {', '.join('*' + s for s in PARTS.values())})")
        out[part] = load_recording(found[0])
    servos = {part: set(recording.servos) for part, recording in out.items()}
    if len({frozenset(s) for s in servos.values()}) > 1:
        raise ValueError(f"recordings {folder}: the files have different servos "
                         f"{ {part: sorted(s) for part, s in servos.items()} }")
    return out


def save_recording(recording: Recording, path: str | Path) -> Path:
    """Write a recording in the format `load_recording` reads (mm, the servos in their order)."""
    header = ["timestamp", "pattern_label", *[f"{name}_mm" for name in recording.servos], *TIP_COLUMNS]
    lines = [",".join(header)]
    for t in range(len(recording)):
        values = [*(recording.commands[t] / MM), *(recording.tips[t] / MM)]
        lines.append(",".join([f"{recording.timestamps[t]:.6f}", recording.labels[t], *(f"{v:.6f}" for v in values)]))
    return atomic_write_text(path, "\n".join(lines) + "\n")
