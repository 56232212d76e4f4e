"""Joint schedules of the canter gait: sub-step lengths -> time-stamped targets of all 12 joints.

This is the interface the plants (the kinematic plant and the MuJoCo digital twin) consume:
:func:`build_schedule` turns a sequence of signed sub-step lengths into a
:class:`JointSchedule`, whose :meth:`JointSchedule.at` interpolates the targets at any time.

What happens in a sub-step (paper Section V-A, eq. (X))
-------------------------------------------------------
Sub-step ``k`` of length ``a_k`` is performed by pair ``p_k`` (pairs alternate, pair 0 = FL + RR
along ``+theta``, pair 1 = FR + RL along ``-theta``, :data:`~morphomove.robot.DIAGONAL_PAIRS`):

* the **stance pair** ``p_k`` keeps its feet fixed on the ground while the body moves by
  ``a_k`` along that pair's diagonal (exactly :func:`morphomove.gait.stepping.rollout`). In
  the body frame its feet move by ``-a_k`` along the diagonal, which is the leg plane of both
  limbs: the *leading* limb's foot (outward axis along ``+d_p``) retracts, ``x: x_c + a/2 ->
  x_c - a/2``, the *trailing* one extends, ``x: x_c - a/2 -> x_c + a/2`` (the two run the loop of
  :mod:`morphomove.gait.trajectory` in opposite directions);
* the **swing pair** lifts its feet and carries them along its own leg planes, on the spiral arc,
  from where its last stance ended to where its next stance must start (``x_c + sigma a_next/2``,
  ``sigma = +1`` leading, ``-1`` trailing), so each stance is centred on the neutral position
  ``x_c``. The body moves perpendicular to the swing pair's leg planes during that time (the
  two diagonals are at 90 deg), so the swing is purely in the leg plane; for equal sub-steps it
  is the mirror image of the stance and the loop closes.

All four feet touch the ground at the instant the pairs swap roles, and with the default
min-jerk timing every joint velocity and acceleration is zero there: the targets are continuous
(and smooth), which the facts file says the twin needs to stay upright.

Stand -> walk -> stand
----------------------
From the standing pose (every foot at ``(x_c, -H)``, ``theta0 = 0``) a schedule holds for
``stand_s``, then a **lead-in** sub-step in which the first pair swings its feet to the start of
its first stance while the other pair stands (no body motion; the centre of mass stays on the
standing pair's diagonal), then the ``K`` walking sub-steps, then a **lead-out** sub-step in
which the pair that stepped last swings back to ``x_c`` (the other pair has already landed
there), and a final hold.

Walking on across schedules
---------------------------
A schedule can instead start from or end in a walking state (:class:`GaitState`), to chain
schedules as a receding-horizon controller does (the paper's MPC ran once per gait cycle while
the robot walked on). With ``next_step_m`` the last swing lands where a stance of that length
starts (the controller's prediction of the next sub-step) and no lead-out follows; the next
schedule, built with ``start=`` the previous ``end_state``, begins with the first pair's stance
from where its feet actually landed. When the actual sub-step differs from the prediction the
stance is off-centre by half the difference; if it would leave the band
``|x - x_c| <= a_max / 2`` that every loop lies in (:func:`stance_fits`), the schedule first
re-places the pair's feet (a ``lead_in`` sub-step from where they stand). Ending a walk from a
walking state (``start`` given, no sub-steps, ``next_step_m=None``) swings every pair that is not
at ``x_c`` back to it, one pair at a time (``lead_out``), with no body motion.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from morphomove.errors import KinematicsError, ParameterError
from morphomove.gait.kinematics import leg_ik, leg_plane_to_body_m
from morphomove.gait.params import DEFAULT_GAIT, GaitParams
from morphomove.gait.schedule_types import PHASE_LABELS, GaitState, JointSchedule
from morphomove.gait.stance import limb_pair_signs, stance_fits, standing_pose_rad
from morphomove.gait.stepping import PAIR_SIGNS, rollout
from morphomove.gait.trajectory import (
    check_step_length,
    gait_max_step_m,
    stance_center_m,
    swing_points,
    time_profile,
)
from morphomove.robot import DEFAULT_PARAMS, DIAGONAL_PAIRS, LIMB_NAMES, MorphoGearParams

FloatArray = NDArray[np.float64]

__all__ = [
    "GROUND_TOL_M",
    "PHASE_LABELS",
    "GaitState",
    "JointSchedule",
    "build_schedule",
    "limb_pair_signs",
    "stance_fits",
    "standing_pose_rad",
]

GROUND_TOL_M = 1e-9


# --------------------------------------------------------------------------- builder
@dataclass(frozen=True)
class _Slot:
    label: str
    stance_pair: int
    length_m: float  # body motion along the stance pair's diagonal
    substep: int  # index into the walking sub-steps, -1 for lead-in / lead-out
    swing_target_m: float  # next stance length of the swing pair (its target offset / sigma*2)


@dataclass
class _Samples:
    """The per-sample lists :func:`_sample_slots` fills, slot by slot (then concatenated)."""

    offsets: FloatArray  # (4,) feet offsets from x_c after the samples so far [m]
    last_step: list[float]  # last stance length of each pair [m]
    leg_x: list[FloatArray] = field(default_factory=list)  # each (m, 4): leg-plane x [m]
    leg_z: list[FloatArray] = field(default_factory=list)  # each (m, 4): foot height [m]
    phase: list[str] = field(default_factory=list)
    stance_pair: list[int] = field(default_factory=list)
    sub_idx: list[int] = field(default_factory=list)
    body_len: list[FloatArray] = field(default_factory=list)  # progress along the diagonal [m]
    body_slot: list[int] = field(default_factory=list)  # -1 stand before, len(slots) after
    starts_s: list[float] = field(default_factory=list)  # start time of each slot [s]


def _checked_inputs(
    step_lengths_m: Sequence[float] | ArrayLike,
    first_pair: int,
    params: MorphoGearParams,
    gait: GaitParams,
    start: GaitState | None,
    next_step_m: float | None,
) -> tuple[FloatArray, float | None, float]:
    """The sub-steps as an array, the checked ``next_step_m`` and the gait's largest step [m]."""
    steps = np.asarray(step_lengths_m, dtype=float).reshape(-1)
    max_step = gait_max_step_m(params, gait)
    for k, a in enumerate(steps):
        check_step_length(float(a), params, key=f"step_lengths_m[{k}]", max_step_m=max_step)
    if first_pair not in (0, 1):
        raise ParameterError(f"must be 0 or 1, got {first_pair!r}", "first_pair")
    if next_step_m is not None:
        next_step_m = check_step_length(next_step_m, params, key="next_step_m", max_step_m=max_step)
    if start is not None and steps.size and start.next_pair != first_pair:
        raise ParameterError(
            f"the start state expects pair {start.next_pair} next, got first_pair={first_pair}",
            "first_pair",
        )
    return steps, next_step_m, max_step


