"""The MuJoCo chain against the Cosserat-rod reference: every shape of both rods at 10, 20 and 50
links per half (`continuum_mj.reference.cosserat`, its report `continuum_mj.reports.cosserat`).

    python scripts/cosserat_statics.py [--links 10 20 50] [--shapes N] [--out assets/reports/cosserat]

Writes ``OUT/cosserat.json`` (per rod and link count: tip and worst-station error, mean, p95 and
max, in mm and in % of the rod's length), ``OUT/cosserat.md`` (the table) and ``OUT/figures/``:
``error_vs_links`` (mean and worst tip error against links, both rods) and ``worst_shapes`` (the
worst shape of each rod at the most links, chain over reference).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from continuum_mj.reference.cosserat import REFERENCE
from continuum_mj.reports.cosserat import markdown, run_comparison, write_report

ROOT = Path(__file__).resolve().parent.parent


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--links", type=int, nargs="+", default=[10, 20, 50], help="links per half of the rod")
    parser.add_argument("--shapes", type=int, default=None, help="the first N shapes of each rod (default: all 500)")
    parser.add_argument("--data", default=str(REFERENCE), help="the folder of the reference's files")
    parser.add_argument("--out", default=str(ROOT / "assets" / "reports" / "cosserat"))
    args = parser.parse_args()
    report, solved = run_comparison(args.data, args.links, args.shapes)
    paths = write_report(report, solved, args.out)
    print(markdown(report))
    print(f"wrote {paths['md']}, {paths['json']} and {Path(args.out) / 'figures'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
