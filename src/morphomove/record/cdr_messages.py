"""ROS 2 messages of the standard types the recording carries, serialised as CDR with the
rosbags typestore of ROS 2 Humble: single messages (``serialize_cdr``) and the
:class:`~morphomove.record.cdr.CdrTemplate` of each fixed-layout type (``/tf``,
``/joint_states``, ``/rotor_thrust``, ``/estimate``, ``/tracking_error``), which write the
numbers of many messages at once.

Stamps are simulated time in integer nanoseconds (:func:`ns`).
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from morphomove.record import topics as tp
from morphomove.record.cdr import CdrTemplate, Slots


@functools.cache
def typestore() -> Any:
    """The rosbags typestore of ROS 2 Humble (the message definitions the bag carries)."""
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_HUMBLE)


def ns(t_s: Any) -> Any:
    """Simulated time [s] -> integer nanoseconds (the bag's and the stamps' unit)."""
    return np.round(np.asarray(t_s, dtype=float) * 1e9).astype(np.int64)


def ros_header(T: Any, stamp: tuple[int, int], frame: str) -> Any:
    """A ``std_msgs/Header`` of ``stamp`` ``(sec, nanosec)`` in ``frame`` (``T``: the typestore's
    types)."""
    return T["std_msgs/msg/Header"](
        stamp=T["builtin_interfaces/msg/Time"](sec=stamp[0], nanosec=stamp[1]), frame_id=frame
    )


def ros_stamp(t_ns: int) -> tuple[int, int]:
    """Integer nanoseconds -> ``(sec, nanosec)``."""
    return int(t_ns) // 1_000_000_000, int(t_ns) % 1_000_000_000


def ros_transform(T: Any, values: Sequence[float]) -> Any:
    """A ``geometry_msgs/Transform`` of 7 values (translation [m], quaternion x, y, z, w)."""
    return T["geometry_msgs/msg/Transform"](
        translation=T["geometry_msgs/msg/Vector3"](x=values[0], y=values[1], z=values[2]),
        rotation=T["geometry_msgs/msg/Quaternion"](
            x=values[3], y=values[4], z=values[5], w=values[6]
        ),
    )


def tf_template(edges: Sequence[tuple[str, str]]) -> CdrTemplate:
    """A ``TFMessage`` of one transform per ``(parent, child)``: 7 values each (translation
    [m], quaternion x, y, z, w), one stamp slot each."""
    T = typestore().types

    def build(s: Slots) -> Any:
        return T["tf2_msgs/msg/TFMessage"](
            transforms=[
                T["geometry_msgs/msg/TransformStamped"](
                    header=ros_header(T, s.stamp(k), parent),
                    child_frame_id=child,
                    transform=ros_transform(T, [s.value(7 * k + i) for i in range(7)]),
                )
                for k, (parent, child) in enumerate(edges)
            ]
        )

    return CdrTemplate(typestore(), tp.TF.msgtype, build)


def tf_static(edges: Sequence[tuple[str, str, Sequence[float]]], t_ns: int) -> bytes:
    """One ``TFMessage`` of fixed transforms ``(parent, child, 7 values)``."""
    T = typestore().types
    msg = T["tf2_msgs/msg/TFMessage"](
        transforms=[
            T["geometry_msgs/msg/TransformStamped"](
                header=ros_header(T, ros_stamp(t_ns), parent),
                child_frame_id=child,
                transform=ros_transform(T, [float(v) for v in values]),
            )
            for parent, child, values in edges
        ]
    )
    return bytes(typestore().serialize_cdr(msg, tp.TF_STATIC.msgtype))


def joint_state_template(names: Sequence[str]) -> CdrTemplate:
    """A ``JointState`` of ``names``: positions, velocities, efforts (3 x n values)."""
    T = typestore().types
    n = len(names)

    def build(s: Slots) -> Any:
        return T["sensor_msgs/msg/JointState"](
            header=ros_header(T, s.stamp(0), ""),
            name=list(names),
            position=np.array([s.value(i) for i in range(n)]),
            velocity=np.array([s.value(n + i) for i in range(n)]),
            effort=np.array([s.value(2 * n + i) for i in range(n)]),
        )

    return CdrTemplate(typestore(), tp.JOINT_STATES.msgtype, build)


def ros_multiarray(T: Any, label: str, data: Sequence[float] | NDArray[np.float64]) -> Any:
    """A ``std_msgs/Float64MultiArray`` of ``data`` along one dimension ``label``."""
    return T["std_msgs/msg/Float64MultiArray"](
        layout=T["std_msgs/msg/MultiArrayLayout"](
            dim=[
                T["std_msgs/msg/MultiArrayDimension"](label=label, size=len(data), stride=len(data))
            ],
            data_offset=0,
        ),
        data=np.asarray(data, dtype=np.float64),
    )


def multiarray_template(label: str, n: int) -> CdrTemplate:
    """A ``Float64MultiArray`` of ``n`` values along one dimension ``label``."""
    T = typestore().types
    return CdrTemplate(
        typestore(),
        tp.ROTOR_THRUST.msgtype,
        lambda s: ros_multiarray(T, label, [s.value(i) for i in range(n)]),
    )


def serialize(msg: Any, typename: str) -> bytes:
    """``serialize_cdr`` of one message."""
    return bytes(typestore().serialize_cdr(msg, typename))


def ros_pose(T: Any, xyz: Any, q_ros: Any) -> Any:
    """A ``geometry_msgs/Pose`` at ``xyz`` [m] with the ROS-order quaternion ``q_ros``."""
    return T["geometry_msgs/msg/Pose"](
        position=T["geometry_msgs/msg/Point"](x=float(xyz[0]), y=float(xyz[1]), z=float(xyz[2])),
        orientation=T["geometry_msgs/msg/Quaternion"](
            x=float(q_ros[0]), y=float(q_ros[1]), z=float(q_ros[2]), w=float(q_ros[3])
        ),
    )


def pose_template(frame: str) -> CdrTemplate:
    """A ``geometry_msgs/PoseStamped`` in ``frame``: 7 values (position [m], quaternion x, y,
    z, w), one stamp slot."""
    T = typestore().types

    def build(s: Slots) -> Any:
        return T["geometry_msgs/msg/PoseStamped"](
            header=ros_header(T, s.stamp(0), frame),
            pose=ros_pose(T, [s.value(i) for i in range(3)], [s.value(3 + i) for i in range(4)]),
        )

    return CdrTemplate(typestore(), tp.ESTIMATE.msgtype, build)


def transform_template(parent: str, child: str) -> CdrTemplate:
    """A ``geometry_msgs/TransformStamped`` of ``child`` in ``parent``: 7 values (translation
    [m], quaternion x, y, z, w), one stamp slot (the motion capture's message)."""
    T = typestore().types

    def build(s: Slots) -> Any:
        return T["geometry_msgs/msg/TransformStamped"](
            header=ros_header(T, s.stamp(0), parent),
            child_frame_id=child,
            transform=ros_transform(T, [s.value(i) for i in range(7)]),
        )

    return CdrTemplate(typestore(), tp.VICON.msgtype, build)


def pose_array_message(points_m: Any, t_ns: int, frame: str) -> bytes:
    """A ``geometry_msgs/PoseArray`` of the points ``(K, 3)`` [m], identity orientations."""
    T = typestore().types
    msg = T["geometry_msgs/msg/PoseArray"](
        header=ros_header(T, ros_stamp(t_ns), frame),
        poses=[
            ros_pose(T, p, (0.0, 0.0, 0.0, 1.0))
            for p in np.asarray(points_m, dtype=float).reshape(-1, 3)
        ],
    )
    return serialize(msg, tp.CORNER_POINTS.msgtype)


def empty_message() -> bytes:
    """A ``std_msgs/Empty``."""
    return serialize(typestore().types["std_msgs/msg/Empty"](), "std_msgs/msg/Empty")


def string_message(text: str) -> bytes:
    """A ``std_msgs/String``."""
    return serialize(typestore().types["std_msgs/msg/String"](data=text), "std_msgs/msg/String")


def float_template() -> CdrTemplate:
    """A ``std_msgs/Float64``: one value."""
    T = typestore().types
    return CdrTemplate(
        typestore(),
        tp.TRACKING_ERROR.msgtype,
        lambda s: T[tp.TRACKING_ERROR.msgtype](data=s.value(0)),
    )
