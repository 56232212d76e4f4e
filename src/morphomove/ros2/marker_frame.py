"""The motion-capture rigid body's frame, as the robot node writes it and the follower reads it
(pure, no ROS).

A mocap system reports the pose of the marker set's rigid body, not of the robot's body frame:
which axis the rigid body's x points along, and in which order a connector puts the
quaternion's components into the message, are conventions of the lab (facts file, "How the gait
executor plays a cycle": the authors' MPC node feeds the components to its quaternion
constructor in another order and then rotates its target by yaw + 135 deg). The follower
therefore reads ``/vicon/morphogear`` through a :class:`MarkerFrame`, an option of the command
line, and never assumes one convention.

Convention: the body yaw is the package's own, counter-clockwise seen from above about the
world's z axis, 0 along the world's x axis (:class:`~morphomove.control.commands.BodyPose`).
The rigid body's yaw is the body yaw plus :attr:`MarkerFrame.yaw_offset_deg`, so the follower
takes ``yaw = yaw(q) - yaw_offset``: the inverse of what ``morphomove ros2 robot`` publishes with
the same ``--marker-yaw-deg`` and ``--marker-axes``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from morphomove.control.commands import BodyPose
from morphomove.errors import ParameterError
from morphomove.rotations import quat_mul, quat_yaw, rotation_to_quat

__all__ = ["AXIS_ORDERS", "MarkerFrame", "pose_from_transform", "yaw_of_quaternion"]

AXIS_ORDERS: tuple[str, ...] = ("xyzw", "wxyz")
"""What the message's ``rotation`` fields ``(x, y, z, w)`` hold, in that order: ``xyzw`` the
ROS convention (field ``x`` holds the quaternion's x); ``wxyz`` the order the authors' node
reads them in (field ``x`` taken as w, ``y`` as x, ``z`` as y, ``w`` as z)."""


@dataclass(frozen=True)
class MarkerFrame:
    """How the mocap rigid body's pose maps onto the body pose.

    Attributes
    ----------
    yaw_offset_deg : yaw of the rigid body's x axis relative to the body's x axis [deg]
        (the follower subtracts it)
    axis_order : :data:`AXIS_ORDERS`, which quaternion component each of the message's fields
        ``(x, y, z, w)`` holds

    Raises
    ------
    ParameterError
        On ``--marker-yaw-deg`` for a non-finite offset, ``--marker-axes`` for an
        unknown order.
    """

    yaw_offset_deg: float = 0.0
    axis_order: str = "xyzw"

    def __post_init__(self) -> None:
        if not math.isfinite(self.yaw_offset_deg):
            raise ParameterError(f"must be finite, got {self.yaw_offset_deg!r}", "--marker-yaw-deg")
        if self.axis_order not in AXIS_ORDERS:
            raise ParameterError(
                f"must be one of {', '.join(AXIS_ORDERS)}, got {self.axis_order!r}",
                "--marker-axes",
            )

    def fields(self, rotation: NDArray[np.float64]) -> tuple[float, float, float, float]:
        """The message's ``(x, y, z, w)`` orientation fields for the body-to-world
        ``rotation`` (3, 3), as the robot node publishes them: the body's orientation times
        ``Rz(yaw_offset)``, in :attr:`axis_order` (the inverse of :meth:`components` and
        :func:`pose_from_transform`)."""
        q = rotation_to_quat(rotation)  # (w, x, y, z)
        if self.yaw_offset_deg:
            q = quat_mul(q, quat_yaw(math.radians(self.yaw_offset_deg)))
        if q[0] < 0:  # one hemisphere, so that consecutive poses never flip sign
            q = -q
        w, x, y, z = (float(v) for v in q)
        return (x, y, z, w) if self.axis_order == "xyzw" else (w, x, y, z)

    def components(
        self, fx: float, fy: float, fz: float, fw: float
    ) -> tuple[float, float, float, float]:
        """The quaternion ``(w, x, y, z)`` held by the message fields ``(x, y, z, w)``."""
        if self.axis_order == "wxyz":
            return fx, fy, fz, fw
        return fw, fx, fy, fz


def yaw_of_quaternion(w: float, x: float, y: float, z: float) -> float:
    """The z-y-x yaw [rad] of the quaternion ``(w, x, y, z)`` (need not be normalised):
    ``atan2(2 (w z + x y), w^2 + x^2 - y^2 - z^2)``."""
    return math.atan2(2.0 * (w * z + x * y), w * w + x * x - y * y - z * z)


def pose_from_transform(
    t_s: float,
    translation: tuple[float, float, float],
    rotation: tuple[float, float, float, float],
    frame: MarkerFrame,
) -> BodyPose:
    """The body pose of a ``TransformStamped``'s ``translation`` [m] and ``rotation`` fields
    ``(x, y, z, w)`` read through ``frame``, stamped ``t_s`` [s]; the yaw wrapped to
    ``(-pi, pi]``.

    Raises
    ------
    ValueError
        A non-finite value, or a zero quaternion (no orientation).
    """
    values = (*translation, *rotation)
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f"non-finite pose: translation {translation}, rotation {rotation}")
    w, x, y, z = frame.components(*rotation)
    if w * w + x * x + y * y + z * z < 1e-12:
        raise ValueError(f"zero quaternion {rotation}: no orientation")
    yaw = yaw_of_quaternion(w, x, y, z) - math.radians(frame.yaw_offset_deg)
    yaw = math.atan2(math.sin(yaw), math.cos(yaw))
    return BodyPose(t_s, float(translation[0]), float(translation[1]), float(translation[2]), yaw)
