"""Scenario file schema (the **contract** of ``docs/architecture.md``), validated once at the edge.

Every section is a frozen pydantic model with ``extra="forbid"``: unknown keys are errors.
Numbers are strict (no ``"1.0"`` strings, no booleans) and finite. Defaults live here and only
here; the CLI never repeats them.

Sections: ``name``, ``description``, ``world`` (size, resolution, obstacles), ``start``,
``goal``, ``planner``, ``robot`` (overrides of :class:`~morphomove.robot.MorphoGearParams`),
``controller`` (MPC settings).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Annotated, Any, Literal, get_args

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

FiniteFloat = Annotated[float, Field(strict=True, allow_inf_nan=False)]
PositiveFloat = Annotated[float, Field(strict=True, allow_inf_nan=False, gt=0.0)]
NonNegativeFloat = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=0.0)]
StrictBool = Annotated[bool, Field(strict=True)]
StrictPositiveInt = Annotated[int, Field(strict=True, gt=0)]
Vec3 = tuple[FiniteFloat, FiniteFloat, FiniteFloat]
PositiveVec3 = tuple[PositiveFloat, PositiveFloat, PositiveFloat]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class BoxSpec(_Model):
    """An axis-aligned box by its corners [m]; ``min <= max`` on every axis."""

    min: Vec3
    max: Vec3

    @model_validator(mode="after")
    def _ordered(self) -> BoxSpec:
        for axis, lo, hi in zip("xyz", self.min, self.max, strict=True):
            if lo > hi:
                raise ValueError(f"min {axis} = {lo} is greater than max {axis} = {hi}")
        return self


class ObstacleSpec(_Model):
    """One obstacle. Only boxes for now: ``{box: {min: [...], max: [...]}}``."""

    box: BoxSpec


class WorldSpec(_Model):
    """``world:``: the extent [0, size] on each axis, the cubic cell size and the obstacles."""

    size_m: PositiveVec3
    resolution_m: PositiveFloat
    obstacles: tuple[ObstacleSpec, ...] = ()
    max_cells: StrictPositiveInt = 50_000_000
    hidden_obstacles: tuple[ObstacleSpec, ...] = ()
    """Obstacles unknown to the planner, revealed during a mission once within
    ``planner.sensor_range_m`` (:mod:`morphomove.mission.sensing`)."""


PlannerName = Annotated[str, Field(strict=True, min_length=1)]
"""A planner's registered name. Checked against the planner registry when it is looked up
(:func:`morphomove.planning.base.get_planner`, an error on key ``planner.objective`` naming the
choices), not here: the registry lives in the planning layer, above the world, and any planner
registered with :func:`~morphomove.planning.base.register_planner` is accepted."""


class PlannerSpec(_Model):
    """``planner:``: obstacle inflation for the robot's footprint and the planning objective."""

    inflation_m: NonNegativeFloat = 0.0
    objective: PlannerName = "paper"
    """The planner (``paper``: Algorithm 1; ``energy``, ``time``, ``distance``: the optimal
    search; or any registered name)."""
    shortcut: StrictBool = True
    """Line-of-sight shortcutting of the energy / time / distance plans."""
    sensor_range_m: PositiveFloat = 1.5
    """Range at which hidden obstacles are revealed during a replanning mission [m]."""


QPSolver = Literal["daqp", "qpoases", "osqp", "qrqp", "highs"]
"""CasADi ``conic`` plugins accepted for the MPC (:data:`morphomove.control.mpc.SUPPORTED_SOLVERS`,
kept equal by a test). Checked here so a misspelt name never reaches CasADi's plugin loader."""

MIN_HORIZON = 2
"""The follower applies two sub-steps (one per diagonal pair) per gait cycle, as the paper does;
with N = 1 it would only ever step pair 0 and could not walk."""


