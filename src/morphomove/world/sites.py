"""Seeded large sites: buildings, walls and trees on a field far too large for a dense voxel grid.

A site is a world of tens of metres on a side with a few hundred boxes, planned at the robot's
fine resolution (0.05 m: a 100 x 100 x 20 m site would be 1.6 G voxels) by the ground search
on the ground layer alone and sampling-based flights against the exact boxes
(:func:`morphomove.planning.algorithm1.plan_bimodal_sampled`). :func:`random_site` builds one
from a seeded :class:`numpy.random.Generator`; :meth:`Site.to_scenario` gives the same boxes
as a scenario mapping (the YAML contract) at a resolution coarse enough for the voxel planners,
for a side-by-side comparison, or with a sampling-based ``planner.flight`` at the fine
resolution, a file that ``morphomove plan`` plans without a 3D grid. :func:`write_site` writes
one; from the shell::

    python -m morphomove.world.sites --seed 0 --out site.yaml      # 100 x 100 x 20 m, 0.05 m
    morphomove plan site.yaml --json plan.json

Layout
------
* a **barrier wall** across the whole site at mid ``x`` (2-5 m high, 0.3 m thick): the robot
  walks up to it, flies over it and walks on (the paper's Fig. 4 at site scale);
* **buildings**: 8 x 8 to 20 x 20 m footprints, 4-16 m high (flown around or over);
* **walls**: 5-25 m long, 0.2-0.4 m thick, 1-3 m high, along ``x`` or ``y``;
* **trees**: 0.4-1.2 m trunks-and-crowns as one box, 3-10 m high;

all kept 2 m clear of the start (near ``x = 0``) and the goal (near ``x = size``), both on the
ground at mid ``y``.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from morphomove import roles
from morphomove.world.grid import Box, grid_shape

__all__ = ["Site", "main", "random_site", "write_site"]

CLEAR_M = 2.0
"""Free radius around the start and the goal [m] (about two robot spans)."""


@dataclass(frozen=True)
class Site:
    """A large world of boxes.

    Attributes
    ----------
    size_m : (3,) float
        Extent [m].
    boxes : tuple of Box
        The obstacles.
    start_m, goal_m : (3,) float
        On the ground [m].
    """

    size_m: tuple[float, float, float]
    boxes: tuple[Box, ...]
    start_m: tuple[float, float, float]
    goal_m: tuple[float, float, float]

    def to_scenario(
        self, resolution_m: float, name: str = "site", flight: str = "astar"
    ) -> dict[str, Any]:
        """The site as a scenario mapping (``parse_scenario``'s input) at ``resolution_m``,
        the ``paper`` objective with ``planner.flight = flight``.

        ``world.max_cells`` is raised to what the scenario allocates: the 3D grid's cells for
        ``flight = "astar"``, the ground layer's ``nx * ny`` for a sampling-based flight (which
        plans without the 3D grid, :attr:`~morphomove.world.scenario.Scenario.needs_voxel_grid`).
        """
        nx, ny, nz = grid_shape(self.size_m, resolution_m)
        sampled = roles.FLIGHT_PLANNERS.get(flight).sampled  # plans without the 3D grid
        cells = nx * ny * (1 if sampled else nz)
        return {
            "name": name,
            "world": {
                "size_m": list(self.size_m),
                "resolution_m": resolution_m,
                "max_cells": max(cells, 1),
                "obstacles": [{"box": {"min": list(lo), "max": list(hi)}} for lo, hi in self.boxes],
            },
            "start": list(self.start_m),
            "goal": list(self.goal_m),
            "planner": {"objective": "paper", "flight": flight},
        }


def _clear(lo: np.ndarray, hi: np.ndarray, points: list[np.ndarray]) -> bool:
    """True when the box's footprint stays :data:`CLEAR_M` away from every point."""
    for p in points:
        if np.all(lo[:2] - CLEAR_M <= p[:2]) and np.all(p[:2] <= hi[:2] + CLEAR_M):
            return False
    return True


