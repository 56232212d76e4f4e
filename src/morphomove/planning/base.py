"""The planner dispatcher: ``plan(scenario, objective)`` picks a planner by objective name.

:data:`PLANNERS` maps an objective (``planner.objective`` in the scenario file) onto a function
``Scenario -> Plan``. ``"paper"`` is the paper's Algorithm 1
(:func:`morphomove.planning.algorithm1.plan_bimodal`). Other objectives (``energy``, ``time``,
``distance``) are added with :func:`register_planner`, or by adding an entry below.

This module imports nothing heavy, so the CLI can read the registry's names to build its
``--objective`` choices without loading numba; each entry imports its planner when called.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

from morphomove.errors import ScenarioError

if TYPE_CHECKING:
    from morphomove.planning.plan import Plan
    from morphomove.world.scenario import Scenario

PlannerFn = Callable[["Scenario"], "Plan"]


def _paper(scenario: Scenario) -> Plan:
    """Algorithm 1 (walk where possible, fly over what cannot be walked around)."""
    from morphomove.planning.algorithm1 import plan_bimodal

    return plan_bimodal(scenario)


def _modal(objective: str) -> PlannerFn:
    """The optimal (cell, mode) search of :mod:`morphomove.planning.optimal` for ``objective``."""

    def run(scenario: Scenario) -> Plan:
        from morphomove.planning.optimal import plan_scenario

        return plan_scenario(scenario, objective)

    run.__doc__ = f"Optimal walk/fly route minimising {objective} (issue 6)."
    return run


PLANNERS: dict[str, PlannerFn] = {
    "paper": _paper,
    "energy": _modal("energy"),
    "time": _modal("time"),
    "distance": _modal("distance"),
}
"""Objective name -> planner. Entries import their planner lazily."""


def register_planner(name: str, fn: PlannerFn) -> None:
    """Add (or replace) the planner for objective ``name``."""
    PLANNERS[name] = fn


def plan(scenario: Scenario, objective: str | None = None) -> Plan:
    """Plan a scenario with the planner of ``objective``.

    Parameters
    ----------
    scenario : Scenario
    objective : str, optional
        A key of :data:`PLANNERS`; defaults to the scenario's ``planner.objective``.

    Raises
    ------
    ScenarioError
        On key ``planner.objective`` when no planner is registered for the objective.
    NoPathError
        When the planner finds no route.
    """
    name = scenario.spec.planner.objective if objective is None else objective
    fn = PLANNERS.get(name)
    if fn is None:
        raise ScenarioError(
            f"no planner for objective {name!r}; available: {', '.join(sorted(PLANNERS))}",
            "planner.objective",
        )
    result = fn(scenario)
    if "energy_j" not in result.extras:  # every plan reports its cost under the energy model
        from morphomove.planning.costs import plan_extras

        result.extras.update(plan_extras(result, scenario.params))
    return result
