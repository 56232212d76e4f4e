"""Typed results of missions: the pose log, the events and the exit status.

:meth:`MissionResult.to_json` is the ``mission --json`` contract: ``status``, ``rmse_m``,
``max_error_m``, ``final_error_m`` (over the walk segments), ``reference``, ``trajectory``
(``[[t, x, y, z, yaw], ...]``), ``plan``, ``modes_executed`` and ``events``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

import numpy as np
from numpy.typing import NDArray

from morphomove.control.commands import BodyPose
from morphomove.mission.metrics import TrackingMetrics
from morphomove.planning.plan import Plan
from morphomove.status import ExitStatus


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


@dataclass(frozen=True, eq=False)
class MissionResult:
    """The outcome of :func:`morphomove.mission.runner.run_mission`.

    Attributes
    ----------
    status : how the mission ended
    plan : the plan that was followed (``None`` when planning found no path)
    poses : every sampled pose, in time order
    events : in time order
    modes_executed : the modes in the order the robot performed them
    segments : per-segment execution records
    metrics : tracking metrics over all walk segments together (``None`` without walking)
    sim : the plant kind ("kinematic", "twin")
    seed : the plant's seed
    message : what went wrong, if anything
    wall_time_s : wall time of the whole run [s]
    """

    status: ExitStatus
    plan: Plan | None
    poses: list[BodyPose]
    events: list[MissionEvent]
    modes_executed: list[str]
    segments: list[SegmentRun] = field(default_factory=list)
    metrics: TrackingMetrics | None = None
    sim: str = "kinematic"
    seed: int = 0
    message: str = ""
    wall_time_s: float = 0.0

    @property
    def reference(self) -> NDArray[np.float64]:
        """``(M, 3)`` the executed reference: every segment's polyline, junctions once [m]."""
        parts = [s.reference_m for s in self.segments if s.reference_m is not None]
        if not parts:
            return self.plan.points if self.plan is not None else np.zeros((0, 3))
        out = [parts[0]]
        for p in parts[1:]:
            out.append(p[1:] if np.allclose(p[0], out[-1][-1]) else p)
        return np.concatenate(out, axis=0)

    @property
    def trajectory(self) -> NDArray[np.float64]:
        """``(S, 5)`` rows ``[t, x, y, z, yaw]``."""
        return np.array([p.as_row() for p in self.poses]).reshape(-1, 5)

    def to_json(self) -> dict[str, Any]:
        """The ``mission --json`` contract (plus ``segments_executed``, ``sim``, ``seed``...)."""
        m = self.metrics
        walk_json = (
            m.to_json()
            if m is not None
            else {
                "rmse_m": 0.0,
                "max_error_m": 0.0,
                "final_error_m": 0.0,
            }
        )
        out: dict[str, Any] = {"status": self.status.value}
        out.update(walk_json)
        out.update(
            {
                "sim": self.sim,
                "seed": self.seed,
                "message": self.message,
                "modes_executed": self.modes_executed,
                "events": [e.to_json() for e in self.events],
                "segments_executed": [
                    {
                        "segment": s.index,
                        "mode": s.mode,
                        "status": s.status.value,
                        "pose_range": [s.first_pose, s.last_pose],
                        "cycle_end_poses": list(s.cycle_end_poses),
                        **({"metrics": s.metrics.to_json()} if s.metrics else {}),
                    }
                    for s in self.segments
                ],
                "reference": np.round(self.reference, 9).tolist(),
                "trajectory": np.round(self.trajectory, 9).tolist(),
                "plan": self.plan.to_json() if self.plan is not None else None,
            }
        )
        return out
