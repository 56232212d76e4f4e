"""Route pieces: where a round's segment starts, where it is cut and where it ends."""

from __future__ import annotations

import numpy as np

from morphomove.mission.segments import cut_at, route_piece
from morphomove.planning.plan import Mode, Segment

WALK = Segment(Mode.WALK, np.array([[1.025, 2.025, 0.0], [2.025, 2.025, 0.0], [3.025, 2.025, 0]]))


def test_first_piece_starts_where_the_robot_stands_on_the_ground() -> None:
    here = np.array([1.0, 2.0, 1e-7])  # on the ground (z within 1e-6 m)
    pts = route_piece(WALK, here, first=True, cut_m=None, goal_m=None, resolution_m=0.05)
    assert np.allclose(pts[0], [1.0, 2.0, 0.0]) and np.allclose(pts[1:], WALK.points[1:])


def test_a_flight_starts_at_the_robot_even_in_the_air() -> None:
    fly = Segment(Mode.FLY, np.array([[1.0, 2.0, 0.0], [1.0, 2.0, 1.0], [2.0, 2.0, 1.0]]))
    here = np.array([1.01, 2.0, 0.5])
    pts = route_piece(fly, here, first=True, cut_m=None, goal_m=None, resolution_m=0.05)
    assert np.allclose(pts[0], here)


def test_last_piece_ends_at_the_goal_in_place_of_the_goal_cell_centre() -> None:
    pts = route_piece(
        WALK, WALK.points[0], first=False, cut_m=None, goal_m=(3.0, 2.0, 0.0), resolution_m=0.05
    )
    assert len(pts) == 3 and np.allclose(pts[-1], [3.0, 2.0, 0.0])
    far = route_piece(
        WALK, WALK.points[0], first=False, cut_m=None, goal_m=(3.5, 2.0, 0.0), resolution_m=0.05
    )
    assert len(far) == 4 and np.allclose(far[-1], [3.5, 2.0, 0.0])  # beyond a cell: appended


def test_cut_keeps_the_route_up_to_the_point_and_ends_there() -> None:
    q = np.array([1.5, 2.025, 0.0])
    assert np.allclose(cut_at(WALK.points, q), [[1.025, 2.025, 0.0], q])
    pts = route_piece(WALK, WALK.points[0], first=False, cut_m=q, goal_m=None, resolution_m=0.05)
    assert np.allclose(pts[-1], q)
