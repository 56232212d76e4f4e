"""One trial: a :class:`TrialSpec` in, a :class:`TrialResult` out, both picklable.

:func:`run_trial` is the one function every batch runs (``experiment paper-table``, the
ablation, ``sweep``), in this process or in a worker of any backend
(:mod:`morphomove.batch.backends`). It is pure and seeded: the result depends only on the spec
(the plant's disturbance draws come from ``spec.seed``), never on which worker runs it or what
ran there before, so the same specs give the same numbers on every backend and for any number
of workers. It never raises for a failing trial: the failure is the result (``status``
``"failed"``, the error's class and message, the exit code the command line would give).

Two kinds of trial:

* ``walk``: one of the paper's experiment paths (:data:`morphomove.mission.experiments.PATHS`)
  walked once with one walk controller on a plant
  (:func:`~morphomove.mission.experiments.run_experiment`); the scenario overrides set the
  ``robot:``, ``controller:`` and ``simulator:`` sections (the world of the experiment is
  fixed: :data:`WALK_SCENARIO`).
* ``plan``: a scenario (a built-in name or a file) with the overrides applied, planned once
  (:func:`morphomove.planning.base.plan`) and checked
  (:func:`~morphomove.planning.validate.validate_plan`); a scenario with no route is a
  completed trial of outcome ``no_path``.

What is built once per worker process (module-level caches of this module, keyed by what they
depend on): the walk controllers (:func:`_walker`: the MPC's CasADi solver is built once per
controller name, robot and MPC settings, and reset by ``start`` at every walk, so reuse does not
change the numbers), the parsed walk settings (:func:`_walk_setup`) and the loaded planning
kernels (:func:`warm_up_planners`; numba compiles them once per installation, ``cache=True``,
and a worker loads them from that disk cache).
"""

from __future__ import annotations

import copy
import functools
import hashlib
import json
import time
from collections.abc import Iterable
from dataclasses import asdict, dataclass, field
from typing import Any

from morphomove.control.base import (
    WalkController,
    WalkSettings,
    make_walk_controller,
    walk_settings,
)
from morphomove.control.mpc import MPCConfig
from morphomove.errors import MorphoMoveError, NoPathError, ScenarioError
from morphomove.mission.experiments import ExperimentRun, run_experiment
from morphomove.planning.base import plan
from morphomove.planning.validate import validate_plan
from morphomove.robot import MorphoGearParams
from morphomove.world.scenario import Scenario, load_scenario, parse_scenario

TRIAL_KINDS = ("walk", "plan")
"""The kinds of trial :func:`run_trial` runs."""

WALK_SECTIONS = ("robot", "controller", "simulator")
"""Scenario sections a ``walk`` trial's overrides may set (the rest do not reach a walk)."""

PLAN_SECTIONS = ("world", "start", "goal", "planner", "robot", "controller")
"""Scenario sections a ``plan`` trial's overrides may set."""

WALK_SCENARIO: dict[str, Any] = {
    "name": "experiment",
    "world": {"size_m": [4.0, 3.0, 1.0], "resolution_m": 0.1},
    "start": [0.5, 0.5, 0.0],
    "goal": [3.5, 0.5, 0.0],
}
"""The scenario a ``walk`` trial's overrides are applied to: its world, start and goal are
never used (the experiment's path is the route); only its ``robot:``, ``controller:`` and
``simulator:`` sections (the schema's defaults unless overridden) reach the walk."""

TIMING_COLUMNS = ("elapsed_s", "planning_time_s")
"""Result fields measured on the clock: the only ones that differ between two runs of the same
trial (a busy machine, another worker beside it)."""

Override = tuple[str, Any]
"""A dotted scenario key and its value (``("controller.horizon", 5)``)."""


def freeze(value: Any) -> Any:
    """``value`` with every list turned into a tuple and every mapping into a tuple of sorted
    pairs (hashable, for a frozen :class:`TrialSpec`)."""
    if isinstance(value, dict):
        return tuple(sorted((str(k), freeze(v)) for k, v in value.items()))
    if isinstance(value, list | tuple):
        return tuple(freeze(v) for v in value)
    return value


