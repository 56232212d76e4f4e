"""Loading scenario files: YAML -> validated :class:`Scenario`, with built-ins by name.

Every problem is a :class:`~morphomove.errors.ScenarioError` that names the key (dotted path,
list indices included: ``world.obstacles.2.box``), says what is wrong and, for a file, on which
line. Checks, in order: the file is readable; is YAML, safely read
(:mod:`morphomove.world.safe_yaml`: PyYAML's reason and position kept, bounded nesting and
aliases, no unhashable keys or text without a UTF-8 form, all before the Python objects are
built; merge keys ``<<: *base`` read the YAML 1.1 way); is a non-empty mapping; the schema
(unknown keys, types, lengths, finite numbers within their physical ranges, box corners
ordered) and the ``robot:`` keys, all of whose problems are reported at once; robot values
(:data:`morphomove.robot.PARAM_RANGES`); the grid fits the cell limit (before it is
allocated); start and goal lie inside the world, on free cells, and outside every inflated
box.

A message with several problems reads::

    planner.inflaton_m: unknown key; did you mean 'inflation_m'? (line 10)
      world.resolution_m: Input should be greater than 0 (got -0.1) (line 4)

(the error's ``key`` is the first one's; :mod:`morphomove.world.problems` folds the problems
into one message of bounded length, however large or deeply aliased the input).
"""

from __future__ import annotations

import copy
import os
from dataclasses import dataclass
from functools import cached_property
from importlib import resources
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from morphomove import roles
from morphomove.errors import ArgumentError, GridTooLargeError, ParameterError, ScenarioError
from morphomove.registry import unknown_name_message
from morphomove.robot import MorphoGearParams
from morphomove.world.grid import Box, VoxelGrid, build_grid, grid_shape
from morphomove.world.overrides import Overrides, apply_overrides
from morphomove.world.problems import (
    Lines,
    Problem,
    line_of,
    robot_problems,
    scenario_error,
    schema_problems,
    shown,
    with_line,
)
from morphomove.world.robots import RobotProfile
from morphomove.world.safe_yaml import collector_paused, read_yaml
from morphomove.world.scenario_checks import check_controller, endpoint_errors
from morphomove.world.schema import (
    ControllerSpec,
    PlannerSpec,
    ScenarioSpec,
    WorldSpec,
)
from morphomove.world.spatial import BoxIndex, ground_layer

BUILTIN_PACKAGE = "morphomove.world.scenarios"


