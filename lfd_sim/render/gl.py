"""Which OpenGL platform renders offscreen, chosen before MuJoCo is imported.

MuJoCo reads ``MUJOCO_GL`` once, when ``mujoco`` is first imported, and PyOpenGL fixes
its platform at its own first import: a process cannot try EGL and then fall back to
OSMesa. So the platform is chosen first, by probing each candidate in a short-lived
subprocess, and written to ``MUJOCO_GL`` for this process. This module imports nothing
of MuJoCo itself.
"""

from __future__ import annotations

import os
import subprocess
import sys

from lfd_sim.errors import RenderError

#: Offscreen platforms, in the order they are tried: EGL (Mesa's llvmpipe on a machine
#: without a GPU), then OSMesa. ``glfw`` needs a display (or Xvfb).
OFFSCREEN_PLATFORMS = ("egl", "osmesa")
#: What a machine without either needs (Debian/Ubuntu package names).
INSTALL_HINT = (
    "install an offscreen OpenGL platform: EGL (apt-get install libegl1 libgl1) or "
    "OSMesa (apt-get install libosmesa6, then MUJOCO_GL=osmesa)"
)
#: The platform chosen in this process, once probed.
_selected: str | None = None
_PROBE = "import mujoco; c = mujoco.GLContext(16, 16); c.make_current(); c.free()"


def _works(platform: str) -> bool:
    env = {**os.environ, "MUJOCO_GL": platform, "PYOPENGL_PLATFORM": platform}
    try:
        done = subprocess.run(
            [sys.executable, "-c", _PROBE], env=env, capture_output=True, timeout=60
        )
    except (OSError, subprocess.TimeoutExpired):
        return False
    return done.returncode == 0


def select_gl_platform() -> str:
    """The platform this process renders with; sets ``MUJOCO_GL`` if it was unset.

    A ``MUJOCO_GL`` set by the user is kept (and probed, so that a platform that cannot
    work fails now, before any work). Otherwise the first platform of
    :data:`OFFSCREEN_PLATFORMS` that creates a context wins (about 0.5 s per probe).

    Raises:
        RenderError: no platform works, or MuJoCo was imported before a platform was
            chosen (it then uses glfw, which needs a display).
    """
    global _selected
    if _selected is not None:  # probed once per process
        return _selected
    chosen = os.environ.get("MUJOCO_GL", "").strip().lower()
    if chosen:
        if "mujoco" not in sys.modules and not _works(chosen):
            raise RenderError(
                f"MUJOCO_GL={chosen} cannot make an OpenGL context here; {INSTALL_HINT}"
            )
        _selected = chosen
        return chosen
    if "mujoco" in sys.modules:
        raise RenderError(
            "MuJoCo was imported before an offscreen OpenGL platform was chosen; set "
            "MUJOCO_GL=egl (or osmesa) in the environment before starting Python"
        )
    for platform in OFFSCREEN_PLATFORMS:
        if _works(platform):
            os.environ["MUJOCO_GL"] = platform
            _selected = platform
            return platform
    raise RenderError(f"no offscreen OpenGL platform works here (egl, osmesa); {INSTALL_HINT}")
