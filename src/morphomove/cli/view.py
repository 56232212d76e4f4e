"""``morphomove view [SCENARIO] [--sim KIND]``: open MuJoCo's interactive viewer on the
scenario's twin (or another registered plant that declares ``renders``).

The twin model of the scenario (its obstacles as static boxes, its world size as the floor; the
same model ``mission --sim twin`` runs) with the robot standing at the scenario's start, in
``mujoco.viewer.launch`` (a window: drag to turn the view, double-click to select, Ctrl+drag to
push a body; the physics runs live). The window needs a display: without ``DISPLAY`` or
``WAYLAND_DISPLAY`` the command says so and exits 1, pointing to ``mission --video``, which
records the twin offscreen. Exit codes: 0 the window was closed; 1 no display; 2 bad scenario.
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Any

from morphomove.cli import add_scenario_argument, plant_kind

DEFAULT_SCENARIO = "paper-barrier"

NO_DISPLAY = "morphomove view needs a display; use --video on mission to record one instead"
"""What ``view`` says (stderr) where no window can open."""


def register(sub: Any) -> None:
    """Add the ``view`` sub-command."""
    p = sub.add_parser(
        "view",
        help="open MuJoCo's interactive viewer on a scenario's digital twin (needs a display)",
        description="Show the scenario's MuJoCo twin, the robot at the start, in a live window.",
    )
    add_scenario_argument(p, DEFAULT_SCENARIO)
    p.add_argument(
        "--sim",
        type=plant_kind,
        default=None,
        help="a simulator that renders (default: the first registered one, the twin)",
    )
    p.set_defaults(func=run)


def has_display() -> bool:
    """Whether a window can open here (an X11 or Wayland display is named)."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def rendering_kind(kind: str | None) -> str:
    """``kind``, or the first registered plant kind that declares ``renders``.

    Raises
    ------
    ScenarioError
        On ``--sim`` for a kind that does not render (exit 2).
    """
    from morphomove.errors import ScenarioError
    from morphomove.sim.registry import plant_declares, plant_kinds_with

    renders = plant_kinds_with(renders=True)
    if kind is None and renders:
        return renders[0]
    if kind is None or not plant_declares(kind).renders:
        offered = ", ".join(renders) or "none is registered"
        raise ScenarioError(
            f"the {kind} simulator does not render a scene; ones that do: {offered}", "--sim"
        )
    return kind


def run(args: argparse.Namespace) -> int:
    """Load the scenario, build a rendering plant of it (from the plant registry), stand the
    robot at the start, launch the viewer."""
    from morphomove.sim.registry import make_plant
    from morphomove.world.scenario import load_scenario

    kind = rendering_kind(args.sim)
    scenario = load_scenario(args.scenario)  # a bad scenario is exit 2, display or not
    if not has_display():
        print(NO_DISPLAY, file=sys.stderr)
        return 1
    import numpy as np

    plant: Any = make_plant(
        kind, scenario.params, seed=0, disturbance="none", sensor="ideal", scenario=scenario
    )
    plant.reset(np.asarray(scenario.start, dtype=float), 0.0)
    import mujoco.viewer

    mujoco.viewer.launch(plant.model, plant.data)
    return 0
