"""Choose an off-screen OpenGL backend before MuJoCo's renderer is imported.

Headless by default: ``MUJOCO_GL`` is set to ``egl`` (Mesa works without a
display or a GPU) unless the user set it already, and PyOpenGL is pointed at
the same platform.  `INSTALL_HINT` is the one clear message, naming the system packages to
install, that a missing GL library becomes.
"""

from __future__ import annotations

import os

INSTALL_HINT = (
    "no off-screen OpenGL is available for rendering (MUJOCO_GL={gl}). Install Mesa's EGL, e.g. on "
    "Debian/Ubuntu `apt-get install libegl1 libgl1 libgles2` (or `libosmesa6` and set MUJOCO_GL=osmesa), "
    "then try again. Underlying error: {error}"
)


class RenderingUnavailable(RuntimeError):
    """No usable off-screen OpenGL backend."""


def configure_headless_gl() -> str:
    """Set MUJOCO_GL and PYOPENGL_PLATFORM to match, unless the user chose; returns the choice.

    Without a display the default is ``egl``; with one, MuJoCo's own default (GLFW).
    MuJoCo reads MUJOCO_GL when it is first imported, so the package calls this
    before anything imports mujoco.
    """
    if "MUJOCO_GL" not in os.environ and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        os.environ["MUJOCO_GL"] = "egl"
    gl = os.environ.get("MUJOCO_GL", "glfw")
    if gl in ("egl", "osmesa"):
        os.environ.setdefault("PYOPENGL_PLATFORM", gl)
    return gl
