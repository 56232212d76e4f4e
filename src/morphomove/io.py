"""Output files written whole or not at all (the CLI contract).

Each writer renders into a temporary file in the destination folder and renames it over the
target only once the content is complete, so an error never leaves a half-written file and never
destroys an earlier good one.

Two kinds of target are not replaced by a rename:

* a **symbolic link** is followed: the file it points to is replaced, the link stays;
* an existing target that is **not a regular file** (``/dev/stdout``, ``/dev/null``, a FIFO, a
  character device) is written into directly, since renaming over it would destroy the device
  node. Such a stream cannot be "whole or not at all"; it receives what the writer wrote.

A new file gets the permissions ``open()`` would give it (``0o666`` minus the umask), not the
``0o600`` of :func:`tempfile.mkstemp`; a replaced regular file keeps its permission bits.
"""

from __future__ import annotations

import errno
import json
import os
import stat
import tempfile
from collections.abc import Callable, Collection
from pathlib import Path
from typing import Any

from morphomove.errors import OutputError

NAME_MAX_BYTES = 255
"""The longest file name most file systems take (ext4, XFS, APFS, NTFS)."""

TEMP_NAME_EXTRA_BYTES = 10
"""What :func:`write_atomic`'s temporary name adds to the target's: a leading dot and
``mkstemp``'s dot and 8 random characters (``.<stem>.<8 chars><suffix>``)."""

FIGURE_SUFFIXES = (".png", ".pdf", ".svg", ".jpg", ".jpeg")
"""File endings the figure writers accept (each names a matplotlib format)."""


def _umask() -> int:
    """The process umask (read by setting and restoring it; there is no getter)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_FD_ALIASES = ("/dev/stdin", "/dev/stdout", "/dev/stderr", "/dev/fd/", "/proc/")
"""Paths that name an open descriptor (``/dev/stdout -> /proc/self/fd/1``): resolving them gives
``pipe:[...]`` or the file the shell redirected to, neither of which may be renamed over."""


def _direct_target(path: str | os.PathLike[str]) -> bool:
    """True when ``path`` must be written into, not replaced: a descriptor alias, or an existing
    target (links followed) that is neither a regular file nor a directory (device, FIFO)."""
    text = os.path.abspath(os.fspath(path))
    if text.startswith(_FD_ALIASES) or text in {a.rstrip("/") for a in _FD_ALIASES}:
        return True
    try:
        mode = os.stat(text).st_mode
    except OSError:
        return False
    return not (stat.S_ISREG(mode) or stat.S_ISDIR(mode))


def output_path_problem(
    path: str | os.PathLike[str], suffixes: Collection[str] | None = None
) -> str | None:
    """Why ``path`` cannot be written by :func:`write_atomic`, or ``None`` when it can.

    Checks, without creating anything: the path is not empty; when ``suffixes`` is given, it
    ends with one of them (case-insensitive: the writer picks its format from it); it is no
    symbolic-link loop; its name leaves room for the temporary file's (at most
    ``NAME_MAX_BYTES - TEMP_NAME_EXTRA_BYTES`` bytes); the (symlink-resolved) target is not a
    directory; every existing component of its folder is a directory; and the nearest existing
    folder is writable (the missing ones would be created there).
    """
    if not os.fspath(path):
        return "the path is empty"
    if suffixes is not None and Path(path).suffix.lower() not in suffixes:
        shown = Path(path).suffix or "no file ending"
        return f"{shown!s} is not a known format; use one of {', '.join(suffixes)}"
    try:
        os.stat(path)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            return "it is a symbolic link loop"
    if _direct_target(path):
        return None if os.access(path, os.W_OK) else "it is not writable"
    target = Path(os.path.realpath(path))
    limit = NAME_MAX_BYTES - TEMP_NAME_EXTRA_BYTES
    if len(os.fsencode(target.name)) > limit:
        return (
            f"its name is {len(os.fsencode(target.name))} bytes long; at most {limit} bytes "
            "leave room for the temporary file it is written to first"
        )
    if target.is_dir():
        return "it is a directory"
    folder = target.parent
    while not folder.exists():
        if folder.is_symlink():  # a dangling link in the folder chain
            return f"{str(folder)!r} is a broken symbolic link"
        folder = folder.parent
    if not folder.is_dir():
        return f"{str(folder)!r} is not a directory"
    if not os.access(folder, os.W_OK | os.X_OK):  # the rename needs the folder, not the file
        return f"folder {str(folder)!r} is not writable"
    return None


def write_atomic(path: str | os.PathLike[str], writer: Callable[[Path], None]) -> Path:
    """Call ``writer(tmp_path)`` and move ``tmp_path`` onto ``path`` once it returned.

    The temporary file keeps the target's suffix, so writers that pick a format from the
    file name (matplotlib's ``savefig``) behave as for the real path. Symbolic links are
    resolved first (the link's target is replaced); an existing non-regular target (device,
    FIFO) is handed to ``writer`` directly. Returns the path actually written.

    Raises
    ------
    OutputError
        When the operating system refuses the write (no space left, a device error...), with
        the file and the reason; the temporary file is removed and an existing target kept.
    """
    try:
        return _write_atomic(path, writer)
    except OSError as exc:  # the disk, not the program: say which file and why
        raise OutputError(f"cannot write {os.fspath(path)!r}: {exc.strerror or exc}") from exc


def _write_atomic(path: str | os.PathLike[str], writer: Callable[[Path], None]) -> Path:
    if _direct_target(path):
        writer(Path(path))  # a device, FIFO or descriptor: a rename would replace the node itself
        return Path(path)
    target = Path(os.path.realpath(path))
    try:
        st: os.stat_result | None = os.stat(target)
    except FileNotFoundError:
        st = None
    target.parent.mkdir(parents=True, exist_ok=True)
    mode = stat.S_IMODE(st.st_mode) if st is not None else 0o666 & ~_umask()
    fd, tmp_name = tempfile.mkstemp(
        prefix=f".{target.stem}.", suffix=target.suffix, dir=target.parent
    )
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        writer(tmp)
        os.chmod(tmp, mode)
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return target


def write_json(path: str | os.PathLike[str], payload: Any) -> Path:
    """Write ``payload`` as indented JSON, atomically. NaN/inf are refused (invalid JSON)."""
    text = json.dumps(payload, indent=2, allow_nan=False) + "\n"

    def _write(tmp: Path) -> None:
        tmp.write_text(text, encoding="utf-8")

    return write_atomic(path, _write)
