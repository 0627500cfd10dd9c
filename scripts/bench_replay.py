"""Replay speed of a calibrated tendon robot: seconds per settled pose of a real recording.

    python scripts/bench_replay.py

The held-out recording of FTDCR v4 (443 settled poses, in order) replayed on the shipped
calibrated robot and on its nominal description, and on a chain of half the links (the
calibration's coarse stage), one core each.  Target (issue 32): at least 5 times faster per
pose than OpenCR-MuJoCo's 0.056 s, which the issue measured with its own code on this data; the
ratio printed is against that figure (its code is not part of this project, so it cannot run
side by side here).
"""

from __future__ import annotations

from benchmarking import machine_line, print_table, rate

from continuum_mj.assets_io import assets_dir
from continuum_mj.calibration.fit import replay
from continuum_mj.calibration.recordings import load_recordings
from continuum_mj.robots.description import load_robot

OPENCR_SECONDS_PER_POSE = 0.056


def main() -> None:
    print(f"machine: {machine_line()}")
    val = load_recordings(assets_dir() / "recordings" / "opencr_ftdcr_v4")["val"]
    calibrated = load_robot("ftdcr_v4_calibrated")
    nominal = load_robot("ftdcr_v4").replace(servos=list(calibrated.servos))
    coarse = calibrated.replace(links_per_segment=[calibrated.links_per_segment[0] // 2] * calibrated.segments)
    rows = []
    for name, description in (("calibrated", calibrated), ("nominal", nominal), ("calibrated, half the links", coarse)):
        poses_per_second = rate(lambda: replay(description, val), len(val), min_seconds=1.0, repeats=2)
        seconds = 1 / poses_per_second
        rows.append([name, f"{description.links_per_segment[0]} x {description.segments}", f"{seconds * 1000:.1f}",
                     f"{OPENCR_SECONDS_PER_POSE / seconds:.1f}x"])
    print_table(["robot", "links", "ms per pose", "faster than 0.056 s"], rows)


if __name__ == "__main__":
    main()
