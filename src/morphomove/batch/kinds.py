"""The registry of trial kinds: which function runs a trial of each kind.

A batch maps its kind's function (:func:`trial_runner`) over its specs, so a worker unpickles
(and imports) only that kind's module: a walk batch's workers never load the planners.
:func:`run_trial` runs a spec of any kind (in this process, or for a mixed batch).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from morphomove.batch.plan import run_plan_trial
from morphomove.batch.trial import TrialResult, TrialSpec, guarded
from morphomove.batch.walk import run_walk_trial
from morphomove.errors import ScenarioError

TrialRunner = Callable[[TrialSpec], TrialResult]
"""A kind's trial function: picklable by reference (a module-level function)."""

_RUNNERS: dict[str, TrialRunner] = {"walk": run_walk_trial, "plan": run_plan_trial}


def register_trial_kind(kind: str, runner: TrialRunner) -> None:
    """Make ``runner`` run the trials of kind ``kind`` (a module-level function, so that the
    workers of every backend can unpickle it)."""
    _RUNNERS[kind] = runner


def trial_kinds() -> list[str]:
    """The registered kinds."""
    return list(_RUNNERS)


def run_trial(spec: TrialSpec) -> TrialResult:
    """Run one trial of any kind; an unknown kind is a failed result, like any failure."""
    runner = _RUNNERS.get(spec.kind)
    if runner is None:
        return guarded(spec, _unknown)
    return runner(spec)


def trial_runner(specs: Sequence[TrialSpec]) -> TrialRunner:
    """The function to map over ``specs``: their kind's runner when they share one (the
    workers then import only that kind's module), else :func:`run_trial`."""
    kinds = {s.kind for s in specs}
    if len(kinds) == 1:
        return _RUNNERS.get(kinds.pop(), run_trial)
    return run_trial


def _unknown(spec: TrialSpec) -> tuple[str, dict[str, float | int], None]:
    raise ScenarioError(
        f"unknown trial kind {spec.kind!r}; choose one of {', '.join(_RUNNERS)}", "kind"
    )
