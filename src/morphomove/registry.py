"""Named implementations of one role: the mechanics every registry of the toolkit shares.

A role (walk controller, flight controller, plant, sensor, estimator, planner, trial kind,
batch backend, experiment, ...) keeps one :class:`Registry`: names mapped to an implementation
(a factory, a class, a planner object), or to its ``"module:attribute"`` name, imported the
first time the name is asked for, each with a one-line description. Built-ins registered by
name cost nothing until used, so listing the names (the scenario schema's choices, the command
line's help, ``morphomove list``, an error message) imports none of them: a walk batch's process
never loads the flight controllers, and a module that registers its own implementation may
import the role's module without a cycle.

The toolkit's registries are kept in one base module, :mod:`morphomove.roles`, whose
``ROLES`` ``morphomove list`` shows; every "unknown name" error is written by one helper
(:func:`unknown_name_message`), with a "did you mean" for a near miss.

Base layer: imports nothing from the project's other layers but :mod:`morphomove.errors`.
"""

from __future__ import annotations

import difflib
import importlib
from collections.abc import Iterable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Generic, TypeVar

from morphomove.errors import ArgumentError, ScenarioError

T = TypeVar("T")


def unknown_name_message(role: str, name: object, known: Iterable[str]) -> str:
    """The one wording of an unknown name, for every registry and every choice:
    ``unknown flight planner 'rrt': known are astar, bitstar, ...; did you mean
    'rrt-connect'?`` (the suggestion only for a close match)."""
    names = list(known)
    text = f"unknown {role} {name!r}: known are {', '.join(names) if names else 'none'}"
    if isinstance(name, str) and names:
        close = difflib.get_close_matches(name, names, n=1, cutoff=0.6)
        if not close:  # a prefix ("rrt" of "rrt-connect") is a near miss too
            close = [n for n in names if name and n.startswith(name)][:1]
        if close:
            text += f"; did you mean {close[0]!r}?"
    return text


@dataclass(frozen=True)
class Entry:
    """One registered name as ``morphomove list`` shows it: the name, its one-line description
    and where it comes from (``"module:attribute"``, or the module of an object)."""

    name: str
    description: str
    source: str


