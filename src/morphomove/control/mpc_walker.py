"""The MPC walk controller (``mpc``): one MPC solve per gait cycle, two sub-steps applied.

As the paper's robot did (Section V-B and the authors' node), the MPC
(:class:`~morphomove.control.mpc.MPC`) runs once per gait cycle and the first two optimal
sub-steps (one per diagonal pair, pair 0 first) are executed. The reference for stage ``k`` is
the path point ``k`` nominal sub-step progresses ahead of the robot's projected progress
(:func:`~morphomove.control.reference.stage_references`, slowing down over ``taper_m`` before
the end).

The walk stops once the body is within ``stop_tolerance_m`` of the path's end with its progress
within ``goal_tolerance_m`` of the path's length (so that a closed loop is walked, not skipped).
A command is ``final`` when the MPC's model predicts that same stop after it; otherwise the
robot walks on, and the MPC's third predicted sub-step is sent as ``next_substep_m`` (where
the last swing lands) when a penalised stage depends on it, else the plant guesses.
"""

from __future__ import annotations

import numpy as np

from morphomove.control.base import WalkSettings
from morphomove.control.commands import BodyPose, WalkCommand
from morphomove.control.mpc import MPC
from morphomove.control.mpc_config import MPCConfig, penalised_stages
from morphomove.control.reference import PathReference, project, stage_references
from morphomove.robot import MorphoGearParams


class MPCWalker:
    """The MPC follower as a :class:`~morphomove.control.base.WalkController` (closed loop).

    Parameters
    ----------
    mpc : the optimiser, built once; :meth:`start` resets its warm start
    """

    closed_loop = True

    def __init__(self, mpc: MPC) -> None:
        self.mpc = mpc
        self.solve_times_s: list[float] = []
        self._path: PathReference | None = None
        self._settings: WalkSettings | None = None
        # the third sub-step is a prediction only if a penalised stage depends on it
        self._predicts_next = max(penalised_stages(mpc.horizon, mpc.config.penalise)) >= 3

    def start(self, path: PathReference, pose: BodyPose, settings: WalkSettings) -> None:
        """Begin a walk along ``path``: forget the MPC's warm start and the solve times."""
        self._path = path
        self._settings = settings
        self.mpc.reset()
        self.solve_times_s = []

    def _at_end(self, xy_m: np.ndarray, progress_m: float) -> bool:
        """The stop test: progress near the path's length and the body near its end."""
        cfg, path = self._settings, self._path
        assert cfg is not None and path is not None, "start() first"
        return bool(
            progress_m >= path.length_m - cfg.goal_tolerance_m  # not a loop's start
            and np.linalg.norm(path.end_m - xy_m) <= cfg.stop_tolerance_m
        )

    def command(self, pose: BodyPose, progress_m: float) -> WalkCommand | None:
        """The next cycle's two sub-steps, or ``None`` once the body is at the path's end.

        Raises :class:`~morphomove.errors.ControlError` when the MPC fails.
        """
        cfg, path = self._settings, self._path
        assert cfg is not None and path is not None, "start() first"
        if self._at_end(pose.xy, progress_m):
            return None
        mpc = self.mpc
        refs = stage_references(
            path,
            progress_m,
            mpc.horizon,
            cfg.substep_progress_m,
            cfg.taper_m,
            cfg.min_frac,
        )
        step = mpc.solve(pose.xy, pose.yaw_rad, refs, first_pair=0, applied=2)
        self.solve_times_s.append(step.solve_time_s)
        cmd = step.substeps_m[:2] if mpc.horizon >= 2 else step.substeps_m[:1]
        # the last command of the walk: the stop test, predicted on the MPC's model
        pred = step.predicted_m[len(cmd) - 1]
        final = self._at_end(pred, project(path, pred, s_hint_m=progress_m))
        nxt = float(step.substeps_m[2]) if self._predicts_next else None
        return WalkCommand(
            np.asarray(cmd, dtype=float), first_pair=0, final=final, next_substep_m=nxt
        )


def make_mpc_walker(params: MorphoGearParams, mpc_config: MPCConfig) -> MPCWalker:
    """Walk controller ``mpc`` (:mod:`morphomove.control.base`'s registry): the MPC follower
    with its optimiser built once for ``params`` and ``mpc_config``."""
    return MPCWalker(MPC(params, mpc_config))
