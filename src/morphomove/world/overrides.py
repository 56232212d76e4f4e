"""Dotted scenario keys set to values: the one override machinery of sweeps, ``--set`` and
:meth:`Scenario.with_overrides <morphomove.world.scenario.Scenario.with_overrides>`.

An override is a dotted path into a scenario mapping and its value (``("controller.horizon",
5)``, ``("world.obstacles", [])``): the keys of a sweep file's ``fixed:``, ``grid:`` and
``random:`` sections, of ``mission``, ``experiment`` and ``sweep``'s ``--set KEY=VALUE`` and of
:meth:`~morphomove.world.scenario.Scenario.with_overrides`, so that all three speak the same
keys. :func:`apply_overrides` sets them in a mapping; :func:`parse_assignment` reads one
``KEY=VALUE`` (the value as YAML, through the bounded loader of
:mod:`morphomove.world.safe_yaml`); :func:`checked_assignments` refuses a key given twice;
:func:`attributed` turns a scenario error into one that names the override it came from.
"""

from __future__ import annotations

import copy
import json
from collections.abc import Callable, Iterable, Mapping
from typing import Any, TypeVar

from morphomove.errors import ScenarioError
from morphomove.world.safe_yaml import read_yaml

Override = tuple[str, Any]
"""A dotted scenario key and its value (``("controller.horizon", 5)``)."""

Overrides = Mapping[str, Any] | Iterable[Override]
"""Overrides as a mapping (``{"controller.horizon": 5}``) or as ``(key, value)`` pairs."""

SET_ORIGIN = "--set"
"""Where the command line's overrides come from, as its messages name it."""

SHOWN_VALUE_CHARS = 40
"""Longest value shown in a message naming an override (``--set world.obstacles=[...]``)."""

T = TypeVar("T")


class FrozenMapping(tuple[tuple[str, Any], ...]):
    """A mapping as :func:`freeze` makes it hashable: its ``(key, value)`` pairs sorted by key
    (equal to and hashing as that tuple); :func:`thaw` gives the mapping back."""

    __slots__ = ()


def freeze(value: Any) -> Any:
    """``value`` with every list turned into a tuple and every mapping into a
    :class:`FrozenMapping` of sorted pairs (hashable, for a frozen trial spec)."""
    if isinstance(value, dict):
        return FrozenMapping(sorted((str(k), freeze(v)) for k, v in value.items()))
    if isinstance(value, list | tuple):
        return tuple(freeze(v) for v in value)
    return value


def thaw(value: Any) -> Any:
    """The YAML form of a :func:`freeze` d value (tuples back to lists, a
    :class:`FrozenMapping` back to a mapping)."""
    if isinstance(value, FrozenMapping):
        return {k: thaw(v) for k, v in value}
    if isinstance(value, tuple):
        return [thaw(v) for v in value]
    return value


def as_pairs(overrides: Overrides) -> tuple[Override, ...]:
    """``overrides`` as ``(key, value)`` pairs, in their order."""
    if isinstance(overrides, Mapping):
        return tuple(overrides.items())
    return tuple((str(k), v) for k, v in overrides)


def check_dotted_key(key: str, where: str | None = None) -> None:
    """Refuse a key that is not a dotted path of non-empty names (``controller.horizon``).

    Raises
    ------
    ScenarioError
        On ``where`` (default: the key itself).
    """
    if not key or any(not part for part in key.split(".")):
        raise ScenarioError(
            f"{key!r} is not a dotted scenario key (controller.horizon)", where or key
        )


def apply_overrides(data: dict[str, Any], overrides: Overrides) -> dict[str, Any]:
    """A deep copy of the scenario mapping ``data`` with each dotted key set to its value, in
    order (missing sections are created: ``controller.horizon`` on a file with no
    ``controller:``; a later override of a key wins over an earlier one).

    Raises
    ------
    ScenarioError
        On the key, when a part of its path is a value, not a section (``start.x``).
    """
    out = copy.deepcopy(data)
    for key, value in as_pairs(overrides):
        parts = key.split(".")
        node = out
        for depth, part in enumerate(parts[:-1]):
            child = node.setdefault(part, {})
            if not isinstance(child, dict):
                where = ".".join(parts[: depth + 1])
                raise ScenarioError(f"{where!r} is a value, not a section", key)
            node = child
        node[parts[-1]] = thaw(value)
    return out


