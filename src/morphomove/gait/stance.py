"""Where the canter gait's feet stand: each limb's sign along its pair's diagonal, the band a
stance must stay in, and the standing pose (paper Section V-A; the schedule builder of
:mod:`morphomove.gait.schedule` uses all three).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from morphomove.errors import ParameterError
from morphomove.gait.kinematics import leg_ik
from morphomove.gait.params import DEFAULT_GAIT, GaitParams
from morphomove.gait.stepping import PAIR_SIGNS
from morphomove.gait.trajectory import stance_center_m
from morphomove.robot import DEFAULT_PARAMS, DIAGONAL_PAIRS, LIMB_NAMES, MorphoGearParams

FloatArray = NDArray[np.float64]


def limb_pair_signs(params: MorphoGearParams) -> FloatArray:
    """(4,) ``sigma`` per limb: +1 if its outward axis is its pair's direction, -1 if opposite.

    The canter gait needs every limb on its pair's diagonal (X layout, ``theta0 = 0``); any
    other layout raises :class:`ParameterError`.
    """
    theta = params.diagonal_angle_rad
    sig = np.zeros(4)
    for p, limbs in enumerate(DIAGONAL_PAIRS):
        d = np.array([math.cos(theta), PAIR_SIGNS[p] * math.sin(theta)])
        for i in limbs:
            az = params.limb_azimuth_rad[i]
            s = float(np.dot(d, [math.cos(az), math.sin(az)]))
            if abs(abs(s) - 1.0) > 1e-9:
                raise ParameterError(
                    f"limb {LIMB_NAMES[i]} (azimuth {math.degrees(az):.1f} deg) is not on the "
                    f"diagonal of pair {p} (direction {math.degrees(PAIR_SIGNS[p] * theta):.1f} "
                    "deg); the canter gait needs limbs at theta, 180-theta, 180+theta, 360-theta",
                    "limb_azimuth_rad",
                )
            sig[i] = math.copysign(1.0, s)
    return sig


def stance_fits(
    offsets_m: ArrayLike,
    step_m: float,
    pair: int,
    sigma: ArrayLike,
    max_step_m: float,
) -> bool:
    """True when pair ``pair`` can push a stance of ``step_m`` from where its feet stand.

    The feet of the pair (``offsets_m``: (4,) leg-plane ``x`` minus ``x_c`` [m]) move by
    ``-sigma_i step_m`` during the stance; it fits when both ends stay within
    ``|offset| <= max_step_m / 2``, the band every loop of :mod:`morphomove.gait.trajectory`
    lies in (its placement makes every stance point and every swing between two of them
    reachable and inside the joint limits). ``sigma``: (4,) from :func:`limb_pair_signs`.
    """
    off = np.asarray(offsets_m, dtype=float).reshape(4)
    sig = np.asarray(sigma, dtype=float).reshape(4)
    half = 0.5 * max_step_m + 1e-9
    for i in DIAGONAL_PAIRS[pair]:
        if abs(off[i]) > half or abs(off[i] - sig[i] * step_m) > half:
            return False
    return True


def standing_pose_rad(
    params: MorphoGearParams = DEFAULT_PARAMS, gait: GaitParams = DEFAULT_GAIT
) -> FloatArray:
    """(4, 3) joint angles ``(theta0, theta1, theta2)`` with every foot at ``(x_c, -H)``.

    For Table I this is ``theta1 = -51.4 deg, theta2 = -61.6 deg``. (The authors' own standing
    pose, -30 / -60 deg, puts the feet at ``z = -0.283 m`` with Table I's lengths, not at
    ``-H``; starting the walk from it would need a vertical transition first.)
    """
    xc = stance_center_m(params, gait)
    ik = leg_ik(np.array([[xc, -params.body_height_m]]), params).require_valid(
        params, "standing pose"
    )
    pose = np.zeros((4, 3))
    pose[:, 1] = ik.theta1_rad[0]
    pose[:, 2] = ik.theta2_rad[0]
    return pose
