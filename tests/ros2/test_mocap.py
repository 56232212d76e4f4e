"""The published mocap pose's rigid-body frame and the measurement tap (pure)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from morphomove.control.measurements import PoseMeasurement
from morphomove.ros2.mocap import MarkerFrame, MeasurementTap, measured_poses
from morphomove.rotations import quat_to_rotation, rot_z, yaw_of


def _yaw_of_fields(fields: tuple[float, float, float, float], order: str) -> float:
    x, y, z, w = fields if order == "xyzw" else (fields[1], fields[2], fields[3], fields[0])
    return yaw_of(quat_to_rotation([w, x, y, z]))


@pytest.mark.parametrize("order", ["xyzw", "wxyz"])
@pytest.mark.parametrize("offset_deg", [0.0, -45.0, 135.0])
def test_the_rigid_body_yaw_is_the_body_yaw_plus_the_offset(order: str, offset_deg: float) -> None:
    frame = MarkerFrame(offset_deg, order)
    body_yaw = math.radians(20.0)
    fields = frame.fields(rot_z(body_yaw))
    assert math.isclose(sum(v * v for v in fields), 1.0)
    got = _yaw_of_fields(fields, order)
    want = math.remainder(body_yaw + math.radians(offset_deg), 2 * math.pi)
    assert got == pytest.approx(want, abs=1e-9)


def test_an_identity_orientation_in_each_order() -> None:
    assert MarkerFrame().fields(np.eye(3)) == (0.0, 0.0, 0.0, 1.0)
    assert MarkerFrame(axis_order="wxyz").fields(np.eye(3)) == (1.0, 0.0, 0.0, 0.0)


def test_a_bad_frame_is_refused() -> None:
    with pytest.raises(ValueError, match="--marker-axes: must be one of xyzw, wxyz"):
        MarkerFrame(axis_order="zyxw")
    with pytest.raises(ValueError, match="--marker-yaw-deg: must be finite"):
        MarkerFrame(float("nan"))


class _Estimator:
    def __init__(self) -> None:
        self.seen: list[object] = []

    def step(self, t_s: float, measurements: list[object]) -> None:
        self.seen += measurements

    def pose(self) -> str:
        return "estimate"


class _Sensing:
    def __init__(self) -> None:
        self.estimator = _Estimator()


def test_the_tap_keeps_each_pose_measurement_and_passes_everything_on() -> None:
    sensing = _Sensing()
    inner = sensing.estimator
    tap = MeasurementTap(sensing)
    assert sensing.estimator is tap
    m = PoseMeasurement(1.0, np.array([1.0, 2.0, 0.3]), np.eye(3), np.zeros((6, 6)))
    tap.step(1.0, ["imu", m])
    assert inner.seen == ["imu", m]
    assert tap.pose() == "estimate"  # everything else is the estimator's
    poses = measured_poses(tap.take(), MarkerFrame())
    assert len(poses) == 1 and poses[0].t_s == 1.0 and poses[0].measured
    assert np.allclose(poses[0].position_m, [1.0, 2.0, 0.3])
    assert tap.take() == [] and tap.delivered == 1
