"""Figure of a plan: a top view and a 3D view, as the paper's Fig. 4 shows a planned route.

Obstacles are drawn from the scenario's boxes (not from the voxels, which would be slow and
blocky), walk and fly segments in their colours of :data:`~morphomove.viz.style.PALETTE`,
take-off (^) and landing (v) points, start (circle) and goal (star). The title gives the
length and the planning time. Drawn in the project's style (:mod:`morphomove.viz.style`).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle
from matplotlib.ticker import MaxNLocator
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from morphomove.planning.plan import Mode, Plan
from morphomove.viz.common import box_faces, frame_3d_view, frame_top_view
from morphomove.viz.style import (
    PALETTE,
    SMALL_FONT_SIZE_PT,
    THICK_LINE_WIDTH_PT,
    THIN_LINE_WIDTH_PT,
    WIDE_TALL_IN,
    figure_style,
    figure_title,
    new_figure,
    write_figure,
)

if TYPE_CHECKING:
    from morphomove.world.scenario import Scenario

__all__ = ["plan_figure", "save_plan_plot"]


def _transitions(plan: Plan) -> tuple[list[Any], list[Any]]:
    """Take-off points (walk -> fly) and landing points (fly -> walk), ``(3,)`` arrays."""
    takeoffs, landings = [], []
    for a, b in zip(plan.segments[:-1], plan.segments[1:], strict=True):
        if a.mode is Mode.WALK and b.mode is Mode.FLY:
            takeoffs.append(b.points[0])
        elif a.mode is Mode.FLY and b.mode is Mode.WALK:
            landings.append(b.points[0])
    return takeoffs, landings


def _draw_obstacles_top(top: Any, boxes: list[Any], size_m: Sequence[float]) -> None:
    """The boxes seen from above, each labelled with its top height when wide enough."""
    sx, sy = size_m[0], size_m[1]
    for lo, hi in boxes:
        top.add_patch(
            Rectangle(
                (lo[0], lo[1]),
                hi[0] - lo[0],
                hi[1] - lo[1],
                facecolor=PALETTE.obstacle,
                edgecolor=PALETTE.edge,
                alpha=0.8,
                zorder=1,
            )
        )
        if min(hi[0] - lo[0], hi[1] - lo[1]) < 0.03 * max(sx, sy):
            continue  # too thin to carry a label (the profile shows the heights too)
        top.annotate(
            f"{hi[2]:.2g} m",
            ((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2),
            ha="center",
            va="center",
            fontsize=SMALL_FONT_SIZE_PT,
            color="white",
            rotation=90 if (hi[1] - lo[1]) > 2.5 * (hi[0] - lo[0]) else 0,
            zorder=2,
        )


def _draw_route(top: Any, prof: Any, ax3: Any, plan: Plan) -> float:
    """Every segment in its mode's colour in the three views (the legend names each mode once);
    returns the route's length [m], the end of the profile's distance axis."""
    labelled: set[Mode] = set()
    travelled = 0.0
    for seg in plan.segments:
        colour = PALETTE.walk if seg.mode is Mode.WALK else PALETTE.fly
        label = None if seg.mode in labelled else seg.mode.value
        labelled.add(seg.mode)
        top.plot(
            seg.points[:, 0],
            seg.points[:, 1],
            color=colour,
            lw=THICK_LINE_WIDTH_PT,
            label=label,
            zorder=3,
        )
        steps = np.linalg.norm(np.diff(seg.points, axis=0), axis=1)
        along = travelled + np.concatenate([[0.0], np.cumsum(steps)])
        prof.plot(along, seg.points[:, 2], color=colour, lw=THICK_LINE_WIDTH_PT)
        travelled = float(along[-1])
        ax3.plot(
            seg.points[:, 0],
            seg.points[:, 1],
            seg.points[:, 2],
            color=colour,
            lw=THICK_LINE_WIDTH_PT,
            zorder=3,
        )
    return travelled


def _draw_markers(top: Any, ax3: Any, plan: Plan) -> None:
    """Take-off (^), landing (v), start (o) and goal (*) in the top and 3D views."""
    takeoffs, landings = _transitions(plan)
    pts = plan.points
    markers = [
        (takeoffs, "^", "take-off", PALETTE.event),
        (landings, "v", "landing", PALETTE.event),
        ([pts[0]], "o", "start", PALETTE.start),
        ([pts[-1]], "*", "goal", PALETTE.goal),
    ]
    for group, marker, label, colour in markers:
        if not group:
            continue
        arr = np.asarray(group)
        size = 220 if marker == "*" else 80
        style = {"marker": marker, "s": size, "c": colour, "edgecolors": "k", "zorder": 4}
        top.scatter(arr[:, 0], arr[:, 1], label=label, **style)
        ax3.scatter(arr[:, 0], arr[:, 1], arr[:, 2], depthshade=False, **style)


def _finish_top(top: Any, size_m: Sequence[float]) -> None:
    """Frame, grid, legend (above the view) and title of the top view."""
    frame_top_view(top, size_m)
    top.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=6, frameon=False)
    top.set_title("top view (obstacle heights in white)", pad=22)


def _draw_profile(prof: Any, boxes: list[Any], height_m: float, travelled_m: float) -> None:
    """The obstacle tops (dashed) behind the altitude along the route, and the profile's frame."""
    wall_tops = [float(hi[2]) for _, hi in boxes]
    for h in sorted(set(wall_tops)):
        prof.axhline(h, color=PALETTE.obstacle, lw=THIN_LINE_WIDTH_PT, ls="--")
    prof.set_xlim(0, max(travelled_m, 1e-9))
    prof.set_ylim(0, height_m)
    prof.set_xlabel("distance along the route [m]")
    prof.set_ylabel("z [m]")
    prof.set_title("altitude (dashed: obstacle tops)")


