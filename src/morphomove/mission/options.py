"""What a mission runs with: :class:`MissionOptions` (the roles and limits) and
:class:`MissionHooks` (the callbacks), the one place their defaults live.

:func:`morphomove.mission.runner.run_mission` takes a scenario, one :class:`MissionOptions` and
optionally one :class:`MissionHooks`::

    run_mission(scenario, MissionOptions(plant="kinematic", seed=1))
    run_mission(scenario, MissionOptions(walker="open-loop"), MissionHooks(progress=print))

Each role (plant, planner, walk controller) is an object or a registry name; a name is resolved
when the mission starts (:mod:`morphomove.mission.setup`), so building options imports nothing
heavy (no CasADi, no MuJoCo): the command line builds them before ``--help`` prints.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from morphomove.control.base import FlightController, WalkController
    from morphomove.mission.sensing import ObstacleSensor
    from morphomove.planning.base import Planner
    from morphomove.planning.plan import Plan
    from morphomove.progress import Say
    from morphomove.sim.plant import Plant
    from morphomove.sim.sensors import PoseSensor


DEFAULT_PLANT = "twin"
"""The plant when none is given: the MuJoCo digital twin, as for ``morphomove mission``
(``"kinematic"`` is the fast stand-in)."""

DEFAULT_WALKER = "mpc"
"""The walk controller when none is given: the paper's MPC path follower."""

MAX_ROUNDS = 50
"""Safety bound on planning rounds (one per sighting)."""


@dataclass(frozen=True)
class MissionOptions:
    """The roles a mission runs with and its limits; every field has its default here.

    Attributes
    ----------
    plant : a :class:`~morphomove.sim.plant.Plant`, or a name of
        :func:`~morphomove.sim.registry.plant_kinds` (default :data:`DEFAULT_PLANT`), built
        from the true world (hidden obstacles included) with ``seed``, ``disturbance``,
        ``sensor`` and ``flight_controller``
    planner : a :class:`~morphomove.planning.base.Planner`, or a name of
        :func:`~morphomove.planning.base.planner_names`; ``None``: the scenario's
        ``planner.objective``
    walker : a :class:`~morphomove.control.base.WalkController`, or a name of
        :func:`~morphomove.control.base.walk_controller_names` (default :data:`DEFAULT_WALKER`)
    flyer : the :class:`~morphomove.control.base.FlightController` for the plant's flights;
        ``None``: the plant's own (the one named by ``flight_controller``)
    obstacle_sensor : ``None``: a range sensor (``planner.sensor_range_m``) for a scenario with
        ``world.hidden_obstacles``, else the null sensor; pass
        :class:`~morphomove.mission.sensing.NullObstacleSensor` for a blind run
    seed : the plant's seed
    disturbance : the plant's disturbance level; ``None``: the scenario's ``simulator:``
        section. Ignored for a plant given as an object
    sensor : the plant's pose sensor, a name of :func:`~morphomove.sim.sensors.sensor_names` or
        a sensor; ``None``: the scenario's ``simulator.sensor``. Ignored for a plant object
    horizon : MPC horizon; ``None``: the scenario's ``controller.horizon``
    flight_controller : the registered flight controller the plant is built with; ``None``:
        the scenario's ``controller.flight``. Ignored for a plant given as an object
    max_rounds : safety bound on planning rounds (one per sighting); more ends the mission
        ``timed_out``
    max_wall_s : wall-clock budget of the execution [s]; ``None``:
        :func:`~morphomove.mission.setup.wall_budget_s` of the first route's length. A
        mission that runs out of it ends ``timed_out`` (a safety net for runs that cannot end,
        e.g. a step length near zero)
    """

    plant: Plant | str = DEFAULT_PLANT
    planner: Planner | str | None = None
    walker: WalkController | str = DEFAULT_WALKER
    flyer: FlightController | None = None
    obstacle_sensor: ObstacleSensor | None = None
    seed: int = 0
    disturbance: str | None = None
    sensor: str | PoseSensor | None = None
    horizon: int | None = None
    flight_controller: str | None = None
    max_rounds: int = MAX_ROUNDS
    max_wall_s: float | None = None

    def __post_init__(self) -> None:
        if self.max_rounds < 1:
            raise ValueError(f"max_rounds must be at least 1, not {self.max_rounds}")
        if self.max_wall_s is not None and self.max_wall_s < 0:
            raise ValueError(f"max_wall_s must not be negative, not {self.max_wall_s}")


@dataclass(frozen=True)
class MissionHooks:
    """Callbacks of a mission run; each may be ``None``.

    Attributes
    ----------
    progress : receives one line per segment, event and sighting
    on_plant : called with a plant built from its name (e.g. to attach a video recorder);
        not called for a plant given as an object
    on_plan : called with the first plan before it is executed (e.g. to draw it in a video)
    """

    progress: Say | None = None
    on_plant: Callable[[Plant], None] | None = None
    on_plan: Callable[[Plan], None] | None = None
