"""The flight reference along a polyline."""

import numpy as np

from morphomove.control.flight.reference import polyline_reference


def test_collinear_corners_are_merged():
    p = [[0, 0, 0], [0, 0, 0.5], [0, 0, 1.0], [1, 0, 1.0], [2, 0, 1.0], [2, 0, 0]]
    np.testing.assert_allclose(
        polyline_reference(p).points_m, [[0, 0, 0], [0, 0, 1], [2, 0, 1], [2, 0, 0]]
    )


def test_reference_starts_and_ends_at_rest_on_the_path():
    path = np.array([[0, 0, 0], [0, 0, 1.5], [2, 0, 1.5], [2, 0, 0]], dtype=float)
    ref = polyline_reference(path)
    r0 = ref.at(0.0)
    np.testing.assert_allclose(r0.position_m, path[0])
    np.testing.assert_allclose(r0.velocity_m_s, 0.0)
    r1 = ref.at(ref.duration_s + 1.0)
    np.testing.assert_allclose(r1.position_m, path[-1])
    for t in np.linspace(0.0, ref.duration_s, 200):
        p = ref.at(t).position_m
        # on the polyline: the climb and descent are vertical, the transfer horizontal
        on_climb = abs(p[0]) < 1e-9 and p[2] <= 1.5 + 1e-9
        on_top = abs(p[2] - 1.5) < 1e-9
        on_descent = abs(p[0] - 2.0) < 1e-9
        assert on_climb or on_top or on_descent
