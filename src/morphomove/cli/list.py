"""``morphomove list [ROLE] [--json [OUT]]``: every registered name of every role, described.

Reads the registries of :mod:`morphomove.roles` (:meth:`Registry.entries
<morphomove.registry.Registry.entries>`) after importing the light role modules
(:data:`ROLE_MODULES`), so the names a role module registers itself are there too; the
built-ins are named by ``"module:attribute"``, so listing them imports none of their modules
(no CasADi, numba, MuJoCo, OMPL, matplotlib or rosbags). ``ROLE`` is a role's name with
spaces, dashes or underscores, singular or plural (``flight-planner``, ``walk_controllers``),
or its scenario key (``planner.flight``); an unknown one is exit 2 with the one unknown-name
message.

JSON (``--json``: to standard output; ``--json OUT``: to that file)::

    {"schema_version": 2,
     "roles": {"flight planner": [{"name": "astar", "description": "...",
                                   "source": "morphomove.planning.flight.planners:ASTAR"}]}}
"""

from __future__ import annotations

import argparse
import importlib
import json
from typing import Any

from morphomove import roles
from morphomove.errors import ScenarioError
from morphomove.registry import Registry, unknown_name_message
from morphomove.versioning import SCHEMA_VERSION

"""Version of the ``--json`` layout above."""

ROLE_MODULES = (
    "morphomove.control.base",
    "morphomove.control.estimation",
    "morphomove.sim.registry",
    "morphomove.sim.sensors",
    "morphomove.batch.kinds",
    "morphomove.batch.backends",
    "morphomove.mission.experiment_role",
)
"""The role modules imported before listing: light protocol modules, some of which register
names themselves (a module that does not exist yet is skipped)."""


def load_role_modules() -> None:
    """Import :data:`ROLE_MODULES` (each once; a missing one is skipped)."""
    for name in ROLE_MODULES:
        try:
            importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name != name:
                raise


def _spelling(text: str) -> str:
    """A role's name as compared: lower case, single spaces for dashes and underscores."""
    return " ".join(text.lower().replace("-", " ").replace("_", " ").split())


def find_role(name: str) -> Registry[Any]:
    """The registry of role ``name`` (:mod:`morphomove.roles`), spelt as the module docstring
    allows.

    Raises
    ------
    ScenarioError
        On ``ROLE`` for an unknown role (exit 2), listing the roles.
    """
    wanted = _spelling(name)
    for registry in roles.ROLES:
        role = _spelling(registry.role)
        if wanted in (role, role + "s", role + "es") or name == registry.key:
            return registry
    known = [r.role.replace(" ", "-") for r in roles.ROLES]
    raise ScenarioError(unknown_name_message("role", name, known), "ROLE")


def catalog(role: str | None = None) -> dict[str, list[dict[str, str]]]:
    """``{role: [{"name", "description", "source"}, ...]}`` of every role, or of ``role`` alone
    (:func:`find_role`), in :data:`morphomove.roles.ROLES` order; imports no implementation."""
    load_role_modules()
    chosen = roles.ROLES if role is None else (find_role(role),)
    return {
        r.role: [
            {"name": e.name, "description": e.description, "source": e.source} for e in r.entries()
        ]
        for r in chosen
    }


def text_lines(listing: dict[str, list[dict[str, str]]]) -> list[str]:
    """The listing as text: each role with its key, then ``  name  description`` per entry."""
    width = max((len(e["name"]) for entries in listing.values() for e in entries), default=0)
    lines: list[str] = []
    for role, entries in listing.items():
        registry = next((r for r in roles.ROLES if r.role == role), None)
        key = f" ({registry.key})" if registry is not None and registry.key else ""
        lines.append(f"{role}{key}:")
        if not entries:
            lines.append("  (none registered)")
        lines.extend(f"  {e['name']:<{width}}  {e['description']}".rstrip() for e in entries)
    return lines


def register(sub: Any) -> None:
    """Add the ``list`` sub-command."""
    p = sub.add_parser(
        "list",
        help="list every registered name of every role (planners, controllers, plants, ...)",
        description="Print every registered name of every role with a one-line description.",
    )
    p.add_argument(
        "role",
        metavar="ROLE",
        nargs="?",
        default=None,
        help="only this role (e.g. flight-planner, walk-controller, sensors)",
    )
    p.add_argument(
        "--json",
        nargs="?",
        const="-",
        default=None,
        metavar="OUT",
        help="write JSON instead of text: to standard output, or to the file OUT",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print (or write) the listing; 0, or exit 2 for an unknown ``ROLE``."""
    listing = catalog(args.role)
    if args.json is None:
        print("\n".join(text_lines(listing)))
        return 0
    payload = {"schema_version": SCHEMA_VERSION, "roles": listing}
    if args.json == "-":
        print(json.dumps(payload, indent=2))
        return 0
    from morphomove.cli import check_output_paths
    from morphomove.io import write_json

    check_output_paths({"--json": args.json})
    write_json(args.json, payload)
    return 0
