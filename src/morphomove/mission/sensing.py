"""The obstacle-sensor role: what the robot learns of the world's unmapped obstacles as it moves.

A scenario's ``world.hidden_obstacles`` are real (the plant is built from the true world) but
unknown to the planner. An :class:`ObstacleSensor` tells the mission loop (a) where along the
route it is about to execute an unseen obstacle would first come into view, so that the loop
stops there, and (b) which obstacles it sees from where the robot actually stands. The loop then
adds them to the map and asks the planner to repair the route. The obstacles of a sighting are
revealed when the robot has stopped at its point (:meth:`ObstacleSensor.reveal`).

Two sensors:

* :class:`NullObstacleSensor`: sees nothing (the known-map mission, and ``--no-replan``, where
  the robot meets the hidden obstacles blind);
* :class:`RangeObstacleSensor`: sees a box once the robot is within ``range_m`` of it
  (Euclidean distance from the body centre to the box, zero inside), as a lidar or depth camera
  with that range would; ``planner.sensor_range_m`` in the scenario.

The route is sampled every ``step_m`` (half a cell) to find where a box comes into range.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from morphomove.planning.base import PlanningProblem
from morphomove.planning.flight.planners import FlightSettings
from morphomove.planning.plan import Segment
from morphomove.world.boxes import box_distance_m
from morphomove.world.grid import Box, VoxelGrid, rasterise_boxes
from morphomove.world.scenario import Scenario


@dataclass(frozen=True, eq=False)
class Sighting:
    """Where along a route unseen obstacles first come into view.

    Attributes
    ----------
    segment : index of the route segment the point lies on (-1: where the robot stands)
    point_m : (3,) the point [m]
    obstacles : indices of the boxes seen there
    """

    segment: int
    point_m: NDArray[np.float64]
    obstacles: tuple[int, ...]


@runtime_checkable
class ObstacleSensor(Protocol):
    """What the mission loop asks of an obstacle sensor."""

    @property
    def boxes(self) -> tuple[Box, ...]:
        """The boxes the sensor can reveal (index = obstacle number)."""
        ...

    def lookahead(
        self, segments: Sequence[Segment], here_m: NDArray[np.float64], step_m: float
    ) -> Sighting | None:
        """Where along ``segments`` (the route about to be executed, from ``here_m``) an unseen
        box first comes into view, or ``None`` if none does."""
        ...

    def reveal(self, sighting: Sighting) -> tuple[int, ...]:
        """The obstacles of ``sighting``, which count as seen from now on."""
        ...


def describe_boxes(indices: Sequence[int], boxes: Sequence[Box]) -> str:
    """``hidden obstacle N [min]-[max], ...`` for a progress line."""
    return ", ".join(
        f"hidden obstacle {n} [{', '.join(f'{v:g}' for v in boxes[n][0])}]-"
        f"[{', '.join(f'{v:g}' for v in boxes[n][1])}]"
        for n in indices
    )


class NullObstacleSensor:
    """Sees nothing: the known-map mission (``boxes`` may still be given, e.g. so that a blind
    run names the hidden obstacles it collided with)."""

    def __init__(self, boxes: Sequence[Box] = ()) -> None:
        self._boxes = tuple(boxes)

    @property
    def boxes(self) -> tuple[Box, ...]:
        """The hidden boxes (never revealed)."""
        return self._boxes

    def lookahead(
        self, segments: Sequence[Segment], here_m: NDArray[np.float64], step_m: float
    ) -> Sighting | None:
        """Never a sighting."""
        return None

    def reveal(self, sighting: Sighting) -> tuple[int, ...]:
        """Nothing seen."""
        return ()


class RangeObstacleSensor:
    """Sees each box once the body centre is within ``range_m`` of it (module docstring).

    Parameters
    ----------
    boxes : the hidden boxes, ``(min, max)`` corners [m]
    range_m : sensing range [m]
    """

    def __init__(self, boxes: Sequence[Box], range_m: float) -> None:
        self._boxes = tuple(boxes)
        self.range_m = float(range_m)
        self._seen = [False] * len(self._boxes)

    @property
    def boxes(self) -> tuple[Box, ...]:
        """The boxes this sensor can reveal."""
        return self._boxes

    def _in_view(self, point_m: NDArray[np.float64]) -> tuple[int, ...]:
        return tuple(
            n
            for n, box in enumerate(self._boxes)
            if not self._seen[n] and box_distance_m(point_m, box) <= self.range_m
        )

    def lookahead(
        self, segments: Sequence[Segment], here_m: NDArray[np.float64], step_m: float
    ) -> Sighting | None:
        """The first point along ``segments`` where an unseen box is in view; ``segment = -1``
        when one is in view already where the robot stands."""
        ahead = self._along(segments, step_m)
        if ahead is None:
            return None
        near = self._in_view(np.asarray(here_m, dtype=float))
        return Sighting(-1, np.asarray(here_m, dtype=float), near) if near else ahead

    def _along(self, segments: Sequence[Segment], step_m: float) -> Sighting | None:
        if all(self._seen):
            return None
        for si, seg in enumerate(segments):
            pts = np.asarray(seg.points, dtype=float)
            if len(pts) == 1:
                pts = np.vstack([pts, pts])
            for a, b in itertools.pairwise(pts):
                n = max(1, int(np.ceil(np.linalg.norm(b - a) / step_m)))
                for t in np.arange(0, n + 1) / n:
                    q = a + t * (b - a)
                    near = self._in_view(q)
                    if near:
                        return Sighting(si, q, near)
        return None

    def reveal(self, sighting: Sighting) -> tuple[int, ...]:
        """The sighting's boxes, marked seen."""
        for n in sighting.obstacles:
            self._seen[n] = True
        return sighting.obstacles


