"""Refresh the README's result tables from the files the commands wrote (no hand-copied numbers).

    python scripts/update_readme.py [--check]

Each block of README.md between ``<!-- generated: NAME -->`` and ``<!-- end: NAME -->`` is
replaced by the table(s) of the result file NAME stands for (``BLOCKS`` below).  With
``--check`` nothing is written and the exit code says whether the README is current
(``tests/test_assets.py`` runs that check).  To refresh a result, re-run the command
recorded beside its block, copy its output folder's report to ``assets/reports/``, run this.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "assets" / "reports"
# block name -> (report file, which tables of it: indices of the markdown tables in the file)
BLOCKS = {
    "ladder": ("ladder/gap.md", (0, 1)),
    "sweep_tip_mass": ("sweep_tip_mass/sweep.md", (0,)),
    "sweep_latency": ("sweep_latency/sweep.md", (0,)),
}


def tables(markdown: str) -> list[str]:
    """The markdown tables of a document, in order."""
    found, current = [], []
    for line in markdown.splitlines() + [""]:
        if line.startswith("|"):
            current.append(line)
        elif current:
            found.append("\n".join(current))
            current = []
    return found


def render(readme: str) -> str:
    for name, (report, which) in BLOCKS.items():
        path = RESULTS / report
        if not path.is_file():
            raise SystemExit(f"update_readme: {path} is missing (run the command recorded in the README)")
        found = tables(path.read_text())
        body = "\n\n".join(found[i] for i in which)
        pattern = re.compile(rf"(<!-- generated: {name} -->\n)(?:.*?\n)?(<!-- end: {name} -->)", re.S)
        if not pattern.search(readme):
            raise SystemExit(f"update_readme: README.md has no block {name!r}")
        readme = pattern.sub(lambda m: m.group(1) + body + "\n" + m.group(2), readme)
    return readme


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--check", action="store_true", help="only check that the README is current")
    args = parser.parse_args()
    path = ROOT / "README.md"
    current = path.read_text()
    fresh = render(current)
    if args.check:
        if fresh != current:
            print("README.md is out of date with assets/reports: run python scripts/update_readme.py")
            return 1
        return 0
    path.write_text(fresh)
    print("README.md refreshed" if fresh != current else "README.md already current")
    return 0


if __name__ == "__main__":
    sys.exit(main())