def _plan_slots(
    steps: FloatArray,
    pairs: NDArray[np.int64],
    first_pair: int,
    offsets0: FloatArray,
    start: GaitState | None,
    next_step_m: float | None,
    sigma: FloatArray,
    max_step_m: float,
) -> list[_Slot]:
    """The slots: lead-in / re-step?, the K walking sub-steps, lead-out?"""
    K = steps.size
    end_standing = next_step_m is None
    # (label, stance pair, body motion along its diagonal, index of the walking sub-step)
    specs: list[tuple[str, int, float, int]] = []
    if K:
        if start is None or not stance_fits(
            offsets0, float(steps[0]), first_pair, sigma, max_step_m
        ):
            specs.append(("lead_in", 1 - first_pair, 0.0, -1))
        specs.extend(("walk", int(pairs[k]), float(steps[k]), k) for k in range(K))
        if end_standing:
            specs.append(("lead_out", 1 - int(pairs[-1]), 0.0, -1))
    elif start is not None and end_standing:
        # stop from a walking state: every pair not at the neutral position swings back to it,
        # the one that pushed last first (the other stands meanwhile; no body motion)
        for p in (1 - start.next_pair, start.next_pair):
            if any(abs(offsets0[i]) > 1e-12 for i in DIAGONAL_PAIRS[p]):
                specs.append(("lead_out", 1 - p, 0.0, -1))
    slots: list[_Slot] = []
    for j, (label, sp, length, sub) in enumerate(specs):
        # the swing pair lands where its next stance starts: that of the next slot (the pairs
        # alternate), or the neutral position / ``next_step_m`` at the end
        last = 0.0 if next_step_m is None else float(next_step_m)
        nxt = specs[j + 1][2] if j + 1 < len(specs) else last
        slots.append(_Slot(label, sp, length, sub, nxt))
    return slots


