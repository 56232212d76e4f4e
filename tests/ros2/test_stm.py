"""The stm layer (pure): 12-angle arrays to the twin's servo goals, /speed and /wrist held."""

from __future__ import annotations

import numpy as np
import pytest

from morphomove.ros2.joints import angles12_from_limbs
from morphomove.ros2.stm import StmLayer


def test_angles_become_the_servo_goals_in_the_package_order() -> None:
    stm = StmLayer(np.tile([0, -25, -65], (4, 1)))
    assert np.allclose(np.degrees(stm.goals_rad()), np.tile([0, -25, -65], (4, 1)))
    q = np.array([[1, -20, -60], [2, -21, -61], [3, -22, -62], [4, -23, -63]])
    stm.take_angles(angles12_from_limbs(q), "/angles_control")
    assert np.allclose(np.degrees(stm.goals_rad()), q)  # whole degrees, identity zero/sign
    assert stm.updates == 1


def test_a_wrong_length_is_refused_naming_the_topic_and_the_angles_are_kept() -> None:
    stm = StmLayer(np.tile([0, -25, -65], (4, 1)))
    before = stm.angles_deg
    with pytest.raises(ValueError, match="/angles_control_mg: needs 12 values, got 7"):
        stm.take_angles(list(range(7)), "/angles_control_mg")
    assert np.array_equal(stm.angles_deg, before)


def test_speed_and_wrist_are_validated_and_held() -> None:
    stm = StmLayer(np.zeros((4, 3), dtype=int))
    assert stm.speed is None and stm.wrist is None
    stm.take_speed(list(range(16)))
    stm.take_wrist([1, 2, 3, 4])
    assert stm.speed is not None and stm.speed.tolist() == list(range(16))
    assert stm.wrist is not None and stm.wrist.tolist() == [1, 2, 3, 4]
    with pytest.raises(ValueError, match="/speed: needs 16"):
        stm.take_speed([1, 2])
    with pytest.raises(ValueError, match="below 0"):
        stm.take_speed([-1] * 16)
    with pytest.raises(ValueError, match="/wrist: needs 4"):
        stm.take_wrist([1])
    assert stm.speed.tolist() == list(range(16))  # the last good one still held
