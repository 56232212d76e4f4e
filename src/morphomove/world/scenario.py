"""Loading scenario files: YAML -> validated :class:`Scenario`, with built-ins by name.

Every problem is a :class:`~morphomove.errors.ScenarioError` that names the key (dotted path,
list indices included: ``world.obstacles.2.box``) and says what is wrong. Checks, in order:
the file is readable, is YAML, is a non-empty mapping; the schema (unknown keys, types,
lengths, finite and positive numbers, box corners ordered); robot overrides; the grid fits the
cell limit; start and goal lie inside the world, on free cells, and outside every inflated box.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace
from functools import cached_property
from importlib import resources
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from morphomove.errors import ParameterError, ScenarioError
from morphomove.robot import DEFAULT_PARAMS, MorphoGearParams
from morphomove.world.boxes import point_in_box
from morphomove.world.grid import Box, VoxelGrid, build_grid
from morphomove.world.schema import ControllerSpec, PlannerSpec, ScenarioSpec, WorldSpec

BUILTIN_PACKAGE = "morphomove.world.scenarios"


@dataclass(frozen=True, eq=False)
class Scenario:
    """A validated scenario: the parsed spec, the robot parameters and (lazily) the grid.

    ``params`` is the default robot with the ``robot:`` overrides and an explicit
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

    @property
    def boxes(self) -> tuple[Box, ...]:
        """The obstacles as ``(min, max)`` corner pairs [m]."""
        return tuple((o.box.min, o.box.max) for o in self.spec.world.obstacles)

    @property
    def hidden_boxes(self) -> tuple[Box, ...]:
        """``world.hidden_obstacles`` as ``(min, max)`` corner pairs [m] (unknown to the planner
        until sensed; :mod:`morphomove.mission.replanning`)."""
        return tuple((o.box.min, o.box.max) for o in self.spec.world.hidden_obstacles)

    @cached_property
    def grid(self) -> VoxelGrid:
        """The voxel grid with obstacles inflated by ``planner.inflation_m``."""
        w = self.spec.world
        return build_grid(
            w.size_m, w.resolution_m, self.boxes, self.spec.planner.inflation_m, w.max_cells
        )

    def replace(self, **changes: Any) -> Scenario:
        """A copy with some keys changed, validated again as a scenario file is.

        Each keyword is a top-level key of the scenario file (``start``, ``goal``, ``robot``,
        ``planner``, ...; a whole section replaces the section) or a key of the ``world``,
        ``planner`` or ``controller`` section by its own name (``inflation_m``, ``shortcut``,
        ``obstacles``, ``horizon``, ...; these names are unique across the sections). Values are
        given as in the file (obstacles as ``{"box": {"min": [...], "max": [...]}}``).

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
        data = self.spec.model_dump(exclude_none=True)
        for key, value in changes.items():
            if key in ScenarioSpec.model_fields:
                data[key] = value
            elif key in _SECTION_OF:
                data.setdefault(_SECTION_OF[key], {})[key] = value
            else:
                raise TypeError(
                    f"{key!r} is no scenario key; use one of "
                    f"{', '.join(sorted([*ScenarioSpec.model_fields, *_SECTION_OF]))}"
                )
        return parse_scenario(data, self.source)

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


_SECTION_OF: dict[str, str] = {
    key: section
    for section, model in (
        ("world", WorldSpec),
        ("planner", PlannerSpec),
        ("controller", ControllerSpec),
    )
    for key in model.model_fields
}
"""Section of each key that :meth:`Scenario.replace` accepts by its own name (the names are
unique across the sections and the top level, a test checks it)."""


def _format_loc(loc: tuple[int | str, ...]) -> str:
    return ".".join(str(p) for p in loc) or "<root>"


def _validation_to_error(exc: ValidationError) -> ScenarioError:
    errors = exc.errors()
    # an unknown key explains the other errors of its mapping best (e.g. a misspelt "box")
    first = next((e for e in errors if e["type"] == "extra_forbidden"), errors[0])
    loc = tuple(p for p in first["loc"] if not (isinstance(p, str) and p.startswith("function-")))
    msg = first["msg"]
    kind = first["type"]
    if kind == "extra_forbidden":
        msg = "unknown key"
    elif kind == "missing" and loc and isinstance(loc[-1], int):
        # a list that is too short: name the list, not the absent element
        got = first.get("input")
        n = len(got) if isinstance(got, list | tuple) else "?"
        msg = f"too few values: got {n} ({got!r}), value number {loc[-1] + 1} is missing"
        loc = loc[:-1]
    elif kind == "missing":
        msg = "required key is missing"
    elif kind == "value_error":
        msg = msg.removeprefix("Value error, ")
    elif "input" in first:
        msg = msg.replace("a valid tuple", "a list").replace("a valid dictionary", "a mapping")
        msg = f"{msg} (got {first['input']!r})"
    more = len(exc.errors()) - 1
    if more:
        msg += f" (and {more} more problem{'s' if more > 1 else ''})"
    return ScenarioError(msg, _format_loc(loc))


class _DuplicateKeyError(Exception):
    def __init__(self, key: object, line: int) -> None:
        self.key, self.line = key, line
        super().__init__(f"key {key!r} appears twice in one mapping (line {line})")


class _UniqueKeyLoader(yaml.SafeLoader):
    """A safe YAML loader that refuses duplicate keys (PyYAML would keep the last silently)."""


def _construct_mapping(loader: yaml.SafeLoader, node: yaml.MappingNode) -> dict[Any, Any]:
    loader.flatten_mapping(node)
    seen: set[Any] = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=True)
        try:
            dup = key in seen
        except TypeError:  # an unhashable key: let the default constructor report it
            break
        if dup:
            raise _DuplicateKeyError(key, key_node.start_mark.line + 1)
        seen.add(key)
    return dict(loader.construct_pairs(node, deep=True))


# YAML 1.2 floats: PyYAML (YAML 1.1) reads ``1e-3`` (no dot) as a string, a classic pitfall
_UniqueKeyLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(
        r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
        |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
        |\.[0-9_]+(?:[eE][-+][0-9]+)?
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""",
        re.X,
    ),
    list("-+0123456789."),
)
_UniqueKeyLoader.add_constructor(
    yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG,
    _construct_mapping,
)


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
        raise ScenarioError(f"{str(path)!r} is not a file")
    raise ScenarioError(
        f"{name!r} is neither a scenario file nor a built-in scenario; "
        f"built-ins: {', '.join(builtin_names())}"
    )


