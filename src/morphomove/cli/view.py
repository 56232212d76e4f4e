"""``morphomove view [SCENARIO]``: open MuJoCo's interactive viewer on the scenario's twin.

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

from morphomove.cli import add_scenario_argument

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
    p.set_defaults(func=run)


def has_display() -> bool:
    """Whether a window can open here (an X11 or Wayland display is named)."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def run(args: argparse.Namespace) -> int:
    """Load the scenario, build its twin, stand the robot at the start, launch the viewer."""
    from morphomove.world.scenario import load_scenario

    scenario = load_scenario(args.scenario)  # a bad scenario is exit 2, display or not
    if not has_display():
        print(NO_DISPLAY, file=sys.stderr)
        return 1
    import numpy as np

    from morphomove.sim.twin import make_twin_plant

    plant: Any = make_twin_plant(scenario.params, seed=0, disturbance="none", scenario=scenario)
    plant.reset(np.asarray(scenario.start, dtype=float), 0.0)
    import mujoco.viewer

    mujoco.viewer.launch(plant.model, plant.data)
    return 0
