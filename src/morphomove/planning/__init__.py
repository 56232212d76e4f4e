"""Planning: the planner role and registry (:mod:`.base`), plans (:mod:`.plan`), the A* kernels,
the paper's bi-modal planner (Algorithm 1) and the optimal (cell, mode) search.

Importing the package registers the built-in planners: ``paper``
(:class:`~.algorithm1.Algorithm1Planner`) and ``energy``, ``time``, ``distance``
(:class:`~.optimal.OptimalPlanner`). Their numba kernels compile (or load from numba's cache)
on first use, not on import.
"""

from morphomove.planning.algorithm1 import Algorithm1Planner
from morphomove.planning.base import register_planner
from morphomove.planning.costs import OBJECTIVES
from morphomove.planning.optimal import OptimalPlanner

register_planner("paper", Algorithm1Planner())
for _objective in OBJECTIVES:
    register_planner(_objective, OptimalPlanner(_objective))
