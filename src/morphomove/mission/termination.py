"""How a mission ends: small checks, combined in one place (:func:`piece_ending`,
:func:`mission_ending`), as RotorPy's ``safety_exit(...) or normal_exit(...) or time_exit(...)``.

* fell / diverged / timed out / control failed: the plant or the walk controller ended the piece
  (:class:`~morphomove.sim.plant.PlantFailure`, the follower's status);
* collided: the body centre entered a true obstacle, hidden ones included (the plant may stop
  at the obstacle itself too: the kinematic plant does, the twin's contacts do);
* reached: the final pose is within the goal tolerance of the goal, horizontally and in height;
  otherwise the mission ended elsewhere (``timed_out``).
"""

from __future__ import annotations

import re

import numpy as np

from morphomove.control.commands import BodyPose
from morphomove.mission.segments import PieceRun
from morphomove.status import ExitStatus
from morphomove.world.boxes import points_in_boxes
from morphomove.world.grid import Box


def name_obstacles(message: str, n_known: int) -> str:
    """Name obstacles in a plant's message by their scenario keys.

    The plant is built from the true world, where hidden obstacle ``m`` is ordinary obstacle
    ``n_known + m``; the kinematic plant says ``world.obstacles.K``, the twin names its geom
    ``obstacle_K``. Known ones become ``world.obstacles.K``, hidden ones ``hidden obstacle m
    (world.hidden_obstacles.m)``.
    """

    def sub(match: re.Match[str]) -> str:
        k = int(match.group(1))
        if k < n_known:
            return (
                f"world.obstacles.{k}" if match.group(0).startswith("obstacle_") else match.group(0)
            )
        return f"hidden obstacle {k - n_known} (world.hidden_obstacles.{k - n_known})"

    message = re.sub(r"(?:obstacle )?world\.obstacles\.(\d+)", sub, message)
    return re.sub(r"\bobstacle_(\d+)\b", sub, message)


def collided(run: PieceRun, hidden: tuple[Box, ...]) -> tuple[ExitStatus, str] | None:
    """``collided`` when the piece's body entered a true obstacle (naming a hidden one)."""
    if not run.collided:
        return None
    message = "the body entered an obstacle"
    if hidden and run.poses:
        inside = np.flatnonzero(points_in_boxes(run.poses[-1].xyz, hidden)[0])
        if inside.size:
            message = f"the body entered hidden obstacle {int(inside[0])}"
    return ExitStatus.COLLIDED, message


def plant_failed(run: PieceRun, n_known: int) -> tuple[ExitStatus, str] | None:
    """The plant's or the walk controller's own ending (fell, diverged, timed out, ...)."""
    if run.failure is None:
        return None
    return run.failure, name_obstacles(run.message, n_known)


def piece_ending(
    run: PieceRun, hidden: tuple[Box, ...], n_known: int
) -> tuple[ExitStatus, str] | None:
    """How ``run`` ended the mission, or ``None`` when the mission goes on. The plant's own
    account comes first (it names the part that touched what, when, where)."""
    return plant_failed(run, n_known) or collided(run, hidden)


def mission_ending(
    final: BodyPose, goal_m: tuple[float, float, float], tolerance_m: float
) -> tuple[ExitStatus, str]:
    """``reached`` within ``tolerance_m`` of the goal (horizontally and in height), else
    ``timed_out`` with the distance."""
    goal_dist = float(np.linalg.norm(final.xy - np.asarray(goal_m[:2])))
    if goal_dist <= tolerance_m and abs(final.z_m - goal_m[2]) <= tolerance_m:
        return ExitStatus.REACHED, ""
    return ExitStatus.TIMED_OUT, (
        f"mission ended {goal_dist:.3f} m from the goal (tolerance {tolerance_m} m)"
    )
