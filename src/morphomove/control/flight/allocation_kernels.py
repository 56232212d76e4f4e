"""The numba kernel of :func:`~morphomove.control.flight.allocation.allocate`.

:func:`allocate_into` is the allocation's arithmetic once, in scalar loops over the mixer
``B`` (4, n) and its pseudo-inverse (n, 4), writing into caller-owned arrays: the thrusts of the
pseudo-inverse when they lie in ``[0, thrust_max]``, else the collective thrust clipped to
``[0, n thrust_max]``, the roll/pitch torque scaled by the largest factor that keeps every rotor
in range, then the yaw torque likewise, and a final clip. It runs at every control tick of a
flight (:mod:`~morphomove.control.flight.cascaded_kernels` calls it from its own kernel), where
building the NumPy temporaries of the same steps cost more than the products themselves.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

__all__ = ["allocate_into", "max_scale"]

STEP_EPS = 1e-12
"""A rotor's share of a torque below this in magnitude does not limit its scale."""


@njit(cache=True)
def max_scale(base: NDArray[np.float64], delta: NDArray[np.float64], hi: float) -> float:
    """Largest ``s`` in [0, 1] with ``0 <= base + s delta <= hi`` (``base`` assumed inside)."""
    s = 1.0
    for i in range(base.shape[0]):
        d = delta[i]
        if d > STEP_EPS:
            v = (hi - base[i]) / d
            if v < s:
                s = v
        elif d < -STEP_EPS:
            v = -base[i] / d
            if v < s:
                s = v
    return max(0.0, s)


@njit(cache=True)
def _partial(
    pinv: NDArray[np.float64], w: NDArray[np.float64], lo: int, hi: int
) -> NDArray[np.float64]:
    """``pinv[:, lo:hi] @ w[lo:hi]``: the rotor thrusts of part of the wrench."""
    n = pinv.shape[0]
    out = np.zeros(n)
    for i in range(n):
        acc = 0.0
        for j in range(lo, hi):
            acc += pinv[i, j] * w[j]
        out[i] = acc
    return out


@njit(cache=True)
def allocate_into(
    w: NDArray[np.float64],
    mixer: NDArray[np.float64],
    pinv: NDArray[np.float64],
    thrust_max_n: float,
    thrusts: NDArray[np.float64],
    achieved: NDArray[np.float64],
) -> tuple[float, float, bool]:
    """Rotor thrusts for the wrench ``w`` (4,) into ``thrusts`` (n,) and the wrench they
    produce into ``achieved`` (4,); return ``(rp_scale, yaw_scale, saturated)`` (module
    docstring; :func:`~morphomove.control.flight.allocation.allocate` states the rule)."""
    n = mixer.shape[1]
    inside = True
    for i in range(n):
        acc = 0.0
        for j in range(4):
            acc += pinv[i, j] * w[j]
        thrusts[i] = acc
        if not (acc >= 0.0 and acc <= thrust_max_n):
            inside = False
    rp = 1.0
    yaw = 1.0
    if not inside:
        f = min(max(w[0], 0.0), n * thrust_max_n)
        u = np.empty(n)
        for i in range(n):
            u[i] = min(max(pinv[i, 0] * f, 0.0), thrust_max_n)
        u_rp = _partial(pinv, w, 1, 3)
        u_yaw = _partial(pinv, w, 3, 4)
        rp = max_scale(u, u_rp, thrust_max_n)
        for i in range(n):
            u[i] = u[i] + rp * u_rp[i]
        yaw = max_scale(u, u_yaw, thrust_max_n)
        for i in range(n):
            thrusts[i] = min(max(u[i] + yaw * u_yaw[i], 0.0), thrust_max_n)
    saturated = False
    for j in range(4):
        acc = 0.0
        for i in range(n):
            acc += mixer[j, i] * thrusts[i]
        achieved[j] = acc
        if not inside and not math.fabs(acc - w[j]) <= 1e-9 + 1e-9 * math.fabs(w[j]):
            saturated = True
    return rp, yaw, saturated
