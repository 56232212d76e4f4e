"""The robot's frames in the recording: ``world -> base`` from the pose log, every link in its
parent from the twin's samples, the foot frames, and the ``plan`` frame's height above
``world``."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from morphomove.control.commands import BodyPose
from morphomove.mission.results import MissionResult
from morphomove.record.rotations import quat_from_rpy, ros_quat
from morphomove.record.sampler import TwinSampler
from morphomove.record.urdf import foot_frames


def standing_offset_m(
    result: MissionResult, sampler: TwinSampler | None, default_m: float
) -> float:
    """Height of the ``plan`` frame above ``world`` [m]: the base's height minus the pose's
    ``z`` at the samples the sampler and the pose log share (the twin's settled standing
    height), else ``default_m``."""
    if sampler is None or sampler.n == 0 or not result.poses:
        return default_m
    t = np.array([p.t_s for p in result.poses])
    z = np.array([p.z_m for p in result.poses])
    at = np.searchsorted(sampler.t_s, t)
    at = np.clip(at, 0, sampler.n - 1)
    same = np.abs(sampler.t_s[at] - t) < 1e-9
    if not same.any():
        return default_m
    return float(np.median(sampler.link_frames[at[same], 0, 2] - z[same]))  # the root: in world


def base_tf_values(poses: Sequence[BodyPose], offset_m: float) -> NDArray[np.float64]:
    """(N, 7) world -> base of the pose log (z raised by the standing height ``offset_m``)."""
    q = ros_quat(
        quat_from_rpy(
            [p.roll_rad for p in poses], [p.pitch_rad for p in poses], [p.yaw_rad for p in poses]
        )
    )
    xyz = np.array([[p.x_m, p.y_m, p.z_m + offset_m] for p in poses]).reshape(-1, 3)
    return np.concatenate([xyz, q.reshape(-1, 4)], axis=1)


def link_tf_values(sampler: TwinSampler) -> NDArray[np.float64]:
    """(N, bodies, 7) every sampled link in its parent (the root in the world), ROS order."""
    frames = sampler.link_frames
    return np.concatenate([frames[..., :3], ros_quat(frames[..., 3:])], axis=-1)


def foot_offsets(model: Any) -> list[tuple[str, str, NDArray[np.float64]]]:
    """``(tibia body, foot frame, (3,) offset [m])`` of the URDF's foot frames."""
    out = []
    for geom, frame in foot_frames(model).items():
        g = model.geom(geom)
        out.append((model.body(int(g.bodyid[0])).name, frame, np.array(g.pos, dtype=float)))
    return out
