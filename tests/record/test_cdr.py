"""The CDR template writes exactly the bytes ``serialize_cdr`` writes for the same numbers."""

from __future__ import annotations

import numpy as np
import pytest

from morphomove.record.cdr import CdrTemplate
from morphomove.record.cdr_messages import (
    joint_state_template,
    multiarray_template,
    tf_template,
    typestore,
)


def _tf(values, t_ns, edges):
    T = typestore().types
    sec, nsec = divmod(int(t_ns), 1_000_000_000)
    return T["tf2_msgs/msg/TFMessage"](
        transforms=[
            T["geometry_msgs/msg/TransformStamped"](
                header=T["std_msgs/msg/Header"](
                    stamp=T["builtin_interfaces/msg/Time"](sec=sec, nanosec=nsec), frame_id=p
                ),
                child_frame_id=c,
                transform=T["geometry_msgs/msg/Transform"](
                    translation=T["geometry_msgs/msg/Vector3"](*values[7 * k : 7 * k + 3]),
                    rotation=T["geometry_msgs/msg/Quaternion"](*values[7 * k + 3 : 7 * k + 7]),
                ),
            )
            for k, (p, c) in enumerate(edges)
        ]
    )


def test_tf_template_equals_serialize_cdr():
    rng = np.random.default_rng(3)
    edges = [("world", "base"), ("base", "front_left_shoulder"), ("a", "bc")]
    tmpl = tf_template(edges)
    values = rng.normal(size=(5, 21))
    t_ns = rng.integers(0, 200 * 10**9, size=5)
    rows = tmpl.render(values, t_ns)
    for k in range(5):
        want = bytes(typestore().serialize_cdr(_tf(values[k], t_ns[k], edges), tmpl.typename))
        assert rows[k].tobytes() == want


def test_joint_state_and_multiarray_round_trip():
    rng = np.random.default_rng(4)
    names = [f"j{k}" for k in range(12)]
    values = rng.normal(size=(3, 36))
    t_ns = np.array([0, 4_000_000, 123_456_789_012])
    rows = joint_state_template(names).render(values, t_ns)
    for k in range(3):
        msg = typestore().deserialize_cdr(rows[k].tobytes(), "sensor_msgs/msg/JointState")
        assert msg.name == names
        np.testing.assert_array_equal(msg.position, values[k, :12])
        np.testing.assert_array_equal(msg.effort, values[k, 24:])
        assert msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec == t_ns[k]
    thrust = rng.uniform(0, 30, size=(2, 6))
    rows = multiarray_template("rotor", 6).render(thrust, np.zeros((2, 0), dtype=np.int64))
    msg = typestore().deserialize_cdr(rows[1].tobytes(), "std_msgs/msg/Float64MultiArray")
    np.testing.assert_array_equal(msg.data, thrust[1])
    assert msg.layout.dim[0].label == "rotor"


def test_a_template_refuses_the_wrong_number_of_values():
    tmpl = tf_template([("world", "base")])
    with pytest.raises(ValueError, match="values per message"):
        tmpl.render(np.zeros((1, 6)), np.zeros(1, dtype=np.int64))


def test_a_slot_that_is_not_placed_is_refused():
    T = typestore().types
    with pytest.raises(ValueError, match="exactly once"):
        CdrTemplate(
            typestore(),
            "std_msgs/msg/Float64",
            lambda s: (s.value(0), T["std_msgs/msg/Float64"](data=0.0))[1],
        )
