"""What the run did when, from its pose log: the mode at every pose (``/mode``) and the walk's
cross-track errors (``/tracking_error``)."""

from __future__ import annotations

import numpy as np

from morphomove.mission.metrics import cross_track_errors
from morphomove.mission.results import MissionResult

VERTICAL_TOLERANCE_M = 0.01
"""Horizontal distance within which a fly reference point counts as straight above (take-off)
or below (landing) the segment's end point [m]: the planner's points are exact, the cut of a
piece at a sighting is the only other source, and it moves no point horizontally."""


def pose_modes(result: MissionResult) -> list[str]:
    """The mode at every pose: ``walk`` in a walk segment; in a fly segment ``take-off``
    while the body is nearest the reference's leading vertical climb (points straight above
    its first one, :data:`VERTICAL_TOLERANCE_M`), ``landing`` nearest its trailing vertical
    descent when the segment ends on the ground, else ``fly``; ``stand`` outside the segments
    (settling at the start)."""
    modes = ["stand"] * len(result.poses)
    for seg in result.segments:
        rng = range(seg.first_pose + 1, min(seg.last_pose, len(result.poses) - 1) + 1)
        if seg.mode == "walk" or seg.reference_m is None:
            for i in rng:
                modes[i] = seg.mode
            continue
        ref = np.asarray(seg.reference_m, dtype=float).reshape(-1, 3)
        flat0 = np.linalg.norm(ref[:, :2] - ref[0, :2], axis=1) <= VERTICAL_TOLERANCE_M
        flat1 = np.linalg.norm(ref[:, :2] - ref[-1, :2], axis=1) <= VERTICAL_TOLERANCE_M
        climb = int(np.argmin(flat0)) if not flat0.all() else len(ref)  # points in the climb
        descent = len(ref) - (int(np.argmin(flat1[::-1])) if not flat1.all() else len(ref))
        lands = bool(ref[-1, 2] <= 1e-9)
        for i in rng:
            p = result.poses[i].xyz
            k = int(np.argmin(np.linalg.norm(ref - p, axis=1)))
            if k < climb and climb > 1:
                modes[i] = "take-off"
            elif lands and k >= descent and descent < len(ref) - 1:
                modes[i] = "landing"
            else:
                modes[i] = "fly"
    return modes


def walk_errors(result: MissionResult) -> list[tuple[float, float]]:
    """``(t_s, cross-track error [m])`` of every pose of every walk segment (its reference)."""
    out = []
    for seg in result.segments:
        if seg.mode != "walk" or seg.reference_m is None:
            continue
        poses = result.poses[seg.first_pose + 1 : seg.last_pose + 1]
        if not poses:
            continue
        xy = np.array([[p.x_m, p.y_m] for p in poses])
        err = cross_track_errors(xy, seg.reference_m)
        out += [(p.t_s, float(e)) for p, e in zip(poses, err, strict=True)]
    return out