def parse_assignment(text: str, origin: str = SET_ORIGIN) -> Override:
    """One ``KEY=VALUE`` as an override: the key up to the first ``=``, the value after it
    read as YAML (``5``, ``0.1``, ``true``, ``null`` or nothing, ``[1, 2]``, ``{a: 1}``,
    ``onboard``; a value may hold ``=`` itself) by the bounded loader of
    :mod:`morphomove.world.safe_yaml` (nesting, aliases and duplicate keys checked), lists
    and mappings frozen (:func:`freeze`).

    Raises
    ------
    ScenarioError
        On ``origin``, for text with no ``=``, a key that is not dotted or a value that is not
        YAML.
    """
    key, equals, value_text = text.partition("=")
    key = key.strip()
    if not equals:
        raise ScenarioError(f"expected KEY=VALUE (controller.horizon=5), got {text!r}", origin)
    check_dotted_key(key, origin)
    try:
        value, _ = read_yaml(value_text, f"{origin} {key}")
    except ScenarioError as exc:
        raise ScenarioError(f"the value of {key} is not valid: {exc}", origin) from None
    return key, freeze(value)


def overlapping(a: str, b: str) -> bool:
    """Whether dotted keys ``a`` and ``b`` set the same place (equal, or one is a section of
    the other: ``controller`` and ``controller.horizon``)."""
    return a == b or a.startswith(b + ".") or b.startswith(a + ".")


def checked_assignments(
    overrides: Iterable[Override], origin: str = SET_ORIGIN
) -> tuple[Override, ...]:
    """``overrides`` (from :func:`parse_assignment`), refusing a key given twice.

    A key given twice (or a key and a section holding it, ``controller`` and
    ``controller.horizon``) is an error rather than the last one winning: which value a run
    used must not depend on the order of the options.

    Raises
    ------
    ScenarioError
        On ``origin KEY``, for the second of two overlapping keys.
    """
    out: list[Override] = []
    for key, value in overrides:
        for seen, _ in out:
            if overlapping(key, seen):
                also = "" if key == seen else f" (it overlaps {seen})"
                raise ScenarioError(f"given twice{also}; set each key once", f"{origin} {key}")
        out.append((key, value))
    return tuple(out)


def shown_assignment(key: str, value: Any) -> str:
    """``KEY=VALUE`` as the command line gives it (YAML scalars, JSON lists and mappings),
    the value cut to :data:`SHOWN_VALUE_CHARS` characters."""
    plain = thaw(value)
    if isinstance(plain, str):
        text = plain
    elif isinstance(plain, list | dict) or plain is None or isinstance(plain, bool):
        text = json.dumps(plain, default=str)
    else:
        text = str(plain)
    if len(text) > SHOWN_VALUE_CHARS:
        text = text[: SHOWN_VALUE_CHARS - 3] + "..."
    return f"{key}={text}"


def attributed(
    check: Callable[[tuple[Override, ...]], T],
    overrides: Iterable[Override],
    origin: str = SET_ORIGIN,
) -> T:
    """``check(overrides)`` (e.g. a scenario parsed with them), its error naming the override
    it came from: ``--set controller.horizn=5: unknown key; did you mean 'horizon'?``.

    The override is the one whose key holds the error's key; else the first one that fails
    alone (``world.obstacles`` covering the start); else the error names ``origin`` alone
    (only their combination fails).

    Raises
    ------
    ScenarioError
        As ``check`` does, on ``origin KEY=VALUE`` (the message then drops the key when it is
        the override's own).
    """
    pairs = tuple(overrides)
    try:
        return check(pairs)
    except ScenarioError as exc:
        culprit = _culprit(exc, pairs, check)
        text = str(exc)
        if culprit is None:
            raise ScenarioError(text, origin) from None
        if exc.key == culprit[0] and text.startswith(f"{exc.key}: "):
            text = text[len(exc.key) + 2 :]
        raise ScenarioError(text, f"{origin} {shown_assignment(*culprit)}") from None


def _culprit(
    exc: ScenarioError, pairs: tuple[Override, ...], check: Callable[[tuple[Override, ...]], Any]
) -> Override | None:
    """The override of ``pairs`` that :func:`attributed`'s error comes from, if one does."""
    if exc.key:
        for pair in pairs:
            if exc.key == pair[0] or exc.key.startswith(pair[0] + "."):
                return pair
    if len(pairs) == 1:
        return pairs[0]
    for pair in pairs:
        try:
            check((pair,))
        except ScenarioError:
            return pair
    return None
