"""A* kernels against C++ and pure-Python peers on the same seeded grids.

Cases (each on one seeded grid shared by both sides, in one process):

* ``2d-1024-4conn`` vs ``pyastar2d``: 1024 x 1024, 10 % random obstacles, corner to corner,
  4-connected, unit weights (pyastar2d gets float32 weights with ``inf`` on obstacles).
* ``2d-256-4conn`` vs ``pathfinding`` (python-pathfinding ``AStarFinder``,
  ``DiagonalMovement.never``): the same on 256 x 256. Its timed call is ``find_path`` alone; the
  O(N) Python ``Grid`` build and the node reset between runs are done outside the timing.
* ``3d-128-6conn`` vs ``dijkstra3d`` (``compass=True``, its A* mode, 6-connected): 128^3,
  10 % obstacles as ``inf`` voxel weights, free voxels weight 1, so its path cost is the
  number of steps, the same as ours at resolution 1.

Before timing, the path costs of both sides are compared and the script fails loudly if they
differ. Our kernels are warmed up first, so numba's compilation is not timed. For information
the 3D search of the whole ``paper-barrier`` grid (160 x 80 x 60, 26-connected) is timed too.

Usage: ``python benchmarks/bench_planner.py [--json OUT] [--quick]``.
"""

from __future__ import annotations

import math
import statistics
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from common import Row, machine, median_time, parse_args, report
from morphomove.io import write_json
from morphomove.planning.astar import SearchResult, astar_2d, astar_3d

OBSTACLE_FRACTION = 0.10


def _grid(shape: tuple[int, ...], seed: int, search: Callable[[np.ndarray], Any]) -> np.ndarray:
    """A seeded random grid with free corners on which ``search`` finds a path."""
    for attempt in range(100):
        rng = np.random.default_rng(seed + attempt)
        free = rng.random(shape) >= OBSTACLE_FRACTION
        free[(0,) * len(shape)] = True
        free[tuple(n - 1 for n in shape)] = True
        if search(free).found:
            return free
    raise RuntimeError(f"no seeded grid of shape {shape} with a corner-to-corner path")


def _check_equal(case: str, ours: SearchResult, peer_name: str, peer: float) -> None:
    if not math.isclose(ours.cost, peer, rel_tol=1e-9):
        raise SystemExit(f"{case}: path costs differ: ours {ours.cost} vs {peer_name} {peer}")
    print(
        f"{case}: path cost {ours.cost:g} (ours, {ours.expanded} nodes expanded) == "
        f"{peer:g} ({peer_name})",
        file=sys.stderr,
    )


def _steps_cost(path: np.ndarray, free: np.ndarray) -> float:
    """Unit-step cost of a peer's path, after checking that it is a valid face-neighbour path."""
    p = np.asarray(path, dtype=np.int64)
    if not free[tuple(p.T)].all():
        raise SystemExit("a peer path goes through an obstacle")
    if not (np.abs(np.diff(p, axis=0)).sum(axis=1) == 1).all():
        raise SystemExit("a peer path makes a non-face step")
    return float(len(p) - 1)


def case_pyastar2d(repeats: int) -> Row:
    import pyastar2d

    n = 1024
    start, goal = (0, 0), (n - 1, n - 1)
    free = _grid((n, n), 1024, lambda f: astar_2d(f, start, goal, connectivity=4))
    weights = np.where(free, 1.0, np.inf).astype(np.float32)
    ours = astar_2d(free, start, goal, connectivity=4)
    peer = pyastar2d.astar_path(weights, start, goal, allow_diagonal=False)
    _check_equal("2d-1024-4conn", ours, "pyastar2d", _steps_cost(peer, free))
    ours_s = median_time(lambda: astar_2d(free, start, goal, connectivity=4), repeats)
    peer_s = median_time(
        lambda: pyastar2d.astar_path(weights, start, goal, allow_diagonal=False), repeats
    )
    return Row("2d-1024-4conn", ours_s, "pyastar2d", peer_s)


