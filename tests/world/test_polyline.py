"""Polyline simplification shared by the flight reference and the kinematic plant."""

import numpy as np

from morphomove.world.polyline import simplify_polyline


def test_repeated_and_collinear_points_are_dropped():
    pts = np.array([[0, 0, 0], [0, 0, 1], [0, 0, 2], [0, 0, 2], [1, 0, 2], [2, 0, 2.0]])
    np.testing.assert_array_equal(simplify_polyline(pts), [[0, 0, 0], [0, 0, 2], [2, 0, 2]])


def test_corners_and_reversals_are_kept_in_2d():
    pts = np.array([[0, 0], [1, 0], [2, 0], [2, 1], [2, 0.5]])
    np.testing.assert_array_equal(simplify_polyline(pts), [[0, 0], [2, 0], [2, 1], [2, 0.5]])


def test_the_tolerance_sets_what_counts_as_a_repeat():
    pts = np.array([[0, 0, 0], [0, 0, 1e-7], [1, 0, 0]])
    assert len(simplify_polyline(pts)) == 3
    assert len(simplify_polyline(pts, tol=1e-6)) == 2
