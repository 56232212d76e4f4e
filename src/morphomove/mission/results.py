"""Typed results of missions: the pose log, the events, the map updates and the exit status.

:meth:`MissionResult.to_json` is the ``mission --json`` contract: ``status``, ``rmse_m``,
``max_error_m``, ``final_error_m`` (over the walk segments), ``reference``, ``trajectory``
(``[[t, x, y, z, yaw], ...]``), ``plan``, ``modes_executed`` and ``events``; and the map
updates: ``objective``, ``replan``, ``replans`` (one :class:`ReplanEvent` per sighting, empty on
a known map), ``executed_plan``, ``plans`` (every planning round), ``hidden_obstacles`` and
``inflation_m``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from morphomove.control.commands import BodyPose
from morphomove.mission.metrics import TrackingMetrics
from morphomove.planning.plan import Plan, Segment
from morphomove.status import ExitStatus
from morphomove.world.grid import Box

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from morphomove.world.scenario import Scenario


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


@dataclass(frozen=True, eq=False)
class MissionResult:
    """The outcome of :func:`morphomove.mission.runner.run_mission`.

    Attributes
    ----------
    status : how the mission ended
    plan : the plan that was followed (``None`` when planning found no path)
    poses : every sampled true pose, in time order
    events : in time order
    modes_executed : the modes in the order the robot performed them
    segments : per-segment execution records
    metrics : tracking metrics over all walk segments together (``None`` without walking)
    sim : the plant kind ("kinematic", "twin")
    seed : the plant's seed
    sensor : the plant's sensor (:mod:`morphomove.sim.sensors`; empty: not declared)
    disturbance : the plant's disturbance level
        (:attr:`~morphomove.sim.plant.PlantCapabilities.disturbance`)
    flight_controller : the plant's flight controller (empty: it flies without one,
        :attr:`~morphomove.sim.plant.PlantCapabilities.flight_controller`)
    message : what went wrong, if anything
    wall_time_s : wall time of the whole run [s]
    objective : the planner every round planned with (``paper``: Algorithm 1)
    replan : False for a blind run (hidden obstacles met without sensing)
    plans : the plan of every round (the first on the initial map, then one per sighting)
    executed : every walk / fly piece handed to the follower or the plant, in order
    replans : one per sighting: what was seen, where, how the plan was repaired
    hidden_boxes : ``world.hidden_obstacles`` as ``(min, max)`` corners [m]
    inflation_m : the inflation the rounds planned with (the plant's clearance when it
        declares one), applied to the known and the revealed obstacles alike
    scenario : the scenario that was run (for :meth:`plot`)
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
    objective: str = ""
    sensor: str = ""
    disturbance: str = ""
    flight_controller: str = ""
    replan: bool = True
    plans: tuple[Plan, ...] = ()
    executed: Plan | None = None
    replans: tuple[ReplanEvent, ...] = ()
    hidden_boxes: tuple[Box, ...] = ()
    inflation_m: float = 0.0
    scenario: Scenario | None = None

    def plot(self, scenario: Scenario | None = None) -> Figure:
        """The mission figure (:func:`morphomove.viz.mission_plot.mission_figure`): top and 3D
        views of plan and trajectory, hidden obstacles and sightings, and the walk error.
        Imports matplotlib only when called."""
        from morphomove.viz.mission_plot import mission_figure

        sc = scenario if scenario is not None else self.scenario
        if sc is None:
            raise ValueError("this result holds no scenario; pass the one it ran")
        return mission_figure(self, sc)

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
                "sensor": self.sensor,
                "disturbance": self.disturbance,
                "flight_controller": self.flight_controller,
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
                "objective": self.objective,
                "replan": self.replan,
                "replans": [e.to_json() for e in self.replans],
                "executed_plan": self.executed.to_json() if self.executed is not None else None,
                "plans": [p.to_json() for p in self.plans],
                "hidden_obstacles": [
                    {"min": list(lo), "max": list(hi)} for lo, hi in self.hidden_boxes
                ],
                "inflation_m": self.inflation_m,
            }
        )
        return out
