"""Control sits below the plants and the mission: it never imports sim, mission or viz."""

import ast
from pathlib import Path

import morphomove.control

FORBIDDEN = ("morphomove.sim", "morphomove.mission", "morphomove.viz", "morphomove.cli")


def _imports(path):
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module:
            yield node.module
        elif isinstance(node, ast.Import):
            yield from (a.name for a in node.names)


def test_control_imports_no_higher_layer():
    root = Path(morphomove.control.__file__).parent
    bad = [
        (p.relative_to(root).as_posix(), m)
        for p in sorted(root.rglob("*.py"))
        for m in _imports(p)
        if m.startswith(FORBIDDEN)
    ]
    assert bad == []
