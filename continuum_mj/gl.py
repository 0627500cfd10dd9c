"""Choose an off-screen OpenGL backend before MuJoCo is imported.

MuJoCo reads ``MUJOCO_GL`` once, when it is first imported, and an unusable
choice (say ``osmesa`` without libOSMesa) makes ``import mujoco`` itself fail
deep inside PyOpenGL.  So the package calls `configure_headless_gl` before
anything imports mujoco:

* the user's ``MUJOCO_GL`` is kept when its library is there;
* without a display the default is ``egl`` (Mesa works with no display and no
  GPU), then ``osmesa``;
* when the chosen library is missing, or ``MUJOCO_GL`` names no backend MuJoCo knows
  (``glfw``, ``egl``, ``osmesa``, ``disable``), rendering is switched off
  (``MUJOCO_GL=disable``) so that everything else still works, and rendering
  fails with `RenderingUnavailable` and one message naming the system packages
  to install.
"""

from __future__ import annotations

import ctypes.util
import os

INSTALL_HINT = (
    "no off-screen OpenGL is available for rendering (MUJOCO_GL={gl}). Install Mesa's EGL, e.g. on "
    "Debian/Ubuntu `apt-get install libegl1 libgl1 libgles2` (or `libosmesa6` and set MUJOCO_GL=osmesa), "
    "then try again. Underlying problem: {error}"
)
_LIBRARIES = {"egl": "EGL", "osmesa": "OSMesa"}
_KNOWN = ("glfw", "egl", "osmesa", "disable")

# Why rendering is unavailable, or None.
GL_PROBLEM: str | None = None
REQUESTED_GL: str | None = None


class RenderingUnavailable(RuntimeError):
    """No usable off-screen OpenGL backend."""


def _has_library(backend: str) -> bool:
    return ctypes.util.find_library(_LIBRARIES[backend]) is not None


def configure_headless_gl() -> str:
    """Settle MUJOCO_GL (and PYOPENGL_PLATFORM to match); returns the choice."""
    global GL_PROBLEM, REQUESTED_GL
    if REQUESTED_GL is not None:
        return os.environ.get("MUJOCO_GL", "")
    chosen = os.environ.get("MUJOCO_GL", "").lower().strip()
    REQUESTED_GL = chosen or "(unset)"
    headless = not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    if not chosen and headless:
        chosen = next((b for b in ("egl", "osmesa") if _has_library(b)), "")
        if not chosen:
            GL_PROBLEM = "neither libEGL nor libOSMesa was found"
            chosen = "disable"
    elif chosen in _LIBRARIES and not _has_library(chosen):
        GL_PROBLEM = f"MUJOCO_GL={chosen} but lib{_LIBRARIES[chosen]} was not found"
        chosen = "disable"
    elif chosen and chosen not in _KNOWN:
        GL_PROBLEM = f"MUJOCO_GL={chosen} is not one of {', '.join(_KNOWN)}"
        chosen = "disable"
    if chosen:
        os.environ["MUJOCO_GL"] = chosen
    if chosen in _LIBRARIES:
        os.environ.setdefault("PYOPENGL_PLATFORM", chosen)
    return chosen


def require_rendering() -> None:
    """Raise `RenderingUnavailable` with the install hint when no GL backend is usable."""
    if GL_PROBLEM is not None:
        raise RenderingUnavailable(INSTALL_HINT.format(gl=REQUESTED_GL, error=GL_PROBLEM))
