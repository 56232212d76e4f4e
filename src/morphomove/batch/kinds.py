"""The registry of trial kinds: which function runs a trial of each kind.

A batch maps its kind's function (:func:`trial_runner`) over its specs, so a worker unpickles
(and imports) only that kind's module: a walk batch's workers never load the planners. The
built-in kinds are registered by name (``"module:function"``) and imported on first use, so
the process that dispatches a batch imports only the kinds it runs too.
:func:`run_trial` runs a spec of any kind (in this process, or for a mixed batch).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from morphomove import roles
from morphomove.batch.trial import TrialResult, TrialSpec, guarded
from morphomove.registry import Registry

TrialRunner = Callable[[TrialSpec], TrialResult]
"""A kind's trial function: picklable by reference (a module-level function)."""

_RUNNERS: Registry[TrialRunner] = roles.TRIAL_KINDS
"""Kind -> its runner, or the runner's ``"module:function"`` until first used."""


def register_trial_kind(kind: str, runner: TrialRunner | str) -> None:
    """Make ``runner`` run the trials of kind ``kind``: a module-level function (so that the
    workers of every backend can unpickle it), or its ``"module:function"`` name, imported
    when a trial of the kind first runs."""
    _RUNNERS.register(kind, runner)


def trial_kinds() -> list[str]:
    """The registered kinds."""
    return _RUNNERS.names()


def runner_of(kind: str) -> TrialRunner | None:
    """The runner of ``kind`` (its module imported on first use), ``None`` if unknown."""
    return _RUNNERS.find(kind)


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
    _RUNNERS.check(spec.kind)
    raise AssertionError(f"trial kind {spec.kind!r} is registered but has no runner")
