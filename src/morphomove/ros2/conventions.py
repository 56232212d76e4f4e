"""The ROS conventions a user's own tools expect of a robot, published by the robot node.

* ``/clock`` (``rosgraph_msgs/Clock``): the simulated time, every control tick, with
  ``--lockstep`` (nodes with ``use_sim_time`` follow it);
* ``/joint_states`` (``sensor_msgs/JointState``): the 12 joints' encoder readings [rad] (what
  the servos report: offset-unaware, quantised; ``TwinPlant.encoder_rad``) and their rates
  from two readings, the names those of the exported URDF's joints;
* ``/robot_description`` (``std_msgs/String``, latched): the URDF of the twin robot as built
  (:func:`morphomove.record.urdf.robot_urdf` of its model);
* ``/diagnostics`` (``diagnostic_msgs/DiagnosticArray``, 1 Hz): the real-time factor, and what
  the robot itself estimates: tilt from its estimated attitude, feet down from its encoder
  readings (:func:`feet_down_estimate`), and whether the mocap stream is on;
* ``/tf`` and ``/tf_static`` (``tf2_msgs/TFMessage``: ``map`` -> ``base_footprint`` ->
  ``base_link``) only where ``tf2_msgs`` imports (a sourced ROS 2 install; it is not among the
  wheels): :func:`tf_available`.

Imports the message packages (the ``ros2`` extra) at module top.
"""

from __future__ import annotations

import importlib.util
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from morphomove.gait.kinematics import body_fk
from morphomove.robot import MorphoGearParams
from morphomove.ros2.graph import message_class

Clock: Any = message_class("rosgraph_msgs/msg/Clock")
JointState: Any = message_class("sensor_msgs/msg/JointState")
String: Any = message_class("std_msgs/msg/String")
DiagnosticArray: Any = message_class("diagnostic_msgs/msg/DiagnosticArray")
DiagnosticStatus: Any = message_class("diagnostic_msgs/msg/DiagnosticStatus")
KeyValue: Any = message_class("diagnostic_msgs/msg/KeyValue")

__all__ = [
    "TF_UNAVAILABLE",
    "clock_msg",
    "diagnostics_msg",
    "feet_down_estimate",
    "joint_state_msg",
    "robot_description_msg",
    "stamp",
    "tf_available",
]

TF_UNAVAILABLE = (
    "tf2_msgs cannot be imported (it is not among the ROS 2 wheels; source a ROS 2 install): "
    "no /tf or /tf_static"
)
"""The one line the node logs when it publishes no transforms."""


def tf_available() -> bool:
    """Whether ``tf2_msgs`` can be imported."""
    return importlib.util.find_spec("tf2_msgs") is not None


def stamp(msg_stamp: Any, t_s: float) -> Any:
    """Set a ``builtin_interfaces/Time`` to ``t_s`` [s]; return it."""
    sec = math.floor(t_s)
    msg_stamp.sec = int(sec)
    msg_stamp.nanosec = min(999_999_999, round((t_s - sec) * 1e9))
    return msg_stamp


def clock_msg(t_s: float) -> Any:
    """``/clock`` at sim time ``t_s`` [s]."""
    msg = Clock()
    stamp(msg.clock, t_s)
    return msg


def joint_state_msg(
    t_s: float,
    names: Sequence[str],
    position_rad: NDArray[np.float64],
    velocity_rad_s: NDArray[np.float64],
) -> Any:
    """``/joint_states`` of the 12 encoder readings at ``t_s`` [s]."""
    msg = JointState()
    stamp(msg.header.stamp, t_s)
    msg.name = list(names)
    msg.position = [float(v) for v in position_rad]
    msg.velocity = [float(v) for v in velocity_rad_s]
    return msg


def robot_description_msg(urdf: str) -> Any:
    """``/robot_description``: the URDF text."""
    return String(data=urdf)


def feet_down_estimate(
    encoder_rad: NDArray[np.float64], params: MorphoGearParams, tol_m: float = 0.01
) -> int:
    """Feet the robot takes to be down from its encoder readings ``encoder_rad`` (4, 3)
    [rad]: the feet within ``tol_m`` [m] of the lowest one in the body frame (forward
    kinematics on the nominal geometry, :func:`morphomove.gait.kinematics.body_fk`)."""
    z = body_fk(np.asarray(encoder_rad, dtype=float).reshape(4, 3), params)[:, 2]
    return int(np.sum(z <= float(np.min(z)) + tol_m))


def diagnostics_msg(
    t_s: float,
    real_time_factor: float,
    tilt_deg: float,
    feet_down: int,
    mocap_on: bool,
    extra: dict[str, str] | None = None,
) -> Any:
    """``/diagnostics`` of the twin at ``t_s`` [s]: one status, ``morphomove twin``, OK unless
    the mocap stream is off (WARN)."""
    status = DiagnosticStatus()
    status.name = "morphomove twin"
    status.hardware_id = "morphogear-twin"
    status.level = DiagnosticStatus.OK if mocap_on else DiagnosticStatus.WARN
    status.message = "running" if mocap_on else "mocap paused"
    values = {
        "real_time_factor": f"{real_time_factor:.3f}",
        "tilt_deg": f"{tilt_deg:.2f}",
        "feet_down": str(int(feet_down)),
        "mocap": "on" if mocap_on else "off",
        **(extra or {}),
    }
    status.values = [KeyValue(key=k, value=v) for k, v in values.items()]
    msg = DiagnosticArray()
    stamp(msg.header.stamp, t_s)
    msg.status = [status]
    return msg
