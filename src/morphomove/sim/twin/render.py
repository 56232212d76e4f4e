"""Offscreen video of the twin: MuJoCo's ``Renderer`` on a headless OpenGL backend -> mp4.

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

Encoding: mp4 (H.264) through the ffmpeg binary shipped by the ``imageio-ffmpeg`` wheel (the
``video`` extra: ``pip install -e '.[video]'``). Frames stream to a temporary file in the
target folder, which replaces the target only when the video is complete (written whole or not
at all, like every output file).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys
import tempfile
from pathlib import Path
from typing import Any

from morphomove.errors import SimulatorUnavailableError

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
    """
    global _gl_problem
    if "mujoco" not in sys.modules and _gl_problem is None:
        backend = os.environ.get("MUJOCO_GL", "").strip().lower()
        problem = gl_backend_problem(backend)
        if problem is not None:
            os.environ["MUJOCO_GL"] = "disabled"
            _gl_problem = problem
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


def _encoder() -> Any:
    try:
        import imageio_ffmpeg
    except ImportError:
        raise SimulatorUnavailableError(
            "--video needs an mp4 encoder: install the 'video' extra "
            "(.venv/bin/pip install -e '.[video]', which brings imageio-ffmpeg and its ffmpeg)"
        ) from None
    return imageio_ffmpeg


class VideoRecorder:
    """Frame hook for :meth:`TwinPlant.set_frame_hook`: renders every ``speed / fps`` simulated
    seconds and streams the frames into ``path`` (mp4).

    Parameters
    ----------
    model : the plant's ``MjModel``
    path : output ``.mp4``
    fps : frames per second of the video
    speed : simulated seconds per video second (8: the video plays 8x faster than real time;
        software rendering takes about 0.1 s a frame, so the default 80 s mission, 251 frames,
        rendered in 27 s here)
    width, height : frame size [px]
    camera : camera name in the model (``"chase"`` follows the robot)
    """

    def __init__(
        self,
        model: Any,
        path: str | os.PathLike[str],
        *,
        fps: int = 25,
        speed: float = 8.0,
        width: int = 640,
        height: int = 360,
        camera: str = "chase",
    ) -> None:
        backend = prepare_gl()
        if _gl_problem is not None:
            raise SimulatorUnavailableError(
                f"--video: no OpenGL backend for MuJoCo's offscreen renderer: {_gl_problem}. "
                "Install one, e.g. Debian 'libegl1 libegl-mesa0' (MUJOCO_GL=egl) or "
                "'libosmesa6' (MUJOCO_GL=osmesa)"
            )
        ffmpeg = _encoder()
        import mujoco

        try:
            self.renderer = mujoco.Renderer(model, height, width)
        except Exception as exc:  # any GL failure means: no usable backend here
            raise SimulatorUnavailableError(
                f"--video: MuJoCo's offscreen renderer could not start (MUJOCO_GL={backend}): "
                f"{exc}. Install an OpenGL backend, e.g. Debian 'libegl1 libegl-mesa0' "
                "(MUJOCO_GL=egl) or 'libosmesa6' (MUJOCO_GL=osmesa)"
            ) from None
        self.target = Path(path)
        self.target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(
            prefix=f".{self.target.stem}.", suffix=".mp4", dir=self.target.parent
        )
        os.close(fd)
        self.tmp = Path(tmp)
        self.camera = camera
        self.period_s = speed / fps
        self.next_t_s = 0.0
        self.frames = 0
        self._writer = ffmpeg.write_frames(
            str(self.tmp),
            (width, height),
            fps=fps,
            quality=6,
            macro_block_size=8,
            ffmpeg_log_level="error",
        )
        self._writer.send(None)  # start the generator

    def __call__(self, model: Any, data: Any) -> None:
        """Render a frame if the simulated time reached the next frame's time."""
        if data.time + 1e-9 < self.next_t_s:
            return
        self.renderer.update_scene(data, camera=self.camera)
        self._writer.send(self.renderer.render())
        self.frames += 1
        self.next_t_s = data.time + self.period_s

    def close(self, target: str | os.PathLike[str] | None = None) -> Path:
        """Finish the file and rename it onto ``target`` (default: the recorder's path; a
        rename, so in the same file system); return the path written."""
        self._writer.close()
        self.renderer.close()
        if self.frames == 0:
            self.tmp.unlink(missing_ok=True)
            raise SimulatorUnavailableError("--video: no frame was rendered")
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(self.tmp, 0o666 & ~umask)  # mkstemp made it private; give it the usual mode
        dest = self.target if target is None else Path(target)
        os.replace(self.tmp, dest)
        return dest

    def abort(self) -> None:
        """Drop the partial file (the target is left untouched)."""
        try:
            self._writer.close()
        finally:
            self.renderer.close()
            self.tmp.unlink(missing_ok=True)
