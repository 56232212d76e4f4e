"""The reach command: a min-jerk move of one limb out to a pose inside the joint ranges and back."""

from __future__ import annotations

import numpy as np
import pytest

from morphomove.control.commands import ReachCommand, min_jerk
from morphomove.errors import ParameterError
from morphomove.robot import DEFAULT_PARAMS

STAND = np.tile([0.0, -0.8, -1.0], (4, 1))
REACH = ReachCommand(1, np.array([0.3, -0.1, -0.2]), duration_s=1.0, hold_s=0.5)


def test_min_jerk_starts_and_ends_at_rest():
    assert min_jerk(0.0) == 0.0 and min_jerk(1.0) == 1.0 and min_jerk(0.5) == pytest.approx(0.5)
    h = 1e-6  # zero slope at both ends
    assert min_jerk(h) / h < 1e-9 and (1.0 - min_jerk(1.0 - h)) / h < 1e-9
    assert min_jerk(-1.0) == 0.0 and min_jerk(2.0) == 1.0


def test_the_limb_goes_out_holds_and_comes_back_alone():
    assert REACH.total_s == pytest.approx(2.5)
    np.testing.assert_array_equal(REACH.joints_at(0.0, STAND), STAND)
    out = REACH.joints_at(1.2, STAND)
    np.testing.assert_allclose(out[1], REACH.joint_targets_rad)
    np.testing.assert_array_equal(np.delete(out, 1, axis=0), np.delete(STAND, 1, axis=0))
    half = REACH.joints_at(0.5, STAND)[1]
    np.testing.assert_allclose(half, 0.5 * (STAND[1] + REACH.joint_targets_rad))
    np.testing.assert_allclose(REACH.joints_at(2.5, STAND), STAND, atol=1e-12)
    stay = ReachCommand(1, REACH.joint_targets_rad, 1.0, back=False)
    np.testing.assert_allclose(stay.joints_at(5.0, STAND)[1], REACH.joint_targets_rad)


@pytest.mark.parametrize(
    ("kw", "key"),
    [
        ({"limb": 4}, "reach.limb"),
        ({"duration_s": 0.0}, "reach.duration_s"),
        ({"hold_s": -1.0}, "reach.hold_s"),
        ({"joint_targets_rad": np.array([0.0, 0.3, -0.2])}, "reach.joint_targets_rad"),
        ({"joint_targets_rad": np.array([0.0, -0.1])}, "reach.joint_targets_rad"),
    ],
)
def test_a_reach_outside_the_robot_names_its_key(kw, key):
    args = {"limb": 0, "joint_targets_rad": np.zeros(3), "duration_s": 1.0, **kw}
    with pytest.raises(ParameterError) as info:
        ReachCommand(**args).check(DEFAULT_PARAMS)
    assert info.value.key == key
    ReachCommand(0, np.zeros(3), 1.0).check(DEFAULT_PARAMS)  # the range's edge is inside
