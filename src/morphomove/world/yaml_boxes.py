"""Building a scenario's lists of obstacle boxes straight from their YAML nodes.

The long lists of a big world (``world.obstacles``, ``world.hidden_obstacles``) are built in one
go (:func:`box_list`) when they are plain, which takes a fraction of the generic constructor's
time; :mod:`morphomove.world.safe_yaml` calls it after its checks and leaves every other list to
the constructor.
"""

from __future__ import annotations

from typing import Any

import yaml

BOX_LISTS = {("world", "obstacles"), ("world", "hidden_obstacles")}
"""Where a scenario file has lists of boxes, the long lists of a big world."""

BOX_NODES = 13
"""YAML nodes of one element ``{box: {min: [x, y, z], max: [x, y, z]}}`` of a box list."""

BOX_LIST_LEVELS = 4
"""Levels of nesting of a box list: the list, an element, its box, a corner."""

_STR_TAG = "tag:yaml.org,2002:str"
_FLOAT_TAG = "tag:yaml.org,2002:float"
_INT_TAG = "tag:yaml.org,2002:int"


def _int(text: str) -> int:
    """``int(text)`` where PyYAML reads the same integer, else ValueError: a leading zero is
    octal to PyYAML (``012`` is 10, ``0_12`` too), decimal to ``int``."""
    digits = text.lstrip("+-")
    if digits.startswith("0") and len(digits) > 1:
        raise ValueError(f"{text!r} is octal, hexadecimal or binary to YAML 1.1")
    return int(text)


def box_list(node: yaml.Node, may_alias: bool) -> list[dict[str, Any]] | None:
    """The value of a plain list of boxes, built straight from its nodes, else None.

    Plain: every element is ``{box: {min: [x, y, z], max: [x, y, z]}}`` written out (no
    alias, merge key or tag beyond the implicit ones) with numbers that Python's ``float`` and
    ``int`` read as PyYAML's constructor does (no ``0x1F``, ``1:30`` or ``.inf``). The value
    is then what the constructor would build, nested dicts and lists, and is validated by the
    schema like any other (same messages, same lines); a list that is not plain (a typo in a
    key, an alias, a string) is left to the constructor, which dispatches on every one of the
    13 nodes of a box.
    """
    if not isinstance(node, yaml.SequenceNode):
        return None
    scalars: list[yaml.ScalarNode] = []
    keys: list[tuple[str, str]] = []
    seen: list[yaml.Node] = []
    mapping, sequence, scalar = yaml.MappingNode, yaml.SequenceNode, yaml.ScalarNode
    for element in node.value:
        if type(element) is not mapping or len(element.value) != 1:
            return None
        ((box_key, box),) = element.value
        if type(box_key) is not scalar or box_key.value != "box" or type(box) is not mapping:
            return None
        if len(box.value) != 2:
            return None
        (k0, v0), (k1, v1) = box.value
        if type(k0) is not scalar or type(k1) is not scalar:
            return None
        if type(v0) is not sequence or type(v1) is not sequence:
            return None
        if len(v0.value) != 3 or len(v1.value) != 3:
            return None
        keys.append((k0.value, k1.value))
        scalars += v0.value
        scalars += v1.value
        if box_key.tag != _STR_TAG or k0.tag != _STR_TAG or k1.tag != _STR_TAG:
            return None
        if may_alias:
            seen += (element, box_key, box, k0, k1, v0, v1)
    if any(type(s) is not scalar for s in scalars):
        return None
    if not all(k in (("min", "max"), ("max", "min")) for k in keys):
        return None
    if may_alias and len({id(n) for n in seen + scalars}) != len(seen) + len(scalars):
        return None  # an aliased node: measured by the walk, its aliases counted
    tags = {s.tag for s in scalars}
    try:
        if tags == {_FLOAT_TAG}:
            numbers: list[Any] = list(map(float, [s.value for s in scalars]))
        elif tags <= {_FLOAT_TAG, _INT_TAG}:
            numbers = [float(s.value) if s.tag == _FLOAT_TAG else _int(s.value) for s in scalars]
        else:
            return None
    except ValueError:  # a form only PyYAML reads (.inf, 0x1F, 1:30) or none reads
        return None
    out: list[dict[str, Any]] = []
    for n, (first, second) in enumerate(keys):
        values = numbers[6 * n : 6 * n + 6]
        out.append({"box": {first: values[:3], second: values[3:]}})
    return out
