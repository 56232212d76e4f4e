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
``0o600`` of :func:`tempfile.mkstemp`; a replaced regular file keeps its permission bits. The
target's folder must exist: nothing creates folders.

A command writing several files groups them in :class:`Outputs`: each is rendered into its
temporary file, and all are renamed only once every one is complete, so a failure (or an
interrupt) in the last output replaces none of the earlier ones. SIGINT and SIGTERM are held
while temporary files are created and renamed (:func:`hold_signals`), so an interrupt never
leaves a temporary file behind nor stops a commit half-way.
"""

from __future__ import annotations

import contextvars
import errno
import json
import os
import signal
import stat
import tempfile
import threading
from collections.abc import Callable, Collection, Iterator
from contextlib import contextmanager
from pathlib import Path
from types import TracebackType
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


def is_direct_target(path: str | os.PathLike[str]) -> bool:
    """True when ``path`` must be written into, not replaced: a descriptor alias, or an existing
    target (links followed) that is neither a regular file nor a directory (device, FIFO).
    Such a target takes no temporary file and needs no file ending."""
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
    directory; its folder exists (folders are not created), and is writable.
    """
    if not os.fspath(path):
        return "the path is empty"
    if suffixes is not None and Path(path).suffix.lower() not in suffixes:
        known = ", ".join(suffixes)
        if os.path.isdir(path):
            return f"it is a folder; name a file in it ending in one of {known}"
        if not Path(path).suffix:
            return f"it has no file ending; use one of {known}"
        return f"{Path(path).suffix} is not a known format; use one of {known}"
    try:
        os.stat(path)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            return "it is a symbolic link loop"
    if is_direct_target(path):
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
    return _folder_problem(target.parent)


def _folder_problem(folder: Path) -> str | None:
    """Why files cannot be created in ``folder`` (missing, not a directory, not writable)."""
    if not folder.is_dir():
        existing = folder
        while not existing.exists() and existing != existing.parent:
            existing = existing.parent
        if not existing.is_dir():
            return f"{str(existing)!r} is not a directory"
        return f"folder {str(folder)!r} does not exist (output folders are not created)"
    if not os.access(folder, os.W_OK | os.X_OK):  # the rename needs the folder, not the file
        return f"folder {str(folder)!r} is not writable"
    return None


HELD_SIGNALS = (signal.SIGINT, signal.SIGTERM)
"""The signals :func:`hold_signals` delays."""


@contextmanager
def hold_signals() -> Iterator[None]:
    """Delay SIGINT and SIGTERM until the block is done, then deliver the first one caught.

    Guards the few steps that must not be cut half-way: creating a temporary file and
    recording it for cleanup, renaming a set of them. Outside the main thread (where no
    handler can be set) and under a handler not set from Python, the block runs unguarded.
    """
    previous = {sig: signal.getsignal(sig) for sig in HELD_SIGNALS}
    if threading.current_thread() is not threading.main_thread() or None in previous.values():
        yield
        return
    caught: list[int] = []
    for sig in HELD_SIGNALS:
        signal.signal(sig, lambda number, _frame: caught.append(number))
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        if caught:
            signal.raise_signal(caught[0])  # the previous handler acts on it now


_active: contextvars.ContextVar[Outputs | None] = contextvars.ContextVar(
    "morphomove_outputs", default=None
)
"""The innermost :class:`Outputs` block being run, which :func:`write_atomic` joins."""


