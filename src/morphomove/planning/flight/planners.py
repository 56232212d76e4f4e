"""The built-in flight planners: Algorithm 1's voxel-grid A* and four OMPL planners.

``planner.flight`` names one of :data:`morphomove.roles.FLIGHT_PLANNERS`, whose built-in
entries are the descriptors here (:class:`~.protocol.FlightPlanner`): :data:`ASTAR` (the
voxel-grid 3D A* of Algorithm 1) and the OMPL planners :data:`RRT_CONNECT` (stops at its first
solution), :data:`RRT_STAR`, :data:`INFORMED_RRT_STAR` and :data:`BIT_STAR` (anytime: they refine
their best path for as long as they are let run), each an :class:`~.leg.OmplFlightPlanner`
(its OMPL class, its iteration rate, whether it is anytime). When a solve stops:
:mod:`.solve`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from morphomove import roles
from morphomove.planning.flight.leg import OmplFlightPlanner
from morphomove.planning.flight.protocol import FlightLeg, FlightPlanner, FlightSettings
from morphomove.planning.flight.solve import SolveCounter, termination
from morphomove.world.spatial import BoxIndex

__all__ = [
    "ASTAR",
    "BIT_STAR",
    "FLIGHT_PLANNERS",
    "INFORMED_RRT_STAR",
    "ITERATIONS_PER_S",
    "RRT_CONNECT",
    "RRT_STAR",
    "FlightPlanner",
    "FlightSettings",
    "GridFlightPlanner",
    "OmplFlightPlanner",
    "SolveCounter",
    "make_planner",
    "termination",
]


@dataclass(frozen=True)
class GridFlightPlanner:
    """``astar``: the 3D A* that Algorithm 1 runs on the voxel grid itself (not leg by leg)."""

    name: str = "astar"
    sampled: bool = False
    needs_ompl: bool = False

    def iterations(self, time_s: float) -> int:
        """0: the grid search is not counted in iterations."""
        return 0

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
        """Not a leg planner: Algorithm 1 searches its flights on the voxel grid."""
        raise ValueError("flight: astar is searched on the voxel grid by Algorithm 1 itself")


ASTAR = GridFlightPlanner()
"""``astar``: the voxel-grid 3D A* of Algorithm 1."""

# Iteration rates (iterations of the planner's main loop per second of ``planner.flight_time_s``):
# a fraction of each planner's rate on the paper-barrier and two-walls flights, low enough that
# the count, not the wall-clock bound, ends the solves on a busy machine
# (``benchmarks/bench_aerial.py`` counts the plans the bound decided).
RRT_CONNECT = OmplFlightPlanner("rrt-connect", "RRTConnect", 500.0, anytime=False)
"""``rrt-connect``: OMPL's RRT-Connect, stops at its first solution (restarted, :mod:`.leg`)."""
RRT_STAR = OmplFlightPlanner("rrtstar", "RRTstar", 400.0, anytime=True)
"""``rrtstar``: OMPL's RRT*, anytime."""
INFORMED_RRT_STAR = OmplFlightPlanner("informed-rrtstar", "InformedRRTstar", 100.0, anytime=True)
"""``informed-rrtstar``: OMPL's Informed RRT*, anytime, sampling where a shorter path can lie."""
BIT_STAR = OmplFlightPlanner("bitstar", "BITstar", 2000.0, anytime=True)
"""``bitstar``: OMPL's BIT* (batch-informed trees), anytime."""

FLIGHT_PLANNERS: tuple[str, ...] = tuple(roles.FLIGHT_PLANNERS.names())
"""The registered values of ``planner.flight`` when this module was imported (the registry,
:data:`morphomove.roles.FLIGHT_PLANNERS`, is the reference)."""

ITERATIONS_PER_S: dict[str, float] = {
    p.name: p.iterations_per_s for p in (RRT_CONNECT, RRT_STAR, INFORMED_RRT_STAR, BIT_STAR)
}
"""The built-in OMPL planners' iteration rates by name (read from their descriptors)."""


def make_planner(geometric: Any, name: str, si: Any) -> Any:
    """OMPL's planner of ``planner.flight`` = ``name`` on the space information ``si``.

    Raises
    ------
    ScenarioError
        On key ``planner.flight`` for an unknown name.
    ValueError
        When ``name`` is not an OMPL planner.
    """
    planner = roles.FLIGHT_PLANNERS.get(name)
    if not isinstance(planner, OmplFlightPlanner):
        raise ValueError(f"flight planner {name!r} is not an OMPL planner")
    return planner.make(geometric, si)