def parse_scenario(data: Any, source: str = "<memory>") -> Scenario:
    """Validate an already-parsed mapping (e.g. from YAML) into a :class:`Scenario`."""
    if data is None:
        raise ScenarioError(f"scenario {source!r} is empty")
    if not isinstance(data, dict):
        raise ScenarioError(
            f"scenario {source!r} must be a mapping of keys (world, start, goal, ...), "
            f"got {type(data).__name__}"
        )
    try:
        spec = ScenarioSpec.model_validate(data)
    except ValidationError as exc:
        raise _validation_to_error(exc) from None
    try:
        params = DEFAULT_PARAMS.with_overrides(spec.robot) if spec.robot else DEFAULT_PARAMS
    except ParameterError:
        raise
    except (TypeError, ValueError) as exc:
        raise ScenarioError(f"invalid robot override: {exc}", "robot") from None
    params = _check_controller(spec, params)
    scenario = Scenario(spec=spec, params=params, source=source)
    _check_endpoints(scenario)
    return scenario


def _check_controller(spec: ScenarioSpec, params: MorphoGearParams) -> MorphoGearParams:
    """Check the controller values that depend on the robot and return the scenario's params.

    ``bound_m <= a_max``; the effective nominal sub-step (``controller.step_length_m``, or the
    robot's ``walk_step_length_m`` when unset) ``<= bound`` (so a mission never fails mid-walk
    on a sub-step the legs cannot make). An explicit ``controller.step_length_m`` must agree
    with an explicit ``robot.walk_step_length_m`` and is folded into the returned params'
    ``walk_step_length_m``: the robot's params are the one source of the nominal gait, read by
    the walk follower and the energy model alike (:class:`~morphomove.world.schema.
    ControllerSpec`).
    """
    ctl = spec.controller
    a_max = params.a_max_m
    if ctl.bound_m is not None and ctl.bound_m > a_max:
        raise ScenarioError(
            f"must not exceed a_max = {a_max:.4f} m (paper eq. amax, sqrt((l_F + l_T)^2 - H^2) "
            f"of this robot), got {ctl.bound_m:g}",
            "controller.bound_m",
        )
    bound = ctl.bound_m if ctl.bound_m is not None else a_max
    if ctl.step_length_m is None:
        # walk_step_length_m <= a_max holds already (MorphoGearParams); only bound_m can be short
        if params.walk_step_length_m > bound:
            raise ScenarioError(
                f"must not be below the nominal sub-step robot.walk_step_length_m = "
                f"{params.walk_step_length_m:g} m (controller.step_length_m is unset), got "
                f"{bound:g}; raise the bound or set a shorter step length",
                "controller.bound_m",
            )
        return params
    if ctl.step_length_m > bound:
        what = "controller.bound_m" if ctl.bound_m is not None else "a_max (paper eq. amax)"
        raise ScenarioError(
            f"must not exceed the sub-step bound {what} = {bound:.4f} m, got {ctl.step_length_m:g}",
            "controller.step_length_m",
        )
    if "walk_step_length_m" in spec.robot and ctl.step_length_m != params.walk_step_length_m:
        raise ScenarioError(
            f"{ctl.step_length_m:g} m disagrees with robot.walk_step_length_m = "
            f"{params.walk_step_length_m:g} m; the nominal sub-step has one source, so set one "
            "of them (or both to the same value)",
            "controller.step_length_m",
        )
    return replace(params, walk_step_length_m=ctl.step_length_m)