def _hold(out: _Samples, m: int, label: str, slot_ref: int, xc: float, height_m: float) -> None:
    """Append ``m`` samples of all four feet standing where they are."""
    out.leg_x.append(np.tile(xc + out.offsets, (m, 1)))
    out.leg_z.append(np.full((m, 4), -height_m))
    out.phase.extend([label] * m)
    out.stance_pair.extend([-1] * m)
    out.sub_idx.extend([-1] * m)
    out.body_len.append(np.zeros(m))
    out.body_slot.extend([slot_ref] * m)


def _add_slot(
    out: _Samples,
    j: int,
    slot: _Slot,
    sigma: FloatArray,
    xc: float,
    params: MorphoGearParams,
    gait: GaitParams,
    t0_s: float,
) -> None:
    """Append the samples of slot ``j``: the stance pair pushes, the swing pair swings."""
    n = gait.samples_per_substep
    dt = gait.substep_s / n
    s = time_profile(np.arange(n) / n, gait.time_profile)
    x = np.empty((n, 4))
    z = np.full((n, 4), -params.body_height_m)
    sp, wp = slot.stance_pair, 1 - slot.stance_pair
    offsets = out.offsets
    for i in DIAGONAL_PAIRS[sp]:
        e0 = offsets[i]
        x[:, i] = xc + e0 - sigma[i] * slot.length_m * s
    for i in DIAGONAL_PAIRS[wp]:
        e0 = offsets[i]
        e1 = 0.5 * sigma[i] * slot.swing_target_m
        pts = swing_points(xc + e0, xc + e1, s, params, gait.swing_clearance_m)
        x[:, i] = pts[:, 0]
        z[:, i] = pts[:, 1]
    out.leg_x.append(x)
    out.leg_z.append(z)
    out.phase.extend([slot.label] * n)
    out.stance_pair.extend([sp] * n)
    out.sub_idx.extend([slot.substep] * n)
    out.body_len.append(slot.length_m * s)
    out.body_slot.extend([j] * n)
    out.starts_s.append(t0_s + (sum(len(b) for b in out.body_len) - n) * dt)
    for i in DIAGONAL_PAIRS[sp]:
        offsets[i] -= sigma[i] * slot.length_m
    for i in DIAGONAL_PAIRS[wp]:
        offsets[i] = 0.5 * sigma[i] * slot.swing_target_m
    out.last_step[sp] = slot.length_m


