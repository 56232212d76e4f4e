"""Executing one piece of a route: a walk with a walk controller, a flight with a flight
controller, each on the plant, each checked against the true obstacles.

A piece is a polyline of one mode (a plan segment, possibly cut where the robot must stop to
sense). :func:`execute_walk` follows it with the walk follower
(:func:`morphomove.mission.follower.follow_path`: the paper's MPC loop, Section V-B);
:func:`execute_fly` flies it (:func:`morphomove.mission.flight.fly`: the flight loop with the
mission's flight controller on a plant with rotors, the path played exactly on one without).
Both return a :class:`PieceRun`: the new poses (ending at the first one inside a true obstacle,
if any), the piece's record for the result, and how it ended.

Walk errors are the cross-track errors of the executed poses to the piece's polyline
(:func:`morphomove.mission.metrics.cross_track_errors`): at the gait-cycle ends, the state
``x(k)`` of eq. (X) (the headline figures), and at every sample.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from morphomove.control.base import FlightController, WalkController, WalkSettings
from morphomove.control.commands import BodyPose, FlyCommand
from morphomove.mission.flight import fly
from morphomove.mission.follower import follow_path
from morphomove.mission.metrics import (
    along_track_m,
    cross_track_errors,
    metrics_from_errors,
    rmse,
)
from morphomove.mission.results import SegmentRun
from morphomove.planning.plan import Mode, Segment
from morphomove.sim.plant import Plant, PlantFailure
from morphomove.status import ExitStatus
from morphomove.world.boxes import points_in_boxes
from morphomove.world.grid import Box


@dataclass(frozen=True, eq=False)
class PieceRun:
    """How one piece was executed.

    Attributes
    ----------
    poses : the new poses (after the pose the piece started from)
    record : the piece's :class:`~morphomove.mission.results.SegmentRun`
    cycle_errors_m : (C,) cross-track errors at the gait-cycle ends [m] (walk; empty for flight)
    sample_errors_m : (S,) cross-track errors at every sample [m] (walk; empty for flight)
    failure : how the piece ended the mission (``None``: it did not)
    message : what went wrong, if anything
    collided : the body entered a true obstacle (``poses`` ends at the first pose inside)
    detail : a short note for the piece's end event
    """

    poses: list[BodyPose]
    record: SegmentRun
    cycle_errors_m: NDArray[np.float64]
    sample_errors_m: NDArray[np.float64]
    failure: ExitStatus | None
    message: str
    collided: bool
    detail: str = ""


def cut_at(points: NDArray[np.float64], q: NDArray[np.float64]) -> NDArray[np.float64]:
    """The polyline ``points`` up to its point nearest ``q`` (``q`` appended)."""
    d = np.linalg.norm(points - q, axis=1)
    for m in range(len(points) - 1):
        a, b = points[m], points[m + 1]
        ab = b - a
        t = float(np.dot(q - a, ab) / max(float(np.dot(ab, ab)), 1e-300))
        if 0.0 <= t <= 1.0 and np.linalg.norm(a + t * ab - q) < 1e-9:
            return np.vstack([points[: m + 1], q])
    return np.vstack([points[: int(np.argmin(d)) + 1], q])


def route_piece(
    segment: Segment,
    here_m: NDArray[np.float64],
    *,
    first: bool,
    cut_m: NDArray[np.float64] | None,
    goal_m: tuple[float, float, float] | None,
    resolution_m: float,
) -> NDArray[np.float64]:
    """The polyline ``(K, 3)`` [m] a round's ``segment`` is executed along.

    The round's ``first`` piece starts where the robot is (``here_m``, on the ground for a
    walk), not at its cell's centre; a piece is cut at ``cut_m`` (where the robot stops to
    sense); the mission's last piece ends at ``goal_m``, in place of the goal cell's centre when
    that is within a cell (no little step back at the end), else appended.
    """
    pts = np.array(segment.points, dtype=float)
    if cut_m is not None:
        pts = cut_at(pts, cut_m)
    if first:
        on_ground = segment.mode is Mode.WALK and here_m[2] <= 1e-6
        pts[0] = (*here_m[:2], 0.0) if on_ground else here_m
    if goal_m is not None:
        g = np.asarray(goal_m, dtype=float)
        if np.linalg.norm(pts[-1] - g) > 1e-9:
            if len(pts) > 2 and np.linalg.norm(pts[-1] - g) <= resolution_m:
                pts[-1] = g
            else:
                pts = np.vstack([pts, g])
    return pts


def _truncate_at_entry(poses: list[BodyPose], boxes: Sequence[Box]) -> tuple[list[BodyPose], bool]:
    """``poses`` up to the first one inside a box (boundary included), and whether one was."""
    inside = np.flatnonzero(points_in_boxes([p.xyz for p in poses], boxes).any(axis=1))
    return (poses, False) if not inside.size else (poses[: int(inside[0]) + 1], True)


def execute_walk(
    plant: Plant,
    points_m: NDArray[np.float64],
    walker: WalkController,
    settings: WalkSettings,
    true_boxes: Sequence[Box],
    index: int,
    first_pose: int,
    deadline_s: float | None = None,
) -> PieceRun:
    """Walk ``points_m`` (K, 3) [m] from the plant's pose; ``index`` numbers the piece,
    ``first_pose`` is the mission's pose index it starts from, ``deadline_s`` the mission's
    wall-clock deadline (:func:`~morphomove.mission.follower.follow_path`)."""
    log = follow_path(plant, points_m, walker, settings, deadline_s)
    new, collided = _truncate_at_entry(log.poses[1:], true_boxes)
    limit = len(new)
    ends = np.array([e for e in log.cycle_end_index[1:] if e <= limit], dtype=int)
    xy = np.array([[p.x_m, p.y_m] for p in log.poses[: limit + 1]])
    ce = cross_track_errors(xy[ends], points_m) if len(ends) else np.zeros(0)
    ae = cross_track_errors(xy[1:], points_m) if len(xy) > 1 else np.zeros(0)
    along = float(along_track_m(xy[-1], points_m)[0])
    failure = log.status if log.status is not ExitStatus.REACHED else None
    record = SegmentRun(
        index,
        "walk",
        first_pose,
        first_pose + len(new),
        metrics_from_errors([ce], [ae], log.goal_distance_m, along),
        ExitStatus.COLLIDED if collided else log.status,
        tuple(int(e) + first_pose for e in ends),
        points_m,
    )
    detail = (
        f"{len(ends)} gait cycles, RMSE {rmse(ce) * 100:.2f} cm, "
        f"{log.goal_distance_m * 100:.2f} cm from the segment end"
    )
    return PieceRun(new, record, ce, ae, failure, log.message, collided, detail)


def execute_fly(
    plant: Plant,
    points_m: NDArray[np.float64],
    flyer: FlightController | None,
    land: bool,
    true_boxes: Sequence[Box],
    index: int,
    first_pose: int,
) -> PieceRun:
    """Fly ``points_m`` (K, 3) [m] with ``flyer`` (``None``: the plant's default controller,
    :func:`~morphomove.mission.flight.flight_controller_for`), landing at the end if ``land``."""
    failure: ExitStatus | None = None
    message = ""
    try:
        new = fly(plant, FlyCommand(points_m, land=land), flyer)
    except PlantFailure as exc:
        new, failure, message = [], exc.status, str(exc)
    new, collided = _truncate_at_entry(new, true_boxes)
    status = ExitStatus.COLLIDED if collided else (failure or ExitStatus.REACHED)
    record = SegmentRun(index, "fly", first_pose, first_pose + len(new), None, status, (), points_m)
    empty = np.zeros(0)
    return PieceRun(new, record, empty, empty, failure, message, collided)
