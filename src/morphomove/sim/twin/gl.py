"""The headless OpenGL backend MuJoCo's offscreen renderer runs on (``MUJOCO_GL``).

Backends: MuJoCo picks its OpenGL context from ``MUJOCO_GL`` **when mujoco is first imported**.
On a headless machine use ``egl`` (Mesa's EGL, Debian package ``libegl1`` + ``libegl-mesa0``,
software-rendered by llvmpipe when there is no GPU) or ``osmesa`` (Debian package
``libosmesa6``). :func:`prepare_gl` sets ``MUJOCO_GL=egl`` when nothing is set; the CLI calls
it before anything imports mujoco. Without a working backend :class:`VideoRecorder` raises
:class:`~morphomove.errors.SimulatorUnavailableError` with what to install, and the mission
itself is unaffected.

MuJoCo 3.2+ loads the ``MUJOCO_GL`` backend **inside** ``import mujoco``, and a backend whose
system library is missing (``osmesa`` without libOSMesa, ``egl`` without libEGL) makes that
import itself fail (PyOpenGL raises ``AttributeError``, not ``ImportError``), which would take
the whole twin down with the video. :func:`guard_gl` (called by :func:`prepare_gl` and on
importing :mod:`morphomove.sim.twin`) therefore checks the backend's libraries first
(:data:`GL_LIBRARIES`, the names PyOpenGL loads) and, if one is missing, switches rendering
off (``MUJOCO_GL=disabled``) and keeps the reason for the video's error message.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys

GL_BACKENDS = ("egl", "osmesa")
"""Headless backends that work without a display."""


GL_LIBRARIES: dict[str, tuple[tuple[str, ...], ...]] = {
    "egl": (("EGL",), ("OpenGL", "GL")),
    "osmesa": (("OSMesa",),),
}
"""Shared libraries each headless backend needs: one name of every group must load (as
PyOpenGL's ``egl`` / ``osmesa`` platforms load them)."""

GL_PACKAGES = {"egl": "libegl1 libegl-mesa0", "osmesa": "libosmesa6"}
"""Debian packages that provide them."""

_gl_problem: str | None = None
"""Why rendering was switched off by :func:`guard_gl` (``None``: it was not)."""


def _loads(name: str) -> bool:
    path = ctypes.util.find_library(name)
    if path is None:
        return False
    try:
        ctypes.CDLL(path)
    except OSError:
        return False
    return True


def gl_backend_problem(backend: str) -> str | None:
    """What is missing for the headless ``backend`` (``"egl"``, ``"osmesa"``), or ``None``.

    Other values (``glfw``, ``glx``, ...) are not checked: MuJoCo reports their absence as an
    ``ImportError`` it handles itself.
    """
    for group in GL_LIBRARIES.get(backend, ()):
        if not any(_loads(name) for name in group):
            names = " or ".join(f"lib{n}" for n in group)
            return (
                f"MUJOCO_GL={backend} needs {names}, which is not installed "
                f"(Debian: {GL_PACKAGES[backend]})"
            )
    return None


def guard_gl() -> str | None:
    """Before mujoco's first import: switch rendering off if ``MUJOCO_GL``'s libraries are
    missing, so that ``import mujoco`` (and with it the twin) still works; return the reason.

    With no ``MUJOCO_GL`` and no display (``DISPLAY``, ``WAYLAND_DISPLAY``) it chooses ``egl``
    first, so that a recorder made after the twin was imported still finds a headless backend.
    """
    global _gl_problem
    if "mujoco" not in sys.modules and _gl_problem is None:
        backend = os.environ.get("MUJOCO_GL", "").strip().lower()
        if not backend and _no_display():  # MuJoCo's default (glfw) cannot render headless
            os.environ["MUJOCO_GL"] = backend = "egl"
        problem = gl_backend_problem(backend)
        if problem is not None:
            os.environ["MUJOCO_GL"] = "disabled"
            _gl_problem = problem
    return _gl_problem


def _no_display() -> bool:
    return not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def gl_problem() -> str | None:
    """Why :func:`guard_gl` switched rendering off, or ``None`` when it did not."""
    return _gl_problem


def prepare_gl() -> str:
    """Choose a headless OpenGL backend (``MUJOCO_GL``) if none is set; return the choice.

    Effective only before mujoco is imported for the first time in the process; a backend
    whose libraries are missing is switched off (:func:`guard_gl`).
    """
    current = os.environ.get("MUJOCO_GL", "").strip().lower()
    if not current:
        os.environ["MUJOCO_GL"] = current = "egl"
    guard_gl()
    return current
