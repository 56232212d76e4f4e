"""The rest-to-rest trapezoidal speed profile."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from morphomove.control.profiles import trapezoid


def test_trapezoid_samples_stay_within_the_limits():
    s = trapezoid(3.0, 1.0, 1.0).samples(0.05)
    assert s[-1] == 3.0 and np.all(np.diff(s) >= 0)
    v = np.diff(np.concatenate([[0.0], s])) / 0.05
    assert v.max() <= 1.0 + 1e-9
    assert len(s) == math.ceil(4.0 / 0.05 - 1e-9)  # 1 s up, 2 s cruise, 1 s down
    tri = trapezoid(0.25, 1.0, 1.0).samples(0.05)  # never reaches v_max: 2 * 0.5 s
    assert tri[-1] == 0.25 and len(tri) == 20
    assert trapezoid(0.0, 1.0, 1.0).samples(0.05).size == 0


def test_durations_of_trapezoid_and_triangle():
    assert trapezoid(3.0, 1.0, 1.0).duration_s == pytest.approx(4.0)  # L / v + v / a
    assert trapezoid(0.25, 1.0, 1.0).duration_s == pytest.approx(1.0)  # 2 sqrt(L / a)


@settings(max_examples=100, deadline=None)
@given(st.floats(0.01, 10.0), st.floats(0.1, 2.0), st.floats(0.1, 2.0), st.floats(0.0, 1.2))
def test_state_at_a_time_is_rest_to_rest_and_matches_the_samples(length, v_max, a_max, frac):
    prof = trapezoid(length, v_max, a_max)
    s, v, a = prof.at(frac * prof.duration_s)
    assert -1e-12 <= s <= length + 1e-12 and 0.0 <= v <= v_max + 1e-12 and abs(a) <= a_max
    assert prof.at(0.0)[1] == 0.0 and prof.at(prof.duration_s) == (length, 0.0, 0.0)
    t = min(frac, 1.0) * prof.duration_s
    assert prof.distance_at(t) == pytest.approx(prof.at(t)[0], abs=1e-9)
