"""What a bag says about a walk: the body's poses (measured, and true where a simulation
recorded them), the path it was asked to follow, its gait-cycle ends, and where each walk ends.

The topics, in the order they are looked for:

* measured poses: ``/vicon/morphogear`` (``geometry_msgs/TransformStamped``, the lab's motion
  capture), else ``/mavros/vision_pose/pose`` (``PoseStamped``); the yaw from the quaternion in
  the package's convention (the body's x axis from the world's, about z,
  :func:`morphomove.rotations.quat_to_rotation_rows`), less the marker frame's yaw offset;
* without either, the run's pose log (below) when the bag does not call it the truth (a live
  run's own recording: the poses it saw);
* true poses, only where the bag's ``custom_data`` says the simulator's truth is in it
  (:data:`morphomove.record.topics.TRUTH_KEY`, written by MorphoMove's recorder for a
  simulated plant): the last ``/executed_path`` (the run's pose log, pose for pose), else
  ``/tf`` world -> base;
* the path: ``/corner_points`` (``PoseArray``; each message starts a walk along its corners),
  else ``/planned_path`` (``nav_msgs/Path``, likewise);
* the gait-cycle ends: ``/request_angles`` (the executor asks for the next cycle once one
  ended; MorphoMove's recordings publish it at each cycle-end pose), else the ``/theta_angles``
  cycles (each one ends when the next one arrives, the last one with the walk);
* a walk's end: the first after its start of the next walk's path, a ``walk_end`` or
  ``failure`` event on ``/mission/events``, an ``initial`` on ``/morphogear_sudo_cmd`` (the
  follower's "every corner reached"), else the last pose.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from morphomove.record.bag_reader import BagMessages
from morphomove.record.topics import TRUTH_KEY
from morphomove.rotations import quat_to_rotation_rows

MEASURED_TOPICS = ("/vicon/morphogear", "/mavros/vision_pose/pose")
"""Where the measured poses are looked for, in order."""

TRUE_TOPICS = ("/executed_path", "/tf")
"""Where a simulation's true poses are looked for, in order."""

PATH_TOPICS = ("/corner_points", "/planned_path")
"""Where the path is looked for, in order."""

CYCLE_TOPICS = ("/request_angles", "/theta_angles")
"""Where the gait-cycle ends are looked for, in order."""

END_TOPICS = ("/mission/events", "/morphogear_sudo_cmd")
"""What ends a walk besides the next walk's path."""

ALL_TOPICS = MEASURED_TOPICS + TRUE_TOPICS + PATH_TOPICS + CYCLE_TOPICS + END_TOPICS
"""Every topic :func:`morphomove.record.validate.validate_bag` reads."""

BASE_EDGES = {("world", "base"), ("map", "base_link"), ("map", "base_footprint")}
"""The ``/tf`` edges that are the body's pose in the world."""

TIME_TOLERANCE_S = 1e-6
"""Two times this close are the same sample's [s] (the bag's stamps are whole nanoseconds)."""


@dataclass(frozen=True)
class PoseSeries:
    """The body's horizontal poses from one topic.

    Attributes
    ----------
    source : ``measured`` or ``true``
    topic : the topic they were read from
    t_s : (S,) times [s], increasing
    xy_m : (S, 2) positions [m]
    yaw_rad : (S,) yaws [rad] in the package's convention
    """

    source: str
    topic: str
    t_s: NDArray[np.float64]
    xy_m: NDArray[np.float64]
    yaw_rad: NDArray[np.float64]


@dataclass(frozen=True)
class WalkSpan:
    """One walk of the bag: when it started and ended [s], along which corners ``(K, 2)`` [m]."""

    start_s: float
    end_s: float
    corners_m: NDArray[np.float64]


def yaw_from_quaternions(q_xyzw: NDArray[np.float64]) -> NDArray[np.float64]:
    """(S,) yaw [rad] of ROS-order quaternions ``(S, 4)``: ``atan2(R10, R00)`` of their rotation,
    as :func:`morphomove.rotations.yaw_of` takes it of a rotation matrix."""
    q = np.asarray(q_xyzw, dtype=float).reshape(-1, 4)
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    rows = quat_to_rotation_rows(q[:, 3], q[:, 0], q[:, 1], q[:, 2])
    return np.asarray(np.arctan2(rows[1][0], rows[0][0]), dtype=float)


def _series(
    source: str, topic: str, rows: Sequence[tuple[float, float, float, Any]], yaw_offset: float
) -> PoseSeries | None:
    """A series from ``(t_s, x, y, quaternion xyzw)`` rows (sorted, repeated times dropped)."""
    if not rows:
        return None
    t = np.array([r[0] for r in rows])
    order = np.argsort(t, kind="stable")
    t = t[order]
    keep = np.r_[True, np.diff(t) > TIME_TOLERANCE_S]
    xy = np.array([[r[1], r[2]] for r in rows])[order][keep]
    yaw = yaw_from_quaternions(np.array([r[3] for r in rows])[order][keep]) - yaw_offset
    ok = np.isfinite(xy).all(axis=1) & np.isfinite(yaw)  # a NaN pose is dropped, as a node does
    if not ok.any():
        return None
    return PoseSeries(source, topic, t[keep][ok], xy[ok], np.unwrap(yaw[ok]))