def thaw(value: Any) -> Any:
    """The YAML form of a :func:`freeze` d value (tuples back to lists)."""
    if isinstance(value, tuple):
        return [thaw(v) for v in value]
    return value


def apply_overrides(data: dict[str, Any], overrides: Iterable[Override]) -> dict[str, Any]:
    """A deep copy of the scenario mapping ``data`` with each dotted key set to its value
    (missing sections are created: ``controller.horizon`` on a file with no ``controller:``).

    Raises
    ------
    ScenarioError
        On the key, when a part of its path is a value, not a section (``start.x``).
    """
    out = copy.deepcopy(data)
    for key, value in overrides:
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


@dataclass(frozen=True)
class TrialSpec:
    """Everything one trial depends on (picklable, hashable; :attr:`spec_hash` names it).

    Attributes
    ----------
    kind : ``walk`` or ``plan`` (:data:`TRIAL_KINDS`)
    seed : the plant's seed (``walk``: its disturbance draws)
    controller : the walk controller (``walk``)
    sim : the plant kind (``walk``)
    experiment : the experiment path (``walk``: ``straight-line`` or ``complex-xy``)
    scenario : the scenario planned (``plan``: a built-in name or a file)
    overrides : ``(dotted key, value)`` pairs applied to the scenario
    disturbance, sensor : the plant's level and sensor (``None``: the scenario's
        ``simulator:`` section)
    cause : the one disturbance cause turned on (``None``: every cause of the level)
    keep_run : keep the whole walk (log, trajectory) in the result, not only its metrics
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
    keep_run: bool = field(default=False, compare=False)

    def to_json(self) -> dict[str, Any]:
        """The spec as plain data (``keep_run``, which does not change the numbers, left out)."""
        d = asdict(self)
        d.pop("keep_run")
        d["overrides"] = {k: thaw(v) for k, v in self.overrides}
        return d

    @property
    def spec_hash(self) -> str:
        """A 16-hex-digit SHA-256 digest of :meth:`to_json` (the key a resumed sweep skips
        finished trials by)."""
        text = json.dumps(self.to_json(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]

    def label(self) -> str:
        """A short human-readable name (progress lines)."""
        what = self.experiment if self.kind == "walk" else str(self.scenario)
        knobs = " ".join(f"{k}={thaw(v)}" for k, v in self.overrides)
        who = f" {self.controller}" if self.kind == "walk" else ""
        return f"{what}{who} seed {self.seed}" + (f" {knobs}" if knobs else "")


@dataclass(frozen=True, eq=False)
class TrialResult:
    """What one trial gave.

    Attributes
    ----------
    spec : the trial
    status : ``ok`` (the trial ran to its end, whatever its outcome) or ``failed`` (an error)
    outcome : ``walk``: the walk's status (``reached``, ``timed_out``...); ``plan``: ``ok`` or
        ``no_path``; empty when failed
    metrics : the numbers (``walk``: the tracking metrics, cycles, MPC solves; ``plan``:
        energy, time, length, expanded nodes, planning time)
    message : the error (``"ControlError: ..."``) when failed
    exit_code : the command line's exit code for that error (0 when ok)
    elapsed_s : wall time of the trial [s]
    run : the whole walk, when ``spec.keep_run``
    """

    spec: TrialSpec
    status: str
    outcome: str = ""
    metrics: dict[str, float | int] = field(default_factory=dict)
    message: str = ""
    exit_code: int = 0
    elapsed_s: float = 0.0
    run: ExperimentRun | None = None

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


def run_trial(spec: TrialSpec) -> TrialResult:
    """Run one trial; a failure is returned as a result, never raised (module docstring)."""
    t0 = time.perf_counter()
    try:
        if spec.kind == "walk":
            outcome, metrics, run = _walk(spec)
        elif spec.kind == "plan":
            outcome, metrics = _plan(spec)
            run = None
        else:
            raise ScenarioError(
                f"unknown trial kind {spec.kind!r}; choose one of {', '.join(TRIAL_KINDS)}",
                "kind",
            )
    except Exception as exc:  # the trial's failure is its result; the batch goes on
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


@functools.lru_cache(maxsize=256)
def _walk_setup(overrides: tuple[Override, ...]) -> tuple[Scenario, WalkSettings]:
    """The walk scenario with ``overrides`` and its walk settings (cached per worker)."""
    scenario = parse_scenario(apply_overrides(WALK_SCENARIO, overrides), "<trial>")
    return scenario, walk_settings(scenario.spec.controller, scenario.params)


_WALKERS: dict[tuple[str, MorphoGearParams, MPCConfig], WalkController] = {}
"""The walk controllers of this worker process, built once each."""


def _walker(name: str, params: MorphoGearParams, mpc: MPCConfig) -> WalkController:
    """Walk controller ``name`` for ``params`` and ``mpc``, built on first use in this process."""
    key = (name, params, mpc)
    if key not in _WALKERS:
        _WALKERS[key] = make_walk_controller(name, params, mpc)
    return _WALKERS[key]


def _walk(spec: TrialSpec) -> tuple[str, dict[str, float | int], ExperimentRun]:
    scenario, settings = _walk_setup(spec.overrides)
    sim_spec = scenario.spec.simulator
    run = run_experiment(
        spec.experiment,
        spec.controller,
        spec.sim,
        spec.seed,
        spec.disturbance or sim_spec.disturbance,
        scenario.params,
        walker=_walker(spec.controller, scenario.params, settings.mpc),
        settings=settings,
        sensor=spec.sensor or sim_spec.sensor,
        cause=spec.cause,
    )
    metrics: dict[str, float | int] = dict(run.metrics.to_json())
    metrics["cycles"] = len(run.log.substeps_m)
    metrics["mpc_solves"] = len(run.log.solve_times_s)
    return run.log.status.value, metrics, run


_planners_warm = False
"""Whether this process has loaded the planning kernels (:func:`warm_up_planners`)."""

WARM_UP_OBJECTIVES = ("paper", "energy", "time", "distance")
"""The planners :func:`warm_up_planners` runs once (every numba kernel they use)."""


def warm_up_planners() -> None:
    """Load (or, the first time on an installation, compile) the planning kernels once in this
    process, by planning a tiny scenario with every built-in planner, so that no trial's
    ``planning_time_s`` includes the loading."""
    global _planners_warm
    if _planners_warm:
        return
    tiny = parse_scenario(
        {
            "world": {
                "size_m": [1.0, 1.0, 0.5],
                "resolution_m": 0.1,
                "obstacles": [{"box": {"min": [0.5, 0.0, 0.0], "max": [0.6, 1.0, 0.2]}}],
            },
            "start": [0.2, 0.5, 0.0],
            "goal": [0.8, 0.5, 0.0],
        }
    )
    for objective in WARM_UP_OBJECTIVES:
        plan(tiny, objective)
    _planners_warm = True


@functools.lru_cache(maxsize=32)
def _base_scenario(source: str) -> dict[str, Any]:
    """The mapping of scenario ``source`` (a built-in name or a file), read once per worker."""
    return plan_scenario_data(source)


def plan_scenario_data(source: str) -> dict[str, Any]:
    """The scenario file ``source`` (a built-in name or a path) as a mapping, validated.

    Raises
    ------
    ScenarioError
        When it does not load (missing file, invalid scenario).
    """
    scenario = load_scenario(source)
    data: dict[str, Any] = scenario.spec.model_dump(mode="json", exclude_unset=True)
    return data


def _plan(spec: TrialSpec) -> tuple[str, dict[str, float | int]]:
    if spec.scenario is None:
        raise ScenarioError("a plan trial needs a scenario", "scenario")
    warm_up_planners()
    data = apply_overrides(_base_scenario(spec.scenario), spec.overrides)
    scenario = parse_scenario(data, spec.scenario)
    try:
        p = plan(scenario)
    except NoPathError:
        return "no_path", {}
    validate_plan(p, scenario.grid, scenario.start, scenario.goal, index=scenario.index)
    return "ok", {
        "energy_j": float(p.extras["energy_j"]),
        "time_s": float(p.extras["time_s"]),
        "length_m": float(p.length_m),
        "expanded_nodes": int(p.expanded_nodes),
        "planning_time_s": float(p.planning_time_s),
    }