def random_site(
    rng: np.random.Generator,
    size_m: tuple[float, float, float] = (100.0, 100.0, 20.0),
    n_boxes: int = 240,
) -> Site:
    """A random site of ``n_boxes`` boxes (the barrier wall included), module docstring.

    Parameters
    ----------
    rng : numpy.random.Generator
        The only source of randomness.
    size_m : (3,) float
        Extent [m]; ``z`` at least 6 m so that every box leaves room above the barrier.
    n_boxes : int
        Number of boxes, at least 1 (the barrier).
    """
    sx, sy, sz = (float(v) for v in size_m)
    start = np.array([min(3.0, 0.05 * sx), sy / 2, 0.0])
    goal = np.array([sx - min(3.0, 0.05 * sx), sy / 2, 0.0])
    h_wall = float(rng.uniform(2.0, min(5.0, sz - 1.0)))
    xw = sx / 2
    boxes: list[Box] = [((xw - 0.15, 0.0, 0.0), (xw + 0.15, sy, h_wall))]
    kinds = rng.choice(3, size=4 * n_boxes, p=[0.15, 0.25, 0.6])
    for kind in kinds:
        if len(boxes) >= n_boxes:
            break
        if kind == 0:  # building
            w = rng.uniform(8.0, 20.0, size=2)
            h = rng.uniform(4.0, min(16.0, sz - 2.0))
        elif kind == 1:  # wall
            w = np.array([rng.uniform(5.0, 25.0), rng.uniform(0.2, 0.4)])
            if rng.random() < 0.5:
                w = w[::-1]
            h = rng.uniform(1.0, 3.0)
        else:  # tree
            w = np.full(2, rng.uniform(0.4, 1.2))
            h = rng.uniform(3.0, min(10.0, sz - 2.0))
        c = rng.uniform([0.0, 0.0], [sx, sy])
        lo = np.array([*(c - w / 2), 0.0])
        hi = np.array([*(c + w / 2), h])
        lo[:2] = np.maximum(lo[:2], 0.0)
        hi[:2] = np.minimum(hi[:2], [sx, sy])
        if not _clear(lo, hi, [start, goal]):
            continue
        boxes.append(
            (
                (round(float(lo[0]), 3), round(float(lo[1]), 3), 0.0),
                (round(float(hi[0]), 3), round(float(hi[1]), 3), round(float(hi[2]), 3)),
            )
        )
    return Site(
        (sx, sy, sz),
        tuple(boxes),
        tuple(start.tolist()),
        tuple(goal.tolist()),
    )


def write_site(
    path: str | Path,
    seed: int = 0,
    size_m: tuple[float, float, float] = (100.0, 100.0, 20.0),
    n_boxes: int = 240,
    resolution_m: float = 0.05,
    flight: str = "rrt-connect",
) -> Site:
    """Write :func:`random_site` (``numpy.random.default_rng(seed)``) as a scenario file.

    Parameters
    ----------
    path : str or Path
        The YAML file to write.
    seed, size_m, n_boxes
        Of :func:`random_site`.
    resolution_m : float
        ``world.resolution_m`` [m].
    flight : str
        ``planner.flight`` (:meth:`Site.to_scenario`).

    Returns
    -------
    Site
        The site written.
    """
    site = random_site(np.random.default_rng(seed), size_m, n_boxes)
    data = site.to_scenario(resolution_m, name=f"site-{seed}", flight=flight)
    Path(path).write_text(yaml.safe_dump(data, sort_keys=False, default_flow_style=None))
    return site


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m morphomove.world.sites [--seed N] [--size X Y Z] [--boxes N]
    [--resolution-m R] [--flight NAME] --out SITE.yaml``: write a site (:func:`write_site`)."""
    p = argparse.ArgumentParser(
        prog="python -m morphomove.world.sites", description="Write a seeded random site."
    )
    p.add_argument("--seed", type=int, default=0, help="random_site's seed (default 0)")
    p.add_argument(
        "--size", type=float, nargs=3, default=(100.0, 100.0, 20.0), metavar=("X", "Y", "Z"),
        help="extent [m] (default 100 100 20)",
    )  # fmt: skip
    p.add_argument("--boxes", type=int, default=240, help="number of boxes (default 240)")
    p.add_argument("--resolution-m", type=float, default=0.05, help="cell edge (default 0.05)")
    p.add_argument("--flight", default="rrt-connect", help="planner.flight (default rrt-connect)")
    p.add_argument("--out", required=True, help="the scenario file to write")
    args = p.parse_args(argv)
    if args.boxes < 1 or min(args.size) <= 0 or args.resolution_m <= 0:
        p.error("--boxes must be at least 1, --size and --resolution-m positive")
    site = write_site(
        args.out, args.seed, tuple(args.size), args.boxes, args.resolution_m, args.flight
    )
    print(f"wrote {args.out}: {len(site.boxes)} boxes", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
