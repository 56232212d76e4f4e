"""Reading any YAML file the package takes (a sweep file, and whatever comes later) with the
scenario loader's bounds.

:func:`read_yaml_file` refuses, each as a :class:`~morphomove.errors.ScenarioError` naming the
file's argument (exit 2) and before the Python objects are built: a file larger than its
``max_bytes`` (checked from the file system, then on the bytes read, so a growing file or a
device cannot slip past), text that is not UTF-8, and whatever
:func:`morphomove.world.safe_yaml.read_yaml` refuses: invalid YAML, a key given twice in one
mapping, nesting deeper than :data:`~morphomove.world.safe_yaml.MAX_DEPTH` levels, a structure
that contains itself, and aliases adding more than ``max_nodes`` nodes (a "billion laughs").
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from morphomove.errors import ScenarioError
from morphomove.world.safe_yaml import read_yaml

MAX_FILE_BYTES = 1_000_000
"""Largest file :func:`read_yaml_file` reads by default [bytes]: a sweep file is a few hundred
bytes; a longer one is a mistake (a data file given in its place)."""

MAX_FILE_ALIAS_NODES = 10_000
"""Most nodes a file's aliases may add by default: far more than any sweep file needs, few
enough that every value is cheap to check once per cell."""


def read_yaml_file(
    path: str | Path,
    what: str,
    key: str,
    max_bytes: int = MAX_FILE_BYTES,
    max_nodes: int = MAX_FILE_ALIAS_NODES,
) -> Any:
    """The Python value of the YAML file ``path`` (module docstring).

    Parameters
    ----------
    path : the file
    what : what the file is, for the messages (``"sweep file"``)
    key : the argument that named it, for the messages (``"SPEC"``)
    max_bytes : largest size accepted [bytes]
    max_nodes : most nodes its aliases may add

    Raises
    ------
    ScenarioError
        (exit 2) On ``key``, for a missing, unreadable, too large or non-UTF-8 file and for
        anything :func:`~morphomove.world.safe_yaml.read_yaml` refuses.
    """
    name = str(path)
    try:
        with open(path, "rb") as handle:
            data = handle.read(max_bytes + 1)
    except OSError as exc:
        raise ScenarioError(f"cannot read {what} {name!r}: {exc.strerror or exc}", key) from None
    except ValueError as exc:  # an embedded NUL in the name
        raise ScenarioError(f"cannot read {what} {name!r}: {exc}", key) from None
    if len(data) > max_bytes:
        raise ScenarioError(f"{what} {name!r} is larger than {max_bytes:,} bytes", key)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise ScenarioError(f"{what} {name!r} is not UTF-8 text", key) from None
    try:
        value, _ = read_yaml(text, name, max_nodes=max_nodes)
    except ScenarioError as exc:
        if exc.key is not None:  # names the key in the file
            raise
        raise ScenarioError(str(exc), key) from None
    return value