def _sample_slots(
    slots: list[_Slot],
    offsets0: FloatArray,
    start: GaitState | None,
    walking_steps: int,
    end_standing: bool,
    sigma: FloatArray,
    params: MorphoGearParams,
    gait: GaitParams,
    t0_s: float,
) -> _Samples:
    """Every sample: the holds, each slot, and the closing sample at the end."""
    xc = stance_center_m(params, gait)
    H = params.body_height_m
    dt = gait.substep_s / gait.samples_per_substep
    n_stand = max(1, round(gait.stand_s / dt)) if gait.stand_s > 0 else 0
    out = _Samples(
        offsets=offsets0.copy(),
        last_step=list(start.last_step_m) if start is not None else [0.0, 0.0],
    )
    if start is None and walking_steps:
        _hold(out, n_stand, "stand", -1, xc, H)
    elif not slots:
        _hold(out, max(1, 2 * n_stand), "stand", -1, xc, H)
    for j, slot in enumerate(slots):
        _add_slot(out, j, slot, sigma, xc, params, gait, t0_s)
    if end_standing and slots:
        _hold(out, n_stand, "stand", len(slots), xc, H)
    # the closing sample: end of the last slot / hold
    out.leg_x.append((xc + out.offsets)[None, :])
    out.leg_z.append(np.full((1, 4), -H))
    end_label = "stand" if (end_standing or not slots) else slots[-1].label
    out.phase.append(end_label)
    out.stance_pair.append(-1 if end_label == "stand" else slots[-1].stance_pair)
    out.sub_idx.append(-1 if end_label == "stand" else slots[-1].substep)
    out.body_len.append(np.zeros(1))
    out.body_slot.append(len(slots))
    return out


def _body_motion(
    slots: list[_Slot], first_pair: int, samples: _Samples, params: MorphoGearParams
) -> tuple[FloatArray, FloatArray]:
    """The slot corners ``(S + 1, 2)`` (stepping model) and the body ``(T, 2)`` between them."""
    slot_len = np.array([sl.length_m for sl in slots], dtype=float)
    first_slot_pair = slots[0].stance_pair if slots else first_pair
    corners = rollout([0.0, 0.0], slot_len, params.diagonal_angle_rad, 0.0, first_slot_pair)
    bl = np.concatenate(samples.body_len)
    bs = np.asarray(samples.body_slot)
    theta = params.diagonal_angle_rad
    unit = np.array(
        [[math.cos(theta), PAIR_SIGNS[sl.stance_pair] * math.sin(theta)] for sl in slots]
        + [[0.0, 0.0]]
    )  # direction of each slot's motion; the last row serves the holds
    inside = (bs >= 0) & (bs < len(slots))
    body_xy = corners[np.clip(bs, 0, len(slots))] + np.where(
        inside[:, None], unit[np.where(inside, bs, len(slots))] * bl[:, None], 0.0
    )
    return corners, body_xy


def _joint_targets(
    X: FloatArray, Z: FloatArray, times: FloatArray, phase: list[str], params: MorphoGearParams
) -> FloatArray:
    """``(T, 4, 3)`` joint angles of every foot target, strictly (KinematicsError naming one)."""
    ik = leg_ik(np.stack([X, Z], axis=-1), params)
    if not ik.all_valid:
        bad = np.argwhere(~ik.valid)[0]
        j, i = int(bad[0]), int(bad[1])
        try:
            leg_ik(np.array([[X[j, i], Z[j, i]]]), params).require_valid(params, "target")
        except KinematicsError as exc:
            raise KinematicsError(
                f"schedule target of limb {LIMB_NAMES[i]} at t = {times[j]:.3f} s "
                f"({phase[j]}, foot at x = {X[j, i]:.4f}, z = {Z[j, i]:.4f} m): {exc}"
            ) from None
    angles = np.zeros((X.shape[0], 4, 3))
    angles[..., 1] = ik.theta1_rad
    angles[..., 2] = ik.theta2_rad
    return angles


def _end_state(samples: _Samples, next_pair: int) -> GaitState:
    """The :class:`GaitState` after the last sample (feet offsets, last stance lengths)."""
    offsets, last_step = samples.offsets, samples.last_step
    return GaitState(
        offsets_m=(float(offsets[0]), float(offsets[1]), float(offsets[2]), float(offsets[3])),
        next_pair=int(next_pair),
        last_step_m=(float(last_step[0]), float(last_step[1])),
    )


