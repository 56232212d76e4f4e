"""MorphoMove on a live ROS 2 graph: the real MorphoGear's topics, spoken by the twin and by
MorphoMove's planner, MPC and mission loop (``morphomove[ros2]`` extra).

The real robot's graph (facts file, "The real robot's control stack") is the contract: the
stm layer takes 12 whole-degree joint angles, the gait executor plays 8 x N-sample leg
trajectories and asks for the next cycle, the MPC node answers from motion-capture poses and
corner points, the flight node turns GUIDED-mode setpoints into autopilot commands under a
fence. :mod:`~morphomove.ros2.topics` lists every topic with its type, rate and QoS, without
importing ROS; the node modules import ``rclpy`` (the ``ros2`` extra) at their top, so this
package's light modules (``topics``, the pure joint and executor logic) load without it and
:func:`require_rclpy` turns its absence into the one missing-extra error (exit 2).
"""

from __future__ import annotations

import importlib.util

from morphomove.errors import MissingExtraError

__all__ = ["rclpy_available", "require_rclpy"]


def rclpy_available() -> bool:
    """Whether ``rclpy`` and the standard message packages can be imported."""
    return all(
        importlib.util.find_spec(name) is not None
        for name in ("rclpy", "std_msgs", "geometry_msgs", "sensor_msgs")
    )


def require_rclpy(what: str = "morphomove ros2") -> None:
    """Raise :class:`~morphomove.errors.MissingExtraError` (exit 2, with the pip command) when
    ``rclpy`` or the message packages are missing; ``what`` names what needs them."""
    if not rclpy_available():
        raise MissingExtraError(what, "ros2")
