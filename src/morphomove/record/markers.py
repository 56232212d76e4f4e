"""The obstacles as a ``visualization_msgs/MarkerArray`` of cubes: the map's, the hidden ones not
seen yet and those seen, each in its colour."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from morphomove.record import topics as tp
from morphomove.record.cdr_messages import ros_header, ros_pose, ros_stamp, serialize, typestore
from morphomove.world.grid import Box

MarkerRGBA = tuple[float, float, float, float]
KNOWN_RGBA: MarkerRGBA = (0.55, 0.45, 0.4, 0.9)
"""The map's obstacles, as the twin draws them (:mod:`morphomove.sim.twin.model`)."""
HIDDEN_RGBA: MarkerRGBA = (1.0, 0.6, 0.1, 0.3)
"""A hidden obstacle not seen yet: translucent orange."""
REVEALED_RGBA: MarkerRGBA = (0.85, 0.15, 0.1, 0.9)
"""A hidden obstacle once sensed."""


def obstacle_markers(
    known: Sequence[Box], hidden: Sequence[Box], revealed: set[int], t_ns: int
) -> bytes:
    """A ``MarkerArray`` of the obstacles (frame world): the map's, the hidden ones not seen
    yet and those seen (namespaces ``known``, ``hidden``, ``revealed``). Every marker is
    ``ADD`` with an id fixed by its box, so a later array replaces the earlier one's."""
    T = typestore().types
    M = T["visualization_msgs/msg/Marker"]
    stamp = ros_stamp(t_ns)
    markers = []
    boxes = [(b, "known", KNOWN_RGBA) for b in known] + [
        (
            b,
            "revealed" if i in revealed else "hidden",
            REVEALED_RGBA if i in revealed else HIDDEN_RGBA,
        )
        for i, b in enumerate(hidden)
    ]
    for k, ((lo, hi), space, rgba) in enumerate(boxes):
        lo_a, hi_a = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
        markers.append(
            M(
                header=ros_header(T, stamp, tp.WORLD_FRAME),
                ns=space,
                id=k,
                type=M.CUBE,
                action=M.ADD,
                pose=ros_pose(T, (lo_a + hi_a) / 2, (0.0, 0.0, 0.0, 1.0)),
                scale=T["geometry_msgs/msg/Vector3"](
                    *(float(v) for v in np.maximum(hi_a - lo_a, 1e-4))
                ),
                color=T["std_msgs/msg/ColorRGBA"](*(float(c) for c in rgba)),
                lifetime=T["builtin_interfaces/msg/Duration"](sec=0, nanosec=0),
                frame_locked=False,
                points=[],
                colors=[],
                texture_resource="",
                texture=T["sensor_msgs/msg/CompressedImage"](
                    header=ros_header(T, (0, 0), ""), format="", data=np.zeros(0, dtype=np.uint8)
                ),
                uv_coordinates=[],
                text="",
                mesh_resource="",
                mesh_file=T["visualization_msgs/msg/MeshFile"](
                    filename="", data=np.zeros(0, dtype=np.uint8)
                ),
                mesh_use_embedded_materials=False,
            )
        )
    return serialize(T["visualization_msgs/msg/MarkerArray"](markers=markers), tp.OBSTACLES.msgtype)
