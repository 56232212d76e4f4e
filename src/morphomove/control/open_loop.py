"""The open-loop baseline: the paper's "without MPC" (Section VI, Table III).

Registered as walk controller ``open-loop`` (:class:`OpenLoopWalker`). The same reference as the
MPC's (:mod:`morphomove.control.reference`) is turned into nominal
sub-steps **before** walking, on the ideal stepping model, and then executed with no feedback.
Per gait cycle the two sub-steps ``(a0, a1)`` are the exact solution of
``a0 R(yaw) d_0 + a1 R(yaw) d_1 = r - p`` (eqs. (X)/(Y) with unequal sub-steps), where ``r`` is
the reference two sub-steps ahead of the ideal position ``p``; they are clipped to the bound, and
the ideal position advances by what the clipped sub-steps give. On the ideal plant the cycle-end
positions therefore lie on the path; on a slipping plant every error stays and adds up.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from morphomove.control.base import WalkSettings
from morphomove.control.commands import BodyPose, WalkCommand
from morphomove.control.mpc_config import MPCConfig
from morphomove.control.reference import PathReference, point_at, progress_schedule, project
from morphomove.gait.stepping import PAIR_SIGNS
from morphomove.robot import MorphoGearParams


def nominal_cycle(
    delta_m: ArrayLike, yaw_rad: float, theta_rad: float, first_pair: int = 0
) -> NDArray[np.float64]:
    """The two sub-steps ``(2,)`` [m] whose sum moves the body by ``delta_m`` (2,) [m].

    Solves the 2x2 system of the stepping model (exact when 0 < theta < pi/2).
    """
    d = np.asarray(delta_m, dtype=float).reshape(2)
    cols = []
    for j in range(2):
        ang = yaw_rad + PAIR_SIGNS[(first_pair + j) % 2] * theta_rad
        cols.append([math.cos(ang), math.sin(ang)])
    m = np.array(cols).T
    return np.asarray(np.linalg.solve(m, d), dtype=float)


def nominal_substeps(
    path: PathReference,
    xy0_m: ArrayLike,
    yaw_rad: float,
    theta_rad: float,
    step_length_m: float,
    bound_m: float,
    taper_m: float = 0.0,
    min_frac: float = 0.25,
    max_cycles: int = 10_000,
) -> NDArray[np.float64]:
    """The open-loop plan: ``(M, 2)`` sub-step pairs [m], one row per gait cycle.

    Walks the ideal model from ``xy0_m`` until the goal is reached (or ``max_cycles``).
    """
    p = np.asarray(xy0_m, dtype=float).reshape(2).copy()
    s = project(path, p)
    progress = step_length_m * math.cos(theta_rad)
    rows: list[NDArray[np.float64]] = []
    for _ in range(max_cycles):
        if s >= path.length_m - 1e-9 and np.linalg.norm(path.end_m - p) <= 1e-9:
            break
        target = point_at(
            path, progress_schedule(s, path.length_m, 2, progress, taper_m, min_frac)[-1]
        )
        a = np.clip(nominal_cycle(target - p, yaw_rad, theta_rad), -bound_m, bound_m)
        for j in range(2):
            ang = yaw_rad + PAIR_SIGNS[j % 2] * theta_rad
            p = p + a[j] * np.array([math.cos(ang), math.sin(ang)])
        s = project(path, p, s_hint_m=s)
        rows.append(a)
    return np.array(rows).reshape(-1, 2)


class OpenLoopWalker:
    """The open-loop baseline as a :class:`~morphomove.control.base.WalkController`.

    :meth:`start` plans the nominal sub-steps of the whole walk (:func:`nominal_substeps`,
    within ``settings.max_cycles`` cycles and the sub-step bound ``controller.bound_m``, else
    a_max); :meth:`command` emits them one gait cycle at a time, ignoring the pose.

    Parameters
    ----------
    params : robot parameters (diagonal angle theta, a_max)
    """

    closed_loop = False

    def __init__(self, params: MorphoGearParams) -> None:
        self.params = params
        self.solve_times_s: list[float] = []
        self.plan_m: NDArray[np.float64] = np.zeros((0, 2))
        self._i = 0

    def start(self, path: PathReference, pose: BodyPose, settings: WalkSettings) -> None:
        """Plan the walk along ``path`` from ``pose`` on the ideal stepping model."""
        bound_m = settings.mpc.bound_m
        self.plan_m = nominal_substeps(
            path,
            pose.xy,
            pose.yaw_rad,
            self.params.diagonal_angle_rad,
            settings.step_length_m,
            bound_m if bound_m is not None else self.params.a_max_m,
            settings.taper_m,
            settings.min_frac,
            settings.cycle_budget(path.length_m),
        )
        self._i = 0

    @property
    def done(self) -> bool:
        """True once every planned cycle has been emitted."""
        return self._i >= len(self.plan_m)

    def command(self, pose: BodyPose, progress_m: float) -> WalkCommand | None:
        """The next planned cycle, or ``None`` when the plan is exhausted.

        The plan's last cycle is ``final``; the others carry the next planned sub-step.
        """
        if self.done:
            return None
        row = self.plan_m[self._i]
        self._i += 1
        final = self.done
        nxt = None if final else float(self.plan_m[self._i][0])
        return WalkCommand(
            np.asarray(row, dtype=float), first_pair=0, final=final, next_substep_m=nxt
        )


def make_open_loop_walker(params: MorphoGearParams, mpc_config: MPCConfig) -> OpenLoopWalker:
    """Walk controller ``open-loop`` (:mod:`morphomove.control.base`'s registry); the MPC
    settings do not apply to it."""
    return OpenLoopWalker(params)
