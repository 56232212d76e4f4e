"""The check of every output path of a command before any work (:func:`check_output_paths`):
writable, with the file ending its writer needs, distinct from each other and from every file
the command reads."""

from __future__ import annotations

import os
from collections.abc import Collection

from morphomove.errors import ScenarioError
from morphomove.io import FIGURE_SUFFIXES, is_direct_target, output_path_problem

OUTPUT_SUFFIXES: dict[str, Collection[str]] = {
    "--plot": FIGURE_SUFFIXES,
    "--schedule-plot": FIGURE_SUFFIXES,
    "--video": (".mp4",),
    "--urdf": (".urdf",),
    "--mjcf": (".xml",),
}
"""File endings an output option needs (the writer picks its format from it); an option not
listed here (``--json``) takes any name."""

IN_PLACE_OPTIONS = ("--video",)
"""Outputs that must go to a regular file: ffmpeg finishes an mp4 by seeking back into it, and
the finished file is renamed onto the target, which would replace a device node."""


def check_output_paths(
    options: dict[str, str | None], inputs: dict[str, str | None] | None = None
) -> None:
    """Check every output path before any work, so no command stops half-way through its outputs
    and none replaces one of its inputs.

    Parameters
    ----------
    options : dict
        ``{"--json": path or None, "--plot": ...}``; ``None`` (option not given) is skipped.
    inputs : dict, optional
        The files the command reads, ``{"SCENARIO": path or None, ...}`` (a name that is no
        existing file, such as a built-in scenario's, is skipped): an output naming the same
        file (resolved: a link or another spelling of it) is refused, naming both.

    Raises
    ------
    ScenarioError
        (exit 2) naming the option, for every problem of
        :func:`morphomove.io.output_path_problem` (a missing file ending of
        :data:`OUTPUT_SUFFIXES`, a name leaving no room for the temporary file, a link loop, a
        directory, a missing or read-only folder), for a name with no file-system form (a lone
        surrogate such as ``"\\ud800"``), and when two options name the same file.
        Existing non-regular targets (``/dev/stdout``, a FIFO) are fine and need no file ending
        (a figure is then PNG): :func:`morphomove.io.write_atomic` writes into them directly;
        except for :data:`IN_PLACE_OPTIONS`.
    """
    seen: dict[str, str] = {}
    for option, path in options.items():
        if path is None:
            continue
        try:
            os.fsencode(path)
        except UnicodeEncodeError:  # a lone surrogate such as "\ud800": no OS argument has one
            raise ScenarioError(
                f"cannot write {path!r}: the name has a character no file name can hold", option
            ) from None
        direct = bool(path) and is_direct_target(path)
        if direct and option in IN_PLACE_OPTIONS:
            raise ScenarioError(f"cannot write {path!r}: it must be a regular file", option)
        problem = output_path_problem(path, None if direct else OUTPUT_SUFFIXES.get(option))
        if problem is not None:
            raise ScenarioError(f"cannot write {path!r}: {problem}", option)
        real = os.path.realpath(path)
        special = os.path.exists(real) and not os.path.isfile(real)  # /dev/null twice is fine
        if real in seen and not special:
            raise ScenarioError(
                f"{path!r} is also the {seen[real]} output; give each output its own file", option
            )
        seen[real] = option
        _check_not_an_input(path, option, inputs or {})


def _check_not_an_input(path: str, option: str, inputs: dict[str, str | None]) -> None:
    """Refuse output ``path`` of ``option`` when it is the same file as one of ``inputs``."""
    for name, source in inputs.items():
        if not source or not os.path.isfile(source):
            continue
        same = os.path.realpath(path) == os.path.realpath(source)
        if not same and os.path.exists(path):
            try:
                same = os.path.samefile(path, source)
            except OSError:
                same = False
        if same:
            raise ScenarioError(
                f"{path!r} is the {name} input; writing it would replace what it reads", option
            )
