"""Named implementations of one role: the mechanics every registry of the toolkit shares.

A role (walk controller, flight controller, plant, sensor, estimator, planner, trial kind,
batch backend) keeps one :class:`Registry`: names mapped to an implementation (a factory, a class, a
planner object), or to its ``"module:attribute"`` name, imported the first time the name is
asked for. Built-ins registered by name cost nothing until used, so listing the names (the
scenario schema's choices, the command line's help, an error message) imports none of them: a
walk batch's process never loads the flight controllers, and a module that registers its own
implementation may import the role's module without a cycle.

Base layer: imports nothing from the project's other layers but :mod:`morphomove.errors`.
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from typing import Generic, TypeVar

from morphomove.errors import ScenarioError

T = TypeVar("T")


class Registry(Generic[T]):
    """Names -> implementations of one role.

    Parameters
    ----------
    role : what an entry is, for messages (``"walk controller"``)
    key : the key an unknown name is reported on (``"controller"``; CLI exit 2)
    entries : the built-ins, each an implementation or its ``"module:attribute"``
    ordered : list the names in registration order (the built-ins' first), not sorted
    """

    def __init__(
        self,
        role: str,
        key: str | None,
        entries: Mapping[str, T | str] | None = None,
        *,
        ordered: bool = False,
    ) -> None:
        self.role = role
        self.key = key
        self.ordered = ordered
        self._entries: dict[str, T | str] = dict(entries or {})

    def register(self, name: str, entry: T | str) -> None:
        """Make ``entry`` (an implementation, or its ``"module:attribute"``) available as
        ``name``; a later registration replaces one."""
        if isinstance(entry, str) and ":" not in entry:
            raise ValueError(f"a lazy {self.role} is 'module:attribute', got {entry!r}")
        self._entries[name] = entry

    def copy(self) -> Registry[T]:
        """A registry with the same entries (a test registers into it and puts it back)."""
        return Registry(self.role, self.key, self._entries, ordered=self.ordered)

    def names(self) -> list[str]:
        """The registered names: sorted, or in registration order (``ordered``)."""
        return list(self._entries) if self.ordered else sorted(self._entries)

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

    def check(self, name: str, key: str | None = None) -> None:
        """Check that ``name`` is registered, importing nothing.

        Raises
        ------
        ScenarioError
            On ``key`` (default the registry's) for an unknown name, listing the known ones.
        """
        if name not in self._entries:
            raise ScenarioError(
                f"unknown {self.role} {name!r}; choose one of {', '.join(self.names())}",
                key if key is not None else self.key,
            )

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
