"""Joint arrays between the package's order and the real robot's messages (pure, no ROS).

The package's per-limb arrays are ``(4, 3)`` in :data:`~morphomove.robot.LIMB_NAMES` order
(front left, rear left, rear right, front right), joints (shoulder yaw, femur, tibia). The
gait executor's ``/theta_angles`` is 8 sequences of N samples, hip then knee pitch (femur,
tibia) for FR, BR, BL, FL (facts file), :data:`THETA_LIMBS` in the package's indices.

The stm layer's 12-angle arrays (``/angles_control``, ``/angles_control_mg``) are
joint-type-major: indices 0-3 hip (shoulder) yaw, 4-7 femur, 8-11 tibia; within each group the
legs are in the gait executor's order front right, rear right, rear left, front left (its
``Control`` builds the legs as ``MakeLeg(0..3)`` for right-forward, right-hind, left-hind,
left-forward, joint ``j`` of leg ``l`` at index ``l + 4 j``), the same order as the
``/theta_angles`` blocks: :func:`angles12_from_limbs` and :func:`limbs_from_angles12`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "JOINT_NAMES12",
    "THETA_LIMBS",
    "angles12_from_limbs",
    "limbs_from_angles12",
    "pack_theta",
    "unpack_theta",
]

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


JOINT_NAMES12: tuple[str, ...] = tuple(
    f"{leg}_{joint}"
    for joint in ("hip_yaw", "femur", "tibia")
    for leg in ("front_right", "rear_right", "rear_left", "front_left")
)
"""What each index of a 12-angle stm array drives (for messages and docs)."""


def angles12_from_limbs(q: NDArray[np.generic]) -> NDArray[np.generic]:
    """(12,) the joint-type-major stm array of per-limb angles ``q`` (4, 3) in the package's
    order (module docstring); same dtype."""
    a = np.asarray(q)
    if a.shape != (4, 3):
        raise ValueError(f"per-limb angles must be (4, 3), got shape {a.shape}")
    return a[list(THETA_LIMBS), :].T.reshape(12)


def limbs_from_angles12(a: NDArray[np.generic] | list[int]) -> NDArray[np.generic]:
    """(4, 3) the per-limb angles in the package's order of a joint-type-major stm array
    ``a`` (12,); same dtype.

    Raises
    ------
    ValueError
        ``a`` does not hold 12 values.
    """
    v = np.asarray(a).reshape(-1)
    if v.size != 12:
        raise ValueError(f"a 12-angle array needs 12 values, got {v.size}")
    out = np.empty((4, 3), dtype=v.dtype)
    out[list(THETA_LIMBS), :] = v.reshape(3, 4).T
    return out
