"""The recording's ``nav_msgs/Path`` messages: a plan, and the executed path as it grows.

``/executed_path`` is published every :data:`EXECUTED_PATH_PERIOD_S` of simulated time, each
message the whole path so far, all of them cut from one serialised path
(:func:`growing_paths`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from morphomove.control.commands import BodyPose
from morphomove.record import topics as tp
from morphomove.record.cdr import CdrTemplate, Slots
from morphomove.record.cdr_messages import ns, ros_header, ros_pose, ros_stamp, serialize, typestore
from morphomove.record.rotations import quat_from_rpy, ros_quat

EXECUTED_PATH_PERIOD_S = 0.5
"""Simulated time between two ``/executed_path`` messages [s] (each the whole path so far)."""


def path_message(points_m: NDArray[np.float64], t_ns: int, frame: str) -> bytes:
    """A ``nav_msgs/Path`` through ``points_m`` (K, 3) [m], every pose stamped ``t_ns``, with
    identity orientations (a plan has positions only)."""
    T = typestore().types
    stamp = ros_stamp(t_ns)
    msg = T["nav_msgs/msg/Path"](
        header=ros_header(T, stamp, frame),
        poses=[
            T["geometry_msgs/msg/PoseStamped"](
                header=ros_header(T, stamp, frame), pose=ros_pose(T, p, (0.0, 0.0, 0.0, 1.0))
            )
            for p in np.asarray(points_m, dtype=float).reshape(-1, 3)
        ],
    )
    return serialize(msg, tp.PLANNED_PATH.msgtype)


def growing_paths(
    poses: Sequence[BodyPose], frame: str, period_s: float
) -> list[tuple[int, bytes]]:
    """``/executed_path``: at every ``period_s`` of simulated time and at the last pose, the
    path of every pose so far (each stamped with its own time).

    The whole path is serialised once; the path of the first ``k`` poses is its bytes up to
    the ``k``-th pose with the sequence length set to ``k`` (CDR aligns relative to the start
    of the payload, so every element keeps its offset).
    """
    T = typestore().types
    rows = np.array([p.as_row() for p in poses], dtype=float).reshape(-1, 5)
    if not len(rows):
        return []
    q = ros_quat(
        quat_from_rpy([p.roll_rad for p in poses], [p.pitch_rad for p in poses], rows[:, 4])
    )

    def build(s: Slots) -> Any:
        return T["nav_msgs/msg/Path"](
            header=ros_header(T, s.stamp(0), frame),
            poses=[
                T["geometry_msgs/msg/PoseStamped"](
                    header=ros_header(T, s.stamp(k + 1), frame),
                    pose=ros_pose(T, rows[k, 1:4], q[k]),
                )
                for k in range(len(rows))
            ],
        )

    template = CdrTemplate(typestore(), tp.EXECUTED_PATH.msgtype, build)
    t = ns(rows[:, 0])
    full = template.render(np.zeros((1, 0)), np.concatenate([[t[-1]], t]).reshape(1, -1))[0]
    full_bytes = full.tobytes()
    starts = template.sec_offsets[1:]  # where pose k's stamp, i.e. pose k, begins
    count_at = int(starts[0]) - 4
    head_at = int(template.sec_offsets[0])
    out = []
    due = rows[0, 0]
    for k in range(len(rows)):
        last = k == len(rows) - 1
        if rows[k, 0] + 1e-9 < due and not last:
            continue
        due = rows[k, 0] + period_s
        end = int(starts[k + 1]) if k + 1 < len(rows) else len(full_bytes)
        raw = bytearray(full_bytes[:end])
        raw[count_at : count_at + 4] = np.uint32(k + 1).tobytes()
        sec, nsec = divmod(int(t[k]), 1_000_000_000)
        raw[head_at : head_at + 8] = (
            np.array([sec], "<i4").tobytes() + np.array([nsec], "<u4").tobytes()
        )
        out.append((int(t[k]), bytes(raw)))
    return out


def growing_paths_from_points(rows: NDArray[np.float64], frame: str) -> bytes:
    """A ``nav_msgs/Path`` through ``rows`` (K, 4) ``[t_s, x, y, z]``, each pose stamped with
    its time, the path stamped with the last (the live view's path so far)."""
    T = typestore().types
    t = ns(rows[:, 0])
    msg = T["nav_msgs/msg/Path"](
        header=ros_header(T, ros_stamp(int(t[-1])), frame),
        poses=[
            T["geometry_msgs/msg/PoseStamped"](
                header=ros_header(T, ros_stamp(int(tk)), frame),
                pose=ros_pose(T, r[1:4], (0, 0, 0, 1.0)),
            )
            for tk, r in zip(t, rows, strict=True)
        ],
    )
    return serialize(msg, tp.EXECUTED_PATH.msgtype)