@dataclass(frozen=True, eq=False)
class Scenario:
    """A validated scenario: the parsed spec, the robot parameters and (lazily) the grid.

    ``params`` is the ``simulator.robot`` profile's robot (:func:`robot_profile`; ``paper``,
    Table I, by default) with the ``robot:`` overrides and an explicit
    ``controller.step_length_m`` folded into ``walk_step_length_m``: the one source of the
    nominal gait for the plants, the walk follower and the energy model.
    """

    spec: ScenarioSpec
    params: MorphoGearParams
    source: str

    @property
    def name(self) -> str:
        """The scenario's name (the file stem when the file has no ``name:``)."""
        return self.spec.name or Path(self.source).stem

    @property
    def start(self) -> tuple[float, float, float]:
        """Start position [m]."""
        return self.spec.start

    @property
    def goal(self) -> tuple[float, float, float]:
        """Goal position [m]."""
        return self.spec.goal

    @cached_property
    def boxes(self) -> tuple[Box, ...]:
        """The obstacles as ``(min, max)`` corner pairs [m]."""
        return tuple((o.box.min, o.box.max) for o in self.spec.world.obstacles)

    @cached_property
    def hidden_boxes(self) -> tuple[Box, ...]:
        """``world.hidden_obstacles`` as ``(min, max)`` corner pairs [m] (unknown to the planner
        until sensed; :mod:`morphomove.mission.sensing`)."""
        return tuple((o.box.min, o.box.max) for o in self.spec.world.hidden_obstacles)

    @property
    def needs_voxel_grid(self) -> bool:
        """False when the scenario plans without the 3D voxel grid: a sampling-based
        ``planner.flight`` (taken only by a planner that plans flight legs, Algorithm 1;
        :func:`~morphomove.planning.base.plan` refuses it with another), whose ground search
        needs only :attr:`ground` and whose flights only :attr:`index`. Then the loader checks
        ``world.max_cells`` against the ground layer's ``nx * ny`` cells, and :attr:`grid` is
        built (and its size checked) only when something asks for it."""
        return not roles.FLIGHT_PLANNERS.get(self.spec.planner.flight).sampled

    @cached_property
    def index(self) -> BoxIndex:
        """The obstacles grown by ``planner.inflation_m``, exactly
        (:class:`~morphomove.world.spatial.BoxIndex`)."""
        return BoxIndex.build(self.boxes, self.spec.planner.inflation_m)

    @cached_property
    def ground(self) -> VoxelGrid:
        """The walkable ground alone, a one-layer grid of ``nx * ny`` cells
        (:func:`~morphomove.world.spatial.ground_layer`): layer 0 of :attr:`grid`."""
        w = self.spec.world
        return ground_layer(w.size_m, w.resolution_m, self.index)

    @cached_property
    def grid(self) -> VoxelGrid:
        """The voxel grid with obstacles inflated by ``planner.inflation_m``, built on first
        use.

        Raises
        ------
        GridTooLargeError
            On key ``world.resolution_m`` when the grid would exceed ``world.max_cells``
            (nothing is allocated): at load time when the scenario needs it, or on first use
            for one that the loader checked against its ground layer alone
            (:attr:`needs_voxel_grid` False) when something asks for the 3D grid anyway (an
            objective other than ``paper``, 3D A* flights, a mission's known map).
        """
        w = self.spec.world
        nx, ny, nz = grid_shape(w.size_m, w.resolution_m)
        if nx * ny * nz > w.max_cells:
            if self.needs_voxel_grid:
                how = (
                    "the paper objective with a sampling-based planner.flight (rrt-connect, "
                    f"rrtstar, informed-rrtstar, bitstar) plans on the {nx * ny:,} ground "
                    "cells without it"
                )
            else:
                how = (
                    "planning with the paper objective and planner.flight = "
                    f"{self.spec.planner.flight} needs only the {nx * ny:,} ground cells, but "
                    "this needs the 3D grid (an objective other than paper, or 3D A* flights)"
                )
            raise GridTooLargeError(
                f"the 3D voxel grid would have {nx} x {ny} x {nz} = {nx * ny * nz:,} cells, "
                f"more than the limit of {w.max_cells:,}; {how}; otherwise use a coarser "
                "world.resolution_m or raise world.max_cells",
                "world.resolution_m",
            )
        return build_grid(
            w.size_m, w.resolution_m, self.boxes, self.spec.planner.inflation_m, w.max_cells
        )

    def replace(self, **changes: Any) -> Scenario:
        """A copy with some keys changed, validated again as a scenario file is.

        Each keyword is a top-level key of the scenario file (``start``, ``goal``, ``robot``,
        ``planner``, ...; a whole section replaces the section) or a key of the ``world``,
        ``planner`` or ``controller`` section by its own name (``inflation_m``, ``shortcut``,
        ``obstacles``, ``horizon``, ``flight_controller`` for ``controller.flight``, ...; these
        names are unique across the sections). Values are
        given as in the file (obstacles as ``{"box": {"min": [...], "max": [...]}}``).
        :meth:`with_overrides` takes the dotted keys of sweeps and ``--set`` instead
        (``controller.horizon``), for any key of any section.

        Examples
        --------
        >>> planned = scenario.replace(inflation_m=0.3)            # doctest: +SKIP
        >>> raw = scenario.replace(shortcut=False)                 # the CLI's --no-shortcut

        Raises
        ------
        ScenarioError
            When the changed scenario is invalid, e.g. the inflated obstacles cover the start.
        TypeError
            For a keyword that is no scenario key.
        """
        data = self.spec.model_dump(exclude_none=True, by_alias=True)  # as a file spells it
        for key, value in changes.items():
            if key in ScenarioSpec.model_fields:
                data[key] = value
            elif key in SECTION_KEYS:
                section, file_key = SECTION_KEYS[key]
                data.setdefault(section, {})[file_key] = value
            else:
                raise TypeError(
                    f"{key!r} is no scenario key; use one of "
                    f"{', '.join(sorted([*ScenarioSpec.model_fields, *SECTION_KEYS]))}"
                )
        return parse_scenario(data, self.source)

    def with_overrides(self, overrides: Overrides) -> Scenario:
        """A copy with dotted keys set, validated again as a scenario file is: the keys of a
        sweep file and of the command line's ``--set KEY=VALUE``
        (:mod:`morphomove.world.overrides`).

        Each key is a path into the scenario file (``controller.horizon``,
        ``planner.inflation_m``, ``simulator.sensor``, ``world.obstacles``, ``start``; a
        section, ``controller``, replaces the whole section), set in order; values are given as
        in the file. Beside :meth:`replace`, which takes the keys by their own names
        (``horizon``) and stays as it is.

        Examples
        --------
        >>> faster = scenario.with_overrides({"controller.horizon": 5})    # doctest: +SKIP
        >>> bare = scenario.with_overrides([("world.obstacles", [])])     # doctest: +SKIP

        Raises
        ------
        ScenarioError
            Naming the key, when a key is unknown, a value is invalid or the changed scenario
            is (the inflated obstacles cover the start).
        """
        data = self.spec.model_dump(exclude_none=True, by_alias=True)  # as a file spells it
        return parse_scenario(apply_overrides(data, overrides), self.source)

    def true_world(self) -> Scenario:
        """The world as it really is: the hidden obstacles become ordinary ones (appended after
        ``world.obstacles``, so hidden obstacle ``m`` is obstacle ``len(boxes) + m``) and the
        hidden list is empty. What the plants of a mission on a partly unknown map are built
        from."""
        world = self.spec.model_dump(exclude_none=True)["world"]
        return self.replace(
            obstacles=list(world.get("obstacles", [])) + list(world.get("hidden_obstacles", [])),
            hidden_obstacles=[],
        )