class Outputs:
    """Output files written together: all of them, whole, or none.

    Use as a context manager. Inside the block, :meth:`write` (and every :func:`write_atomic`
    / :func:`write_json`, e.g. by the figure writers) renders each file into a temporary file
    in its target's folder; leaving the block normally renames them all onto their targets,
    leaving it by an exception (an ``OutputError`` of a later file, ``KeyboardInterrupt``...)
    removes them all and leaves every target as it was. Devices and FIFOs are written into
    directly (:func:`is_direct_target`), as by :func:`write_atomic`.
    """

    def __init__(self) -> None:
        self._staged: list[tuple[Path, Path, int]] = []  # (temporary, target, mode)
        self._token: contextvars.Token[Outputs | None] | None = None

    def __enter__(self) -> Outputs:
        self._token = _active.set(self)
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if self._token is not None:
            _active.reset(self._token)
            self._token = None
        if exc_type is None:
            self.commit()
        else:
            self.discard()

    def write(self, path: str | os.PathLike[str], writer: Callable[[Path], None]) -> Path:
        """Call ``writer(tmp_path)`` now; ``tmp_path`` replaces ``path`` on :meth:`commit`.

        The temporary file keeps the target's suffix (writers that pick a format from the file
        name, as matplotlib's ``savefig``, behave as for the real path). Symbolic links are
        resolved (the link's target will be replaced). Returns the path that will be written.

        Raises
        ------
        OutputError
            When the operating system refuses the write, with the file and the reason; this
            file's temporary is removed at once, the others on leaving the block.
        """
        try:
            return self._write(path, writer)
        except OSError as exc:  # the disk, not the program: say which file and why
            raise OutputError(f"cannot write {os.fspath(path)!r}: {exc.strerror or exc}") from exc

    def _write(self, path: str | os.PathLike[str], writer: Callable[[Path], None]) -> Path:
        if is_direct_target(path):
            writer(Path(path))  # a device, FIFO or descriptor: a rename would replace the node
            return Path(path)
        target = Path(os.path.realpath(path))
        try:
            mode = stat.S_IMODE(os.stat(target).st_mode)
        except FileNotFoundError:
            mode = 0o666 & ~_umask()
        with hold_signals():  # no interrupt between creating the file and recording it
            fd, tmp_name = tempfile.mkstemp(
                prefix=f".{target.stem}.", suffix=target.suffix, dir=target.parent
            )
            os.close(fd)
            tmp = Path(tmp_name)
            self._staged.append((tmp, target, mode))
        try:
            writer(tmp)
            os.chmod(tmp, mode)
        except BaseException:
            with hold_signals():
                self._staged.remove((tmp, target, mode))
                tmp.unlink(missing_ok=True)
            raise
        return target

    def commit(self) -> list[Path]:
        """Rename every rendered file onto its target (signals held meanwhile); return them.

        Raises
        ------
        OutputError
            When a rename fails (the files renamed before it stay, the rest are removed).
        """
        done = []
        with hold_signals():
            try:
                for tmp, target, _mode in self._staged:
                    os.replace(tmp, target)
                    done.append(target)
            except OSError as exc:
                failed = self._staged[len(done)][1]
                self._staged = self._staged[len(done) :]
                self.discard()
                raise OutputError(f"cannot write {str(failed)!r}: {exc.strerror or exc}") from exc
            self._staged = []
        return done

    def discard(self) -> None:
        """Remove every rendered temporary file; no target is touched."""
        with hold_signals():
            for tmp, _target, _mode in self._staged:
                tmp.unlink(missing_ok=True)
            self._staged = []


def write_atomic(path: str | os.PathLike[str], writer: Callable[[Path], None]) -> Path:
    """Call ``writer(tmp_path)`` and move ``tmp_path`` onto ``path`` once it returned.

    Inside an :class:`Outputs` block the file joins it (renamed when the block ends well);
    otherwise it is a block of its own, renamed at once. See :meth:`Outputs.write` for the
    temporary file, links and devices. Returns the path (to be) written.

    Raises
    ------
    OutputError
        When the operating system refuses the write (no space left, a device error, a missing
        folder...), with the file and the reason; the temporary file is removed and an
        existing target kept.
    """
    active = _active.get()
    if active is not None:
        return active.write(path, writer)
    with Outputs() as outputs:
        return outputs.write(path, writer)


def write_json(path: str | os.PathLike[str], payload: Any) -> Path:
    """Write ``payload`` as indented JSON, atomically. NaN/inf are refused (invalid JSON)."""
    text = json.dumps(payload, indent=2, allow_nan=False) + "\n"

    def _write(tmp: Path) -> None:
        tmp.write_text(text, encoding="utf-8")

    return write_atomic(path, _write)