class ControllerSpec(_Model):
    """``controller:``: the MPC path follower (paper Table II) and the walk follower.

    Checks that need the robot (``bound_m <= a_max``, ``step_length_m <= bound``) run in
    :func:`morphomove.world.scenario.parse_scenario` once the ``robot:`` overrides are applied.

    The nominal sub-step length has one source, the robot's ``walk_substep_time_s`` /
    ``walk_step_length_m`` (:class:`~morphomove.robot.MorphoGearParams`). ``step_length_m``
    unset (``null``, the default) walks with ``robot.walk_step_length_m``; set, it is that same
    value for this scenario: :func:`~morphomove.world.scenario.parse_scenario` folds it into
    :attr:`Scenario.params.walk_step_length_m <morphomove.world.scenario.Scenario.params>`,
    so the walk follower and the energy model (plan costs, the energy / time objectives) use
    the same step length. Setting it to a value different from an explicit
    ``robot.walk_step_length_m`` is an error (two sources for one number).
    """

    horizon: StrictPositiveInt = 3
    q_diag: tuple[PositiveFloat, PositiveFloat] = (3.0, 3.0)
    r: PositiveFloat = 0.2
    bound_m: PositiveFloat | None = None
    """Bound on each sub-step length along its diagonal [m]; null: a_max (eq. amax)."""
    penalise: Literal["cycle_end", "all"] = "cycle_end"
    """Which predicted positions the MPC cost penalises (:mod:`morphomove.control.mpc`)."""
    solver: QPSolver = "daqp"
    """CasADi ``conic`` plugin for the MPC's QP."""
    on_failure: Literal["raise", "hold"] = "raise"
    """A failed MPC solve ends the walk (``raise``) or holds still (``hold``)."""
    step_length_m: PositiveFloat | None = None
    """Nominal sub-step length of the walk follower [m]; null: the robot's
    ``walk_step_length_m`` (0.12 m by default). See the class docstring for how it reaches the
    energy model."""
    goal_tolerance_m: PositiveFloat = 0.05
    """Distance from the goal that counts as reached [m]."""

    @field_validator("horizon")
    @classmethod
    def _two_substeps_per_cycle(cls, value: int) -> int:
        if value < MIN_HORIZON:
            raise ValueError(
                f"must be at least {MIN_HORIZON}, got {value}: the follower applies two "
                "sub-steps (one per diagonal pair) per gait cycle, as in the paper, so N = 1 "
                "would only ever step pair 0"
            )
        return value


class ScenarioSpec(_Model):
    """The whole scenario file."""

    name: str | None = None
    description: str | None = None
    world: WorldSpec
    start: Vec3
    goal: Vec3
    planner: PlannerSpec = PlannerSpec()
    robot: dict[str, Any] = Field(default_factory=dict)
    controller: ControllerSpec = ControllerSpec()


def section_model(loc: Sequence[int | str]) -> type[BaseModel] | None:
    """The model of the mapping at ``loc`` in a scenario file, or None when it has none.

    Parameters
    ----------
    loc : sequence of str and int
        Keys and list indices from the top of the file, as in a pydantic error's ``loc``:
        ``("world", "obstacles", 0, "box")`` is :class:`BoxSpec`, ``()`` is
        :class:`ScenarioSpec`. The ``robot`` mapping (checked against the robot's parameters,
        not a model) and unknown keys give None.
    """
    model: type[BaseModel] | None = ScenarioSpec
    for part in loc:
        if model is None:
            return None
        if isinstance(part, int):  # an element of a list of models: the model already
            continue
        field = model.model_fields.get(part)
        model = None if field is None else _model_in(field.annotation)
    return model


def allowed_keys(loc: Sequence[int | str]) -> list[str]:
    """The keys the mapping at ``loc`` accepts (:func:`section_model`), in schema order; empty
    when the schema does not list them."""
    model = section_model(loc)
    return [] if model is None else list(model.model_fields)


def _model_in(annotation: Any) -> type[BaseModel] | None:
    """The model inside a field's type (itself, ``X | None``, ``tuple[X, ...]``), else None."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in get_args(annotation):
        found = _model_in(arg)
        if found is not None:
            return found
    return None
