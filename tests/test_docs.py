"""The documentation site: it builds strictly (broken links, missing anchors and API objects
fail), every page in the nav exists, and the generated results tables match the code."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parents[1]
MKDOCS_YML = ROOT / "mkdocs.yml"
DOCS = ROOT / "docs"


def _nav_pages(node: Any) -> list[str]:
    if isinstance(node, str):
        return [node]
    if isinstance(node, list):
        return [page for item in node for page in _nav_pages(item)]
    if isinstance(node, dict):
        return [page for value in node.values() for page in _nav_pages(value)]
    raise TypeError(f"unexpected nav entry {node!r}")


class _MkdocsLoader(yaml.SafeLoader):
    """The safe loader, taking mkdocs.yml's ``!!python/name:`` tags (the mermaid fence's
    formatter) for plain text."""


_MkdocsLoader.add_multi_constructor(
    "tag:yaml.org,2002:python/name:", lambda loader, suffix, node: suffix
)


def test_every_nav_page_exists_and_every_page_is_in_the_nav():
    nav = _nav_pages(yaml.load(MKDOCS_YML.read_text(), Loader=_MkdocsLoader)["nav"])
    assert len(nav) == len(set(nav))
    missing = [page for page in nav if not (DOCS / page).is_file()]
    assert not missing
    on_disk = {str(p.relative_to(DOCS)) for p in DOCS.rglob("*.md")}
    assert on_disk == set(nav)


def test_mkdocs_build_strict(tmp_path):
    proc = subprocess.run(
        [
            *(sys.executable, "-m", "mkdocs", "build", "--strict"),
            *("-f", str(MKDOCS_YML), "-d", str(tmp_path / "site")),
        ],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr[-4000:]
    warnings = re.findall(r"^WARNING\b.*$", proc.stderr, re.M)  # strict: a warning is a failure
    assert not warnings, warnings
    for page in ("index.html", "reference/runner/index.html", "results/missions/index.html"):
        assert (tmp_path / "site" / page).is_file()
    # the API reference rendered the docstrings, not an empty page
    assert "run_mission" in (tmp_path / "site" / "reference/runner/index.html").read_text()


def test_fill_rewrites_only_the_named_regions(load_tool):
    fill = load_tool("make_results").fill
    text = (
        "prose before\n<!-- generated: a -->\nold a\n<!-- end generated -->\nprose between\n"
        "<!-- generated: b -->\nold b\n<!-- end generated -->\nprose after\n"
    )
    new, found = fill(text, {"a": "| new | a |"})
    assert found == {"a"}
    assert new == text.replace("old a\n", "\n| new | a |\n\n")
    assert fill(new, {"a": "| new | a |"}) == (new, {"a"})  # idempotent


def test_generated_kinematic_results_are_current():
    # kinematic runs only (about 5 s); the twin's tables need `--twin` and are not checked here
    proc = subprocess.run(
        [sys.executable, str(ROOT / "tools" / "make_results.py"), "--check"],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr[-4000:]