def _draw_3d(ax3: Any, boxes: list[Any], size_m: Sequence[float]) -> None:
    """The boxes (transparent faces) in the 3D view, and its frame and viewpoint."""
    faces = [f for lo, hi in boxes for f in box_faces(lo, hi)]
    if faces:
        ax3.add_collection3d(
            Poly3DCollection(
                faces,
                facecolor=PALETTE.obstacle,
                edgecolor=PALETTE.edge,
                alpha=0.3,
                lw=0.4,
                zorder=1,
            )
        )
    frame_3d_view(ax3, size_m)
    ax3.set_box_aspect(tuple(size_m), zoom=0.9)  # room for the z label
    ax3.view_init(elev=24, azim=-62)
    for axis in (ax3.xaxis, ax3.yaxis, ax3.zaxis):
        axis.set_major_locator(MaxNLocator(5))
    ax3.set_title("3D view")


def plan_figure(plan: Plan, scenario: Scenario) -> Figure:
    """The top view (left) and 3D view (right) of ``plan`` in ``scenario``'s world."""
    size = scenario.spec.world.size_m
    boxes = [(np.clip(lo, 0, size), np.clip(hi, 0, size)) for lo, hi in scenario.boxes]
    with figure_style():
        fig = new_figure(WIDE_TALL_IN)
        gs = fig.add_gridspec(2, 2, width_ratios=[1.0, 1.1], height_ratios=[2.2, 1.0])
        top = fig.add_subplot(gs[0, 0])
        prof = fig.add_subplot(gs[1, 0])
        # computed_zorder off: the route is drawn over the (transparent) obstacles
        ax3 = fig.add_subplot(gs[:, 1], projection="3d", computed_zorder=False)

        _draw_obstacles_top(top, boxes, size)
        travelled = _draw_route(top, prof, ax3, plan)
        _draw_markers(top, ax3, plan)
        _finish_top(top, size)
        _draw_profile(prof, boxes, size[2], travelled)
        _draw_3d(ax3, boxes, size)

        modes = " \u2192 ".join(plan.modes)
        fig.suptitle(
            figure_title(
                "plan",
                scenario.name,
                f"{modes}   length {plan.length_m:.2f} m, "
                f"planning time {plan.planning_time_s * 1e3:.1f} ms, "
                f"{plan.expanded_nodes} expanded nodes (objective {plan.objective})",
            )
        )
    return fig


def save_plan_plot(plan: Plan, scenario: Scenario, path: str | os.PathLike[str]) -> Path:
    """Render :func:`plan_figure` to ``path`` (PNG, PDF... by suffix), whole or not at all."""
    fig = plan_figure(plan, scenario)
    return write_figure(fig, path)