SECTION_KEYS: dict[str, tuple[str, str]] = {
    name: (section, field.alias or name)
    for section, model in (
        ("world", WorldSpec),
        ("planner", PlannerSpec),
        ("controller", ControllerSpec),
    )
    for name, field in model.model_fields.items()
}
"""Section and file key of each key that :meth:`Scenario.replace` accepts by its attribute's
name (the names are unique across the sections and the top level, a test checks it; a file key
that is not, ``controller.flight`` beside ``planner.flight``, has an attribute name that is:
``flight_controller``)."""


def builtin_names() -> list[str]:
    """Names of the built-in scenarios shipped with the package, sorted."""
    root = resources.files(BUILTIN_PACKAGE)
    return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".yaml"))


def builtin_descriptions() -> dict[str, str]:
    """``{name: one-line description}`` of every built-in scenario."""
    out: dict[str, str] = {}
    for name in builtin_names():
        text = resources.files(BUILTIN_PACKAGE).joinpath(f"{name}.yaml").read_text("utf-8")
        data = yaml.safe_load(text) or {}
        out[name] = str(data.get("description", "")).strip().splitlines()[0] if data else ""
    return out


def _read_source(source: str | Path) -> tuple[str, str]:
    path = Path(source)
    if path.is_file():
        try:
            return path.read_text(encoding="utf-8"), str(path)
        except (OSError, UnicodeDecodeError) as exc:
            raise ScenarioError(f"cannot read scenario file {str(path)!r}: {exc}") from None
    name = str(source)
    if name in builtin_names():
        text = resources.files(BUILTIN_PACKAGE).joinpath(f"{name}.yaml").read_text("utf-8")
        return text, name
    if path.exists():
        raise ScenarioError(f"{shown(str(path))} is not a file")
    raise ScenarioError(
        f"no scenario file {shown(name)}, and "
        + unknown_name_message("built-in scenario", name, builtin_names())
    )


def parse_scenario(data: Any, source: str = "<memory>", *, lines: Lines | None = None) -> Scenario:
    """Validate an already-parsed mapping (e.g. from YAML) into a :class:`Scenario`.

    Parameters
    ----------
    data : mapping
        The scenario file's content.
    source : str
        Where it came from, for the messages and :attr:`Scenario.name`.
    lines : mapping, optional
        The YAML line of each key by dotted path (what :func:`load_scenario` records); the
        messages then end with ``(line N)``.

    Raises
    ------
    ScenarioError
        One error for all the problems of the schema and the ``robot:`` keys at once (one per
        line, ``KEY: problem (line N)``, unknown keys with a "did you mean"); its ``key`` is
        the first one's. The checks that need a valid file (robot values, controller against
        robot, cell limit, start and goal) report the first problem they meet.
    """
    if data is None:
        raise ScenarioError(f"scenario {source!r} is empty")
    if not isinstance(data, dict):
        raise ScenarioError(
            f"scenario {source!r} must be a mapping of keys (world, start, goal, ...), "
            f"got {type(data).__name__}"
        )
    robot, robot_unlisted = robot_problems(data.get("robot"), lines)
    try:
        spec = ScenarioSpec.model_validate(data)
    except ValidationError as exc:
        schema, unlisted = schema_problems(exc, lines)
        semantic = _problems_beside_unknown_keys(data, exc, source, lines) if not robot else []
        raise scenario_error(schema + robot + semantic, unlisted + robot_unlisted) from None
    if robot:
        raise scenario_error(robot, robot_unlisted, ParameterError)
    scenario, problems = _checked(spec, source, lines)
    if problems:
        raise scenario_error(problems)
    assert scenario is not None
    return scenario