def _quat(o: Any) -> tuple[float, float, float, float]:
    return (float(o.x), float(o.y), float(o.z), float(o.w))


def measured_poses(bag: BagMessages, yaw_offset_rad: float = 0.0) -> PoseSeries | None:
    """The measured poses (module docstring), the marker frame's yaw ``yaw_offset_rad``
    subtracted; without a mocap topic, a pose log the bag does not call the truth (a live
    run's recording, e.g. ``ros2 mission --record``: what it saw); ``None`` when none."""
    for topic in MEASURED_TOPICS:
        rows = []
        for t_ns, m in bag.messages.get(topic, []):
            if hasattr(m, "transform"):
                tr = m.transform.translation
                rows.append((t_ns * 1e-9, float(tr.x), float(tr.y), _quat(m.transform.rotation)))
            else:
                p = m.pose.position
                rows.append((t_ns * 1e-9, float(p.x), float(p.y), _quat(m.pose.orientation)))
        series = _series("measured", topic, rows, yaw_offset_rad)
        if series is not None:
            return series
    return pose_log(bag, "measured") if bag.custom.get(TRUTH_KEY) != "simulator" else None


def true_poses(bag: BagMessages) -> PoseSeries | None:
    """The simulator's true poses (module docstring); ``None`` when the bag does not say it
    holds them or has none."""
    if bag.custom.get(TRUTH_KEY) != "simulator":
        return None
    return pose_log(bag, "true")


def pose_log(bag: BagMessages, source: str) -> PoseSeries | None:
    """The run's pose log labelled ``source``: the last ``/executed_path``, else ``/tf``
    world -> base (``None``: neither)."""
    paths = bag.messages.get("/executed_path", [])
    if paths:
        rows = [
            (_stamp_s(p.header.stamp), float(p.pose.position.x), float(p.pose.position.y),
             _quat(p.pose.orientation))
            for p in paths[-1][1].poses
        ]  # fmt: skip
        series = _series(source, "/executed_path", rows, 0.0)
        if series is not None:
            return series
    rows = []
    for t_ns, m in bag.messages.get("/tf", []):
        for tr in m.transforms:
            if (tr.header.frame_id, tr.child_frame_id) in BASE_EDGES:
                v = tr.transform.translation
                rows.append((t_ns * 1e-9, float(v.x), float(v.y), _quat(tr.transform.rotation)))
    return _series(source, "/tf", rows, 0.0)


def _stamp_s(stamp: Any) -> float:
    return (int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)) * 1e-9


def bag_paths(bag: BagMessages) -> tuple[str, list[tuple[float, NDArray[np.float64]]]]:
    """``(topic, [(t_s, corners (K, 2) [m]), ...])`` of the first path topic with messages
    (``("", [])`` when none)."""
    for topic in PATH_TOPICS:
        out = []
        for t_ns, m in bag.messages.get(topic, []):
            poses = m.poses if topic == "/corner_points" else [p.pose for p in m.poses]
            xy = np.array([[float(p.position.x), float(p.position.y)] for p in poses])
            if len(xy) and np.isfinite(xy).all():
                out.append((t_ns * 1e-9, xy))
        if out:
            return topic, out
    return "", []


def end_times(bag: BagMessages) -> NDArray[np.float64]:
    """Times [s] that end a walk: ``walk_end`` / ``failure`` events, ``initial`` commands."""
    out = []
    for t_ns, m in bag.messages.get("/mission/events", []):
        try:
            kind = json.loads(m.data).get("kind")
        except (ValueError, AttributeError):
            continue
        if kind in ("walk_end", "failure"):
            out.append(t_ns * 1e-9)
    out += [
        t * 1e-9 for t, m in bag.messages.get("/morphogear_sudo_cmd", []) if m.data == "initial"
    ]
    return np.sort(np.array(out, dtype=float))


def walk_spans(
    starts: Sequence[tuple[float, NDArray[np.float64]]], ends_s: NDArray[np.float64], last_s: float
) -> list[WalkSpan]:
    """Each path message's walk: from its time to the first end after it (the next path, an
    end time of :func:`end_times`, else ``last_s``)."""
    spans = []
    for k, (t0, corners) in enumerate(starts):
        nxt = starts[k + 1][0] if k + 1 < len(starts) else np.inf
        later = ends_s[ends_s >= t0 - TIME_TOLERANCE_S]
        end = min(nxt, float(later[0]) if len(later) else np.inf, last_s)
        if end >= t0:
            spans.append(WalkSpan(t0, end, corners))
    return spans


def cycle_times(bag: BagMessages) -> tuple[str, NDArray[np.float64], bool]:
    """``(topic, times [s], ends)``: the gait-cycle source (module docstring), its message
    times, and whether they are cycle ends (``/request_angles``) or starts (``/theta_angles``);
    ``("", [], True)`` when the bag has neither."""
    for topic in CYCLE_TOPICS:
        t = np.array([t_ns * 1e-9 for t_ns, _ in bag.messages.get(topic, [])], dtype=float)
        if len(t):
            return topic, np.sort(t), topic == "/request_angles"
    return "", np.zeros(0), True
