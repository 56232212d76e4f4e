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

On a plant that declares a clearance (the twin's rotor tips), every round plans with obstacles
inflated by it, revealed ones included; when the start or goal is closer to an obstacle than
that, the largest inflation that keeps them valid is used, and when no route exists with it,
the scenario's own inflation.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from morphomove.control.base import FlightController, WalkController, walk_settings
from morphomove.errors import NoPathError, ScenarioError
from morphomove.mission.loop import MissionLoop
from morphomove.mission.metrics import metrics_from_errors
from morphomove.mission.results import (
    MissionResult,
    describe_legs,
)
from morphomove.mission.sensing import (
    KnownMap,
    NullObstacleSensor,
    ObstacleSensor,
)
from morphomove.mission.setup import (
    check_start_on_the_ground,
    default_sensor,
    no_path_result,
    plan_inflated,
    planning_inflation,
    resolve_plant,
    resolve_walker,
    wall_budget_s,
)
from morphomove.planning.base import Planner, PlanningProblem, get_planner
from morphomove.planning.costs import plan_extras
from morphomove.planning.plan import Plan
from morphomove.sim.plant import Plant
from morphomove.sim.sensors import PoseSensor
from morphomove.status import ExitStatus
from morphomove.world.scenario import Scenario

if TYPE_CHECKING:
    from morphomove.progress import Say


MAX_ROUNDS = 50
"""Safety bound on planning rounds (one per sighting)."""


def _quiet(_text: str) -> None:
    return None


def run_mission(
    scenario: Scenario,
    plant: Plant | str | None = None,
    planner: Planner | str | None = None,
    walker: WalkController | str | None = None,
    flyer: FlightController | None = None,
    *,
    obstacle_sensor: ObstacleSensor | None = None,
    seed: int = 0,
    disturbance: str | None = None,
    sensor: str | PoseSensor | None = None,
    horizon: int | None = None,
    flight_controller: str | None = None,
    progress: Say | None = None,
    on_plant: Callable[[Plant], None] | None = None,
    on_plan: Callable[[Plan], None] | None = None,
    max_rounds: int = MAX_ROUNDS,
    max_wall_s: float | None = None,
) -> MissionResult:
    """Plan ``scenario`` and execute it on a plant (module docstring).

    Each role may be given as an object or by its registry name:

    Parameters
    ----------
    scenario : Scenario
    plant : Plant, or a name of :func:`~morphomove.sim.registry.plant_kinds` (default
        ``twin``), built from the true world (hidden obstacles included) with ``seed``,
        ``disturbance`` and ``sensor``
    disturbance, sensor : the plant's disturbance level and sensor (a name of
        :func:`~morphomove.sim.sensors.sensor_names` or a sensor); ``None``: the scenario's
        ``simulator:`` section (``default``, ``mocap``). Ignored for a plant given as an object
    planner : Planner, or a name of :func:`~morphomove.planning.base.planner_names`
        (default: the scenario's ``planner.objective``)
    walker : WalkController, or a name of
        :func:`~morphomove.control.base.walk_controller_names` (default ``mpc``)
    flyer : FlightController for the plant's flights (default: the plant's own, the one named by
        ``flight_controller``)
    obstacle_sensor : default: a range sensor (``planner.sensor_range_m``) for a scenario with
        ``world.hidden_obstacles``, else the null sensor; pass
        :class:`~morphomove.mission.sensing.NullObstacleSensor` for a blind run
    horizon : MPC horizon (overrides ``controller.horizon``)
    flight_controller : the registered flight controller the plant is built with (overrides
        ``controller.flight``; ignored for a plant given as an object)
    progress : receives one line per segment, event and sighting
    on_plant : called with a plant built here (e.g. to attach a video recorder)
    on_plan : called with the first plan before it is executed (e.g. to draw it in a video)
    max_wall_s : wall-clock budget of the execution [s]; default
        :func:`~morphomove.mission.setup.wall_budget_s` of the first route's length. A mission
        that runs out of it ends ``timed_out`` (a safety net for runs that cannot end, e.g.
        a step length near zero; no built-in scenario comes near it)

    Returns
    -------
    MissionResult
        Status ``no_path`` (no plan, no poses) when no first route exists.

    Raises
    ------
    ScenarioError
        A start above the ground; a sensor range not beyond the planning inflation.
    """
    t_wall = time.perf_counter()
    say = progress or _quiet
    check_start_on_the_ground(scenario)
    hidden = scenario.hidden_boxes
    truth = scenario.true_world() if hidden else scenario
    built = resolve_plant(plant, truth, seed, disturbance, sensor, flight_controller)
    if on_plant is not None and built is not plant:
        on_plant(built)
    sim = built.capabilities.name
    the_planner = (
        planner
        if isinstance(planner, Planner)
        else get_planner(planner or scenario.spec.planner.objective)
    )
    settings = walk_settings(scenario.spec.controller, scenario.params, horizon)
    the_walker = resolve_walker(walker, scenario, settings.mpc)
    seer = obstacle_sensor if obstacle_sensor is not None else default_sensor(scenario)
    infl = planning_inflation(truth, built.capabilities.clearance_m, say)
    range_m = scenario.spec.planner.sensor_range_m
    if hidden and range_m <= infl:
        raise ScenarioError(
            f"sensor range {range_m} m must exceed the planning inflation {infl:.3f} m, or a "
            "hidden obstacle is seen only from inside its inflated cells",
            "planner.sensor_range_m",
        )
    the_planner.warm_up()
    t0 = time.perf_counter()
    try:
        planned, first = plan_inflated(
            scenario, infl, lambda sc: the_planner.plan(PlanningProblem.from_scenario(sc)), say
        )
    except NoPathError as exc:
        say(f"no path: {exc}")
        return no_path_result(exc, sim, seed, time.perf_counter() - t0)
    infl = planned.spec.planner.inflation_m
    if on_plan is not None:
        on_plan(first)
    say(
        f"planned {scenario.name} ({the_planner.name}): {describe_legs(first.segments)} "
        f"({first.planning_time_s:.3f} s)"
    )
    budget_s = wall_budget_s(first.length_m) if max_wall_s is None else max_wall_s
    mission = MissionLoop(
        scenario,
        built,
        the_planner,
        the_walker,
        flyer,
        seer,
        settings,
        say,
        deadline_s=time.perf_counter() + budget_s,
    )
    mission.run(first, KnownMap(planned, infl), max_rounds)
    goal_dist = float(np.linalg.norm(mission.poses[-1].xy - np.asarray(scenario.goal[:2])))
    walks = [r.metrics for r in mission.runs if r.metrics is not None]
    along = walks[-1].along_track_final_m if walks else 0.0  # where the last walk ended
    travelled = Plan(tuple(mission.executed), 0, 0.0, the_planner.name)
    return MissionResult(
        status=mission.status,
        plan=mission.plans[0],
        poses=mission.poses,
        events=mission.events,
        modes_executed=mission.modes,
        segments=mission.runs,
        metrics=metrics_from_errors(mission.cycle_err, mission.all_err, goal_dist, along),
        sim=sim,
        seed=seed,
        sensor=built.capabilities.sensor,
        disturbance=built.capabilities.disturbance,
        flight_controller=built.capabilities.flight_controller,
        message=mission.message if mission.status is not ExitStatus.REACHED else "",
        wall_time_s=time.perf_counter() - t_wall,
        objective=the_planner.name,
        replan=not isinstance(seer, NullObstacleSensor),
        plans=tuple(mission.plans),
        executed=replace(travelled, extras=plan_extras(travelled, scenario.params)),
        replans=tuple(mission.replans),
        hidden_boxes=hidden,
        inflation_m=infl,
        scenario=scenario,
    )
