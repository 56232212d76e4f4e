"""Trial kinds: what a kind of trial is (:class:`TrialKind`) and the registry of them.

A kind says everything the batch machinery needs to know about its trials, so that a new kind
is one module (its :class:`TrialKind` and its runner) and one :func:`register_trial_kind` call:

* ``runner``: the function that runs one trial (module-level, so that the workers of every
  backend can unpickle it), or its ``"module:function"``, imported when a trial first runs:
  a walk batch's workers never load the planners;
* ``sections``: the scenario sections a sweep's dotted keys may set for it;
* ``metric``: its headline metric (sweep summary and plot);
* ``seeded``: whether its trials take seeds spawned from the root seed (a plan is
  deterministic: one trial, seed 0);
* :meth:`~TrialKind.check`: the sweep file's fixed settings validated and their defaults filled
  (:class:`KindSetup`); :meth:`~TrialKind.base_data`: the scenario the overrides are checked
  against; :meth:`~TrialKind.label`: a trial's short name in progress lines.

The built-in kinds (``walk``, ``plan``, ``flight``, ``compare``) are described in
:mod:`morphomove.batch.builtin_kinds`, which imports none of their bodies.
:func:`run_trial` runs a spec of any kind (in this process, or for a mixed batch).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any, Protocol

from morphomove import roles
from morphomove.batch.trial import TrialResult, TrialSpec, guarded, thaw
from morphomove.registry import Registry

TrialRunner = Callable[[TrialSpec], TrialResult]
"""A kind's trial function: picklable by reference (a module-level function)."""


@dataclass(frozen=True)
class KindSetup:
    """The fixed settings of a sweep's trials (``None``: the kind's default).

    Attributes
    ----------
    experiment : the experiment the trials run (``walk``, ``flight``)
    scenario : the scenario they plan (``plan``: a built-in name or a file)
    controllers : the controllers each cell runs with (``("",)`` for a kind without one)
    sim : the plant kind
    seeds : trial seeds per cell
    """

    experiment: str | None = None
    scenario: str | None = None
    controllers: tuple[str, ...] | None = None
    sim: str | None = None
    seeds: int = 1


class TrialKind(Protocol):
    """One kind of trial (module docstring). The attributes are read-only, so a frozen
    dataclass (as the built-ins are) satisfies the protocol."""

    @property
    def name(self) -> str:
        """The kind's registered name (a sweep file's ``kind``)."""
        ...

    @property
    def runner(self) -> TrialRunner | str:
        """The module-level trial function, or its ``"module:function"`` (picklable by
        reference, so that every backend's workers can run it)."""
        ...

    @property
    def sections(self) -> tuple[str, ...]:
        """The scenario sections a sweep of this kind may override."""
        ...

    @property
    def metric(self) -> str:
        """The headline metric of the sweep's summary (empty: none)."""
        ...

    @property
    def seeded(self) -> bool:
        """Whether the trials are drawn per seed."""
        ...

    def check(self, setup: KindSetup) -> KindSetup:
        """``setup`` validated, with the kind's defaults filled in.

        Raises
        ------
        ScenarioError
            On the sweep file's key of a bad setting (exit 2).
        """
        ...

    def base_data(self, setup: KindSetup) -> dict[str, Any]:
        """The scenario mapping the trials' overrides apply to."""
        ...

    def label(self, spec: TrialSpec) -> str:
        """A short human-readable name of trial ``spec``."""
        ...


def spec_label(spec: TrialSpec, what: str) -> str:
    """``what`` (the experiment, the scenario; then the controller) with the seed and the
    overrides: the label most kinds give a trial."""
    knobs = " ".join(f"{k}={thaw(v)}" for k, v in spec.overrides)
    return f"{what} seed {spec.seed}" + (f" {knobs}" if knobs else "")