def _checked(
    spec: ScenarioSpec, source: str, lines: Lines | None
) -> tuple[Scenario | None, list[Problem]]:
    """The scenario of a valid ``spec`` and the problems of the checks that need one (robot
    values, controller against robot, cell limit, start and goal: each end's first problem)."""
    try:
        params = _robot_params(spec)
        params = check_controller(spec, params)
        scenario = Scenario(spec=spec, params=params, source=source)
        errors = endpoint_errors(scenario)
    except ScenarioError as exc:
        raise with_line(exc, lines) from None
    return scenario, [_problem(e, lines) for e in errors]


def _problem(exc: ScenarioError, lines: Lines | None) -> Problem:
    """``exc`` as a :class:`~morphomove.world.problems.Problem` at its key's line."""
    key = exc.key or "<root>"
    message = str(exc).removeprefix(f"{key}: ")
    return Problem(key, message, line_of(lines, key.split(".")) if exc.key else None)


def _problems_beside_unknown_keys(
    data: dict[str, Any], exc: ValidationError, source: str, lines: Lines | None
) -> list[Problem]:
    """When the schema's only complaints are unknown keys, the problems the checks of a
    valid file find in ``data`` without them (a goal outside the world stays hidden
    otherwise until the next run); none when the rest does not validate either."""
    errors = exc.errors(include_url=False, include_context=False)
    if any(e["type"] != "extra_forbidden" for e in errors):
        return []
    stripped = copy.deepcopy(data)
    for error in errors:
        *parents, last = error["loc"]
        node: Any = stripped
        for part in parents:
            node = node[part]
        node.pop(last, None)
    try:
        spec = ScenarioSpec.model_validate(stripped)
    except (ValidationError, LookupError, TypeError):
        return []
    try:
        return _checked(spec, source, lines)[1]
    except ScenarioError as problem:  # already with its line (with_line)
        return [Problem(problem.key or "<root>", str(problem).removeprefix(f"{problem.key}: "))]


def robot_profile(spec: ScenarioSpec) -> RobotProfile:
    """The robot profile the scenario names (``simulator.robot``, ``roles.ROBOTS``)."""
    profile: RobotProfile = roles.ROBOTS.get(spec.simulator.robot, "simulator.robot")
    return profile


def _robot_params(spec: ScenarioSpec) -> MorphoGearParams:
    """The ``simulator.robot`` profile's parameters (:meth:`RobotProfile.params
    <morphomove.world.robots.RobotProfile.params>`) with the ``robot:`` overrides on top."""
    base = robot_profile(spec).params()
    try:
        return base.with_overrides(spec.robot) if spec.robot else base
    except ParameterError:
        raise
    except (TypeError, ValueError) as exc:
        raise ScenarioError(f"invalid robot override: {exc}", "robot") from None


def load_scenario(source: str | Path) -> Scenario:
    """Load a scenario from a YAML file path or a built-in name (see :func:`builtin_names`).

    The file is composed into YAML nodes by libyaml where PyYAML has it, checked in one walk
    over the nodes (nesting, keys, text, aliases), built into Python values (a plain list of
    obstacle boxes in one go; :func:`~morphomove.world.safe_yaml.read_yaml`) and
    validated (:func:`parse_scenario`), with Python's cyclic garbage collector paused
    (:func:`collector_paused`), so a world of many boxes loads in one pass over its nodes.

    Raises
    ------
    ScenarioError
        Naming the key and its line in the file (:func:`parse_scenario`).
    ArgumentError
        ``source`` is neither a path nor a name (a ``ScenarioError`` too).
    """
    if not isinstance(source, str | os.PathLike):
        raise ArgumentError(
            f"load_scenario needs a file path or a built-in scenario's name, got "
            f"{type(source).__name__}",
            "source",
        )
    text, origin = _read_source(source)
    with collector_paused():
        data, lines = read_yaml(text, origin)
        scenario = parse_scenario(data, origin, lines=lines)
        del data, lines  # the nodes and the raw values, freed before the collector runs again
    return scenario