class Registry(Generic[T]):
    """Names -> implementations of one role.

    Parameters
    ----------
    role : what an entry is, for messages and ``morphomove list`` (``"walk controller"``)
    key : the key an unknown name is reported on (``"controller.walk"``; CLI exit 2)
    entries : the built-ins, each an implementation or its ``"module:attribute"``
    ordered : list the names in registration order (the built-ins' first), not sorted
    descriptions : one line per built-in name (what ``morphomove list`` prints)
    """

    def __init__(
        self,
        role: str,
        key: str | None,
        entries: Mapping[str, T | str] | None = None,
        *,
        ordered: bool = False,
        descriptions: Mapping[str, str] | None = None,
    ) -> None:
        self.role = role
        self.key = key
        self.ordered = ordered
        self._entries: dict[str, T | str] = {}
        self._descriptions: dict[str, str] = {}
        self._sources: dict[str, str] = {}
        for name, entry in (entries or {}).items():
            self.register(name, entry, (descriptions or {}).get(name, ""))
        self.builtins: frozenset[str] = frozenset(self._entries)
        """The names the registry was made with: :meth:`register` replaces one only when asked."""

    def register(
        self, name: str, entry: T | str, description: str = "", *, replace: bool = False
    ) -> None:
        """Make ``entry`` (an implementation, or its ``"module:attribute"``) available as
        ``name``, described by one line. A name registered before is replaced, except a
        built-in (:attr:`builtins`), which only ``replace=True`` replaces.

        Raises
        ------
        ArgumentError
            (a ``ValueError``) An empty name, no entry, a lazy entry that is not
            ``"module:attribute"``, or a built-in's name without ``replace=True``.
        """
        if not isinstance(name, str) or not name.strip():
            raise ArgumentError(f"a {self.role} needs a non-empty name, got {name!r}", "name")
        if entry is None:
            raise ArgumentError(f"{self.role} {name!r}: the entry is None", "entry")
        if isinstance(entry, str) and ":" not in entry:
            raise ArgumentError(f"a lazy {self.role} is 'module:attribute', got {entry!r}", "entry")
        if name in getattr(self, "builtins", ()) and not replace:
            raise ArgumentError(
                f"{name!r} is a built-in {self.role}; pass replace=True to replace it, or "
                "register under another name",
                "name",
            )
        self._entries[name] = entry
        # an entry registered again without a description keeps the one it had
        self._descriptions[name] = " ".join(description.split()) or self._descriptions.get(name, "")
        self._sources[name] = entry if isinstance(entry, str) else _source_of(entry)

    def unregister(self, name: str) -> None:
        """Forget ``name`` (a test's or a plug-in's own entry); an unknown name is no error."""
        self._entries.pop(name, None)
        self._descriptions.pop(name, None)
        self._sources.pop(name, None)

    @contextmanager
    def registered(self, name: str, entry: T | str, description: str = "") -> Iterator[None]:
        """In the block, ``name`` is ``entry`` (:meth:`register`); after it, the registry has
        what it had before (the earlier entry of ``name``, or none). For a test that adds an
        implementation for itself: the scenario schema and the command line check names
        against this very registry, so a name registered here is accepted there too."""
        before = (
            (self._entries[name], self._descriptions[name], self._sources[name])
            if name in self._entries
            else None
        )
        self.register(name, entry, description, replace=True)
        try:
            yield
        finally:
            self.unregister(name)
            if before is not None:
                self._entries[name], self._descriptions[name], self._sources[name] = before

    def copy(self) -> Registry[T]:
        """A registry with the same entries (a test registers into it and puts it back)."""
        out: Registry[T] = Registry(self.role, self.key, ordered=self.ordered)
        out._entries = dict(self._entries)
        out._descriptions = dict(self._descriptions)
        out._sources = dict(self._sources)
        out.builtins = self.builtins
        return out

    def names(self) -> list[str]:
        """The registered names: sorted, or in registration order (``ordered``)."""
        return list(self._entries) if self.ordered else sorted(self._entries)

    def describe(self, name: str) -> str:
        """The one-line description of ``name`` (empty when it was registered without one)."""
        return self._descriptions.get(name, "")

    def entries(self) -> list[Entry]:
        """Every name with its description and source, in :meth:`names` order; imports
        nothing."""
        return [
            Entry(n, self._descriptions.get(n, ""), self._sources.get(n, "")) for n in self.names()
        ]

    def __contains__(self, name: object) -> bool:
        return name in self._entries

    def find(self, name: str) -> T | None:
        """The implementation of ``name`` (imported on first use), ``None`` if unknown."""
        entry = self._entries.get(name)
        if isinstance(entry, str):
            module, _, attribute = entry.partition(":")
            entry = getattr(importlib.import_module(module), attribute)
            self._entries[name] = entry
        return entry

    def unknown(self, name: object) -> str:
        """The message for an unknown ``name`` (:func:`unknown_name_message`)."""
        return unknown_name_message(self.role, name, self.names())

    def check(self, name: str, key: str | None = None) -> None:
        """Check that ``name`` is registered, importing nothing.

        Raises
        ------
        ScenarioError
            On ``key`` (default the registry's) for an unknown name, listing the known ones.
        """
        if name not in self._entries:
            raise ScenarioError(self.unknown(name), key if key is not None else self.key)

    def get(self, name: str, key: str | None = None) -> T:
        """The implementation of ``name`` (imported on first use).

        Raises
        ------
        ScenarioError
            As :meth:`check`, for an unknown name.
        """
        self.check(name, key)
        found = self.find(name)
        assert found is not None  # checked just above
        return found


def _source_of(entry: object) -> str:
    module = getattr(entry, "__module__", None) or type(entry).__module__
    qual = getattr(entry, "__qualname__", None) or type(entry).__qualname__
    return f"{module}:{qual}"