@dataclass(frozen=True)
class SimpleKind:
    """A kind that is only its runner: no scenario sections, no headline metric, seeded (what
    :func:`register_trial_kind` makes of a bare function)."""

    name: str
    runner: TrialRunner | str
    sections: tuple[str, ...] = ()
    metric: str = ""
    seeded: bool = True

    def check(self, setup: KindSetup) -> KindSetup:
        """``setup`` as given, with one (empty) controller when none is named."""
        return replace(setup, controllers=setup.controllers or ("",))

    def base_data(self, setup: KindSetup) -> dict[str, Any]:
        """No base scenario: the kind reads no scenario section."""
        return {}

    def label(self, spec: TrialSpec) -> str:
        """The kind's name, controller, seed and overrides."""
        who = f" {spec.controller}" if spec.controller else ""
        return spec_label(spec, f"{self.name}{who}")


_KINDS: Registry[Any] = roles.TRIAL_KINDS
"""Kind name -> its :class:`TrialKind` (or its ``"module:attribute"`` until first used)."""

BUILTIN_KINDS = {
    "walk": "morphomove.batch.builtin_kinds:WALK",
    "plan": "morphomove.batch.builtin_kinds:PLAN",
    "flight": "morphomove.batch.builtin_kinds:FLIGHT",
    "compare": "morphomove.batch.builtin_kinds:COMPARE",
}
"""The built-in kinds' descriptions (light: their bodies load when a trial runs)."""

_DESCRIPTIONS = {
    "flight": "one flight experiment flown once with one flight controller on a flight plant",
    "compare": "one scenario planned with every objective (or the flight comparison)",
}
for _name, _entry in BUILTIN_KINDS.items():
    _KINDS.register(_name, _entry, _DESCRIPTIONS.get(_name, ""), replace=True)


def register_trial_kind(
    kind: str, entry: TrialKind | TrialRunner | str, description: str = "", *, replace: bool = False
) -> None:
    """Make trial kind ``kind`` available: a :class:`TrialKind`, its ``"module:attribute"``
    (imported when first used), or a bare runner function (a :class:`SimpleKind`)."""
    if callable(entry) and not hasattr(entry, "runner"):
        _KINDS.register(kind, SimpleKind(kind, entry), description, replace=replace)
    else:
        _KINDS.register(kind, entry, description, replace=replace)


def trial_kinds() -> list[str]:
    """The registered kinds."""
    return _KINDS.names()


def kind_of(kind: str) -> TrialKind:
    """The :class:`TrialKind` named ``kind`` (imported on first use).

    Raises
    ------
    ScenarioError
        On key ``kind``, for an unknown kind (the registry's message).
    """
    found = _KINDS.get(kind)
    if callable(found) and not hasattr(found, "runner"):  # registered as a bare runner
        found = SimpleKind(kind, found)
        _KINDS.register(kind, found, replace=True)
    kind_obj: TrialKind = found
    return kind_obj


def runner_of(kind: str) -> TrialRunner | None:
    """The runner of ``kind`` (its module imported on first use), ``None`` if unknown."""
    if kind not in _KINDS:
        return None
    runner = kind_of(kind).runner
    if isinstance(runner, str):
        module, _, attribute = runner.partition(":")
        loaded: TrialRunner = getattr(importlib.import_module(module), attribute)
        return loaded
    return runner


def label_of(spec: TrialSpec) -> str:
    """The progress label of ``spec`` (its kind's :meth:`~TrialKind.label`)."""
    if spec.kind not in _KINDS:
        return spec_label(spec, spec.kind)
    return kind_of(spec.kind).label(spec)


def run_trial(spec: TrialSpec) -> TrialResult:
    """Run one trial of any kind; an unknown kind is a failed result, like any failure."""
    runner = runner_of(spec.kind)
    if runner is None:
        return guarded(spec, _unknown)
    return runner(spec)


def trial_runner(specs: Sequence[TrialSpec]) -> TrialRunner:
    """The function to map over ``specs``: their kind's runner when they share one (the
    workers then import only that kind's module), else :func:`run_trial`."""
    kinds = {s.kind for s in specs}
    if len(kinds) == 1:
        return runner_of(kinds.pop()) or run_trial
    return run_trial


def _unknown(spec: TrialSpec) -> tuple[str, dict[str, float | int], None]:
    """The failure of a trial whose kind has no runner: the registry's unknown-name error."""
    _KINDS.check(spec.kind)
    raise AssertionError(f"trial kind {spec.kind!r} is registered but has no runner")
