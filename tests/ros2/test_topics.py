"""The topic table and the joint packing, without ROS."""

from __future__ import annotations

import numpy as np
import pytest

from morphomove.ros2 import joints, topics


def test_every_robot_topic_is_absolute_and_unique() -> None:
    names = [t.name for t in topics.ROBOT_TOPICS]
    assert len(names) == len(set(names))
    assert all(n.startswith("/") for n in names)
    assert topics.topic("/theta_angles").type_name == "std_msgs/msg/Int8MultiArray"
    with pytest.raises(KeyError, match="no topic"):
        topics.topic("/nope")


def test_theta_packing_round_trips_in_the_executors_order() -> None:
    rng = np.random.default_rng(0)
    s = rng.integers(-90, 30, size=(200, 4, 3)).astype(np.int8)
    s[..., 0] = 0
    data = joints.pack_theta(s)
    assert data.shape == (1600,)
    # block 0 is the front-right femur (package limb 3), block 7 the front-left tibia (limb 0)
    assert np.array_equal(data[:200], s[:, 3, 1])
    assert np.array_equal(data[1400:], s[:, 0, 2])
    assert np.array_equal(joints.unpack_theta(data), s)
    with pytest.raises(ValueError, match="8 x N"):
        joints.unpack_theta([1, 2, 3])
