"""The mp4 writer of the twin's video: frames streamed into H.264 through ffmpeg.

Encoding: mp4 (H.264) through the ffmpeg binary shipped by the ``imageio-ffmpeg`` wheel (the
``video`` extra: ``pip install -e '.[video]'``). Frames stream to a temporary file in the
target folder, which replaces the target only when the video is complete (written whole or not
at all, like every output file).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from morphomove.errors import MissingExtraError, SimulatorUnavailableError

ENCODER_PARAMS = ("-preset", "veryfast")
"""x264 options of the mp4: the ``veryfast`` preset at the same quality (``quality=6``, a
constant rate factor of 20), which spends less of the encoder's CPU time per frame than the
default ``medium`` for a slightly larger file; ffmpeg runs beside the renderer, on the same
cores."""


def encoder() -> Any:
    """The ``imageio_ffmpeg`` module (its ffmpeg binary encodes the mp4).

    Raises
    ------
    MissingExtraError
        When the ``video`` extra is not installed (exit 2, with the pip command)."""
    try:
        import imageio_ffmpeg
    except ImportError:
        raise MissingExtraError("--video (an mp4 encoder, imageio-ffmpeg)", "video") from None
    return imageio_ffmpeg


class Mp4Writer:
    """Frames streamed into a temporary mp4 beside ``path``, which replaces ``path`` only when
    the video is complete (:meth:`close`; :meth:`abort` drops it).

    Parameters
    ----------
    path : output ``.mp4`` (its folder is created)
    size : ``(width, height)`` of every frame [px]
    fps : frames per second
    ffmpeg : the encoder module (:func:`encoder`)
    """

    def __init__(
        self, path: str | os.PathLike[str], size: tuple[int, int], fps: int, ffmpeg: Any
    ) -> None:
        self.target = Path(path)
        self.target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(
            prefix=f".{self.target.stem}.", suffix=".mp4", dir=self.target.parent
        )
        os.close(fd)
        self.tmp = Path(tmp)
        self._writer = ffmpeg.write_frames(
            str(self.tmp),
            size,
            fps=fps,
            quality=6,
            macro_block_size=8,
            ffmpeg_log_level="error",
            output_params=list(ENCODER_PARAMS),
        )
        self._writer.send(None)  # start the generator

    def send(self, frame: NDArray[np.uint8]) -> None:
        """Encode one ``(height, width, 3)`` frame."""
        self._writer.send(np.ascontiguousarray(frame))

    def close(self, frames: int, target: str | os.PathLike[str] | None = None) -> Path:
        """Finish the file and rename it onto ``target`` (default: the writer's path; a
        rename, so in the same file system); return the path written.

        Raises
        ------
        SimulatorUnavailableError
            When ``frames`` is 0 (no frame was rendered; the partial file is dropped).
        """
        self._writer.close()
        if frames == 0:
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
            self.tmp.unlink(missing_ok=True)
