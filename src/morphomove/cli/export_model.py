"""``morphomove export-model [SCENARIO] [--urdf OUT.urdf] [--mjcf OUT.xml]``: write the robot's
URDF and the twin's MJCF.

Every model exporter of ``roles.EXPORTERS`` (:mod:`morphomove.record.exporters`) is an option
``--NAME OUT``: ``--urdf`` the robot alone, read from the twin's compiled model, the same URDF
a recording's ``/robot_description`` carries; ``--mjcf`` the XML the twin generates for the
scenario (the robot, its obstacles as static boxes, the ground). At least one is needed. All
are written whole or none (:class:`morphomove.io.Outputs`). Exit codes: 0 written; 2 bad
scenario, no output or a bad path.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path
from typing import Any

from morphomove import roles
from morphomove.cli import add_scenario_argument, check_output_paths

DEFAULT_SCENARIO = "paper-barrier"

METAVARS = {"urdf": "OUT.urdf", "mjcf": "OUT.xml"}
"""How the built-in formats' options show their output (the file ending each needs,
:data:`morphomove.cli.OUTPUT_SUFFIXES`)."""


def _dest(name: str) -> str:
    return "export_" + name.replace("-", "_")


def register(sub: Any) -> None:
    """Add the ``export-model`` sub-command, one ``--NAME OUT`` per registered exporter."""
    p = sub.add_parser(
        "export-model",
        help="write the robot's URDF and the twin's MJCF (generated from the twin's model)",
        description="Export the robot model the MuJoCo twin runs, in every registered format.",
    )
    add_scenario_argument(p, DEFAULT_SCENARIO)
    for entry in roles.EXPORTERS.entries():
        p.add_argument(
            f"--{entry.name}",
            dest=_dest(entry.name),
            metavar=METAVARS.get(entry.name, "OUT"),
            default=None,
            help=f"write {entry.description or 'the model as ' + entry.name}",
        )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Check the paths, load the scenario, write one file per format asked for."""
    from morphomove.errors import ScenarioError
    from morphomove.io import Outputs
    from morphomove.world.scenario import load_scenario

    asked = {
        name: getattr(args, _dest(name))
        for name in roles.EXPORTERS.names()
        if getattr(args, _dest(name), None) is not None
    }
    if not asked:
        options = ", ".join(f"--{n}" for n in roles.EXPORTERS.names())
        raise ScenarioError(f"give at least one output: {options}", "export-model")
    check_output_paths(
        {f"--{name}": path for name, path in asked.items()}, inputs={"SCENARIO": args.scenario}
    )
    scenario = load_scenario(args.scenario)
    texts = {
        name: roles.EXPORTERS.get(name)(scenario.params, scenario.boxes, scenario.spec.world.size_m)
        for name in asked
    }
    lines = []
    with Outputs() as outputs:
        for name, path in asked.items():
            outputs.write(path, _text_writer(texts[name]))
            lines.append(f"wrote {path}")
    print("\n".join(lines))
    return 0


def _text_writer(text: str) -> Callable[[Path], None]:
    """A writer for :meth:`morphomove.io.Outputs.write`: ``text`` as UTF-8."""

    def write(tmp: Path) -> None:
        tmp.write_text(text, encoding="utf-8")

    return write
