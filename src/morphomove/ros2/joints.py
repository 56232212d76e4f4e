"""Joint arrays between the package's order and the real robot's messages (pure, no ROS).

The package's per-limb arrays are ``(4, 3)`` in :data:`~morphomove.robot.LIMB_NAMES` order
(front left, rear left, rear right, front right), joints (shoulder yaw, femur, tibia). The
gait executor's ``/theta_angles`` is 8 sequences of N samples, hip then knee pitch (femur,
tibia) for FR, BR, BL, FL (facts file), :data:`THETA_LIMBS` in the package's indices.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["THETA_LIMBS", "pack_theta", "unpack_theta"]

THETA_LIMBS: tuple[int, int, int, int] = (3, 2, 1, 0)
"""The package's limb index of each ``/theta_angles`` block pair: FR, BR, BL, FL."""


def pack_theta(samples_deg: NDArray[np.integer]) -> NDArray[np.int8]:
    """(8 N,) the ``/theta_angles`` data of ``samples_deg`` (N, 4, 3) whole-degree samples
    in the package's order: blocks ``t1_FR, t2_FR, t1_BR, t2_BR, t1_BL, t2_BL, t1_FL, t2_FL``
    of N samples each (femur then tibia; the shoulder yaw is not sent)."""
    s = np.asarray(samples_deg)
    if s.ndim != 3 or s.shape[1:] != (4, 3):
        raise ValueError(f"samples must be (N, 4, 3), got shape {s.shape}")
    blocks = [s[:, limb, joint] for limb in THETA_LIMBS for joint in (1, 2)]
    return np.concatenate(blocks).astype(np.int8)


def unpack_theta(data: NDArray[np.integer] | list[int]) -> NDArray[np.int8]:
    """(N, 4, 3) whole-degree samples of ``/theta_angles`` ``data`` (8 N values, the layout
    field ignored as the authors' executor ignores it), shoulder yaw 0.

    Raises
    ------
    ValueError
        ``data`` is empty or its length is not a multiple of 8.
    """
    d = np.asarray(data, dtype=np.int64).reshape(-1)
    if d.size == 0 or d.size % 8:
        raise ValueError(f"/theta_angles needs 8 x N values, got {d.size}")
    n = d.size // 8
    out = np.zeros((n, 4, 3), dtype=np.int8)
    blocks = d.reshape(8, n)
    for b, limb in enumerate(THETA_LIMBS):
        out[:, limb, 1] = blocks[2 * b]
        out[:, limb, 2] = blocks[2 * b + 1]
    return out
