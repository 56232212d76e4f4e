"""The quaternion helpers the recording's transforms use, from :mod:`morphomove.rotations`.

The maths lives in the base module :mod:`morphomove.rotations` (MuJoCo order ``(w, x, y, z)``;
ROS order ``(x, y, z, w)`` by :func:`ros_quat`); the recording's modules import these names
from here.
"""

from __future__ import annotations

from morphomove.rotations import quat_conj, quat_from_rpy, quat_mul, quat_rotate, ros_quat

__all__ = ["quat_conj", "quat_from_rpy", "quat_mul", "quat_rotate", "ros_quat"]
