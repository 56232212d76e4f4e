"""Planning: the planner role (:mod:`.base`, its types in :mod:`.problem`), plans (:mod:`.plan`),
the A* searches (:mod:`.astar` over the kernels of :mod:`.astar_kernels`), the paper's bi-modal
planner (Algorithm 1: :mod:`.algorithm1`, :mod:`.ground_phase`, :mod:`.sampled`) and the optimal
(cell, mode) search (:mod:`.optimal` over :mod:`.modal`), their costs (:mod:`.energy`,
:mod:`.costs`) and repairs (:mod:`.replan`, :mod:`.repair`).

The built-in planners are registered in :data:`morphomove.roles.PLANNERS` by
``"module:attribute"``: ``paper`` (:data:`.algorithm1.PAPER_PLANNER`) and ``energy``, ``time``,
``distance`` (:class:`~.optimal.OptimalPlanner`), imported when first asked for; their numba
kernels compile (or load from numba's cache) on first use.
"""
