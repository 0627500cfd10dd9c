"""The ``continuum-mj`` command line."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from continuum_mj.io import atomic_write_text


def _cmd_info(args: argparse.Namespace) -> int:
    import gymnasium
    import mujoco
    import numpy

    import continuum_mj
    from continuum_mj.backends.mujoco_model import PRESET_DOCS, preset_config

    robot = continuum_mj.RobotSpec()
    versions = {"continuum_mj": continuum_mj.__version__, "mujoco": mujoco.__version__,
                "gymnasium": gymnasium.__version__, "numpy": numpy.__version__}
    for name in ("stable_baselines3", "torch", "dm_control"):
        try:
            module = __import__(name)
            versions[name] = getattr(module, "__version__", "installed")
        except ImportError:
            versions[name] = "not installed"
    envs = sorted(env_id for env_id in gymnasium.registry if env_id in continuum_mj.ENV_IDS)
    info = {"versions": versions, "robot_spec": robot.to_dict(), "env_ids": envs,
            "mujoco_presets": PRESET_DOCS,
            "default_mujoco_substeps": preset_config("default").substeps(robot)}
    if args.json:
        print(json.dumps(info, indent=2))
        return 0
    print("continuum_mj", versions["continuum_mj"])
    print("versions:   " + ", ".join(f"{k} {v}" for k, v in versions.items() if k != "continuum_mj"))
    print("robot spec: " + ", ".join(f"{k}={v}" for k, v in robot.to_dict().items()))
    print("env ids:    " + ", ".join(envs))
    print("MuJoCo presets:")
    for name, doc in PRESET_DOCS.items():
        print(f"  {name:8s} {doc}")
    return 0


def _cmd_export_mjcf(args: argparse.Namespace) -> int:
    from continuum_mj.assets_io import default_mjcf_path, export_mjcf

    out = Path(args.out) if args.out else default_mjcf_path()
    text = export_mjcf(preset=args.preset, links_per_section=args.links)
    atomic_write_text(out, text)
    print(f"wrote {out}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="continuum-mj", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("info", help="versions, the robot spec and the registered env ids")
    p.add_argument("--json", action="store_true", help="print as JSON")
    p.set_defaults(func=_cmd_info)

    p = sub.add_parser("export-mjcf", help="regenerate the MJCF model file")
    p.add_argument("--out", help="output path (default: the shipped assets/continuum_planar_3x10.xml)")
    p.add_argument("--preset", default="default", help="MuJoCo fidelity preset")
    p.add_argument("--links", type=int, default=10, help="links per section")
    p.set_defaults(func=_cmd_export_mjcf)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, FileNotFoundError) as error:
        print(f"continuum-mj {args.command}: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
