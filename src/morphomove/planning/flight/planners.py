"""The flight planners, their settings, and when they stop.

``planner.flight`` names one of :data:`FLIGHT_PLANNERS`: ``astar`` (the voxel-grid 3D A* of
Algorithm 1) or an OMPL planner: RRT-Connect (stops at its first solution), RRT*, Informed RRT*
and BIT* (anytime: they refine their best path for as long as they are let run).

When they stop (reproducibility)
--------------------------------
OMPL's random number generator is seeded from ``planner.flight_seed`` before every leg
(``ompl.util.RNG.setSeed``), so the samplers and the simplifier draw the same numbers on the same
input. What is left is when a planner stops. A wall-clock budget would stop an anytime planner
after however many iterations fit in it on this machine at this moment; here every solve stops on
a **count** instead, :func:`termination`: OMPL evaluates the termination condition once per
iteration of its main loop, and the condition counts the calls.

* RRT*, Informed RRT*, BIT* stop once they have run :meth:`FlightSettings.iterations`
  iterations (the budget ``planner.flight_time_s`` times :data:`ITERATIONS_PER_S`, the
  planner's measured rate) **and** hold a solution (:meth:`Planner.bestCost` finite: RRT* hands
  its path to the problem definition only when it returns); without one they go on until they
  find one.
* RRT-Connect stops at its first solution; a leg runs it again (up to four times) while its runs
  have used less than a quarter of that iteration count (:mod:`.leg`).

The wall-clock budget stays an upper bound: a solve stops when ``flight_time_s`` has passed, and
the leg reports it (:attr:`~.leg.FlightLeg.timed_out`). A leg that did not hit it is the same for
the same seed on any machine, however busy; one that did depends on the machine's speed.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, get_args

from morphomove.world.schema import PlannerSpec

__all__ = [
    "FLIGHT_PLANNERS",
    "ITERATIONS_PER_S",
    "FlightSettings",
    "SolveCounter",
    "make_planner",
    "termination",
]

FLIGHT_PLANNERS: tuple[str, ...] = get_args(PlannerSpec.model_fields["flight"].annotation)
"""Values of ``planner.flight``: ``astar`` is the voxel-grid 3D A* of Algorithm 1, the others
the OMPL planners."""

ITERATIONS_PER_S: dict[str, float] = {
    "rrt-connect": 500.0,
    "rrtstar": 400.0,
    "informed-rrtstar": 100.0,
    "bitstar": 2000.0,
}
"""Iterations of each OMPL planner's main loop (evaluations of its termination condition) per
second of ``planner.flight_time_s``. Measured on the paper-barrier and two-walls flights
(0.5 s, OMPL 2.0.1, one core of the quiet 2-core development machine, Python validity checks):
RRT* 1400 to 2000 /s, Informed RRT* 300 to 440 /s (its informed rejection sampling over the
goal samples), BIT* 14 000 to 24 000 /s, RRT-Connect's runs about 2000 /s. A quarter of that
is taken (an eighth for BIT*, whose iterations are the least even: some start a batch of
samples): at half, the compare suite's flights ran into the budget in 12 of 45 plans with RRT*
and 41 of 45 with BIT* while the machine ran three other jobs (load average 4.8), since an
iteration costs more on worlds with more boxes near the flight and on a shared core; at a
quarter BIT* still did in 7 of 45. With these rates none did on such a machine
(``benchmarks/bench_aerial.py`` counts the plans the budget decided), and the budget, an upper
bound, rarely decides."""


@dataclass(frozen=True)
class FlightSettings:
    """How the flight legs are planned (``planner.flight``, ``planner.flight_time_s``,
    ``planner.flight_seed``).

    Attributes
    ----------
    planner : str
        One of :data:`FLIGHT_PLANNERS`.
    time_s : float
        OMPL's planning budget per leg [s]: the iteration count derives from it
        (:meth:`iterations`), and it bounds every solve's wall time.
    seed : int
        Seed of OMPL's random number generator (> 0).
    """

    planner: str = "astar"
    time_s: float = 0.5
    seed: int = 1

    @property
    def sampled(self) -> bool:
        """True for an OMPL planner (anything but ``astar``)."""
        return self.planner != "astar"

    def iterations(self) -> int:
        """The iteration count of a leg: ``time_s`` times the planner's
        :data:`ITERATIONS_PER_S` (at least 1); 0 for ``astar``."""
        if not self.sampled:
            return 0
        return max(1, math.ceil(self.time_s * ITERATIONS_PER_S[self.planner]))


def make_planner(geometric: Any, name: str, si: Any) -> Any:
    """OMPL's planner of ``planner.flight`` = ``name`` on the space information ``si``."""
    if name == "rrt-connect":
        return geometric.RRTConnect(si)
    if name == "rrtstar":
        return geometric.RRTstar(si)
    if name == "informed-rrtstar":
        return geometric.InformedRRTstar(si)
    if name == "bitstar":
        return geometric.BITstar(si)
    raise ValueError(f"no OMPL flight planner {name!r}; use one of {FLIGHT_PLANNERS[1:]}")


class SolveCounter:
    """The iterations of the solves of one leg and whether the wall-clock bound stopped one.

    Attributes
    ----------
    iterations : int
        Evaluations of the termination conditions so far (one per iteration of a planner's main
        loop).
    timed_out : bool
        True once a solve was stopped by its wall-clock bound rather than by its count or its
        first solution.
    """

    def __init__(self) -> None:
        self.iterations = 0
        self.timed_out = False


def termination(
    base: Any,
    planner: Any,
    count: int | None,
    time_s: float,
    counter: SolveCounter,
) -> Any:
    """The termination condition of one solve (module docstring).

    Parameters
    ----------
    base : ``ompl.base``
    planner : the OMPL planner (its ``bestCost``)
    count : stop after this many iterations once the planner holds a solution; ``None``: stop
        on the time bound alone (RRT-Connect, which returns at its first solution anyway)
    time_s : the wall-clock bound of this solve [s]
    counter : counts the iterations, records a stop by the time bound
    """
    t0 = time.perf_counter()
    start = counter.iterations

    def done() -> bool:
        counter.iterations += 1
        past = count is not None and counter.iterations - start > count
        if past and math.isfinite(planner.bestCost().value()):
            return True
        if time.perf_counter() - t0 >= time_s:
            counter.timed_out = True
            return True
        return False

    return base.PlannerTerminationCondition(done)
