"""The package's layers (architecture guide, "Target design"): no module imports from a higher
layer, the import graph has no cycle, and project imports sit at module top.

Walks every module's syntax tree (``ast``); nothing is imported.

Allowed below module top, each for a stated reason:
* ``morphomove.viz`` from a result's ``plot`` method (a result plots itself, importing
  matplotlib only when asked, as python-control's ``TimeResponseData.plot``);
* ``morphomove.sim.twin`` from outside the twin (MuJoCo loads only when a twin is built);
* anything from ``morphomove.cli`` (the command line loads a sub-command's dependencies only
  when that sub-command runs, so ``morphomove scenarios`` does not load numba, CasADi or MuJoCo);
* the package facade ``morphomove/__init__.py`` (names resolved lazily on first access).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "morphomove"

LAYERS = [
    {
        "errors",
        "status",
        "io",
        "robot",
        "progress",
        "registry",
        "roles",
        "rotations",
        "vehicle",
        "versioning",
    },
    {"world"},
    {"planning"},
    {"gait"},
    {"control"},
    {"sim"},
    {"mission"},
    {"record"},
    {"batch"},
    {"ros2"},
    {"gym"},
    {"viz"},
    {"cli", "__main__"},
]


def _layer(top: str) -> int:
    for i, names in enumerate(LAYERS):
        if top in names:
            return i
    raise AssertionError(f"module morphomove.{top} is in no layer; add it to LAYERS")


def _modules() -> list[tuple[str, Path]]:
    out = []
    for path in sorted(SRC.rglob("*.py")):
        rel = path.relative_to(SRC).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out.append((".".join(["morphomove", *parts]), path))
    return out


def _project_imports(path: Path, module: str, typing: bool = False) -> list[tuple[str, bool, int]]:
    """``(imported module, at module top, line)`` for every ``morphomove`` import; with
    ``typing``, the imports of ``if TYPE_CHECKING:`` blocks too (as at module top)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    top_level = {id(n) for n in tree.body}
    for node in tree.body:  # `if TYPE_CHECKING:` blocks count as typing-only, not imports
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            for sub in ast.walk(node):
                top_level.add(id(sub))
            if not typing:
                node.body = []
    is_pkg = path.name == "__init__.py"
    out = []
    for node in ast.walk(tree):
        names: list[str] = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = module.split(".")
                base = base if is_pkg else base[:-1]
                base = base[: len(base) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            names = [mod]
        for name in names:
            if name == "morphomove" or name.startswith("morphomove."):
                out.append((name, id(node) in top_level, node.lineno))
    return out


MODULES = _modules()


def _top(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


@pytest.mark.parametrize(("module", "path"), MODULES, ids=[m for m, _ in MODULES])
def test_imports_respect_the_layers(module: str, path: Path) -> None:
    if module == "morphomove":
        return  # the facade
    here = _layer(_top(module))
    for name, at_top, line in _project_imports(path, module):
        if name == "morphomove":
            continue
        there = _layer(_top(name))
        lazy_ok = (
            _top(module) == "cli"
            or _top(name) == "viz"
            or (
                name.startswith("morphomove.sim.twin")
                and not module.startswith("morphomove.sim.twin")
                and here >= _layer("sim")  # MuJoCo on first use, never from below the plants
            )
        )
        assert at_top or lazy_ok, f"{module}:{line} imports {name} inside a function"
        if at_top:
            assert there <= here, f"{module}:{line} imports the higher layer {name}"


def _import_graph(typing: bool) -> dict[str, set[str]]:
    """Module -> the project modules it imports at module top (``typing``: and for type
    checking)."""
    known = {m for m, _ in MODULES}
    graph: dict[str, set[str]] = {}
    for module, path in MODULES:
        deps = set()
        for name, at_top, _ in _project_imports(path, module, typing):
            if not at_top:
                continue
            while name not in known and "." in name:  # `from pkg.mod import name`
                name = name.rsplit(".", 1)[0]
            if name != module and not module.startswith(name + "."):
                deps.add(name)
        graph[module] = deps
    return graph


def _find_cycle(graph: dict[str, set[str]], roots: list[str]) -> list[str] | None:
    """A cycle reachable from ``roots`` (a module list ending where it began), or None."""
    state: dict[str, int] = {}

    def visit(m: str, trail: list[str]) -> list[str] | None:
        state[m] = 1
        for d in sorted(graph.get(m, ())):
            if state.get(d) == 1:
                return [*trail[trail.index(d) :], d] if d in trail else [m, d]
            if d not in state:
                found = visit(d, [*trail, d])
                if found:
                    return found
        state[m] = 2
        return None

    for m in sorted(roots):
        if m not in state:
            found = visit(m, [m])
            if found:
                return found
    return None


def test_no_import_cycles_between_modules() -> None:
    graph = _import_graph(typing=False)
    cycle = _find_cycle(graph, list(graph))
    assert cycle is None, "import cycle: " + " -> ".join(cycle or [])


def test_no_import_cycles_even_counting_type_checking_imports() -> None:
    """An ``if TYPE_CHECKING:`` import is still a dependency of the design (the planning
    package once closed a circle through one): no cycle even with them."""
    graph = _import_graph(typing=True)
    cycle = _find_cycle(graph, list(graph))
    assert cycle is None, "import cycle (type-checking imports counted): " + " -> ".join(
        cycle or []
    )


def test_a_cycle_through_a_type_checking_import_is_caught(tmp_path: Path) -> None:
    """The checker itself: a typing-only import is seen with ``typing`` and closes a cycle."""
    mod = tmp_path / "mod.py"
    mod.write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from morphomove.x import A\n"
    )
    assert _project_imports(mod, "morphomove.y") == []
    ((name, at_top, _line),) = _project_imports(mod, "morphomove.y", typing=True)
    assert name == "morphomove.x" and at_top
    graph = {"morphomove.x": {"morphomove.y"}, "morphomove.y": {"morphomove.x"}}
    assert _find_cycle(graph, ["morphomove.x"]) == ["morphomove.x", "morphomove.y", "morphomove.x"]


def test_a_higher_layer_import_is_caught(tmp_path: Path) -> None:
    """The checker itself: a planning module importing the mission layer is found."""
    bad = tmp_path / "bad.py"
    bad.write_text("from morphomove.mission.runner import run_mission\n")
    (name, at_top, _line), *_ = _project_imports(bad, "morphomove.planning.bad")
    assert at_top and _layer(_top(name)) > _layer("planning")
