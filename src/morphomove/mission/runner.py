"""The mission loop: plan, execute piece by piece, sense, repair, go on.

As in the paper's Unity mission (Section VI, Figs. 9-11): the planner (Algorithm 1 for the
``paper`` objective) splits the route into walk and fly segments; each walk segment is followed
by the MPC walk follower, each fly segment by the plant's flight with the flight controller,
landing at its end when walking follows.

One loop serves a known map and a map that changes. Each round:

1. the obstacle sensor looks along the route for the first point where an unseen hidden
   obstacle would come into view (:class:`~morphomove.mission.sensing.ObstacleSensor`; the null
   sensor of a known map never sees one, so the first round is the whole mission);
2. the route is executed up to that point (:mod:`morphomove.mission.segments`), hovering if it
   lies in a flight; every pose is checked against the true obstacles
   (:mod:`morphomove.mission.termination`);
3. the sighting's obstacles join the map and the planner repairs the route from where the
   robot actually is (:meth:`morphomove.planning.base.Planner.repair`).

The robot starts standing at the scenario's start; each round's route starts where the robot is
(not at its cell's centre) and the last piece ends at the scenario's goal (in place of the goal
cell's centre when that is within a cell, so there is no little step back at the end).

:func:`run_mission` takes the scenario, one :class:`~morphomove.mission.options.MissionOptions`
(the roles, each an object or a registry name, and the limits) and optionally one
:class:`~morphomove.mission.options.MissionHooks` (the callbacks). It sets the mission up
(:func:`~morphomove.mission.setup.prepare_mission`), plans the first route, executes the rounds
(:class:`~morphomove.mission.loop.MissionLoop`) and groups the result
(:class:`~morphomove.mission.results.MissionResult`).

On a plant that declares a clearance (the twin's rotor tips), every round plans with obstacles
inflated by it, revealed ones included; when the start or goal is closer to an obstacle than
that, the largest inflation that keeps them valid is used, and when no route exists with it,
the scenario's own inflation.
"""

from __future__ import annotations

import time
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from morphomove.errors import NoPathError
from morphomove.mission.loop import MissionLoop
from morphomove.mission.metrics import mission_metrics
from morphomove.mission.options import MAX_ROUNDS, MissionHooks, MissionOptions
from morphomove.mission.results import (
    MissionResult,
    PlanRecord,
    RunConfig,
    Trace,
    describe_legs,
    no_route_result,
)
from morphomove.mission.sensing import KnownMap, NullObstacleSensor
from morphomove.mission.setup import MissionRoles, plan_inflated, prepare_mission, wall_budget_s
from morphomove.planning.base import PlanningProblem
from morphomove.planning.costs import plan_extras
from morphomove.planning.plan import Plan
from morphomove.status import ExitStatus
from morphomove.world.scenario import Scenario

if TYPE_CHECKING:
    from morphomove.progress import Say

__all__ = ["MAX_ROUNDS", "MissionHooks", "MissionOptions", "run_mission"]


def _quiet(_text: str) -> None:
    return None


def run_mission(
    scenario: Scenario,
    options: MissionOptions | None = None,
    hooks: MissionHooks | None = None,
) -> MissionResult:
    """Plan ``scenario`` and execute it on a plant (module docstring).

    Parameters
    ----------
    scenario : Scenario
    options : the plant, planner, walk and flight controllers, obstacle sensor, seed,
        disturbance, sensor, horizon and limits (:class:`~morphomove.mission.options.
        MissionOptions`; ``None``: every default, the twin plant)
    hooks : progress lines and the plant and first-plan callbacks
        (:class:`~morphomove.mission.options.MissionHooks`; ``None``: none)

    Returns
    -------
    MissionResult
        Status ``no_path`` (no plan, no poses) when no first route exists.

    Raises
    ------
    ScenarioError
        A start above the ground; a sensor range not beyond the planning inflation; an unknown
        role name.
    TypeError
        ``options`` is not a :class:`~morphomove.mission.options.MissionOptions` (e.g. a plant
        name in the place of the options of earlier versions).
    """
    t_wall = time.perf_counter()
    opts = _checked(options)
    hooks = hooks if hooks is not None else MissionHooks()
    say = hooks.progress or _quiet
    roles = prepare_mission(scenario, opts, hooks.on_plant, say)
    try:
        planned, first = _plan(scenario, roles, say)
    except NoPathError as exc:  # the result says it (the CLI prints it once, as its error)
        return no_route_result(_config(scenario, roles, opts, t_wall), str(exc))
    if hooks.on_plan is not None:
        hooks.on_plan(first)
    mission = _execute(scenario, roles, planned, first, opts, say)
    inflation_m = planned.spec.planner.inflation_m
    config = _config(scenario, roles, opts, t_wall)
    return _result(scenario, roles, mission, inflation_m, config)


