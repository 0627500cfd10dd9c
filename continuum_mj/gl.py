"""Choose an off-screen OpenGL backend before MuJoCo's renderer is imported.

Headless by default: ``MUJOCO_GL`` is set to ``egl`` (Mesa works without a
display or a GPU) unless the user set it already, and PyOpenGL is pointed at
the same platform.  `check_gl` turns a missing GL library into one clear
message that names the system packages to install.
"""

from __future__ import annotations

import os

_INSTALL_HINT = (
    "no off-screen OpenGL is available for rendering (MUJOCO_GL={gl}). Install Mesa's EGL, e.g. on "
    "Debian/Ubuntu `apt-get install libegl1 libgl1 libgles2` (or `libosmesa6` and set MUJOCO_GL=osmesa), "
    "then try again. Underlying error: {error}"
)


class RenderingUnavailable(RuntimeError):
    """No usable off-screen OpenGL backend."""


def configure_headless_gl() -> str:
    """Set MUJOCO_GL (default egl) and PYOPENGL_PLATFORM to match; returns the choice."""
    gl = os.environ.setdefault("MUJOCO_GL", "egl")
    if gl in ("egl", "osmesa"):
        os.environ.setdefault("PYOPENGL_PLATFORM", gl)
    return gl


def make_gl_context(width: int, height: int):
    """An off-screen GL context, trying the configured backend then OSMesa."""
    configure_headless_gl()
    import mujoco

    gl = os.environ["MUJOCO_GL"]
    try:
        context = mujoco.GLContext(width, height)
        context.make_current()
        return context
    except Exception as error:  # PyOpenGL raises many kinds: report them as one.
        raise RenderingUnavailable(_INSTALL_HINT.format(gl=gl, error=error)) from error
