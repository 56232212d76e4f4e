"""``plan`` trials: a scenario (a built-in name or a file) with the overrides applied, planned
once (:func:`morphomove.planning.base.plan`) and checked
(:func:`~morphomove.planning.validate.validate_plan`); a scenario with no route is a completed
trial of outcome ``no_path``.

Once per worker process: the planning kernels are loaded (:func:`warm_up_planners`; numba
compiles them once per installation, ``cache=True``, and a worker loads them from that disk
cache) before the first plan, so that no trial's ``planning_time_s`` includes the loading, and
each base scenario file is read once (:func:`_base_scenario`).
"""

from __future__ import annotations

import functools
from typing import Any

from morphomove.batch.bases import plan_scenario_data
from morphomove.batch.trial import Outcome, TrialResult, TrialSpec, apply_overrides, guarded
from morphomove.errors import NoPathError, ScenarioError
from morphomove.planning.base import plan
from morphomove.planning.validate import validate_plan
from morphomove.world.scenario import parse_scenario

WARM_UP_OBJECTIVES = ("paper", "energy", "time", "distance")
"""The planners :func:`warm_up_planners` runs once (every numba kernel they use)."""

_planners_warm = False
"""Whether this process has loaded the planning kernels (:func:`warm_up_planners`)."""


def run_plan_trial(spec: TrialSpec) -> TrialResult:
    """Run one ``plan`` trial (a failure is the result, :func:`~morphomove.batch.trial.guarded`)."""
    return guarded(spec, _plan)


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
    """The mapping of scenario ``source``, read once per worker."""
    return plan_scenario_data(source)


def _plan(spec: TrialSpec) -> Outcome:
    if spec.kind != "plan" or spec.scenario is None:
        raise ScenarioError("a plan trial needs a scenario", "scenario")
    warm_up_planners()
    data = apply_overrides(_base_scenario(spec.scenario), spec.overrides)
    scenario = parse_scenario(data, spec.scenario)
    try:
        p = plan(scenario)
    except NoPathError:
        return "no_path", {}, None
    validate_plan(p, scenario.grid, scenario.start, scenario.goal, index=scenario.index)
    metrics: dict[str, float | int] = {
        "energy_j": float(p.extras["energy_j"]),
        "time_s": float(p.extras["time_s"]),
        "length_m": float(p.length_m),
        "expanded_nodes": int(p.expanded_nodes),
        "planning_time_s": float(p.planning_time_s),
    }
    return "ok", metrics, None
