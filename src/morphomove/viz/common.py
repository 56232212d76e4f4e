"""Drawing pieces shared by the figures: box corners, faces and edges, and the frame of the
top and 3D views of a world (limits from ``world.size_m``, axis labels in metres)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["box_corners", "box_edges", "box_faces", "frame_3d_view", "frame_top_view"]

# corner indices of box_corners: the bottom face, the top face and the four sides
_FACES = ((0, 1, 2, 3), (4, 5, 6, 7), (0, 1, 5, 4), (2, 3, 7, 6), (1, 2, 6, 5), (0, 3, 7, 4))
# the bottom ring, the top ring and the four vertical edges
_EDGES = (
    (0, 1),
    (1, 2),
    (2, 3),
    (3, 0),
    (4, 5),
    (5, 6),
    (6, 7),
    (7, 4),
    (0, 4),
    (1, 5),
    (2, 6),
    (3, 7),
)


def box_corners(lo: Any, hi: Any) -> list[tuple[float, float, float]]:
    """The 8 corners of the box ``lo``-``hi`` [m]: the bottom ring (z = lo), then the top ring,
    both counter-clockwise from ``lo``."""
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    return [
        (x0, y0, z0),
        (x1, y0, z0),
        (x1, y1, z0),
        (x0, y1, z0),
        (x0, y0, z1),
        (x1, y0, z1),
        (x1, y1, z1),
        (x0, y1, z1),
    ]


def box_faces(lo: Any, hi: Any) -> list[list[tuple[float, float, float]]]:
    """The 6 faces of the box, 4 corners each (for a ``Poly3DCollection``)."""
    v = box_corners(lo, hi)
    return [[v[i] for i in f] for f in _FACES]


def box_edges(lo: Any, hi: Any) -> list[np.ndarray]:
    """The 12 edges of the box, each a ``(2, 3)`` array of its end points."""
    c = np.array(box_corners(lo, hi))
    return [c[[a, b]] for a, b in _EDGES]


def frame_top_view(ax: Any, size_m: Sequence[float]) -> None:
    """Limits ``[0, size_m]`` in x and y, equal aspect and the axis labels of a top view."""
    ax.set_xlim(0, size_m[0])
    ax.set_ylim(0, size_m[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


def frame_3d_view(ax: Any, size_m: Sequence[float]) -> None:
    """Limits ``[0, size_m]`` in x, y and z and the axis labels of a 3D view."""
    ax.set_xlim(0, size_m[0])
    ax.set_ylim(0, size_m[1])
    ax.set_zlim(0, size_m[2])
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
