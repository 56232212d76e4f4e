"""The canter foot loop in the leg plane (paper Section V-A, Fig. "leg_traj").

Leg plane as in :mod:`morphomove.gait.kinematics`: ``x`` outward from the hip, ``z`` up, hip
at the origin, ground at ``z = -H``.

The loop for a sub-step of length ``|a|``
-----------------------------------------
* **Stance**: the straight segment ``z = -H`` from ``x_c - |a|/2`` to ``x_c + |a|/2``, where
  ``x_c`` is the neutral foot position (:func:`stance_range`, :class:`GaitParams`).
* **Swing**: a section of an Archimedes spiral with its pole ``P`` at the far (outer) stance
  end. With ``Q`` the other end, ``d = Q - P`` and the progress ``psi in [0, pi]``::

      x = P - d (psi / pi) cos(psi)
      z = -H + c psi sin(psi) / max(psi sin psi)

  i.e. in polar form around ``P`` the radius ``r = |d| psi / pi`` grows linearly from 0 to
  ``|a|`` while the polar angle ``phi = pi - psi`` (measured from the direction towards ``Q``)
  sweeps from ``pi`` to 0, with the height factor ``h = c pi / (1.8197 |d|)`` that makes the
  apex exactly the clearance ``c = swing_clearance_m``. At ``P`` the curve is tangent to the
  ground and it overshoots outwards by up to ``0.1786 |d|`` at low height; it meets ``Q``
  steeply; ``z >= -H`` everywhere. The leading limb (stance inwards) touches down at ``P``
  moving inwards, along its coming stance; the trailing limb lifts off at ``P`` moving
  outwards, along its past stance; both leave or land on ``Q`` steeply. This form also covers
  a swing of length ``d = 0`` (lift and land in place), which the schedules need when
  consecutive sub-steps of a pair cancel.
* **Direction.** Front and rear limbs run the same loop in opposite directions: in a sub-step of
  length ``a > 0`` along a pair's diagonal the body moves by ``a`` along the *leading* limb's
  outward axis, so the leading foot (fixed on the ground) *retracts*, ``x: x_c + a/2 -> x_c -
  a/2``, and the trailing foot, whose outward axis points the other way, *extends*, ``x: x_c -
  a/2 -> x_c + a/2``. Their swings undo this. ``a < 0`` swaps the roles.

Placement: the feasible range of ``x_c``
----------------------------------------
:func:`stance_range` finds numerically every ``x_c`` for which the stance segment of the longest
sub-step ``a_max`` and **every** swing between two points of it (which contains all loops with
``|a| <= a_max`` and the unequal swings of :mod:`morphomove.gait.schedule`) is reachable and
inside the joint limits; :class:`GaitParams` takes the middle by default. For Table I and a
0.04 m clearance the range is ``x_c in [-0.0430, 0.0745] m``, and both ends can be read off:

* inner end ``-0.1345 + a_max/2``: the inner stance end of ``a_max`` reaches the foot position
  where the femur points straight down (``theta1 = -90 deg`` at ``x = -0.1345 m, z = -H``);
* outer end: the swing's low outward overshoot beyond the outer stance end (at most
  ``0.1786 |d|`` further out, 1.4 cm above the ground there) reaches the stretched limb
  (``x^2 + z^2 = (l_F + l_T)^2``).

So ``x_c ~ 0.016 m``: the neutral foot stands almost under the hip, which is what leaves room
for a_max = 0.183 m of stance within a limb that reaches only 0.183 m beyond the hip at
``z = -H``. The standing pose there is ``theta1 = -51.4 deg, theta2 = -61.6 deg``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

from morphomove.errors import ParameterError
from morphomove.gait.kinematics import leg_ik
from morphomove.gait.params import DEFAULT_GAIT, GaitParams
from morphomove.robot import MorphoGearParams

FloatArray = NDArray[np.float64]

SPIRAL_PEAK_PSI = 2.028757838110434
"""``psi`` where ``psi sin psi`` peaks on ``[0, pi]`` (root of ``tan psi = -psi``)."""
SPIRAL_PEAK = SPIRAL_PEAK_PSI * math.sin(SPIRAL_PEAK_PSI)
"""``max psi sin psi = 1.8197...``: divides the height so that the apex is the clearance."""

STEP_TOL_M = 1e-12


def check_step_length(
    step_length_m: float,
    params: MorphoGearParams,
    key: str = "step_length_m",
    max_step_m: float | None = None,
) -> float:
    """Return ``step_length_m`` as float, or raise :class:`ParameterError` giving a_max.

    ``max_step_m`` (default a_max) is the gait's own limit when the joint limits do not allow
    a_max (:attr:`StanceRange.max_step_m`; never the case for Table I).
    """
    a = float(step_length_m)
    limit = params.a_max_m if max_step_m is None else min(max_step_m, params.a_max_m)
    if not math.isfinite(a) or abs(a) > limit + STEP_TOL_M:
        if limit < params.a_max_m - STEP_TOL_M:
            bound = (
                f"|a| <= {limit:.4f} m (a_max = {params.a_max_m:.4f} m by eq. amax, but the "
                "joint limits allow only this much stance for this limb geometry)"
            )
        else:
            bound = f"|a| <= a_max = {params.a_max_m:.4f} m (paper eq. amax)"
        raise ParameterError(f"sub-step length must satisfy {bound}, got {step_length_m!r}", key)
    return a


def time_profile(tau: ArrayLike, kind: str = "min_jerk") -> FloatArray:
    """Progress ``s(tau)`` in [0, 1] over a sub-step's normalised time ``tau`` in [0, 1].

    ``"min_jerk"``: ``10 tau^3 - 15 tau^4 + 6 tau^5`` (zero velocity and acceleration at both
    ends); ``"linear"``: ``tau``. Input ``(...)``, output ``(...)``.
    """
    t = np.clip(np.asarray(tau, dtype=float), 0.0, 1.0)
    if kind == "linear":
        return t
    return t * t * t * (10.0 + t * (-15.0 + 6.0 * t))


def stance_points(
    x_from_m: float, x_to_m: float, u: ArrayLike, params: MorphoGearParams
) -> FloatArray:
    """(N, 2) stance samples: straight on ``z = -H`` from ``x_from`` to ``x_to``, progress ``u``."""
    uu = np.asarray(u, dtype=float)
    x = x_from_m + (x_to_m - x_from_m) * uu
    return np.stack([x, np.full_like(x, -params.body_height_m)], axis=-1)


def swing_points(
    x_from_m: float,
    x_to_m: float,
    u: ArrayLike,
    params: MorphoGearParams,
    clearance_m: float,
) -> FloatArray:
    """(N, 2) swing samples from ``x_from`` to ``x_to`` (both on the ground), progress ``u``.

    The Archimedes-spiral section of the module docstring, pole at the outer of the two ends;
    ``u = 0`` is lift-off at ``x_from``, ``u = 1`` touch-down at ``x_to``.
    """
    uu = np.asarray(u, dtype=float)
    if x_from_m >= x_to_m:  # lift-off at the pole
        pole, other, psi = x_from_m, x_to_m, np.pi * uu
    else:  # touch-down at the pole: run the spiral backwards
        pole, other, psi = x_to_m, x_from_m, np.pi * (1.0 - uu)
    d = other - pole
    x = pole - d * (psi / np.pi) * np.cos(psi)
    z = -params.body_height_m + clearance_m * psi * np.sin(psi) / SPIRAL_PEAK
    return np.stack([x, z], axis=-1)


def height_factor(swing_length_m: float, clearance_m: float) -> float:
    """The spiral's height factor ``h = c pi / (max(psi sin psi) |d|)`` (inf for ``d = 0``)."""
    d = abs(swing_length_m)
    return math.inf if d == 0 else clearance_m * math.pi / (SPIRAL_PEAK * d)


