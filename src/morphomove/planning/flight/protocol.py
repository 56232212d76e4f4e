"""The flight planner role: what a name of ``planner.flight`` must provide.

A flight planner plans the flight legs of the paper's planner (Algorithm 1, lines 19-29): from
a take-off point on the ground (or a hovering start) to the goal in the air or to the first
landable ground beyond the obstacle. They are registered in
:data:`morphomove.roles.FLIGHT_PLANNERS`; a new one is one object satisfying
:class:`FlightPlanner` and one ``roles.FLIGHT_PLANNERS.register(name, planner, description)``::

    class StraightUp:
        name = "straight-up"
        sampled = True          # plans its legs itself, against the exact boxes
        needs_ompl = False

        def iterations(self, time_s): return 0
        def plan_leg(self, index, size_m, resolution_m, start_m, goal_m, landable, settings):
            ...                 # a FlightLeg, or raise NoPathError

The built-in ``astar`` is the exception: ``sampled`` is False and Algorithm 1 runs its 3D A* on
the voxel grid itself (:func:`~morphomove.planning.algorithm1.plan_bimodal_grid`).

Imports no planner: the descriptors live in :mod:`.planners`, loaded on first use.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from morphomove import roles
from morphomove.world.spatial import BoxIndex

__all__ = ["FlightLeg", "FlightPlanner", "FlightSettings"]


@dataclass(frozen=True, eq=False)
class FlightLeg:
    """One planned flight.

    Attributes
    ----------
    points : (K, 3) float array [m]
        From the take-off point on the ground (or the hovering start) through the climb, the
        flight and the descent to the landing point on the ground (or the air goal).
    landing_cell : (2,) int tuple or None
        The ground cell landed in (the walk resumes at its centre); None when the leg ends at
        an air goal.
    time_s : float
        Wall time of the leg [s].
    iterations : int
        Iterations of the planner's solves (for OMPL: evaluations of their termination
        conditions).
    timed_out : bool
        True when a wall-clock bound rather than the iteration count stopped a solve: then the
        leg depends on the machine's speed.
    """

    points: NDArray[np.float64]
    landing_cell: tuple[int, int] | None
    time_s: float
    iterations: int = 0
    timed_out: bool = False


@runtime_checkable
class FlightPlanner(Protocol):
    """What :data:`morphomove.roles.FLIGHT_PLANNERS` holds (module docstring).

    Attributes
    ----------
    name : str
        The registered name, the value of ``planner.flight``.
    sampled : bool
        True when :meth:`plan_leg` plans the legs (in continuous space against the exact
        boxes); False for the voxel-grid A* of Algorithm 1.
    needs_ompl : bool
        True when planning needs OMPL (checked before planning, an error on ``planner.flight``).
    """

    name: str
    sampled: bool
    needs_ompl: bool

    def iterations(self, time_s: float) -> int:
        """The iteration count of a leg given the budget ``time_s`` [s] (0 when not counted)."""
        ...

    def plan_leg(
        self,
        index: BoxIndex,
        size_m: tuple[float, float, float],
        resolution_m: float,
        start_m: NDArray[np.float64],
        goal_m: NDArray[np.float64],
        landable: NDArray[np.bool_],
        settings: FlightSettings,
    ) -> FlightLeg:
        """One flight leg from ``start_m`` (on the ground, ``z = 0``, or hovering) to
        ``goal_m`` when it is in the air (``z > 0``), else to a landing on a ``landable`` ground
        cell (``(nx, ny)`` bool, cells of edge ``resolution_m``), clear of ``index``'s boxes
        inside the world ``size_m``; raises :class:`~morphomove.errors.NoPathError` when none
        is found."""
        ...


@dataclass(frozen=True)
class FlightSettings:
    """How the flight legs are planned (``planner.flight``, ``planner.flight_time_s``,
    ``planner.flight_seed``).

    Attributes
    ----------
    planner : str
        A name of :data:`morphomove.roles.FLIGHT_PLANNERS`.
    time_s : float
        OMPL's planning budget per leg [s]: the iteration count derives from it
        (:meth:`iterations`), and it bounds every solve's wall time.
    seed : int
        Seed of OMPL's random number generator (> 0).
    """

    planner: str = "astar"
    time_s: float = 0.5
    seed: int = 1

    def flight_planner(self) -> FlightPlanner:
        """The flight planner registered as :attr:`planner`
        (:data:`morphomove.roles.FLIGHT_PLANNERS`).

        Raises
        ------
        ScenarioError
            On key ``planner.flight`` for an unknown name.
        """
        planner: FlightPlanner = roles.FLIGHT_PLANNERS.get(self.planner)
        return planner

    @property
    def sampled(self) -> bool:
        """True when the flight planner plans its legs itself (:attr:`FlightPlanner.sampled`),
        False for the voxel-grid A* that Algorithm 1 runs on the grid."""
        return self.flight_planner().sampled

    def iterations(self) -> int:
        """The iteration count of a leg (:meth:`FlightPlanner.iterations` of ``time_s``)."""
        return self.flight_planner().iterations(self.time_s)


def register_flight_planner(
    name: str, planner: FlightPlanner | str, description: str = "", *, replace: bool = False
) -> None:
    """Make ``planner`` (a :class:`FlightPlanner`, or its ``"module:attribute"``) the flight
    planner ``planner.flight: NAME`` (``--flight NAME``), described by one line."""
    roles.FLIGHT_PLANNERS.register(name, planner, description, replace=replace)


def flight_planner_names() -> list[str]:
    """The registered flight planners (the built-ins first)."""
    return roles.FLIGHT_PLANNERS.names()
