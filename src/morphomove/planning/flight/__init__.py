"""Sampling-based flight legs with OMPL (RRT-Connect, RRT*, Informed RRT*, BIT*), one concept a
module.

The paper closes with "sampling-based algorithms for aerial mode since they can potentially
perform better in 3D scenarios and are relatively faster". These modules plan one flight leg of
Algorithm 1 (:func:`~morphomove.planning.sampled.plan_bimodal_sampled` runs the rounds) in
continuous space against the exact boxes (:class:`~morphomove.world.spatial.BoxIndex`), so its
cost does not grow with the volume of a voxel grid:

* :mod:`.protocol`: the flight planner role (:class:`~.protocol.FlightPlanner`, what a name of
  ``planner.flight`` in :data:`morphomove.roles.FLIGHT_PLANNERS` provides), the settings and
  the planned leg; imports no planner;
* :mod:`.planners`: the built-in flight planners (the grid's ``astar`` and four OMPL ones);
* :mod:`.solve`: when an OMPL solve stops (an iteration count derived from the budget, the
  budget an upper bound: the same seed gives the same plan);
* :mod:`.space`: OMPL's import, the state space over the world and its exact validity checks;
* :mod:`.landing`: Algorithm 1's landing rule as OMPL's goal region, the landing cut and the
  lowered landing point;
* :mod:`.refine`: the exact post-processing (string pulling, pattern search);
* :mod:`.leg`: one OMPL leg, from the take-off point to the landing cell.

OMPL is an optional dependency (``pip install morphomove[aerial]``), imported on first use;
asking for a sampling-based flight without it is an error on key ``planner.flight`` (exit 2).
"""