# --------------------------------------------------------------------------- placement
@dataclass(frozen=True)
class StanceRange:
    """The neutral foot positions ``x_c`` for which every loop up to ``max_step_m`` is feasible.

    Attributes
    ----------
    lo_m, hi_m : ends of the feasible interval of ``x_c`` [m] (leg plane)
    max_step_m : the longest sub-step the placement supports [m]: a_max for Table I; for a
        geometry whose joint limits cannot fit a stance of a_max, the longest that fits
        (rounded down to 0.1 mm)
    center_m : the middle of the interval, the default neutral position [m]
    """

    lo_m: float
    hi_m: float
    max_step_m: float

    @property
    def center_m(self) -> float:
        """Middle of the feasible interval [m]."""
        return 0.5 * (self.lo_m + self.hi_m)


def _probe_points(
    xc: FloatArray, params: MorphoGearParams, clearance_m: float, step_m: float
) -> FloatArray:
    """(len(xc), M, 2) every sample that must be feasible when the stance centre is ``xc``."""
    half = 0.5 * step_m
    n_end, n_s = 9, 48
    offs = np.linspace(-half, half, n_end)
    psi = np.linspace(0.0, np.pi, n_s)
    # swings between every pair of grid ends, with the pole at the outer end
    o1, o2 = np.meshgrid(offs, offs, indexing="ij")
    pole = np.maximum(o1, o2).reshape(-1)
    other = np.minimum(o1, o2).reshape(-1)
    d = (other - pole)[:, None]
    sx = pole[:, None] - d * (psi / np.pi) * np.cos(psi)  # (E, n_s), relative to xc
    sz = np.broadcast_to(
        -params.body_height_m + clearance_m * psi * np.sin(psi) / SPIRAL_PEAK, sx.shape
    )
    ground = np.linspace(-half, half, 33)
    rel_x = np.concatenate([ground, sx.reshape(-1)])
    rel_z = np.concatenate([np.full(ground.size, -params.body_height_m), sz.reshape(-1)])
    x = xc[:, None] + rel_x[None, :]
    return np.stack([x, np.broadcast_to(rel_z, x.shape)], axis=-1)


