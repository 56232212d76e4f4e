"""The zig-zag sub-step model of the canter gait (paper Section V-A, eqs. (X) and (Y)).

A *sub-step* is performed by one diagonal pair of limbs and moves the body by its signed length
``a`` along that pair's diagonal. Pair 0 (front-left + rear-right) pushes along the unit vector
``d0 = (cos theta, sin theta)``, pair 1 (front-right + rear-left) along
``d1 = (cos theta, -sin theta)`` (body frame, theta = 45 deg for the X layout); the pairs
alternate. Rotated into the world by the body yaw ``psi``::

    p(k+1) = p(k) + a(k) * R(psi) d_{pair(k)}

* Two equal sub-steps ``a, a`` give eq. (X): ``(2 a cos theta, 0)``.
* ``a, -a`` give eq. (Y) for the X layout: ``(0, 2 a sin theta)`` (the paper writes
  ``2 a cos theta_0``, equal at theta = 45 deg).
* Unequal sub-steps give any direction in the xy-plane without turning.

The model is written **once**, in :func:`substep_displacement`, over an injected ``cos``/``sin``
pair; :func:`rollout` is its NumPy form and :func:`casadi_rollout_function` its CasADi form, and
``tests/control/test_stepping.py`` checks that the two agree.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray

PAIR_SIGNS = (1.0, -1.0)
"""Sign of theta in the direction of pair 0 and pair 1."""


def substep_displacement(
    a: Any,
    pair_sign: Any,
    theta: Any,
    yaw: Any,
    cos: Callable[[Any], Any],
    sin: Callable[[Any], Any],
) -> tuple[Any, Any]:
    """World-frame displacement ``(dx, dy)`` of one sub-step — the single model definition.

    Parameters
    ----------
    a : signed sub-step length [m]
    pair_sign : +1 for pair 0 (direction yaw + theta), -1 for pair 1 (yaw - theta)
    theta : diagonal angle [rad] (paper's theta_0 in eqs. (X)/(Y); 45 deg)
    yaw : body yaw in the world [rad]
    cos, sin : the math of the backend (``numpy.cos`` or ``casadi.cos``)
    """
    angle = yaw + pair_sign * theta
    return a * cos(angle), a * sin(angle)


def pair_signs(n: int, first_pair: int = 0) -> NDArray[np.float64]:
    """``(n,)`` signs (+1 / -1) of the pairs that perform sub-steps ``0..n-1``."""
    idx = (np.arange(n) + first_pair) % 2
    return np.where(idx == 0, PAIR_SIGNS[0], PAIR_SIGNS[1])


def rollout(
    xy0: ArrayLike,
    a: ArrayLike,
    theta: float,
    yaw: float = 0.0,
    first_pair: int = 0,
) -> NDArray[np.float64]:
    """NumPy form: positions after each sub-step (paper eqs. (X)/(Y), one sub-step at a time).

    Parameters
    ----------
    xy0 : (2,) start position [m]
    a : (N,) signed sub-step lengths [m]
    theta, yaw : see :func:`substep_displacement`
    first_pair : which pair performs sub-step 0

    Returns
    -------
    (N + 1, 2) float array [m]: ``xy0`` then the position after every sub-step.
    """
    steps = np.asarray(a, dtype=float).reshape(-1)
    signs = pair_signs(len(steps), first_pair)
    dx, dy = substep_displacement(steps, signs, theta, yaw, np.cos, np.sin)
    out = np.empty((len(steps) + 1, 2))
    out[0] = np.asarray(xy0, dtype=float).reshape(2)
    out[1:, 0] = out[0, 0] + np.cumsum(dx)
    out[1:, 1] = out[0, 1] + np.cumsum(dy)
    return out


def casadi_rollout_function(n: int, first_pair: int = 0) -> Any:
    """CasADi form: ``f(xy0 (2), a (n), theta, yaw) -> xy (2, n)``, positions after each sub-step.

    The MPC's model ``x_u(k+1) = f(x_u(k), u(k))`` (paper eqs. (X)/(Y)), built from
    :func:`substep_displacement` with ``casadi.cos``/``casadi.sin``; the pair order is fixed at
    build time (``first_pair``), as the MPC alternates pairs stage by stage.
    """
    xy0 = ca.SX.sym("xy0", 2)
    a = ca.SX.sym("a", n)
    theta = ca.SX.sym("theta")
    yaw = ca.SX.sym("yaw")
    signs = pair_signs(n, first_pair)
    cols = []
    p = xy0
    for k in range(n):
        dx, dy = substep_displacement(a[k], float(signs[k]), theta, yaw, ca.cos, ca.sin)
        p = p + ca.vertcat(dx, dy)
        cols.append(p)
    return ca.Function(
        "substep_rollout",
        [xy0, a, theta, yaw],
        [ca.horzcat(*cols)],
        ["xy0", "a", "theta", "yaw"],
        ["xy"],
    )
