"""Figure of an executed mission: planned path vs executed trajectory (paper Fig. 11).

Three panels: a top view and a 3D view with the obstacles (boxes), the planned path (dashed)
and the executed trajectory coloured by phase (walk and fly in their colours of
:data:`~morphomove.viz.style.PALETTE`, as in the plan figure), with take-off (^), landing (v),
start (o) and goal (*); and the cross-track error of the walk segments (at the gait-cycle ends
and at every sample) along the executed reference. A mission with hidden obstacles adds them
(dashed outlines), the first plan (dotted) and where each sighting happened. Figures are built
without pyplot (no backend is chosen for the user) in the project's style
(:mod:`morphomove.viz.style`); files are written atomically.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from morphomove.control.reference import make_path, project
from morphomove.mission.metrics import cross_track_errors
from morphomove.mission.results import EventKind, MissionResult, SegmentRun
from morphomove.viz.common import box_edges, frame_3d_view, frame_top_view
from morphomove.viz.style import (
    LINE_WIDTH_PT,
    PALETTE,
    SMALL_FONT_SIZE_PT,
    THIN_LINE_WIDTH_PT,
    WIDE_IN,
    figure_style,
    figure_title,
    new_figure,
    write_figure,
)

__all__ = ["mission_figure", "save_mission_plot"]


def _hidden(ax_top: Any, ax_3d: Any, scenario: Any, result: MissionResult) -> None:
    """Hidden obstacles dashed, the first plan dotted, the sightings marked."""
    hidden = scenario.hidden_boxes
    for n, (lo, hi) in enumerate(hidden):
        ax_top.add_patch(
            Rectangle(
                (lo[0], lo[1]),
                hi[0] - lo[0],
                hi[1] - lo[1],
                fill=False,
                ls="--",
                lw=LINE_WIDTH_PT,
                ec=PALETTE.hidden,
                label="hidden obstacle" if n == 0 else None,
            )
        )
        for e in box_edges(lo, hi):
            ax_3d.plot(e[:, 0], e[:, 1], e[:, 2], "--", color=PALETTE.hidden, lw=THIN_LINE_WIDTH_PT)
    if not hidden:
        return
    if result.plan.rounds:
        pts = result.plan.rounds[0].points
        style: dict[str, Any] = {"color": PALETTE.reference, "alpha": 0.6, "lw": LINE_WIDTH_PT}
        ax_top.plot(pts[:, 0], pts[:, 1], ":", label="first plan", **style)
        ax_3d.plot(pts[:, 0], pts[:, 1], pts[:, 2], ":", **style)
    for n, ev in enumerate(result.plan.replans):
        p = ev.position_m
        ax_top.plot(
            p[0],
            p[1],
            "D",
            color=PALETTE.hidden,
            mec="k",
            ms=7,
            label="sighting" if n == 0 else None,
        )
        ax_top.annotate(
            f"{ev.method} {ev.time_s * 1e3:.1f} ms",
            (p[0], p[1]),
            textcoords="offset points",
            xytext=(6, -12),
            fontsize=SMALL_FONT_SIZE_PT,
            color=PALETTE.hidden,
        )
        ax_3d.plot([p[0]], [p[1]], [p[2]], "D", color=PALETTE.hidden, mec="k", ms=6)
        for m in ev.revealed:  # a line from the robot to the nearest point of what it saw
            lo, hi = hidden[m]
            q = np.clip(np.asarray(p, dtype=float), lo, hi)
            ax_top.plot(
                [p[0], q[0]], [p[1], q[1]], "-", color=PALETTE.hidden, lw=THIN_LINE_WIDTH_PT
            )


def _draw_obstacles(ax_top: Any, ax_3d: Any, boxes: Sequence[Any]) -> None:
    """The known boxes: filled from above, as edges in 3D."""
    for lo, hi in boxes:
        ax_top.add_patch(
            Rectangle(
                (lo[0], lo[1]),
                hi[0] - lo[0],
                hi[1] - lo[1],
                facecolor=PALETTE.obstacle,
                edgecolor=PALETTE.edge,
                alpha=0.8,
            )
        )
        for e in box_edges(lo, hi):
            ax_3d.plot(e[:, 0], e[:, 1], e[:, 2], color=PALETTE.obstacle, lw=THIN_LINE_WIDTH_PT)


def _draw_walk_error(ax_err: Any, s: SegmentRun, seg: np.ndarray, ref: Any, offset: float) -> float:
    """The cross-track error of one walk segment against its reference, at every sample and at
    the gait-cycle ends, along the executed reference from ``offset`` [m]; returns the largest
    cycle-end error [m] (0 without cycle ends)."""
    path = make_path(ref)
    along, hint = [], 0.0
    for p in seg[:, 1:3]:
        hint = project(path, p, s_hint_m=hint)
        along.append(offset + hint)
    err = cross_track_errors(seg[:, 1:3], ref)
    ax_err.plot(along, err * 100, "-", color=PALETTE.aux, lw=0.4)
    ends = [k - s.first_pose for k in s.cycle_end_poses]
    if not ends:
        return 0.0
    ax_err.plot(np.asarray(along)[ends], err[ends] * 100, ".-", color=PALETTE.walk, ms=4, lw=1.0)
    return float(err[ends].max())


def _draw_executed(ax_top: Any, ax_3d: Any, ax_err: Any, result: MissionResult) -> float:
    """The executed trajectory by phase in the two views, each segment's stretch of the
    executed reference shaded in the error panel, and the walk error; returns the largest
    cycle-end error [m]."""
    traj = result.trajectory
    offset = 0.0  # arc length of the executed reference before the current segment [m]
    peak = 0.0  # largest cycle-end error [m]
    for s in result.trace.segments:
        seg = traj[s.first_pose : s.last_pose + 1]
        c = PALETTE.of(s.mode)
        ax_top.plot(seg[:, 1], seg[:, 2], "-", color=c, lw=1.0)
        ax_3d.plot(seg[:, 1], seg[:, 2], seg[:, 3], "-", color=c, lw=1.0)
        ref = s.reference_m if s.reference_m is not None else seg[:, 1:4]
        length = float(np.linalg.norm(np.diff(ref, axis=0), axis=1).sum())
        if s.mode == "walk" and len(seg) > 1:
            peak = max(peak, _draw_walk_error(ax_err, s, seg, ref, offset))
        ax_err.axvspan(offset, offset + length, color=c, alpha=0.06)
        offset += length
    for label, c in (("walk", PALETTE.walk), ("fly", PALETTE.fly)):
        ax_top.plot([], [], color=c, label=f"executed: {label}")
    return peak


def _draw_markers(ax_top: Any, ax_3d: Any, result: MissionResult, scenario: Any) -> None:
    """Take-off (^) and landing (v) events, where a failed mission ended (X), start (o) and
    goal (*) in the two views."""
    kinds = {EventKind.TAKE_OFF: ("^", "take-off"), EventKind.LANDING: ("v", "landing")}
    for kind, (marker, label) in kinds.items():
        ev = [e for e in result.events if e.kind is kind]
        if ev:
            p = np.array([e.position_m for e in ev])
            ax_top.plot(p[:, 0], p[:, 1], marker, color=PALETTE.event, ms=8, label=label)
            ax_3d.plot(p[:, 0], p[:, 1], p[:, 2], marker, color=PALETTE.event, ms=7)
    failures = [e for e in result.events if e.kind is EventKind.FAILURE]
    if failures:  # where the mission ended without reaching the goal (a collision, a fall...)
        p = np.array(failures[-1].position_m)
        style: dict[str, Any] = {"color": PALETTE.failure, "mec": "white"}
        ax_top.plot(p[0], p[1], "X", ms=11, label=result.status.value, **style)
        ax_3d.plot([p[0]], [p[1]], [p[2]], "X", ms=9, **style)
    st, gl = scenario.start, scenario.goal
    ax_top.plot(st[0], st[1], "o", color=PALETTE.start, mec="k", ms=8, label="start")
    ax_top.plot(gl[0], gl[1], "*", color=PALETTE.goal, mec="k", ms=13, label="goal")
    ax_3d.plot([st[0]], [st[1]], [st[2]], "o", color=PALETTE.start, mec="k")
    ax_3d.plot([gl[0]], [gl[1]], [gl[2]], "*", color=PALETTE.goal, mec="k", ms=11)


def _finish_error(ax_err: Any, peak_m: float, result: MissionResult) -> None:
    """Labels, legend, y range (3x the largest cycle-end error) and title of the error panel."""
    m = result.metrics.walk
    ax_err.set_xlabel("distance along the executed reference [m] (shaded by mode)")
    ax_err.set_ylabel("cross-track error of the walk [cm]")
    ax_err.plot([], [], ".-", color=PALETTE.walk, label="gait-cycle ends")
    ax_err.plot(
        [], [], "-", color=PALETTE.aux, label="every sample (with the gait's zig-zag, clipped)"
    )
    if peak_m > 0:
        ax_err.set_ylim(0.0, max(3.0 * peak_m * 100, 1.0))
    ax_err.legend(loc="upper right")
    title = "cross-track error of the walk segments"
    if m is not None:
        title += f"\ncycle ends: RMSE {m.rmse_m * 100:.2f} cm, max {m.max_error_m * 100:.2f} cm"
    else:
        title += f"\n{result.metrics.reason}"
    ax_err.set_title(title)


def mission_figure(result: MissionResult, scenario: Any) -> Figure:
    """Top view, 3D view and walk error of a mission; with hidden obstacles in ``scenario``,
    also the first plan and the sightings of ``result``."""
    with figure_style():
        fig = new_figure(WIDE_IN)
        ax_top = fig.add_subplot(1, 3, 1)
        ax_3d = fig.add_subplot(1, 3, 2, projection="3d")
        ax_err = fig.add_subplot(1, 3, 3)
        _draw_obstacles(ax_top, ax_3d, scenario.boxes)
        _hidden(ax_top, ax_3d, scenario, result)
        if result.plan.first is not None:
            pts = result.reference
            style: dict[str, Any] = {"color": PALETTE.reference, "lw": LINE_WIDTH_PT}
            ax_top.plot(pts[:, 0], pts[:, 1], "--", label="planned path", **style)
            ax_3d.plot(pts[:, 0], pts[:, 1], pts[:, 2], "--", **style)
        peak = _draw_executed(ax_top, ax_3d, ax_err, result)
        _draw_markers(ax_top, ax_3d, result, scenario)
        size = scenario.spec.world.size_m
        frame_top_view(ax_top, size)
        ax_top.legend(loc="upper left")
        ax_top.set_title("top view")
        frame_3d_view(ax_3d, size)
        ax_3d.set_box_aspect(None, zoom=0.85)  # room for the z label beside the error panel
        ax_3d.set_title("3D view")
        _finish_error(ax_err, peak, result)
        fig.suptitle(
            figure_title(
                "mission",
                scenario.name,
                f"{' -> '.join(result.trace.modes)}, {result.status.value} "
                f"({result.config.sim} plant, seed {result.config.seed})",
            )
        )
    return fig


def save_mission_plot(result: MissionResult, scenario: Any, path: str | os.PathLike[str]) -> Path:
    """Write :func:`mission_figure` to ``path`` (PNG, atomically)."""
    fig = mission_figure(result, scenario)
    return write_figure(fig, path)