def build_schedule(
    step_lengths_m: Sequence[float] | ArrayLike,
    first_pair: int = 0,
    params: MorphoGearParams = DEFAULT_PARAMS,
    gait: GaitParams = DEFAULT_GAIT,
    *,
    start: GaitState | None = None,
    next_step_m: float | None = None,
    t0_s: float = 0.0,
) -> JointSchedule:
    """Joint targets for the sub-steps ``step_lengths_m`` (paper Section V-A).

    Parameters
    ----------
    step_lengths_m : (K,) signed sub-step lengths [m], ``|a| <= a_max``; pairs alternate
        starting with ``first_pair`` (as :func:`~morphomove.gait.stepping.rollout`)
    first_pair : pair of sub-step 0 (0: FL + RR along +theta, 1: FR + RL along -theta)
    params, gait : robot and gait parameters
    start : ``None`` (default): start standing, with a ``stand_s`` hold and a lead-in
        sub-step; a :class:`GaitState` (e.g. a previous schedule's ``end_state``): continue
        walking from there (``first_pair`` must equal ``start.next_pair``), with a lead-in
        only if the first stance would not fit from there (:func:`stance_fits`); with no
        sub-steps and ``next_step_m=None``, the lead-out from that state to standing
    next_step_m : ``None`` (default): end standing (lead-out sub-step and ``stand_s`` hold);
        a length: end walking, the last swing landing where a stance of that length starts
    t0_s : time of the first sample [s]

    Returns
    -------
    :class:`JointSchedule`. Raises :class:`ParameterError` for lengths beyond a_max (naming
    the index) and :class:`KinematicsError` if any target leaves the workspace.
    """
    steps, next_step_m, max_step = _checked_inputs(
        step_lengths_m, first_pair, params, gait, start, next_step_m
    )
    sigma = limb_pair_signs(params)
    K = steps.size
    pairs = (np.arange(K) + first_pair) % 2
    offsets0 = np.array(start.offsets_m if start is not None else (0.0,) * 4, dtype=float)
    end_standing = next_step_m is None
    slots = _plan_slots(steps, pairs, first_pair, offsets0, start, next_step_m, sigma, max_step)
    samples = _sample_slots(slots, offsets0, start, K, end_standing, sigma, params, gait, t0_s)

    X = np.concatenate(samples.leg_x)
    Z = np.concatenate(samples.leg_z)
    T = X.shape[0]
    dt = gait.substep_s / gait.samples_per_substep
    times = np.asarray(t0_s + np.arange(T) * dt, dtype=np.float64)
    corners, body_xy = _body_motion(slots, first_pair, samples, params)
    angles = _joint_targets(X, Z, times, samples.phase, params)

    walk_slots = [j for j, sl in enumerate(slots) if sl.substep >= 0]
    sub_start = np.array([samples.starts_s[j] for j in walk_slots], dtype=float)
    disp = np.array([corners[j + 1] - corners[j] for j in walk_slots], dtype=float).reshape(-1, 2)
    return JointSchedule(
        times_s=times,
        angles_rad=angles,
        phase=np.asarray(samples.phase),
        stance_pair=np.asarray(samples.stance_pair, dtype=np.int64),
        substep_index=np.asarray(samples.sub_idx, dtype=np.int64),
        feet_body_m=leg_plane_to_body_m(X, Z, params),
        on_ground=-params.body_height_m + GROUND_TOL_M >= Z,
        body_xy_m=body_xy,
        step_lengths_m=steps.copy(),
        pairs=pairs.astype(np.int64),
        substep_start_s=sub_start,
        substep_end_s=sub_start + gait.substep_s,
        substep_displacement_m=disp,
        end_state=_end_state(samples, (first_pair + K) % 2),
    )
