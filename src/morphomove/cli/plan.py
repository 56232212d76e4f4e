"""``morphomove plan SCENARIO [--objective NAME] [--json OUT] [--plot OUT.png]``.

Loads the scenario (a file or a built-in name), plans it (default objective: the scenario's
``planner.objective``, ``paper`` = Algorithm 1), prints a short summary on stdout, and writes
the ``plan --json`` contract and / or a figure. Exit codes: 0 planned; 2 invalid scenario;
3 no path even by flying. Output files are written whole or not at all, and only once the
plan exists (the figure first, then the JSON).

Only the plan path is imported unless ``--plot`` is given: matplotlib stays out of it.
"""

from __future__ import annotations

import argparse
from typing import Any


def planner_name(text: str) -> str:
    """argparse ``type`` of ``--objective``: a registered planner name
    (:func:`morphomove.planning.base.planner_names`). Looked up only when the option is given,
    so building the parser does not import the planners (numba, scipy)."""
    from morphomove.planning.base import planner_names

    names = planner_names()
    if text not in names:
        raise argparse.ArgumentTypeError(
            f"unknown planner {text!r}; choose one of {', '.join(names)}"
        )
    return text


def register(sub: Any) -> None:
    """Add the ``plan`` sub-command."""
    p = sub.add_parser(
        "plan",
        help="plan a walk/fly route (the paper's Algorithm 1)",
        description="Plan a walk/fly route for a scenario and print a summary.",
    )
    p.add_argument("scenario", metavar="SCENARIO", help="scenario YAML file or built-in name")
    p.add_argument(
        "--objective",
        type=planner_name,
        default=None,
        help="planner: paper, energy, time, distance or another registered one (default: the "
        "scenario's planner.objective)",
    )
    p.add_argument(
        "--no-shortcut",
        action="store_true",
        help="keep the grid path of the energy/time/distance objectives (planner.shortcut: false)",
    )
    p.add_argument("--json", metavar="OUT", default=None, help="write the plan as JSON")
    p.add_argument("--plot", metavar="OUT.png", default=None, help="write a figure of the plan")
    p.set_defaults(func=run)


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


def run(args: argparse.Namespace) -> int:
    """Plan and report; errors propagate as MorphoMoveError (exit code from the class)."""
    from morphomove.cli import check_output_paths
    from morphomove.io import write_json
    from morphomove.planning.base import plan
    from morphomove.world.scenario import load_scenario

    check_output_paths({"--plot": args.plot, "--json": args.json})
    scenario = load_scenario(args.scenario)
    if getattr(args, "no_shortcut", False):
        scenario = scenario.replace(shortcut=False)
    result = plan(scenario, args.objective)
    print(summary(scenario.name, result))
    if args.plot:
        from morphomove.viz.plan_plot import save_plan_plot

        save_plan_plot(result, scenario, args.plot)
        print(f"wrote {args.plot}")
    if args.json:
        write_json(args.json, result.to_json())
        print(f"wrote {args.json}")
    return 0
