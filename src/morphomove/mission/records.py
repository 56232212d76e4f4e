"""The records a mission keeps as it goes: its events, its map updates, how each piece was
executed; and the one-line description of a route's legs.

They are the parts of a :class:`~morphomove.mission.results.MissionResult` (which re-exports
them); :mod:`morphomove.mission.grid_mission` keeps :class:`ReplanEvent` too.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum
from typing import Any

import numpy as np
from numpy.typing import NDArray

from morphomove.mission.metrics import TrackingMetrics
from morphomove.planning.plan import Segment
from morphomove.status import ExitStatus


def describe_legs(segments: Sequence[Segment]) -> str:
    """``walk 2.45 m -> fly 2.80 m -> ...`` for a progress or summary line."""
    return " -> ".join(f"{s.mode.value} {s.length_m:.2f} m" for s in segments)


class EventKind(StrEnum):
    """What happened during a mission."""

    WALK_START = "walk_start"
    WALK_END = "walk_end"
    TAKE_OFF = "take_off"
    LANDING = "landing"
    GOAL_REACHED = "goal_reached"
    FAILURE = "failure"


@dataclass(frozen=True)
class MissionEvent:
    """One event: when [s], where [m], which segment, and a short note."""

    t_s: float
    kind: EventKind
    position_m: tuple[float, float, float]
    segment: int
    detail: str = ""

    def to_json(self) -> dict[str, Any]:
        """``{"t_s", "kind", "position_m", "segment", "detail"}``."""
        return {
            "t_s": self.t_s,
            "kind": self.kind.value,
            "position_m": list(self.position_m),
            "segment": self.segment,
            "detail": self.detail,
        }


@dataclass(frozen=True)
class ReplanEvent:
    """One map update during a mission.

    Attributes
    ----------
    step : int
        Index of the pose (or, in the grid-level mission, of the move) at which the obstacles
        were seen.
    position_m : (3,) tuple
        Where the robot was [m].
    revealed : tuple of int
        Indices into ``world.hidden_obstacles``.
    method : str
        ``intact``, ``repair``, ``scratch`` or ``none`` (replanning off, or no repair possible).
    expanded : int
        States expanded by the repair (Algorithm 1's expansions for ``paper``).
    time_s : float
        Wall time of the repair [s].
    t_s : float
        Mission time of the sighting [s] (0 in the grid-level mission).
    distance_m : float
        Distance from the robot to the nearest revealed box [m] (0 when not measured).
    """

    step: int
    position_m: tuple[float, float, float]
    revealed: tuple[int, ...]
    method: str
    expanded: int
    time_s: float
    t_s: float = 0.0
    distance_m: float = 0.0

    def to_json(self) -> dict[str, Any]:
        """Plain dict."""
        return {
            "step": self.step,
            "position_m": list(self.position_m),
            "revealed": list(self.revealed),
            "method": self.method,
            "expanded": self.expanded,
            "time_s": self.time_s,
            "t_s": self.t_s,
            "distance_m": self.distance_m,
        }


@dataclass(frozen=True, eq=False)
class SegmentRun:
    """How one plan segment was executed: its mode, pose-index range and (walk) metrics."""

    index: int
    mode: str
    first_pose: int
    last_pose: int
    metrics: TrackingMetrics | None = None
    status: ExitStatus = ExitStatus.REACHED
    cycle_end_poses: tuple[int, ...] = ()
    """Walk: indices into the mission's poses of the gait-cycle ends."""
    reference_m: NDArray[np.float64] | None = None
    """The polyline this segment followed, ``(K, 3)`` [m] (walk: from the start / to the goal)."""