def case_pathfinding(repeats: int) -> Row:
    from pathfinding.core.diagonal_movement import DiagonalMovement
    from pathfinding.core.grid import Grid
    from pathfinding.finder.a_star import AStarFinder

    n = 256
    start, goal = (0, 0), (n - 1, n - 1)
    free = _grid((n, n), 256, lambda f: astar_2d(f, start, goal, connectivity=4))
    grid = Grid(matrix=free.T.astype(np.int64))  # its matrix is [y][x]; node(x, y) = free[x, y]
    finder = AStarFinder(diagonal_movement=DiagonalMovement.never)

    def peer_run() -> list[Any]:
        path, _runs = finder.find_path(grid.node(*start), grid.node(*goal), grid)
        return list(path)

    def fresh() -> None:  # reset the nodes outside the timing
        grid.cleanup()
        grid.dirty = False

    ours = astar_2d(free, start, goal, connectivity=4)
    fresh()
    peer_path = np.array([(node.x, node.y) for node in peer_run()])
    _check_equal("2d-256-4conn", ours, "pathfinding", _steps_cost(peer_path, free))
    ours_s = median_time(lambda: astar_2d(free, start, goal, connectivity=4), repeats)
    times = []
    for _ in range(max(3, repeats // 2)):
        fresh()
        t0 = time.perf_counter()
        peer_run()
        times.append(time.perf_counter() - t0)
    return Row("2d-256-4conn", ours_s, "pathfinding", statistics.median(times))


def case_dijkstra3d(repeats: int) -> Row:
    import dijkstra3d

    n = 128
    start, goal = (0, 0, 0), (n - 1, n - 1, n - 1)
    free = _grid((n, n, n), 128, lambda f: astar_3d(f, start, goal, connectivity=6))
    field = np.where(free, 1.0, np.inf).astype(np.float32)
    ours = astar_3d(free, start, goal, connectivity=6, resolution_m=1.0)

    def peer_run() -> np.ndarray:
        return dijkstra3d.dijkstra(field, start, goal, connectivity=6, compass=True)

    _check_equal("3d-128-6conn", ours, "dijkstra3d", _steps_cost(peer_run(), free))
    ours_s = median_time(lambda: astar_3d(free, start, goal, connectivity=6), repeats)
    peer_s = median_time(peer_run, repeats)
    return Row("3d-128-6conn", ours_s, "dijkstra3d", peer_s)


def flood_info(repeats: int) -> dict[str, Any]:
    """Raw kernel speed where tie-breaking cannot help (for information, not a target row).

    The 1024^2 grid of ``2d-1024-4conn`` with a wall across x = 512 open at a single cell near
    the far side: every cell with f below the detour's cost must be expanded (by both sides),
    so this compares heap/bucket and neighbour work rather than search order.
    """
    import pyastar2d

    n = 1024
    start, goal = (0, 0), (n - 1, n - 1)

    def walled(f: np.ndarray) -> np.ndarray:
        f = f.copy()
        f[n // 2, :] = False
        f[n // 2, n - 24] = True
        f[n // 2 - 1, n - 24] = f[n // 2 + 1, n - 24] = True
        return f

    free = _grid((n, n), 1024, lambda f: astar_2d(walled(f), start, goal, connectivity=4))
    free = walled(free)
    weights = np.where(free, 1.0, np.inf).astype(np.float32)
    ours = astar_2d(free, start, goal, connectivity=4)
    peer = pyastar2d.astar_path(weights, start, goal, allow_diagonal=False)
    _check_equal("2d-1024-4conn-wall", ours, "pyastar2d", _steps_cost(peer, free))
    ours_s = median_time(lambda: astar_2d(free, start, goal, connectivity=4), repeats)
    peer_s = median_time(
        lambda: pyastar2d.astar_path(weights, start, goal, allow_diagonal=False), repeats
    )
    return {
        "case": "2d-1024-4conn-wall",
        "ours_s": ours_s,
        "peer": "pyastar2d",
        "peer_s": peer_s,
        "ratio": ours_s / peer_s,
        "expanded": ours.expanded,
    }


def paper_barrier_info() -> dict[str, Any]:
    """One 26-connected 3D search over the whole built-in paper-barrier grid (for information)."""
    from morphomove.world.scenario import load_scenario

    sc = load_scenario("paper-barrier")
    grid = sc.grid
    start, goal = grid.world_to_cell(sc.start), grid.world_to_cell(sc.goal)
    free = grid.free
    astar_3d(free, start, start)  # compiled already; keep the call symmetric anyway
    t0 = time.perf_counter()
    r = astar_3d(free, start, goal, connectivity=26, resolution_m=grid.resolution_m)
    dt = time.perf_counter() - t0
    return {
        "case": "paper-barrier-3d-26conn",
        "shape": list(grid.shape),
        "time_s": dt,
        "found": r.found,
        "cost_m": r.cost,
        "expanded": r.expanded,
    }


def main() -> None:
    args = parse_args(__doc__.splitlines()[0])
    repeats = 3 if args.quick else 9
    # warm up (numba compile or cache load) on tiny grids, all code paths
    astar_2d(np.ones((3, 3), bool), (0, 0), (2, 2), connectivity=4)
    astar_3d(np.ones((3, 3, 3), bool), (0, 0, 0), (2, 2, 2), connectivity=6)
    rows = [case_pyastar2d(repeats), case_pathfinding(repeats), case_dijkstra3d(repeats)]
    flood = flood_info(max(3, repeats // 3))
    info = paper_barrier_info()
    report(rows, None)
    print(
        f"info: {flood['case']}: ours {flood['ours_s']:.6f} s, {flood['peer']} "
        f"{flood['peer_s']:.6f} s, ratio {flood['ratio']:.3f} ({flood['expanded']} expanded)"
    )
    print(
        f"info: {info['case']} {'x'.join(map(str, info['shape']))}: {info['time_s']:.4f} s, "
        f"cost {info['cost_m']:.3f} m, {info['expanded']} nodes expanded"
    )
    if args.json:
        write_json(
            args.json,
            {"machine": machine(), "rows": [r.to_json() for r in rows], "info": [flood, info]},
        )


if __name__ == "__main__":
    main()
