"""``morphomove plan SCENARIO [--objective NAME] [--flight NAME] [--sim KIND | --clearance-m X]
[--json OUT] [--plot OUT.png]``.

Loads the scenario (a file or a built-in name), plans it (default objective: the scenario's
``planner.objective``, ``paper`` = Algorithm 1), prints a short summary on stdout, and writes
the ``plan --json`` contract (with ``inflation_m``, the obstacle inflation planned with) and /
or a figure. Exit codes: 0 planned; 2 invalid scenario or output path (checked before any
work); 3 no path even by flying. Output files are written whole or not at all, and only once
the plan exists: both are rendered first and renamed together (:class:`morphomove.io.Outputs`),
so a failing JSON leaves an earlier figure of the same name untouched.

``--sim kinematic|twin`` plans the route a ``mission --sim`` would take first: the obstacles
inflated by that plant's declared clearance as far as the start and goal allow
(:func:`morphomove.mission.setup.planning_inflation`, on the true world when some obstacles are
hidden), falling back to the scenario's own inflation when the clearance leaves no route.
``--clearance-m X`` does the same for a clearance given directly. Without either, the plan is
on the scenario's ``planner.inflation_m``, as before. What the clearance changed goes to stderr.

``--flight NAME`` overrides the scenario's ``planner.flight``: how the ``paper`` planner plans
its flight legs (``astar``, or an OMPL planner: ``rrt-connect``, ``rrtstar``,
``informed-rrtstar``, ``bitstar``; :mod:`morphomove.planning.flight`).

Only the plan path is imported unless ``--plot`` is given: matplotlib stays out of it (and
MuJoCo unless ``--sim twin``: the twin is built to read its clearance).
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from morphomove.cli import (
    add_objective_option,
    add_scenario_argument,
    non_negative_float,
    plant_kind,
)


def register(sub: Any) -> None:
    """Add the ``plan`` sub-command."""
    p = sub.add_parser(
        "plan",
        help="plan a walk/fly route (the paper's Algorithm 1)",
        description="Plan a walk/fly route for a scenario and print a summary.",
    )
    add_scenario_argument(p)
    add_objective_option(p)
    p.add_argument(
        "--flight",
        type=flight_planner,
        default=None,
        metavar="NAME",
        help="flight legs of the paper planner: astar, rrt-connect, rrtstar, informed-rrtstar "
        "or bitstar (OMPL, pip install morphomove[aerial]; default: the scenario's "
        "planner.flight)",
    )
    p.add_argument(
        "--no-shortcut",
        action="store_true",
        help="keep the grid path of the energy/time/distance objectives (planner.shortcut: false)",
    )
    clearance = p.add_mutually_exclusive_group()
    clearance.add_argument(
        "--sim",
        type=plant_kind,
        default=None,
        help="plan as a mission on this plant does: obstacles inflated by its declared "
        "clearance (kinematic or twin; default: no plant, the scenario's planner.inflation_m)",
    )
    clearance.add_argument(
        "--clearance-m",
        type=clearance_float,
        default=None,
        metavar="X",
        help="plan as a mission on a plant that needs X m of clearance from the obstacles",
    )
    p.add_argument("--json", metavar="OUT", default=None, help="write the plan as JSON")
    p.add_argument("--plot", metavar="OUT.png", default=None, help="write a figure of the plan")
    p.set_defaults(func=run)


def clearance_float(text: str) -> float:
    """argparse ``type`` of ``--clearance-m``: a finite number >= 0 within the range of
    ``planner.inflation_m`` (:data:`~morphomove.world.schema.INFLATION_RANGE_M`), which it
    replaces; else exit 2 naming the option."""
    from morphomove.world.schema import INFLATION_RANGE_M  # loads pydantic: only when given

    value = non_negative_float(text)
    problem = INFLATION_RANGE_M.problem(value)
    if problem is not None:
        raise argparse.ArgumentTypeError(problem)
    return value


def flight_planner(text: str) -> str:
    """argparse ``type`` of ``--flight``: a flight planner (``roles.FLIGHT_PLANNERS``, what
    ``planner.flight`` accepts); else exit 2 naming the option."""
    from morphomove import roles
    from morphomove.cli.options import registered_in

    return registered_in(roles.FLIGHT_PLANNERS, text)


def summary(name: str, plan: Any) -> str:
    """A few human-readable lines about a plan."""
    legs = " -> ".join(f"{s.mode.value} {s.length_m:.2f} m" for s in plan.segments)
    walk = sum(s.length_m for s in plan.segments if s.mode.value == "walk")
    fly = plan.length_m - walk
    n_fly = sum(1 for s in plan.segments if s.mode.value == "fly")
    return "\n".join(
        [
            f"{name}: {legs}",
            f"length {plan.length_m:.3f} m (walk {walk:.3f} m, fly {fly:.3f} m), "
            f"{len(plan.segments)} segment{'s' if len(plan.segments) != 1 else ''}, "
            f"{n_fly} flight{'s' if n_fly != 1 else ''}",
            f"planning time {plan.planning_time_s:.4f} s, {plan.expanded_nodes} expanded nodes "
            f"(objective {plan.objective})",
        ]
    )


def planned_with_clearance(
    scenario: Any, sim: str | None, clearance_m: float | None, objective: str | None
) -> tuple[Any, Any]:
    """The scenario as planned (obstacle inflation applied) and its plan.

    With neither ``sim`` nor ``clearance_m``: the scenario itself. Otherwise the inflation a
    mission would plan with (:func:`morphomove.mission.setup.planning_inflation` on the true
    world) for ``clearance_m``, or for the declared clearance of plant ``sim``; when that
    inflation leaves no route, the scenario's own, as the mission does
    (:func:`morphomove.mission.runner.run_mission`).
    """
    from morphomove.planning.base import plan

    if sim is None and clearance_m is None:
        return scenario, plan(scenario, objective)
    from morphomove.mission.setup import plan_inflated, planning_inflation, resolve_plant

    def say(text: str) -> None:
        print(text, file=sys.stderr, flush=True)

    truth = scenario.true_world() if scenario.hidden_boxes else scenario
    if clearance_m is None:
        clearance_m = resolve_plant(sim, truth, 0, "default").capabilities.clearance_m
    inflation_m = planning_inflation(truth, clearance_m, say)
    return plan_inflated(scenario, inflation_m, lambda sc: plan(sc, objective), say)


def run(args: argparse.Namespace) -> int:
    """Plan and report; errors propagate as MorphoMoveError (exit code from the class)."""
    from morphomove.cli import check_output_paths
    from morphomove.io import Outputs, write_json
    from morphomove.progress import notice_first_compile
    from morphomove.world.scenario import load_scenario

    check_output_paths(
        {"--plot": args.plot, "--json": args.json}, inputs={"SCENARIO": args.scenario}
    )
    scenario = load_scenario(args.scenario)
    notice_first_compile()
    if getattr(args, "no_shortcut", False):
        scenario = scenario.replace(shortcut=False)
    if getattr(args, "flight", None) is not None:
        scenario = scenario.replace(flight=args.flight)
    scenario, result = planned_with_clearance(
        scenario, getattr(args, "sim", None), getattr(args, "clearance_m", None), args.objective
    )
    result = result.with_extras({"inflation_m": scenario.spec.planner.inflation_m})
    print(summary(scenario.name, result))
    with Outputs():
        if args.plot:
            from morphomove.viz.plan_plot import save_plan_plot

            save_plan_plot(result, scenario, args.plot)
        if args.json:
            write_json(args.json, result.to_json())
    for path in (args.plot, args.json):
        if path:
            print(f"wrote {path}")
    return 0