def _grown(box: Box, by_m: float) -> Box:
    """``box`` grown by ``by_m`` [m] on every side (as :class:`~morphomove.world.spatial.BoxIndex`
    grows its boxes)."""
    (x0, y0, z0), (x1, y1, z1) = box
    return (x0 - by_m, y0 - by_m, z0 - by_m), (x1 + by_m, y1 + by_m, z1 + by_m)


@dataclass
class KnownMap:
    """The map as the robot knows it: the planning grid plus the revealed hidden obstacles, each
    rasterised with the mission's ``inflation_m`` (the occupancy rule of
    :func:`~morphomove.world.grid.rasterise_boxes`)."""

    scenario: Scenario
    inflation_m: float
    occupied: NDArray[np.bool_] = field(init=False)
    hidden_occupied: list[NDArray[np.bool_]] = field(init=False)
    revealed: list[int] = field(init=False, default_factory=list)
    """Indices of the hidden obstacles revealed so far, in the order seen."""

    def __post_init__(self) -> None:
        grid = self.base_grid
        self.occupied = np.array(grid.occupied, copy=True)
        self.hidden_occupied = [
            rasterise_boxes(grid.shape, grid.resolution_m, [b], self.inflation_m)
            for b in self.scenario.hidden_boxes
        ]

    def reveal(self, obstacles: tuple[int, ...]) -> None:
        """Add hidden obstacles ``obstacles`` (indices) to the map."""
        for n in obstacles:
            self.occupied |= self.hidden_occupied[n]
            if n not in self.revealed:
                self.revealed.append(n)

    def problem(self, start_m: NDArray[np.float64]) -> PlanningProblem:
        """The planning problem from ``start_m`` to the goal on the known map.

        With a sampling-based ``planner.flight`` the problem carries its settings, the known
        boxes' index and the revealed hidden boxes (grown by :attr:`inflation_m`, as the index's
        are), so a repair re-plans its flights with the same planner
        (:func:`~morphomove.planning.repair.with_revealed`).
        """
        sc = self.scenario
        spec = sc.spec.planner
        flight = FlightSettings(spec.flight, spec.flight_time_s, spec.flight_seed)
        revealed = tuple(_grown(sc.hidden_boxes[n], self.inflation_m) for n in self.revealed)
        return PlanningProblem(
            self.grid(),
            (float(start_m[0]), float(start_m[1]), float(start_m[2])),
            sc.goal,
            sc.params,
            spec.shortcut,
            flight=flight,
            index=sc.index if flight.sampled else None,
            revealed=revealed if flight.sampled else (),
        )

    @property
    def base_grid(self) -> VoxelGrid:
        """The scenario's map the known map starts from: its 3D grid, or its ground layer alone
        when it plans without one (:attr:`~morphomove.world.scenario.Scenario.needs_voxel_grid`
        False: Algorithm 1 with a sampling-based flight, whose flights are checked against the
        box index, the revealed boxes added to it)."""
        sc = self.scenario
        return sc.grid if sc.needs_voxel_grid else sc.ground

    def grid(self) -> VoxelGrid:
        """The known map as a read-only grid."""
        ro = self.occupied.copy()
        ro.setflags(write=False)
        g = self.base_grid
        return VoxelGrid(ro, g.resolution_m, g.size_m)