def _check_endpoints(scenario: Scenario) -> None:
    grid = scenario.grid  # also enforces the cell limit
    size = scenario.spec.world.size_m
    infl = scenario.spec.planner.inflation_m
    bounds = ", ".join(f"{a} 0..{s:g}" for a, s in zip("xyz", size, strict=True))
    for key in ("start", "goal"):
        p = getattr(scenario.spec, key)
        shown = "(" + ", ".join(f"{v:g}" for v in p) + ")"
        if not grid.contains(p):
            raise ScenarioError(f"{key} {shown} is outside the world bounds {bounds}", key)
        what = "obstacle" if infl == 0 else f"obstacle (inflated by {infl:g} m)"
        for idx, box in enumerate(scenario.boxes):
            if point_in_box(p, box, infl):
                raise ScenarioError(f"{key} {shown} lies inside {what} world.obstacles.{idx}", key)
        cell = grid.world_to_cell(p)
        centre = grid.cell_to_world(cell)
        for idx, box in enumerate(scenario.hidden_boxes):
            # the hidden box joins the grid once sensed: the point itself, or its cell's centre
            # (the occupancy rule), inside it would strand the robot in an obstacle
            if point_in_box(p, box, infl) or point_in_box(centre, box, infl):
                raise ScenarioError(
                    f"{key} {shown} lies inside hidden {what} (or its cell {cell} does); move "
                    f"the {key} or the hidden obstacle",
                    f"world.hidden_obstacles.{idx}",
                )
        if grid.occupied[cell]:
            raise ScenarioError(
                f"{key} {shown} falls in occupied cell {cell} (an obstacle covers that cell's "
                "centre); move it clear of the obstacles",
                key,
            )


def load_scenario(source: str | Path) -> Scenario:
    """Load a scenario from a YAML file path or a built-in name (see :func:`builtin_names`)."""
    text, origin = _read_source(source)
    try:
        data = yaml.load(text, Loader=_UniqueKeyLoader)  # a SafeLoader subclass: safe
    except _DuplicateKeyError as exc:
        raise ScenarioError(f"{origin!r}: {exc}", str(exc.key)) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ScenarioError(f"{origin!r} is not valid YAML{where}") from None
    return parse_scenario(data, origin)
