"""Progress of long work on stderr: a bar with ETA on a terminal, plain lines otherwise.

:class:`ProgressReporter` counts steps (one per seed x controller of ``experiment paper-table``,
one per scenario of ``compare``, one per video frame) and shows them with rich's ``Progress``
(description, bar, ``done/total``, elapsed, remaining) **only when stderr is a terminal**. Text
lines that a command writes beside the bar (:meth:`ProgressReporter.say`) go above the bar on
a terminal and, the plain fallback, as ordinary lines to stderr otherwise: pipes, logs and
tests see exactly the lines they saw before there was a bar, and no control characters.

:func:`notice_first_compile` prints one line when the planning kernels (numba, ``cache=True``)
have no cache yet in this installation, so that the first run's pause of several seconds is
explained.

Base layer: imports nothing from the project's other layers.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from pathlib import Path
from types import TracebackType
from typing import IO, TYPE_CHECKING

if TYPE_CHECKING:  # rich is imported only to draw a bar (not for pipes and logs)
    from rich.console import Console
    from rich.progress import Progress, TaskID

Say = Callable[[str], None]
"""A line-of-text sink (``print`` to stderr, a reporter's :meth:`ProgressReporter.say`)."""


def say_stderr(text: str) -> None:
    """Print ``text`` as one line to stderr (flushed)."""
    print(text, file=sys.stderr, flush=True)


def _isatty(stream: IO[str]) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):  # a closed or file-less stream
        return False


class ProgressReporter:
    """Step counter with a rich progress bar on a terminal, quiet (plain lines) elsewhere.

    Use as a context manager (the bar is removed, and the terminal restored, on exit)::

        with ProgressReporter("compare", total=len(suite)) as bar:
            for scenario in suite:
                ...
                bar.say(line)  # above the bar, or a plain stderr line
                bar.advance()

    Parameters
    ----------
    description : str
        Shown left of the bar.
    total : int or None
        Number of steps (``None``: unknown, no ETA; :meth:`set_total` may give it later).
    console : rich ``Console`` or None
        Where to draw; default ``sys.stderr`` (at the time of the call), with a bar exactly
        when ``sys.stderr.isatty()`` (rich is imported only then). The bar is shown when
        ``console.is_terminal`` (a test passes ``Console(file=StringIO(),
        force_terminal=True)``).
    """

    def __init__(
        self, description: str, total: int | None = None, *, console: Console | None = None
    ) -> None:
        self.done = 0
        self._progress: Progress | None = None
        self._task: TaskID | None = None
        self._plain: IO[str] = sys.stderr if console is None else console.file
        # decided here, so FORCE_COLOR & co. cannot put a bar into a pipe
        self.shown = console.is_terminal if console is not None else _isatty(sys.stderr)
        if self.shown:
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )

            if console is None:
                console = Console(file=sys.stderr, force_terminal=True)
            self._progress = Progress(
                TextColumn("[progress.description]{task.description}"),
                BarColumn(),
                MofNCompleteColumn(),
                TimeElapsedColumn(),
                TextColumn("ETA"),
                TimeRemainingColumn(),
                console=console,
                transient=True,
            )
            self._task = self._progress.add_task(description, total=total)
            self._progress.start()

    def set_total(self, total: int | None) -> None:
        """Give (or change) the number of steps."""
        if self._progress is not None and self._task is not None:
            self._progress.update(self._task, total=total)

    def advance(self, steps: int = 1) -> None:
        """Count ``steps`` more steps done."""
        self.done += steps
        if self._progress is not None and self._task is not None:
            self._progress.advance(self._task, steps)

    def say(self, text: str) -> None:
        """One line of text: above the bar on a terminal, else a plain stderr line."""
        if self._progress is not None:
            self._progress.console.print(text, markup=False, highlight=False)
        else:
            print(text, file=self._plain, flush=True)

    def step(self, text: str) -> None:
        """One line of text for a step done (:meth:`say`, then :meth:`advance` by one)."""
        self.say(text)
        self.advance()

    def close(self) -> None:
        """Remove the bar (idempotent)."""
        if self._progress is not None:
            self._progress.stop()
            self._progress = None

    def __enter__(self) -> ProgressReporter:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


PLANNING_KERNEL_MODULES = ("astar_kernels", "modal", "modal_costs", "heap")
"""Modules of ``morphomove.planning`` whose ``@njit(cache=True)`` kernels numba compiles on the
first run (their cache files live in the ``__pycache__`` beside them)."""

FIRST_COMPILE_S = 10
"""About how long the first compilation of the planning kernels takes [s]: the order of
magnitude the progress message announces, not a measurement of this machine (an empty cache
compiles every kernel, a warm one only loads them)."""


def planning_kernels_cached(package_dir: Path | None = None) -> bool:
    """Whether numba's index files (``*.nbi``) exist for every planning kernel module, in its
    ``__pycache__`` or under ``NUMBA_CACHE_DIR``.

    ``package_dir``: the ``morphomove`` package folder (default: this module's folder), so the
    check needs no import of the planning layer (which would load numba).
    """
    root = package_dir if package_dir is not None else Path(__file__).resolve().parent
    for stem in PLANNING_KERNEL_MODULES:
        source = root / "planning" / f"{stem}.py"
        pattern = f"{stem}.*.nbi"
        local = source.parent / "__pycache__"
        custom = os.environ.get("NUMBA_CACHE_DIR")
        cached = local.is_dir() and any(local.glob(pattern))
        if not cached and custom and Path(custom).is_dir():
            cached = any(Path(custom).rglob(pattern))
        if not cached:
            return False
    return True


def notice_first_compile(say: Say = say_stderr, package_dir: Path | None = None) -> bool:
    """Say one line if the planning kernels are about to be compiled; return whether it did.

    Call it before the first plan of a command. The line is always said (terminal or not): it
    appears only when compiling happens, once per installation.
    """
    if planning_kernels_cached(package_dir):
        return False
    say(f"compiling the planning kernels (first run only, ~{FIRST_COMPILE_S} s)...")
    return True
