"""One trial: a :class:`TrialSpec` in, a :class:`TrialResult` out, both picklable.

A trial is pure and seeded: its result depends only on the spec (the plant's disturbance draws
come from ``spec.seed``), never on which worker runs it or what ran there before, so the same
specs give the same numbers on every backend (:mod:`morphomove.batch.backends`) and for any
number of workers. A failing trial is not raised: the failure is the result (``status``
``"failed"``, the error's class and message, the exit code the command line would give;
:func:`guarded`).

Each kind of trial (:mod:`morphomove.batch.kinds`, the built-ins in
:mod:`morphomove.batch.builtin_kinds`) has its own module, so that a worker imports only what
its kind needs; :func:`morphomove.batch.kinds.run_trial` runs a spec of any kind. The overrides a
spec carries (:data:`Override`, :func:`apply_overrides`, :func:`freeze`, :func:`thaw`) are those of
:mod:`morphomove.world.overrides`, named here too.
"""

from __future__ import annotations

import functools
import hashlib
import json
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

from morphomove.errors import MorphoMoveError
from morphomove.world.overrides import Override, apply_overrides, freeze, thaw

__all__ = [
    "TIMING_COLUMNS",
    "Outcome",
    "Override",
    "TrialFailedError",
    "TrialResult",
    "TrialSpec",
    "apply_overrides",
    "freeze",
    "guarded",
    "thaw",
]

TIMING_COLUMNS = ("elapsed_s", "planning_time_s")
"""Result fields measured on the clock: the only ones that differ between two runs of the same
trial (a busy machine, another worker beside it)."""


@dataclass(frozen=True)
class TrialSpec:
    """Everything one trial depends on (picklable, hashable; :attr:`spec_hash` names it).

    Attributes
    ----------
    kind : a registered trial kind (:func:`~morphomove.batch.kinds.trial_kinds`: ``walk``,
        ``plan``, ``flight``, ``compare``, ...)
    seed : the plant's seed (``walk``, ``flight``: its disturbance draws)
    controller : the walk controller (``walk``) or flight controller (``flight``)
    sim : the plant kind (``walk``, ``flight``)
    experiment : the experiment (``walk``: ``straight-line`` or ``complex-xy``; ``flight``: a
        flight experiment)
    scenario : the scenario planned (``plan``, ``compare``: a built-in name or a file)
    overrides : ``(dotted key, value)`` pairs applied to the scenario
    disturbance, sensor : the plant's level and sensor (``None``: the scenario's
        ``simulator:`` section)
    cause : the one disturbance cause turned on (``None``: every cause of the level)
    options : ``(name, value)`` settings of the kind that are not scenario keys (``compare``:
        its objectives); left out of :meth:`to_json` when empty, so that the hashes of the
        kinds that take none do not change
    keep_run : keep the whole run (log, trajectory; ``compare``: its row) in the result, not
        only its metrics
    """

    kind: str = "walk"
    seed: int = 0
    controller: str = "mpc"
    sim: str = "kinematic"
    experiment: str = "straight-line"
    scenario: str | None = None
    overrides: tuple[Override, ...] = ()
    disturbance: str | None = None
    sensor: str | None = None
    cause: str | None = None
    options: tuple[Override, ...] = ()
    keep_run: bool = field(default=False, compare=False)

    def to_json(self) -> dict[str, Any]:
        """The spec as plain data (``keep_run``, which does not change the numbers, left out)."""
        d = asdict(self)
        d.pop("keep_run")
        d["overrides"] = {k: thaw(v) for k, v in self.overrides}
        if self.options:
            d["options"] = {k: thaw(v) for k, v in self.options}
        else:
            d.pop("options")
        return d

    @functools.cached_property
    def spec_hash(self) -> str:
        """A 16-hex-digit SHA-256 digest of :meth:`to_json` (the key a resumed sweep skips
        finished trials by; computed once per spec, which is immutable)."""
        text = json.dumps(self.to_json(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


@dataclass(frozen=True, eq=False)
class TrialResult:
    """What one trial gave.

    Attributes
    ----------
    spec : the trial
    status : ``ok`` (the trial ran to its end, whatever its outcome) or ``failed`` (an error)
    outcome : ``walk``, ``flight``: the run's status (``reached``, ``timed_out``...);
        ``plan``: ``ok`` or ``no_path``; empty when failed
    metrics : the numbers (``walk``: the tracking metrics, cycles, MPC solves; ``plan``:
        energy, time, length, expanded nodes, planning time; ``flight``: the flight metrics)
    message : the error (``"ControlError: ..."``) when failed
    exit_code : the command line's exit code for that error (0 when ok)
    elapsed_s : wall time of the trial [s]
    run : the whole run (an ``ExperimentRun``, a ``FlightExperimentRun``, a compare row),
        when ``spec.keep_run``
    """

    spec: TrialSpec
    status: str
    outcome: str = ""
    metrics: dict[str, Any] = field(default_factory=dict)
    message: str = ""
    exit_code: int = 0
    elapsed_s: float = 0.0
    run: Any = None

    @property
    def ok(self) -> bool:
        """Whether the trial ran to its end."""
        return self.status == "ok"


class TrialFailedError(MorphoMoveError):
    """A trial of a batch that needs every trial (a table over seeds) failed; the command line
    exits with the code the trial's own error carries."""

    def __init__(self, result: TrialResult) -> None:
        super().__init__(result.message.split(": ", 1)[-1])
        self.exit_code = result.exit_code
        self.result = result


Outcome = tuple[str, dict[str, Any], Any]
"""What a kind's body returns: the outcome, the metrics and the whole run (kept when
``spec.keep_run``)."""


def guarded(spec: TrialSpec, body: Callable[[TrialSpec], Outcome]) -> TrialResult:
    """``body(spec)`` as a :class:`TrialResult`, timed; an exception becomes a failed result
    (the trial's failure is its result; the batch goes on)."""
    t0 = time.perf_counter()
    try:
        outcome, metrics, run = body(spec)
    except Exception as exc:
        code = exc.exit_code if isinstance(exc, MorphoMoveError) else 1
        return TrialResult(
            spec,
            "failed",
            message=f"{type(exc).__name__}: {exc}",
            exit_code=code,
            elapsed_s=time.perf_counter() - t0,
        )
    return TrialResult(
        spec,
        "ok",
        outcome,
        metrics,
        elapsed_s=time.perf_counter() - t0,
        run=run if spec.keep_run else None,
    )
