"""Reading a scenario file's YAML safely and fast, before the schema sees it.

:func:`read_yaml` composes the text into YAML nodes (libyaml's composer where PyYAML has it,
:data:`LOADER`), checks them in one walk (:func:`check_nodes`: nesting at most
:data:`MAX_DEPTH` levels, no list or mapping as a key, no text without a UTF-8 form, no alias
that contains itself or expands beyond :data:`MAX_DEPTH` levels or :data:`MAX_NODES` nodes),
all before the Python objects are built, then builds them: a plain list of obstacle boxes in
one go (:func:`box_list`), the rest by the constructor, which refuses duplicate keys, merges
``<<`` keys the YAML 1.1 way (:func:`construct_mapping`) and reads YAML 1.2 floats. The lines
of the keys (:class:`NodeLines`) are worked out only when a message needs them.
"""

from __future__ import annotations

import gc
import re
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from typing import Any

import yaml

from morphomove.errors import ScenarioError
from morphomove.world.problems import Lines, format_loc, shown
from morphomove.world.yaml_boxes import BOX_LIST_LEVELS, BOX_LISTS, BOX_NODES, box_list


class _DuplicateKeyError(Exception):
    def __init__(self, key: object, line: int) -> None:
        self.key, self.line = key, line
        super().__init__(f"key {shown(key)} appears twice in one mapping (line {line})")


_MERGE_TAG = "tag:yaml.org,2002:merge"


def construct_mapping(loader: yaml.SafeLoader, node: yaml.MappingNode) -> dict[Any, Any]:
    """A mapping whose own keys are unique, with YAML 1.1 merge keys: ``<<: *base`` or
    ``<<: [*a, *b]`` takes the keys of those mappings (an earlier one wins over a later one)
    that the mapping does not set itself. PyYAML's own merge lets a later mapping of the list
    win; :func:`check_nodes` has refused unhashable keys already."""
    merged: dict[Any, Any] = {}
    own: dict[Any, Any] = {}
    for key_node, value_node in node.value:
        if key_node.tag == _MERGE_TAG:
            sources = (
                value_node.value if isinstance(value_node, yaml.SequenceNode) else [value_node]
            )
            for source in sources:
                if not isinstance(source, yaml.MappingNode):
                    raise yaml.constructor.ConstructorError(
                        "while constructing a mapping", node.start_mark,
                        f"expected a mapping for merging, but found {source.id}",
                        source.start_mark,
                    )  # fmt: skip
                for key, value in loader.construct_object(source, deep=True).items():
                    merged.setdefault(key, value)
            continue
        key = loader.construct_object(key_node, deep=True)
        if key in own:
            raise _DuplicateKeyError(key, key_node.start_mark.line + 1)
        own[key] = loader.construct_object(value_node, deep=True)
    return {**merged, **own}


