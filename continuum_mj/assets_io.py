"""Files shipped in ``assets/`` (installed as the package ``continuum_mj.assets``)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from continuum_mj.backends.mujoco_model import build_model_spec, rung_config
from continuum_mj.spec import RobotSpec

DEFAULT_MJCF = "continuum_planar_3x10.xml"
SPATIAL_MJCF = "continuum_spatial_3x10.xml"  # the spatial robot's, `RobotSpec(spatial=True)`


def assets_dir() -> Path:
    """The installed assets folder, found through the package, never the working directory."""
    return Path(str(resources.files("continuum_mj.assets")))


def default_mjcf_path(spatial: bool = False) -> Path:
    return assets_dir() / (SPATIAL_MJCF if spatial else DEFAULT_MJCF)


def export_mjcf(rung: str = "default", links_per_section: int = 10, robot: RobotSpec | None = None) -> str:
    """MJCF text of the model; the defaults give the shipped file."""
    config = rung_config(rung, links_per_section=links_per_section)
    return build_model_spec(robot or RobotSpec(), config).to_xml()
