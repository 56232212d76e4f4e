"""Plan and Segment: what every planner returns and every follower consumes.

A :class:`Plan` is a sequence of :class:`Segment` s, each walked or flown. Consecutive segments
share their junction point (the last point of one is the first of the next); walk points have
``z = 0``. The ``plan --json`` contract is :meth:`Plan.to_json`. A grid planner's plan also
carries its cell route (:attr:`Plan.cells`, what a repair continues from);
:meth:`Plan.from_cells` (through :func:`cells_to_segments`) is the one conversion of a cell
route into walk / fly segments.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from enum import StrEnum
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from morphomove.versioning import SCHEMA_VERSION

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from morphomove.world.scenario import Scenario


class Mode(StrEnum):
    """Locomotion mode of a segment."""

    WALK = "walk"
    FLY = "fly"


@dataclass(frozen=True, eq=False)
class Segment:
    """A piece of the route in one mode.

    Attributes
    ----------
    mode : Mode
    points : (K, 3) float array [m]
        Waypoints (cell centres; walk points projected to z = 0), K >= 2 unless the whole plan
        is a single point.
    """

    mode: Mode
    points: NDArray[np.float64]

    @property
    def length_m(self) -> float:
        """Polyline length [m]."""
        if len(self.points) < 2:
            return 0.0
        return float(np.linalg.norm(np.diff(self.points, axis=0), axis=1).sum())

    def to_json(self) -> dict[str, Any]:
        """``{"mode": "walk"|"fly", "points": [[x, y, z], ...]}``."""
        return {"mode": self.mode.value, "points": np.round(self.points, 9).tolist()}


def drop_repeated_cells(cells: NDArray[np.int64]) -> NDArray[np.int64]:
    """``(M, 3)`` cells without consecutive repeats: ``(K, 3)``, K <= M."""
    cells = np.asarray(cells, dtype=np.int64).reshape(-1, 3)
    keep = np.ones(len(cells), bool)
    keep[1:] = np.any(cells[1:] != cells[:-1], axis=1)
    return cells[keep]


def cells_to_segments(
    cells: NDArray[np.int64], resolution_m: float, touch_and_go: bool = False
) -> tuple[Segment, ...]:
    """Split a cell route into walk (``k = 0``) and fly (``k >= 1``) segments sharing junctions.

    Points are cell centres ``(cell + 0.5) * resolution_m``, ground cells at ``z = 0``. A move
    between two ground cells is walked, any other move flown, so the take-off and landing
    junctions lie on the ground (a flight starting or ending in the air, at a hovering start
    or an air goal, starts or ends at the air cell's centre). A one-cell route is one
    one-point segment.

    Parameters
    ----------
    cells : (M, 3) int array
        The route, consecutive cells neighbours (or equal).
    resolution_m : float
        Cell edge [m].
    touch_and_go : bool
        Algorithm 1's convention (True) or the optimal search's (False). They agree on every
        route without repeated cells and without a ground cell between two flown moves, and
        differ on those two, which only Algorithm 1 produces on purpose: it lands wherever it
        can and may take off again at once (:mod:`.algorithm1`). True: consecutive repeated
        cells are dropped, and a ground cell between two flown moves (a landing followed at
        once by a take-off) becomes a zero-length walk segment ``[p, p]``, so fly segments
        touch the ground only at their ends. False: the cells are taken as they come (a
        repeated cell is a repeated point, which shortcutting removes) and such a ground cell
        ends one fly segment and starts the next.

    Returns
    -------
    tuple of Segment
    """
    cells = np.asarray(cells, dtype=np.int64).reshape(-1, 3)
    if touch_and_go:
        cells = drop_repeated_cells(cells)
    pts = (cells.astype(float) + 0.5) * resolution_m
    ground = cells[:, 2] == 0
    pts[ground, 2] = 0.0
    if len(cells) == 1:
        return (Segment(Mode.WALK if ground[0] else Mode.FLY, pts.copy()),)
    if touch_and_go:
        return _split_with_touch_and_go(pts, ground)
    segments: list[Segment] = []
    idx = 0
    n = len(cells)
    while idx < n - 1:
        mode = Mode.WALK if ground[idx] else Mode.FLY
        end = idx
        if mode is Mode.WALK:
            while end + 1 < n and ground[end + 1]:
                end += 1
            if end == idx:  # taking off right here: no walk segment
                mode = Mode.FLY
        if mode is Mode.FLY:
            # a flight starts at its ground junction (idx is ground) or an air cell
            end = idx + 1
            while end < n and not ground[end]:
                end += 1
            end = min(end, n - 1)
        segments.append(Segment(mode, pts[idx : end + 1].copy()))
        idx = end
    return tuple(segments)


def _split_with_touch_and_go(
    pts: NDArray[np.float64], ground: NDArray[np.bool_]
) -> tuple[Segment, ...]:
    """:func:`cells_to_segments` with ``touch_and_go``, for ``(M, 3)`` points, M >= 2."""
    walk = ground[:-1] & ground[1:]
    # touch-and-go: a ground cell between two flown moves becomes a zero-length walk
    touch = np.nonzero(ground[1:-1] & ~walk[:-1] & ~walk[1:])[0] + 1
    if len(touch):
        pts = np.insert(pts, touch, pts[touch], axis=0)
        walk = np.insert(walk, touch, True)
    out: list[Segment] = []
    start = 0
    for m in range(1, len(walk) + 1):
        if m == len(walk) or walk[m] != walk[start]:
            mode = Mode.WALK if walk[start] else Mode.FLY
            out.append(Segment(mode, pts[start : m + 1].copy()))
            start = m
    return tuple(out)


@dataclass(frozen=True, eq=False)
class Plan:
    """A planned route from start to goal. Frozen: derive changed plans with
    :func:`dataclasses.replace` or :meth:`with_extras`.

    Attributes
    ----------
    segments : tuple of Segment
        In travel order, sharing junction points.
    expanded_nodes : int
        A* expansions over every search the planner ran.
    planning_time_s : float
        Wall time of the planning call [s].
    objective : str
        Which planner produced the plan (``"paper"`` for Algorithm 1).
    extras : read-only mapping
        Planner-specific numbers added to the JSON (e.g. ``energy_j``, ``time_s``), in order.
        Given as any mapping; stored as a read-only copy.
    cells : (M, 3) int array or None
        The cell route the segments follow (read-only), for a repair to continue from; None for
        a plan that is not a grid route (e.g. read back from JSON or an executed path).
    """

    segments: tuple[Segment, ...]
    expanded_nodes: int
    planning_time_s: float
    objective: str = "paper"
    extras: Mapping[str, Any] = field(default_factory=dict)
    cells: NDArray[np.int64] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "extras", MappingProxyType(dict(self.extras)))
        if self.cells is not None:
            cells = np.array(self.cells, dtype=np.int64).reshape(-1, 3)
            cells.setflags(write=False)
            object.__setattr__(self, "cells", cells)

    @classmethod
    def from_cells(
        cls,
        cells: NDArray[np.int64],
        resolution_m: float,
        expanded_nodes: int,
        planning_time_s: float,
        objective: str = "paper",
        *,
        touch_and_go: bool = False,
        extras: Mapping[str, Any] | None = None,
    ) -> Plan:
        """The plan following a cell route (segments by :func:`cells_to_segments`).

        Parameters
        ----------
        cells : (M, 3) int array
            The route; kept as :attr:`cells`.
        resolution_m : float
            Cell edge [m].
        expanded_nodes, planning_time_s, objective, extras
            As the attributes.
        touch_and_go : bool
            Algorithm 1's conversion (True) or the optimal search's (False), see
            :func:`cells_to_segments`.
        """
        return cls(
            segments=cells_to_segments(cells, resolution_m, touch_and_go),
            expanded_nodes=int(expanded_nodes),
            planning_time_s=float(planning_time_s),
            objective=objective,
            extras={} if extras is None else extras,
            cells=cells,
        )

    def with_extras(self, extras: Mapping[str, Any]) -> Plan:
        """A copy with ``extras`` added to :attr:`extras` (existing keys take the new values)."""
        return replace(self, extras={**self.extras, **extras})

    @property
    def length_m(self) -> float:
        """Total length over all segments [m]."""
        return float(sum(s.length_m for s in self.segments))

    @property
    def modes(self) -> list[str]:
        """Segment modes in order, e.g. ``["walk", "fly", "walk"]``."""
        return [s.mode.value for s in self.segments]

    @property
    def points(self) -> NDArray[np.float64]:
        """All waypoints in order, junctions once: ``(M, 3)`` float array [m]."""
        parts = [self.segments[0].points] + [s.points[1:] for s in self.segments[1:]]
        return np.concatenate(parts, axis=0)

    def to_json(self) -> dict[str, Any]:
        """The ``plan --json`` contract (with ``schema_version``, ``objective`` and any extras
        added)."""
        out: dict[str, Any] = {
            "schema_version": SCHEMA_VERSION,
            "status": "ok",
            "objective": self.objective,
            "length_m": self.length_m,
            "expanded_nodes": int(self.expanded_nodes),
            "planning_time_s": float(self.planning_time_s),
            "modes": self.modes,
        }
        out.update(self.extras)
        out["segments"] = [s.to_json() for s in self.segments]
        return out

    def plot(self, scenario: Scenario) -> Figure:
        """The plan figure (:func:`morphomove.viz.plan_plot.plan_figure`): top view, altitude
        along the route and 3D view of the plan in ``scenario``'s world. Imports matplotlib
        only when called."""
        from morphomove.viz.plan_plot import plan_figure

        return plan_figure(self, scenario)

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> Plan:
        """Inverse of :meth:`to_json` (extras are not restored)."""
        segs = tuple(
            Segment(Mode(s["mode"]), np.asarray(s["points"], dtype=float)) for s in data["segments"]
        )
        return cls(
            segments=segs,
            expanded_nodes=int(data.get("expanded_nodes", 0)),
            planning_time_s=float(data.get("planning_time_s", 0.0)),
            objective=str(data.get("objective", "paper")),
        )