_YAML12_FLOAT = re.compile(
    r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
    |\.[0-9_]+(?:[eE][-+][0-9]+)?
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""",
    re.X,
)
"""YAML 1.2 floats: PyYAML (YAML 1.1) reads ``1e-3`` (no dot) as a string, a classic pitfall."""


def _scenario_loader(base: Any) -> Any:
    """A safe YAML loader on ``base`` (PyYAML's ``CSafeLoader`` or ``SafeLoader``) that refuses
    duplicate keys (PyYAML would keep the last silently), merges ``<<`` keys the YAML 1.1 way
    (:func:`construct_mapping`) and reads YAML 1.2 floats."""
    loader: Any = type(f"Scenario{base.__name__}", (base,), {"__doc__": _scenario_loader.__doc__})
    loader.add_implicit_resolver("tag:yaml.org,2002:float", _YAML12_FLOAT, list("-+0123456789."))
    loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, construct_mapping)
    return loader


LOADERS: dict[str, Any] = {"python": _scenario_loader(yaml.SafeLoader)}
"""The scenario loaders by name: ``python`` (pure-Python PyYAML) and, where PyYAML was built
with libyaml, ``libyaml``; both build the same nodes with the same line marks."""
if hasattr(yaml, "CSafeLoader"):
    LOADERS["libyaml"] = _scenario_loader(yaml.CSafeLoader)
LOADER: Any = LOADERS.get("libyaml", LOADERS["python"])
"""The loader :func:`load_scenario` uses: libyaml's where there is one (the C parser, faster on
a long list), else the pure-Python one."""


def read_yaml(text: str, origin: str, max_nodes: int | None = None) -> tuple[Any, Lines | None]:
    """The Python value of the YAML ``text`` and the lines of its keys (:class:`NodeLines`),
    after the checks of :func:`check_nodes` (``max_nodes``: the most nodes its aliases may
    add, :data:`MAX_NODES` when None)."""
    if issubclass(LOADER, yaml.composer.Composer):
        # the pure-Python composer recurses once per level: measure the nesting first, from
        # the parser's events. libyaml refuses more than 1000 levels itself, and its composer
        # has no Python recursion limit, so its nodes are measured by check_nodes alone.
        _check_nesting(text, origin, LOADER)
    loader = LOADER(text)  # a SafeLoader or CSafeLoader subclass: safe
    try:
        try:
            node = loader.get_single_node()
        except yaml.YAMLError as exc:
            if getattr(exc, "problem", None) == "exceeded maximum nesting depth":
                # libyaml's limit of 1000 levels: name the key where it passes MAX_DEPTH (its
                # scanner reads far ahead, so from the pure-Python parser's events)
                _check_nesting(text, origin, LOADERS["python"])
            raise
        if node is None:
            return None, None
        built = check_nodes(node, origin, may_alias="&" in text, max_nodes=max_nodes)
        loader.constructed_objects.update(built)
        return loader.construct_document(node), NodeLines(node)
    except _DuplicateKeyError as exc:
        raise ScenarioError(f"{origin!r}: {exc}", format_loc((str(exc.key),))) from None
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{origin!r} is not valid YAML: {_yaml_problem(exc)}") from None
    except ScenarioError:
        raise
    except (ValueError, OverflowError, IndexError) as exc:  # a scalar its constructor cannot read
        raise ScenarioError(f"{origin!r}: cannot read a value: {str(exc)[:120]}") from None
    finally:
        loader.dispose()


@contextmanager
def collector_paused() -> Iterator[None]:
    """Python's cyclic garbage collector off in the block (as it was after).

    Composing a long file allocates millions of YAML nodes, lists and dicts, none of them in a
    reference cycle (a recursive alias is refused before its value is built); each allocation
    burst would start a collection that walks all of them again, which made composing alone
    several times slower. Reference counting still frees everything as usual.
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


MAX_DEPTH = 64
"""Deepest nesting of mappings and lists in a scenario file, aliases expanded (a scenario
needs 5: ``world.obstacles.0.box.min``); deeper ones are refused before they are built, so no
recursion limit is ever reached."""

MAX_NODES = 1_000_000
"""Most YAML nodes (keys, values, list elements) a scenario file's aliases may add to those
written in it (about 80,000 obstacles' worth); a nest of aliases (a "billion laughs") is refused
before it is built. A file that writes its nodes out (100,000 obstacles, say) is not limited."""


def _yaml_problem(exc: yaml.YAMLError) -> str:
    """PyYAML's reason for ``exc`` and its position, e.g. ``mapping values are not allowed
    here (line 3, column 7)``, cut short."""
    problem = getattr(exc, "problem", None)
    if problem is None:  # e.g. a ReaderError (a control character): its text says where
        return shown(str(exc)).strip("'\"")
    mark = getattr(exc, "problem_mark", None)
    where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""
    context = getattr(exc, "context", None)
    return f"{context + ': ' if context else ''}{problem}"[:200] + where


def _at(mark: Any) -> str:
    """`` (line N)`` of a YAML mark, empty without one."""
    return f" (line {mark.line + 1})" if mark is not None else ""


def _check_nesting(text: str, origin: str, loader: Any) -> None:
    """Refuse nesting deeper than :data:`MAX_DEPTH`, naming the key where it goes too deep, from
    the parser's events: before the composer (recursive in pure-Python PyYAML) builds nodes.

    ``frames`` holds, for each open mapping, ``[key, expecting a key]`` and for each open list
    ``[index, None]``; an event is a key, a value or a list element of the innermost one.
    """
    frames: list[list[Any]] = []
    try:
        for event in yaml.parse(text, Loader=loader):
            if isinstance(event, yaml.CollectionEndEvent):
                frames.pop()
                continue
            if not isinstance(event, yaml.NodeEvent):
                continue  # stream and document events
            if frames:
                frame = frames[-1]
                if frame[1] is None:  # a list element
                    frame[0] += 1
                elif frame[1]:  # a key
                    frame[0] = getattr(event, "value", "?")
                frame[1] = None if frame[1] is None else not frame[1]
            if isinstance(event, yaml.CollectionStartEvent):
                if len(frames) == MAX_DEPTH:
                    raise ScenarioError(
                        f"mappings and lists nest deeper than {MAX_DEPTH} levels"
                        f"{_at(event.start_mark)}",
                        _key_of(tuple(str(f[0]) for f in frames)),
                    )
                is_map = isinstance(event, yaml.MappingStartEvent)
                frames.append(["?", True] if is_map else [-1, None])
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{origin!r} is not valid YAML: {_yaml_problem(exc)}") from None


def check_nodes(
    root: yaml.Node, origin: str, may_alias: bool = True, max_nodes: int | None = None
) -> dict[yaml.Node, Any]:
    """Refuse, before anything is built: mappings and lists nested deeper than
    :data:`MAX_DEPTH` levels, a key that is a mapping or a list (unhashable), text that is not
    valid Unicode (a lone surrogate such as ``"\\ud800"``), a structure that contains itself
    through an alias, and aliases that expand beyond :data:`MAX_DEPTH` levels or ``max_nodes``
    nodes (:data:`MAX_NODES` when None). One depth-first walk that visits each node once (an
    aliased node is measured once and its measure reused), so a nest of aliases costs its size
    in the file, not expanded. A plain list of boxes at ``world.obstacles`` or
    ``world.hidden_obstacles`` (:func:`box_list`) is measured and built in one go;
    ``may_alias`` False (the text has no ``&``, so no anchor and no alias) spares that check of
    its nodes. Returns the values built here, by node (for ``constructed_objects``).
    """
    limit = MAX_NODES if max_nodes is None else max_nodes
    built: dict[yaml.Node, Any] = {}
    measured: dict[int, tuple[int, int]] = {}  # node id -> (levels, nodes) once expanded
    distinct = 0  # nodes measured so far, each counted once however often it is aliased
    open_ids: set[int] = set()  # the nodes whose subtree is being walked: the ancestors
    Children = list[tuple[tuple[str, ...], yaml.Node]]
    # (node, its path, its level of nesting (the top collection is 1), its children once
    # expanded: None on the way down)
    stack: list[tuple[yaml.Node, tuple[str, ...], int, Children | None]] = [(root, (), 1, None)]
    while stack:
        node, loc, level, children = stack.pop()
        if children is not None:  # its subtree is measured
            open_ids.discard(id(node))
            depth = 1 + max((measured[id(c)][0] for _, c in children), default=0)
            size = 1 + sum(measured[id(c)][1] for _, c in children)
            distinct += 1
            added = size - distinct  # beyond the distinct nodes walked so far: by aliases
            if depth > MAX_DEPTH or added > limit:
                while loc and loc[-1].isdigit():  # name the key, not an element of its list
                    loc = loc[:-1]
                what = f"{depth} levels deep" if depth > MAX_DEPTH else f"{size:,} nodes"
                raise ScenarioError(
                    f"its aliases expand to {what}, more than the limit of "
                    f"{MAX_DEPTH if depth > MAX_DEPTH else limit:,}"
                    f" (line {node.start_mark.line + 1})",
                    _key_of(loc),
                )
            measured[id(node)] = (depth, size)
            continue
        if id(node) in measured:
            continue
        if isinstance(node, yaml.ScalarNode):
            _check_text(node, loc)
            measured[id(node)] = (0, 1)
            distinct += 1
            continue
        if level > MAX_DEPTH:
            raise ScenarioError(
                f"mappings and lists nest deeper than {MAX_DEPTH} levels{_at(node.start_mark)}",
                _key_of(loc),
            )
        if loc in BOX_LISTS:
            boxes = box_list(node, may_alias)
            if boxes is not None:
                built[node] = boxes
                measured[id(node)] = (BOX_LIST_LEVELS, 1 + BOX_NODES * len(boxes))
                distinct += 1 + BOX_NODES * len(boxes)
                continue
        children = _child_nodes(node, loc, origin)
        open_ids.add(id(node))
        stack.append((node, loc, level, children))
        for child_loc, child in children:
            if id(child) in open_ids:
                raise ScenarioError(
                    "an alias refers to a mapping or list that contains it (a recursive "
                    f"structure) (line {child.start_mark.line + 1})",
                    _key_of(child_loc),
                )
            if id(child) not in measured:
                stack.append((child, child_loc, level + 1, None))
    return built


def _child_nodes(
    node: yaml.Node, loc: tuple[str, ...], origin: str
) -> list[tuple[tuple[str, ...], yaml.Node]]:
    """The keys and values of a mapping node, the elements of a list node, with their paths."""
    if isinstance(node, yaml.SequenceNode):
        return [((*loc, str(i)), child) for i, child in enumerate(node.value)]
    if not isinstance(node, yaml.MappingNode):
        return []
    out: list[tuple[tuple[str, ...], yaml.Node]] = []
    for key, value in node.value:
        if not isinstance(key, yaml.ScalarNode):
            raise ScenarioError(
                f"{origin!r}: a key must be a plain value, not a "
                f"{'mapping' if isinstance(key, yaml.MappingNode) else 'list'} "
                f"(line {key.start_mark.line + 1})",
                _key_of(loc),
            )
        name = key.value.encode("utf-8", "backslashreplace").decode("utf-8")
        out.append(((*loc, name), key))
        out.append(((*loc, name), value))
    return out


def _key_of(loc: tuple[str, ...]) -> str | None:
    """The dotted key of ``loc`` for an error, None at the top, cut to 200 characters."""
    key = format_loc(loc) if loc else None
    return key if key is None or len(key) <= 200 else "..." + key[-197:]


def _check_text(node: yaml.ScalarNode, loc: tuple[str, ...]) -> None:
    try:
        node.value.encode("utf-8")
    except UnicodeEncodeError:
        escaped = node.value.encode("utf-8", "backslashreplace").decode("utf-8")
        raise ScenarioError(
            f"text {shown(escaped)} is not valid Unicode (a lone surrogate such as \\ud800 "
            f"has no UTF-8 form) (line {node.start_mark.line + 1})",
            _key_of(loc),
        ) from None


class NodeLines(Mapping[str, int]):
    """The lines of the keys under a YAML node (:func:`node_lines`), worked out on first use:
    only a scenario with a problem needs them."""

    def __init__(self, root: yaml.Node) -> None:
        self._root = root
        self._lines: dict[str, int] | None = None

    def _table(self) -> dict[str, int]:
        if self._lines is None:
            self._lines = node_lines(self._root)
        return self._lines

    def __getitem__(self, path: str) -> int:
        return self._table()[path]

    def __iter__(self) -> Iterator[str]:
        return iter(self._table())

    def __len__(self) -> int:
        return len(self._table())


def node_lines(root: yaml.Node) -> dict[str, int]:
    """The line of every key and list element under ``root``, by dotted path.

    A node reached again through a YAML alias is not walked again: its own keys keep the
    lines (and paths) of its first use, so a nest of aliases costs its size in the file, not
    its size once expanded (:func:`line_of` falls back to the nearest recorded ancestor).
    """
    lines: dict[str, int] = {}
    seen: set[int] = set()
    stack: list[tuple[str, yaml.Node]] = [("", root)]
    while stack:
        path, node = stack.pop()
        if id(node) in seen:
            continue
        seen.add(id(node))
        if isinstance(node, yaml.MappingNode):
            children = [(k.value, k, v) for k, v in node.value if isinstance(k, yaml.ScalarNode)]
        elif isinstance(node, yaml.SequenceNode):
            children = [(str(i), v, v) for i, v in enumerate(node.value)]
        else:
            continue
        for name, marked, child in children:
            child_path = f"{path}.{name}" if path else str(name)
            lines.setdefault(child_path, marked.start_mark.line + 1)
            stack.append((child_path, child))
    return lines
