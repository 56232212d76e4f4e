"""One optimal search over (cell, mode) states: the cheapest walk/fly route for an objective.

The paper's Algorithm 1 (Section IV) is greedy: a 2D A* first (lines 1-8), then a 3D A* from
the explored ground cell nearest the goal that lands as soon as it can (lines 9-14). It never
weighs a short hop against a long walk around, nor where taking off is cheapest. Here one A*
searches the whole bi-modal graph at once and minimises the objective's cost exactly
(:mod:`.costs`):

* **Walk states**: the free ground cells (k = 0), 8-connected in the plane, diagonal moves only
  when both orthogonal neighbours are free (no corner cutting). Position: the cell centre at
  z = 0.
* **Fly states**: the free cells with k >= 1, 26-connected; a move is allowed only when every
  cell of the unit box it spans is free (no corner cutting). Position: the cell centre.
* **Mode switches**: take-off from a free ground cell (i, j, 0) to the free air cell above it
  (i, j, 1), a vertical climb of 1.5 cells plus the fixed take-off cost; landing the other way.

Since walking happens only on k = 0 and flying only on k >= 1, a state is just a cell: its
layer tells the mode. The heuristic is ``heuristic_per_m * |p - goal|`` (admissible and
consistent, :class:`~.costs.EdgeCosts`), so the first time the goal is popped its cost is
optimal on this graph (up to the tie-break towards the start-goal line: a key offset of at most
1e-9 of a cell's cost per cell of cross-track distance, which makes equal-cost grid paths hug
the line so that they shortcut well). The kernel runs in numba with no Python per node (the
binary heap with lazy deletion of :mod:`.heap` over flat cell indices).

*Heuristic.* Let ``F(d)`` be the cost of flying the straight displacement ``d`` (the edge
cost of :class:`~.costs.EdgeCosts`: a seminorm of ``d`` plus the climb, hence subadditive).
When walking costs at least as much per metre as level flight (true for all three objectives
with the default robot: 1025 vs 773 J/m, 11.8 vs 0.5 s/m, 1 vs 1 m/m), every route from p costs
at least ``F(goal - p)`` plus the switches it cannot avoid: an air state bound for a ground goal
must land (``L + F``); a ground state either walks all the way (``>= walk_per_m * |dh|``) or takes
off and lands at least once (``T + L + F``), so ``h = min(walk_per_m |dh|, T + L + F)``. Each
term is consistent over every edge type, and so is their minimum. Otherwise the bound falls
back to ``heuristic_per_m * |goal - p|`` with the same switch terms. The switch terms matter: a
pure distance-rate heuristic leaves the fixed take-off and landing costs (12 kJ for energy) out
of the estimate and A* then floods nearly every air cell before the goal.

After the search, :mod:`.shortcut` (on by default, ``planner.shortcut``) removes the grid
zig-zags; shortcutting never raises the cost (the cost of a flight piece is a seminorm of its
displacement plus the climb, so a straight line is never dearer than the path it replaces).

:class:`OptimalPlanner` is this search as the ``energy`` / ``time`` / ``distance`` planner
(:mod:`.base`); :class:`ModalSearch` and :func:`modal_search` are the search itself.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass, replace

import numba
import numpy as np
from numpy.typing import NDArray

from morphomove.errors import NoPathError
from morphomove.planning.base import (
    Planner,
    PlanningProblem,
    Repair,
    resume_route,
    robot_cell,
    warm_up_problem,
)
from morphomove.planning.costs import (
    EdgeCosts,
    edge_costs,
    energy_model,
    estimate_plan,
    objective_weights,
)
from morphomove.planning.heap import heap_grow, heap_pop, heap_push, trace
from morphomove.planning.plan import Plan
from morphomove.planning.repair import repair_path
from morphomove.planning.shortcut import shortcut_segments


@dataclass(frozen=True)
class ModalResult:
    """What :func:`modal_search` found.

    Attributes
    ----------
    found : bool
    path : (M, 3) int array
        Cells (i, j, k) from start to goal; k = 0 walked, k >= 1 flown. Empty when not found.
    cost : float
        Objective cost of the path (``inf`` when not found).
    expanded : int
        States expanded.
    """

    found: bool
    path: NDArray[np.int64]
    cost: float
    expanded: int


@numba.njit(cache=True, inline="always")
def _fly_cost(dh: float, dz: float, c: NDArray[np.float64]) -> float:
    t = max(dh * c[2], abs(dz) * c[3])
    return c[1] * t + c[4] * max(dz, 0.0) + c[5] * math.sqrt(dh * dh + dz * dz)


def _flight_moves(
    res: float, cvec: NDArray[np.float64]
) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """The 26 flight moves (cells) and their costs."""
    moves = np.array(
        [
            (a, b, k)
            for a in (-1, 0, 1)
            for b in (-1, 0, 1)
            for k in (-1, 0, 1)
            if (a, b, k) != (0, 0, 0)
        ],
        dtype=np.int64,
    )
    cost = np.array(
        [
            _fly_cost.py_func(res * math.hypot(float(a), float(b)), res * float(k), cvec)
            for a, b, k in moves
        ]
    )
    return moves, cost


def lattice_gauge_vertices(res: float, costs: EdgeCosts) -> NDArray[np.float64]:
    """Vertices ``y`` of the dual polytope ``{y : y . m_q <= c_q}`` of the 26 flight moves.

    The cheapest obstacle-free lattice flight over a displacement ``d`` (cells) is the LP
    ``min sum n_q c_q  s.t.  sum n_q m_q = d, n >= 0``, whose dual optimum is
    ``max_y y . d`` over these vertices (LP duality; the polytope is bounded because the moves
    span every direction). That gauge is exact on each move and subadditive, hence a
    consistent A* heuristic that also accounts for the lattice's limited climb slopes.

    Returns
    -------
    (V, 3) float array [cost per cell].
    """
    moves, cost = _flight_moves(res, costs.kernel_vector())
    mf = moves.astype(float)
    idx = np.array(
        [(a, b, c) for a in range(26) for b in range(a + 1, 26) for c in range(b + 1, 26)]
    )
    mats = mf[idx]  # (T, 3, 3)
    det = np.linalg.det(mats)
    ok = np.abs(det) > 1e-9
    ys = np.linalg.solve(mats[ok], cost[idx[ok]][..., None])[..., 0]
    scale = max(float(cost.max()), 1e-300)
    feasible = np.all(ys @ mf.T <= cost[None, :] + 1e-9 * scale, axis=1)
    verts = ys[feasible]
    if len(verts) == 0:  # cannot happen for positive costs; keep a valid (zero) bound
        return np.zeros((1, 3))
    _, first = np.unique(np.round(verts / scale, 9), axis=0, return_index=True)
    return np.ascontiguousarray(verts[np.sort(first)])


@numba.njit(cache=True, inline="always")
def _gauge(verts: NDArray[np.float64], a: float, b: float, k: float) -> float:
    best = 0.0
    for v in range(verts.shape[0]):
        val = verts[v, 0] * a + verts[v, 1] * b + verts[v, 2] * k
        if val > best:
            best = val
    return best


@numba.njit(cache=True)
def _heuristic(
    i: int,
    j: int,
    k: int,
    gi: int,
    gj: int,
    gk: int,
    res: float,
    c: NDArray[np.float64],
    verts: NDArray[np.float64],
    to_cost: float,
    la_cost: float,
) -> float:
    """Consistent lower bound of the cost from cell (i, j, k) to the goal (module docstring,
    *Heuristic*). ``to_cost`` / ``la_cost``: full take-off / landing edge costs."""
    di = float(gi - i)
    dj = float(gj - j)
    dh = math.sqrt(di * di + dj * dj)
    lattice = c[9] > 0.5
    if lattice:
        adi = abs(di)
        adj = abs(dj)
        walk = c[0] * res * (max(adi, adj) - min(adi, adj) + math.sqrt(2.0) * min(adi, adj))
    else:
        walk = c[8] * res * dh
    if k == 0:
        if gk == 0:
            fly = _gauge(verts, di, dj, 0.0) if lattice else c[8] * res * dh
            return min(walk, to_cost + la_cost + fly)
        if lattice:
            return to_cost + _gauge(verts, di, dj, float(gk - 1))
        return to_cost + c[8] * res * math.sqrt(dh * dh + (gk - 1.0) ** 2)
    if gk == 0:
        if lattice:
            return la_cost + _gauge(verts, di, dj, float(1 - k))
        return la_cost + c[8] * res * math.sqrt(dh * dh + (1.0 - k) ** 2)
    if lattice:
        return _gauge(verts, di, dj, float(gk - k))
    return c[8] * res * math.sqrt(dh * dh + float(gk - k) ** 2)


@numba.njit(cache=True)
def _flight_tables(
    res: float, c: NDArray[np.float64]
) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.int64], NDArray[np.int64]]:
    """The 26 flight moves for :func:`_search_kernel`: offsets ``(26, 3)``, costs ``(26,)``,
    the cells of the unit box each one spans ``(26, 7, 3)`` (offsets from the move's origin)
    and how many of them ``(26,)``."""
    offs = np.empty((26, 3), dtype=np.int64)
    ocost = np.empty(26, dtype=np.float64)
    box = np.zeros((26, 7, 3), dtype=np.int64)
    nbox = np.zeros(26, dtype=np.int64)
    m = 0
    for di in range(-1, 2):
        for dj in range(-1, 2):
            for dk in range(-1, 2):
                if di == 0 and dj == 0 and dk == 0:
                    continue
                offs[m, 0] = di
                offs[m, 1] = dj
                offs[m, 2] = dk
                ocost[m] = _fly_cost(res * math.sqrt(di * di + dj * dj), res * dk, c)
                cnt = 0
                for sub in range(1, 8):
                    if (sub & 1 and di == 0) or (sub & 2 and dj == 0) or (sub & 4 and dk == 0):
                        continue
                    box[m, cnt, 0] = di if sub & 1 else 0
                    box[m, cnt, 1] = dj if sub & 2 else 0
                    box[m, cnt, 2] = dk if sub & 4 else 0
                    cnt += 1
                nbox[m] = cnt
                m += 1
    return offs, ocost, box, nbox


@numba.njit(cache=True)
def _search_kernel(
    occ: NDArray[np.bool_],
    start: int,
    goal: int,
    res: float,
    c: NDArray[np.float64],
    verts: NDArray[np.float64],
    g: NDArray[np.float64],
    parent: NDArray[np.int64],
    seen: NDArray[np.int32],
    closed: NDArray[np.int32],
    gen: int,
    term: NDArray[np.int32],
    term_cost: NDArray[np.float64],
    use_term: bool,
) -> tuple[bool, float, int, int]:
    """A* on the (cell, mode) graph over flat indices of ``occ`` (nx, ny, nz).

    ``g``, ``parent``, ``seen``, ``closed`` are (nx*ny*nz,) work arrays reused across calls:
    ``g[v]`` and ``parent[v]`` are valid only where ``seen[v] == gen`` and ``v`` is closed where
    ``closed[v] == gen``, so a call costs nothing for the cells it never touches (repairs).
    With ``use_term``, cells with ``term[v] == gen`` are also terminals: reaching ``v`` and
    then paying ``term_cost[v]`` (a known path on to ``goal``) ends the search, through a
    virtual entry ``-(v + 1)`` of key ``g[v] + term_cost[v]`` (exact, so the first one popped
    is optimal; ``term_cost[v] >= h(v)`` keeps A* admissible). Returns
    (found, cost, expanded, node reached: ``goal`` or the terminal spliced at).

    One function of about 150 lines on purpose: numba compiles it into one loop with no
    Python per node, and the per-node work (neighbour gathering for the two modes, relaxation
    with the tie-break and the terminals) shares the loop's local state.
    """
    nx, ny, nz = occ.shape
    syz = ny * nz
    gi = goal // syz
    gj = (goal // nz) % ny
    gk = goal % nz
    walk_diag = c[0] * res * math.sqrt(2.0)
    walk_straight = c[0] * res
    offs, ocost, box, nbox = _flight_tables(res, c)
    to_cost = c[6] + _fly_cost(0.0, 1.5 * res, c)
    la_cost = c[7] + _fly_cost(0.0, -1.5 * res, c)

    keys = np.empty(1 << 16, dtype=np.float64)
    vals = np.empty(1 << 16, dtype=np.int64)
    size = 0
    g[start] = 0.0
    parent[start] = start + 1
    seen[start] = gen
    h0 = _heuristic(
        start // syz, (start // nz) % ny, start % nz, gi, gj, gk, res, c, verts, to_cost, la_cost
    )
    # Tie-break towards the start-goal line: among equal f, expand the node nearest the line
    # (a key offset of at most 1e-9 of a cell's cost per cell of cross-track distance, far below
    # any real cost difference), so equal-cost grid paths hug the line and shortcut well.
    si0 = float(start // syz)
    sj0 = float((start // nz) % ny)
    sk0 = float(start % nz)
    ux = gi - si0
    uy = gj - sj0
    uz = gk - sk0
    un = math.sqrt(ux * ux + uy * uy + uz * uz)
    if un > 0:
        ux /= un
        uy /= un
        uz /= un
    tie = 1e-9 * c[8] * res
    size = heap_push(keys, vals, size, h0, start)
    if use_term and term[start] == gen:
        size = heap_push(keys, vals, size, term_cost[start], -(start + 1))
    expanded = 0
    nb = np.empty(32, dtype=np.int64)
    nbc = np.empty(32, dtype=np.float64)
    while size > 0:
        u = vals[0]
        ku = keys[0]
        size = heap_pop(keys, vals, size)
        if u < 0:
            return True, ku, expanded, -u - 1
        if closed[u] == gen:
            continue
        closed[u] = gen
        expanded += 1
        if u == goal:
            return True, g[u], expanded, u
        i = u // syz
        j = (u // nz) % ny
        k = u % nz
        cnt = 0
        if k == 0:
            for di in range(-1, 2):
                for dj in range(-1, 2):
                    if di == 0 and dj == 0:
                        continue
                    a = i + di
                    b = j + dj
                    if a < 0 or a >= nx or b < 0 or b >= ny or occ[a, b, 0]:
                        continue
                    if di != 0 and dj != 0:
                        if occ[a, j, 0] or occ[i, b, 0]:
                            continue
                        nbc[cnt] = walk_diag
                    else:
                        nbc[cnt] = walk_straight
                    nb[cnt] = a * syz + b * nz
                    cnt += 1
            if nz > 1 and not occ[i, j, 1]:
                nb[cnt] = u + 1
                nbc[cnt] = to_cost
                cnt += 1
        else:
            interior = i >= 1 and i < nx - 1 and j >= 1 and j < ny - 1 and k >= 2 and k < nz - 1
            for q in range(26):
                a = i + offs[q, 0]
                b = j + offs[q, 1]
                e = k + offs[q, 2]
                if not interior and (a < 0 or a >= nx or b < 0 or b >= ny or e < 1 or e >= nz):
                    continue
                ok = True
                for r in range(nbox[q]):
                    if occ[i + box[q, r, 0], j + box[q, r, 1], k + box[q, r, 2]]:
                        ok = False
                        break
                if not ok:
                    continue
                nb[cnt] = a * syz + b * nz + e
                nbc[cnt] = ocost[q]
                cnt += 1
            if k == 1 and not occ[i, j, 0]:
                nb[cnt] = u - 1
                nbc[cnt] = la_cost
                cnt += 1
        gu = g[u]
        for q in range(cnt):
            v = nb[q]
            if closed[v] == gen:
                continue
            nv = gu + nbc[q]
            if seen[v] != gen or nv < g[v]:
                seen[v] = gen
                g[v] = nv
                parent[v] = u + 1
                h = _heuristic(
                    v // syz, (v // nz) % ny, v % nz, gi, gj, gk, res, c, verts, to_cost, la_cost
                )
                if size >= len(keys):
                    keys, vals = heap_grow(keys, vals, size)
                wx = v // syz - si0
                wy = (v // nz) % ny - sj0
                wz = v % nz - sk0
                cx = wy * uz - wz * uy
                cy = wz * ux - wx * uz
                cz = wx * uy - wy * ux
                h += tie * math.sqrt(cx * cx + cy * cy + cz * cz)
                size = heap_push(keys, vals, size, nv + h, v)
                if use_term and term[v] == gen:
                    if size >= len(keys):
                        keys, vals = heap_grow(keys, vals, size)
                    size = heap_push(keys, vals, size, nv + term_cost[v], -(v + 1))
    return False, np.inf, expanded, -1


class ModalSearch:
    """Reusable work arrays for repeated searches on grids of one shape (replanning).

    ``search(occ, start, goal, costs)`` runs the kernel without reallocating its
    ``(nx*ny*nz,)`` arrays.
    """

    def __init__(self, shape: tuple[int, int, int]) -> None:
        n = shape[0] * shape[1] * shape[2]
        self.shape = shape
        self._g = np.empty(n, dtype=np.float64)
        self._parent = np.empty(n, dtype=np.int64)
        self._seen = np.zeros(n, dtype=np.int32)
        self._closed = np.zeros(n, dtype=np.int32)
        self._term = np.zeros(n, dtype=np.int32)
        self._term_cost = np.zeros(n, dtype=np.float64)
        self._gen = 0
        self._consts: dict[
            tuple[float, EdgeCosts], tuple[NDArray[np.float64], NDArray[np.float64]]
        ] = {}

    def search(
        self,
        occupied: NDArray[np.bool_],
        resolution_m: float,
        start: tuple[int, int, int],
        goal: tuple[int, int, int],
        costs: EdgeCosts,
        terminals: NDArray[np.int64] | None = None,
        terminal_costs: NDArray[np.float64] | None = None,
    ) -> ModalResult:
        """Optimal path from cell ``start`` to cell ``goal`` (each (i, j, k)).

        ``terminals`` ((T, 3) cells) with ``terminal_costs`` ((T,), the known cost from each
        on to ``goal``, at least the heuristic) allow ending at a terminal: the result's path
        then ends there (see :attr:`ModalResult.path`), and its cost includes the terminal's.
        """
        nx, ny, nz = occupied.shape
        s = (start[0] * ny + start[1]) * nz + start[2]
        t = (goal[0] * ny + goal[1]) * nz + goal[2]
        key = (float(resolution_m), costs)
        if key not in self._consts:
            self._consts[key] = (
                costs.kernel_vector(),
                lattice_gauge_vertices(float(resolution_m), costs),
            )
        cvec, verts = self._consts[key]
        self._gen += 1
        if self._gen >= 2**31 - 1:
            self._seen[:] = 0
            self._closed[:] = 0
            self._term[:] = 0
            self._gen = 1
        use_term = terminals is not None and len(terminals) > 0
        if use_term:
            assert terminals is not None and terminal_costs is not None
            flat_t = (terminals[:, 0] * ny + terminals[:, 1]) * nz + terminals[:, 2]
            self._term[flat_t] = self._gen
            self._term_cost[flat_t] = terminal_costs
        found, cost, expanded, reached = _search_kernel(
            np.ascontiguousarray(occupied),
            s,
            t,
            float(resolution_m),
            cvec,
            verts,
            self._g,
            self._parent,
            self._seen,
            self._closed,
            self._gen,
            self._term,
            self._term_cost,
            use_term,
        )
        if not found:
            return ModalResult(False, np.zeros((0, 3), dtype=np.int64), math.inf, int(expanded))
        flat = trace(self._parent, reached)
        path = np.stack(np.unravel_index(flat, (nx, ny, nz)), axis=1).astype(np.int64)
        return ModalResult(True, path, float(cost), int(expanded))


def modal_search(
    occupied: NDArray[np.bool_],
    resolution_m: float,
    start: tuple[int, int, int],
    goal: tuple[int, int, int],
    costs: EdgeCosts,
) -> ModalResult:
    """Optimal (cell, mode) path from ``start`` to ``goal`` cells (module docstring).

    Parameters
    ----------
    occupied : (nx, ny, nz) bool array
    resolution_m : float
    start, goal : (i, j, k) cells; k = 0 means standing on the ground (walk state).
    costs : EdgeCosts of the objective.
    """
    return ModalSearch(occupied.shape).search(occupied, resolution_m, start, goal, costs)


class OptimalPlanner(Planner):
    """The optimal (cell, mode) search as the planner of one objective (module docstring).

    ``OptimalPlanner("energy")``, ``("time")`` and ``("distance")`` are registered under their
    objective's name. Plans are shortcut on the problem's map when ``problem.shortcut``
    (:mod:`.shortcut`); :attr:`Plan.extras` holds the plan's cost under the energy model
    (``energy_j``, ``time_s``, ...), ``search_cost`` (the objective's optimum on the grid) and
    ``shortcut``. The repair is the local repair of :mod:`.repair` (:func:`~.repair.repair_path`:
    search near the break and splice, a search from scratch as the fall-back).

    The work arrays of the search (``(nx*ny*nz,)`` each, :class:`ModalSearch`) are kept per
    thread for the last grid shape, so a mission's repairs do not allocate them again.
    """

    def __init__(self, objective: str) -> None:
        objective_weights(objective)  # ValueError for an objective without a cost
        self.name = objective
        self._local = threading.local()
        self._warm = False

    def _search(self, shape: tuple[int, int, int]) -> ModalSearch:
        search: ModalSearch | None = getattr(self._local, "search", None)
        if search is None or search.shape != shape:
            search = ModalSearch(shape)
            self._local.search = search
        return search

    def _costs(self, problem: PlanningProblem) -> EdgeCosts:
        return edge_costs(energy_model(problem.params), self.name)

    def plan(self, problem: PlanningProblem) -> Plan:
        """The optimal plan for the objective: ``start_m`` / ``goal_m`` with z = 0 (or in a
        ground cell) are walk states, higher ones fly states.

        Raises
        ------
        NoPathError
            When the goal cannot be reached even by flying.
        """
        t0 = time.perf_counter()
        model = energy_model(problem.params)
        costs = edge_costs(model, self.name)
        grid = problem.grid
        start = grid.world_to_cell(problem.start_m)
        goal = grid.world_to_cell(problem.goal_m)
        occ = np.array(grid.occupied, dtype=bool, order="C")  # writable: one kernel type
        result = self._search(grid.shape).search(occ, grid.resolution_m, start, goal, costs)
        if not result.found:
            raise NoPathError(
                f"no route from start {tuple(problem.start_m)} to goal {tuple(problem.goal_m)}, "
                f"not even by flying ({result.expanded} states explored)"
            )
        plan = self.follow_cells(problem, result.path, result.expanded, 0.0)
        plan = replace(plan, planning_time_s=time.perf_counter() - t0)
        return plan.with_extras(
            {
                **estimate_plan(plan, model).to_json(),
                "search_cost": float(result.cost),
                "shortcut": bool(problem.shortcut),
            }
        )

    def follow_cells(
        self, problem: PlanningProblem, cells: NDArray[np.int64], expanded: int, time_s: float
    ) -> Plan:
        """The plan along ``cells``, shortcut on ``problem.grid`` when ``problem.shortcut``."""
        plan = Plan.from_cells(cells, problem.grid.resolution_m, expanded, time_s, self.name)
        if problem.shortcut:
            plan = replace(plan, segments=shortcut_segments(plan.segments, problem.grid))
        return plan

    def repair(self, problem: PlanningProblem, previous: Plan) -> Repair:
        """Local repair of the route the robot resumes (:func:`~.base.resume_route`) on the
        updated map: ``intact``, ``repair`` or ``scratch`` as :func:`~.repair.repair_path`
        decides (``none`` when the robot's own cell is occupied). A plan without cells is
        planned again from scratch (:meth:`Planner.repair`)."""
        t0 = time.perf_counter()
        grid = problem.grid
        if previous.cells is None or grid.occupied[robot_cell(grid, problem.start_m)]:
            return super().repair(problem, previous)
        path = resume_route(grid, previous.cells, problem.start_m)
        occ = np.array(grid.occupied, dtype=bool, order="C")
        search = self._search(grid.shape)
        rep = repair_path(search, occ, grid.resolution_m, path, 0, self._costs(problem))
        if not rep.found:
            return Repair(None, rep.method, rep.expanded, time.perf_counter() - t0)
        plan = self.follow_cells(problem, rep.path, rep.expanded, rep.time_s)
        return Repair(plan, rep.method, rep.expanded, time.perf_counter() - t0)

    def warm_up(self) -> None:
        """Load the search, repair and shortcut kernels once, on a tiny world (a first plan,
        then a repair round a wall across it)."""
        if self._warm:
            return
        problem, _ = warm_up_problem(wall=False)
        first = self.plan(problem)
        blocked, _ = warm_up_problem(wall=True)
        self.repair(replace(problem, grid=blocked.grid), first)
        self._warm = True


ENERGY_PLANNER = OptimalPlanner("energy")
"""The ``energy`` objective (:data:`morphomove.roles.PLANNERS`)."""
TIME_PLANNER = OptimalPlanner("time")
"""The ``time`` objective."""
DISTANCE_PLANNER = OptimalPlanner("distance")
"""The ``distance`` objective."""
