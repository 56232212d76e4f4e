"""The version of every JSON document MorphoMove writes (``plan``, ``mission``, ``compare``,
``experiment NAME``, ``gait``, ``list``, a sweep's ``summary.json``): a top-level
``"schema_version"``, so that a script reading them can tell which keys to expect. The keys of
each version are listed in CHANGELOG.md.

Base layer: imports nothing from the project.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

SCHEMA_VERSION = 2
"""The version of the documents written now (1: the documents before they carried one)."""


def versioned(document: Mapping[str, Any]) -> dict[str, Any]:
    """``document`` with ``"schema_version"`` first (replacing one it had)."""
    return {
        "schema_version": SCHEMA_VERSION,
        **{k: v for k, v in document.items() if k != "schema_version"},
    }
