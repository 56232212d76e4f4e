"""Planning: the planner role (:mod:`.base`), plans (:mod:`.plan`), the A* kernels, the paper's
bi-modal planner (Algorithm 1) and the optimal (cell, mode) search.

The built-in planners are registered in :data:`morphomove.roles.PLANNERS` by
``"module:attribute"``: ``paper`` (:data:`.algorithm1.PAPER_PLANNER`) and ``energy``, ``time``,
``distance`` (:class:`~.optimal.OptimalPlanner`), imported when first asked for; their numba
kernels compile (or load from numba's cache) on first use.
"""