def placement_feasible(
    xc_m: ArrayLike, params: MorphoGearParams, clearance_m: float, step_m: float | None = None
) -> NDArray[np.bool_]:
    """(N,) bool: for each candidate neutral position ``x_c`` [m], is every probe sample valid?

    The probes: the stance segment of ``step_m`` (default a_max) centred on ``x_c`` and the
    swings between every pair of 9 points of it (48 samples each), as :func:`stance_range`
    uses them.
    """
    xc = np.asarray(xc_m, dtype=float).reshape(-1)
    step = params.a_max_m if step_m is None else step_m
    return np.all(leg_ik(_probe_points(xc, params, clearance_m, step), params).valid, axis=-1)


def _longest_run(
    params: MorphoGearParams, clearance_m: float, step_m: float, n: int = 145
) -> tuple[FloatArray, NDArray[np.intp]] | None:
    """The scan grid and the indices of its longest feasible run, or ``None``."""
    reach = params.femur_m + params.tibia_m
    grid = np.linspace(-reach, reach, n)
    ok = placement_feasible(grid, params, clearance_m, step_m)
    if not ok.any():
        return None
    idx = np.flatnonzero(ok)
    runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
    return grid, max(runs, key=len)


@lru_cache(maxsize=32)
def _stance_range_cached(params: MorphoGearParams, clearance_m: float) -> StanceRange:
    step = params.a_max_m
    found = _longest_run(params, clearance_m, step)
    if found is None:
        # a_max does not fit within the joint limits: the longest step that does, by bisection
        # on the 5 mm scan (conservative: the feasible window must hold a grid point)
        lo_s, hi_s = 0.0, step
        for _ in range(14):
            mid = 0.5 * (lo_s + hi_s)
            if _longest_run(params, clearance_m, mid) is not None:
                lo_s = mid
            else:
                hi_s = mid
        step = math.floor(lo_s * 1e4) / 1e4
        found = _longest_run(params, clearance_m, step) if step > 0 else None
        if found is None:
            raise ParameterError(
                f"no neutral foot position lets the foot walk at z = -H and lift by "
                f"{clearance_m} m within the joint limits; lower gait.swing_clearance_m or "
                "change the limb geometry",
                "swing_clearance_m",
            )
    grid, run = found
    dx = grid[1] - grid[0]

    def edge(inside: float, outside: float) -> float:
        for _ in range(40):
            mid = 0.5 * (inside + outside)
            if placement_feasible(np.array([mid]), params, clearance_m, step)[0]:
                inside = mid
            else:
                outside = mid
        return inside

    lo = edge(float(grid[run[0]]), float(grid[run[0]] - dx))
    hi = edge(float(grid[run[-1]]), float(grid[run[-1]] + dx))
    return StanceRange(lo, hi, step)


def stance_range(params: MorphoGearParams, gait: GaitParams = DEFAULT_GAIT) -> StanceRange:
    """Feasible interval of the neutral stance position ``x_c`` (numerical, cached).

    For each candidate ``x_c`` the check runs the leg IK on the full stance segment of
    ``a_max`` and on swings between every pair of 9 points of it (48 samples each), which covers
    the closed loops of every ``|a| <= a_max`` and the unequal swings of a schedule; the
    longest feasible run of a 5 mm scan is refined by bisection to ~1e-12 m. If no ``x_c``
    supports a_max (not the case for Table I, but e.g. for l_F = 0.155, l_T = 0.275 m, whose
    a_max = 0.298 m needs more knee travel than -90..0 deg), the longest sub-step that has a
    placement is found by bisection and reported as :attr:`StanceRange.max_step_m`; the loops
    and schedules then refuse longer sub-steps. Raises :class:`ParameterError` when not even a
    standing foot can lift by the clearance.
    """
    return _stance_range_cached(params, float(gait.swing_clearance_m))