def _plan(scenario: Scenario, roles: MissionRoles, say: Say) -> tuple[Scenario, Plan]:
    """The first route, with obstacles inflated as :func:`~morphomove.mission.setup.
    plan_inflated` does: ``(scenario as planned, plan)``; raises :class:`NoPathError`."""
    roles.planner.warm_up()
    return plan_inflated(
        scenario,
        roles.inflation_m,
        lambda sc: roles.planner.plan(PlanningProblem.from_scenario(sc)),
        say,
    )


def _execute(
    scenario: Scenario,
    roles: MissionRoles,
    planned: Scenario,
    first: Plan,
    options: MissionOptions,
    say: Say,
) -> MissionLoop:
    """Run the rounds of the mission from the ``first`` plan on the map as ``planned``, within
    the wall-clock budget; the loop holds what the run accumulated."""
    say(
        f"planned {scenario.name} ({roles.planner.name}): {describe_legs(first.segments)} "
        f"({first.planning_time_s:.3f} s)"
    )
    budget_s = wall_budget_s(first.length_m) if options.max_wall_s is None else options.max_wall_s
    mission = MissionLoop(
        scenario,
        roles.plant,
        roles.planner,
        roles.walker,
        roles.flyer,
        roles.obstacle_sensor,
        roles.settings,
        say,
        deadline_s=time.perf_counter() + budget_s,
    )
    known = KnownMap(planned, planned.spec.planner.inflation_m)
    mission.run(first, known, options.max_rounds)
    return mission


def _checked(options: object) -> MissionOptions:
    """``options``, or the defaults for ``None``; a clear error for anything else."""
    if options is None:
        return MissionOptions()
    if not isinstance(options, MissionOptions):
        raise TypeError(
            f"run_mission(scenario, options) takes a MissionOptions, not {options!r}: e.g. "
            "run_mission(scenario, MissionOptions(plant='kinematic', seed=0))"
        )
    return options


def _config(
    scenario: Scenario, roles: MissionRoles, options: MissionOptions, t_wall: float
) -> RunConfig:
    """What the run ran with, as its plant declares it (with the scenario's whole
    ``simulator:`` section), and its wall time so far."""
    declared = roles.plant.capabilities
    simulator = {
        **scenario.spec.simulator.model_dump(mode="json"),
        "sensor": declared.sensor or scenario.spec.simulator.sensor,
        "disturbance": declared.disturbance or scenario.spec.simulator.disturbance,
    }
    built_with = getattr(roles.plant, "configuration", None)  # a plant may say more
    if callable(built_with):
        simulator.update(built_with())
    return RunConfig(
        sim=declared.name,
        seed=options.seed,
        sensor=declared.sensor,
        disturbance=declared.disturbance,
        flight_controller=declared.flight_controller,
        wall_time_s=time.perf_counter() - t_wall,
        simulator=simulator,
    )


def _result(
    scenario: Scenario,
    roles: MissionRoles,
    mission: MissionLoop,
    inflation_m: float,
    config: RunConfig,
) -> MissionResult:
    """The grouped result of a mission that ran its rounds (``inflation_m``: as planned)."""
    goal_dist = float(np.linalg.norm(mission.poses[-1].xy - np.asarray(scenario.goal[:2])))
    walks = [r.metrics for r in mission.runs if r.metrics is not None]
    along = walks[-1].along_track_final_m if walks else 0.0  # where the last walk ended
    travelled = Plan(tuple(mission.executed), 0, 0.0, roles.planner.name)
    plans = PlanRecord(
        first=mission.plans[0],
        rounds=tuple(mission.plans),
        executed=replace(travelled, extras=plan_extras(travelled, scenario.params)),
        replans=tuple(mission.replans),
        objective=roles.planner.name,
        replan=not isinstance(roles.obstacle_sensor, NullObstacleSensor),
        inflation_m=inflation_m,
        hidden_boxes=scenario.hidden_boxes,
    )
    return MissionResult(
        status=mission.status,
        plan=plans,
        trace=Trace(mission.poses, mission.runs, mission.modes),
        metrics=mission_metrics(mission.cycle_err, mission.all_err, goal_dist, along),
        events=mission.events,
        config=config,
        message=mission.message if mission.status is not ExitStatus.REACHED else "",
        scenario=scenario,
    )
