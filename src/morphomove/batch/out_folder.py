"""A batch's output folder (``sweep --out DIR``): checked before any work and held by one run.

:func:`check_out_folder` refuses, before anything runs, an empty name, a name that is an
existing file, a folder whose parent does not exist and a folder this process cannot write
into (each a :class:`~morphomove.errors.ScenarioError` on ``--out``, exit 2).
:class:`FolderLock` then holds the folder for one run: an exclusive advisory lock
(:func:`fcntl.flock`) on its :data:`LOCK_FILE`, which names the holder (process id, host,
start time). A second run into the same folder is refused at once, naming that holder; the
lock goes with the process, so a killed run leaves nothing to clean up (the file stays, empty
of meaning, and the next run takes it).
"""

from __future__ import annotations

import os
import socket
import tempfile
import time
from pathlib import Path
from types import TracebackType

from morphomove.errors import ScenarioError

try:
    import fcntl
except ImportError:  # pragma: no cover - Windows: no advisory locks, the folder is not held
    fcntl = None  # type: ignore[assignment]

LOCK_FILE = ".morphomove.lock"
"""The file in the output folder that a run holds locked (it names the holder)."""


def check_out_folder(path: str | Path, option: str = "--out") -> Path:
    """``path`` as a :class:`~pathlib.Path` once it can take a batch's outputs (module
    docstring); the folder itself is not created.

    Raises
    ------
    ScenarioError
        (exit 2) On ``option``: an empty name, an existing file, a missing parent folder, a
        folder that cannot be written into, or a folder another run holds.
    """
    text = os.fspath(path)
    if not text.strip():
        raise ScenarioError("give a folder name (an empty one would be this folder)", option)
    if "\0" in text:
        raise ScenarioError(f"{text!r} is not a file name (it holds a NUL)", option)
    try:
        os.fsencode(text)
    except UnicodeEncodeError:  # a lone surrogate such as "\ud800"
        raise ScenarioError(
            f"{text!r}: the name has a character no file name can hold", option
        ) from None
    folder = Path(text)
    if folder.exists() and not folder.is_dir():
        raise ScenarioError(f"{text!r} exists and is not a folder", option)
    parent = folder.resolve().parent
    if not parent.is_dir():
        raise ScenarioError(f"folder {str(parent)!r} does not exist", option)
    probe_in = folder if folder.is_dir() else parent
    try:
        handle, name = tempfile.mkstemp(prefix=".probe-", dir=probe_in)
    except OSError as exc:
        raise ScenarioError(
            f"cannot write into {str(probe_in)!r}: {exc.strerror or exc}", option
        ) from None
    os.close(handle)
    os.unlink(name)
    holder = _holder_if_locked(folder / LOCK_FILE)
    if holder is not None:
        raise ScenarioError(_busy(text, holder), option)
    return folder


def _busy(folder: str, holder: str) -> str:
    return (
        f"{folder!r} is in use by another run ({holder or 'holder unknown'}); wait for it to "
        "end or give another folder"
    )


def _holder_if_locked(lock: Path) -> str | None:
    """The holder's text when another process holds ``lock``, else None."""
    if fcntl is None or not lock.is_file():
        return None
    try:
        fd = os.open(lock, os.O_RDONLY)
    except OSError:
        return None
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except OSError:
        return _read_holder(fd)
    finally:
        os.close(fd)  # also releases the probe's shared lock
    return None


def _read_holder(fd: int) -> str:
    try:
        return os.pread(fd, 300, 0).decode("utf-8", "replace").strip()
    except OSError:
        return ""


class FolderLock:
    """Context manager: ``folder`` (created when missing, :func:`check_out_folder` first)
    held exclusively for the block.

    Raises
    ------
    ScenarioError
        (exit 2) On ``option``, as :func:`check_out_folder`, or when another run holds it.
    """

    def __init__(self, folder: str | Path, option: str = "--out") -> None:
        self.folder = check_out_folder(folder, option)
        self.option = option
        self._fd: int | None = None

    def __enter__(self) -> Path:
        try:
            self.folder.mkdir(exist_ok=True)
            fd = os.open(self.folder / LOCK_FILE, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
        except OSError as exc:
            raise ScenarioError(
                f"cannot write into {str(self.folder)!r}: {exc.strerror or exc}", self.option
            ) from None
        if fcntl is not None:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                holder = _read_holder(fd)
                os.close(fd)
                raise ScenarioError(_busy(str(self.folder), holder), self.option) from None
        stamp = time.strftime("%Y-%m-%dT%H:%M:%S%z")
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"pid {os.getpid()} on {socket.gethostname()}, since {stamp}\n".encode(), 0)
        self._fd = fd
        return self.folder

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if self._fd is not None:
            os.close(self._fd)  # releases the lock
            self._fd = None