def gait_max_step_m(params: MorphoGearParams, gait: GaitParams = DEFAULT_GAIT) -> float:
    """The longest sub-step the gait accepts [m]: a_max (paper eq. (amax)), unless the joint
    limits forbid it.

    With an explicit ``gait.stance_center_m`` this is a_max (the caller chose the placement;
    the strict IK of a schedule reports any target it makes infeasible).
    """
    if gait.stance_center_m is not None:
        return params.a_max_m
    return stance_range(params, gait).max_step_m


def stance_center_m(params: MorphoGearParams, gait: GaitParams = DEFAULT_GAIT) -> float:
    """The neutral foot position ``x_c`` [m]: ``gait.stance_center_m`` or the feasible middle."""
    if gait.stance_center_m is not None:
        return float(gait.stance_center_m)
    return stance_range(params, gait).center_m


# --------------------------------------------------------------------------- the loop
@dataclass(frozen=True)
class FootLoop:
    """One closed canter foot loop, sampled uniformly in phase.

    Attributes
    ----------
    step_length_m : signed sub-step length ``a`` [m]
    stance_dx_m : signed stance displacement of this foot along ``x`` [m] (``-a`` for the
        leading limb of the pair, ``+a`` for the trailing one)
    phase : (N,) phases in [0, 1); 0 is touch-down, ``stance_fraction`` is lift-off
    foot_m : (N, 2) leg-plane ``(x, z)`` [m]
    in_stance : (N,) bool
    stance_center_m : ``x_c`` [m]
    clearance_m : swing apex above the ground [m]
    height_factor : the spiral's height factor ``h`` (see :func:`height_factor`)
    """

    step_length_m: float
    stance_dx_m: float
    phase: FloatArray
    foot_m: FloatArray
    in_stance: NDArray[np.bool_]
    stance_center_m: float
    clearance_m: float
    height_factor: float


def foot_at_phase(
    phase: ArrayLike,
    stance_dx_m: float,
    params: MorphoGearParams,
    gait: GaitParams = DEFAULT_GAIT,
    stance_fraction: float = 0.5,
) -> FloatArray:
    """Leg-plane foot position at the given phases of the loop, vectorised.

    Parameters
    ----------
    phase : (N,) float array, taken modulo 1; ``[0, stance_fraction)`` is stance
    stance_dx_m : signed stance displacement (``-a`` leading limb, ``+a`` trailing limb) [m]
    stance_fraction : share of the cycle in stance, in (0, 1)

    Returns
    -------
    (N, 2) float array [m].
    """
    if not 0.0 < stance_fraction < 1.0:
        raise ParameterError(f"must be in (0, 1), got {stance_fraction!r}", "stance_fraction")
    check_step_length(stance_dx_m, params, max_step_m=gait_max_step_m(params, gait))
    xc = stance_center_m(params, gait)
    x0, x1 = xc - 0.5 * stance_dx_m, xc + 0.5 * stance_dx_m
    ph = np.mod(np.asarray(phase, dtype=float).reshape(-1), 1.0)
    st = ph < stance_fraction
    out = np.empty((ph.size, 2))
    out[st] = stance_points(x0, x1, ph[st] / stance_fraction, params)
    sw = ~st
    u = (ph[sw] - stance_fraction) / (1.0 - stance_fraction)
    out[sw] = swing_points(x1, x0, u, params, gait.swing_clearance_m)
    return out


def foot_loop(
    step_length_m: float,
    params: MorphoGearParams,
    gait: GaitParams = DEFAULT_GAIT,
    samples_per_half: int = 100,
    stance_fraction: float = 0.5,
    leading: bool = True,
) -> FootLoop:
    """The closed loop of one foot for a sub-step of signed length ``a``.

    Parameters
    ----------
    step_length_m : ``a`` with ``|a| <= a_max``, else :class:`ParameterError` (giving a_max)
    samples_per_half : samples per half cycle; the loop has ``2 * samples_per_half`` samples
    stance_fraction : share of the cycle in stance (0.5 in the canter schedules)
    leading : the leading limb of its pair (its foot retracts during stance when ``a > 0``);
        ``False``: the trailing limb, which runs the same loop the other way round
    """
    a = check_step_length(step_length_m, params, max_step_m=gait_max_step_m(params, gait))
    if samples_per_half < 2:
        raise ParameterError(f"must be >= 2, got {samples_per_half}", "samples_per_half")
    dx = -a if leading else a
    phase = np.arange(2 * samples_per_half) / (2 * samples_per_half)
    foot = foot_at_phase(phase, dx, params, gait, stance_fraction)
    return FootLoop(
        step_length_m=a,
        stance_dx_m=dx,
        phase=phase,
        foot_m=foot,
        in_stance=phase < stance_fraction,
        stance_center_m=stance_center_m(params, gait),
        clearance_m=gait.swing_clearance_m,
        height_factor=height_factor(a, gait.swing_clearance_m),
    )
