"""The scenarios the trial kinds' overrides apply to, and the sections they may set.

Kept apart from the kinds' bodies (:mod:`~morphomove.batch.walk`, :mod:`~morphomove.batch.plan`)
so that checking a sweep up front imports neither the walk plants nor the planners.
"""

from __future__ import annotations

from typing import Any

from morphomove.world.scenario import load_scenario

WALK_SECTIONS = ("robot", "controller", "simulator")
"""Scenario sections a ``walk`` trial's overrides may set (the rest do not reach a walk)."""

WALK_SCENARIO: dict[str, Any] = {
    "name": "experiment",
    "world": {"size_m": [4.0, 3.0, 1.0], "resolution_m": 0.1},
    "start": [0.5, 0.5, 0.0],
    "goal": [3.5, 0.5, 0.0],
}
"""The scenario a ``walk`` trial's overrides are applied to: its world, start and goal are
never used (the experiment's path is the route); only its ``robot:``, ``controller:`` and
``simulator:`` sections (the schema's defaults unless overridden) reach the walk."""

PLAN_SECTIONS = ("world", "start", "goal", "planner", "robot", "controller")
"""Scenario sections a ``plan`` trial's overrides may set."""


def plan_scenario_data(source: str) -> dict[str, Any]:
    """The scenario file ``source`` (a built-in name or a path) as a mapping, validated: the
    base of a ``plan`` trial.

    Raises
    ------
    ScenarioError
        When it does not load (missing file, invalid scenario).
    """
    scenario = load_scenario(source)
    data: dict[str, Any] = scenario.spec.model_dump(mode="json", exclude_unset=True)
    return data
