"""When an OMPL solve stops: an iteration count, the wall-clock budget an upper bound.

When they stop (reproducibility)
--------------------------------
OMPL's random number generator is seeded from ``planner.flight_seed`` before every leg
(``ompl.util.RNG.setSeed``), so the samplers and the simplifier draw the same numbers on the same
input. What is left is when a planner stops. A wall-clock budget would stop an anytime planner
after however many iterations fit in it on this machine at this moment; here every solve stops on
a **count** instead, :func:`termination`: OMPL evaluates the termination condition once per
iteration of its main loop, and the condition counts the calls.

* RRT*, Informed RRT*, BIT* stop once they have run
  :meth:`~.protocol.FlightSettings.iterations` iterations (the budget
  ``planner.flight_time_s`` times the planner's
  :attr:`~.leg.OmplFlightPlanner.iterations_per_s`) **and** hold a solution
  (``Planner.bestCost`` finite: RRT* hands its path to the problem definition only when it
  returns); without one they go on until they find one.
* RRT-Connect stops at its first solution; a leg runs it again (up to four times) while its runs
  have used less than a quarter of that iteration count (:mod:`.leg`).

The wall-clock budget stays an upper bound: a solve stops when ``flight_time_s`` has passed, and
the leg reports it (:attr:`~.leg.FlightLeg.timed_out`). A leg that did not hit it is the same for
the same seed on any machine, however busy; one that did depends on the machine's speed.
"""

from __future__ import annotations

import math
import time
from typing import Any

__all__ = ["SolveCounter", "termination"]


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
