"""The gait models sit below control: gait never imports control, sim, mission or viz."""

import ast
from pathlib import Path

import morphomove.gait

FORBIDDEN = (
    "morphomove.control",
    "morphomove.sim",
    "morphomove.mission",
    "morphomove.viz",
    "morphomove.cli",
)


def test_gait_imports_no_higher_layer():
    root = Path(morphomove.gait.__file__).parent
    bad = []
    for p in sorted(root.rglob("*.py")):
        for node in ast.walk(ast.parse(p.read_text())):
            names = (
                [node.module or ""]
                if isinstance(node, ast.ImportFrom)
                else [a.name for a in node.names]
                if isinstance(node, ast.Import)
                else []
            )
            bad += [(p.name, m) for m in names if m.startswith(FORBIDDEN)]
    assert bad == []
