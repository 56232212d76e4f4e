"""Figure of a plan: a top view and a 3D view, as the paper's Fig. 4 shows a planned route.

Obstacles are drawn from the scenario's boxes (not from the voxels, which would be slow and
blocky), walk segments in blue, fly segments in red, take-off (^) and landing (v) points, start
(circle) and goal (star). The title gives the length and the planning time.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle
from matplotlib.ticker import MaxNLocator
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from morphomove.io import write_atomic
from morphomove.planning.plan import Mode, Plan

if TYPE_CHECKING:
    from morphomove.world.scenario import Scenario

__all__ = ["plan_figure", "save_plan_plot"]

WALK_COLOUR = "tab:blue"
FLY_COLOUR = "tab:red"
OBSTACLE_COLOUR = "0.55"


def _transitions(plan: Plan) -> tuple[list[Any], list[Any]]:
    """Take-off points (walk -> fly) and landing points (fly -> walk), ``(3,)`` arrays."""
    takeoffs, landings = [], []
    for a, b in zip(plan.segments[:-1], plan.segments[1:], strict=True):
        if a.mode is Mode.WALK and b.mode is Mode.FLY:
            takeoffs.append(b.points[0])
        elif a.mode is Mode.FLY and b.mode is Mode.WALK:
            landings.append(b.points[0])
    return takeoffs, landings


def _box_faces(lo: Any, hi: Any) -> list[list[tuple[float, float, float]]]:
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    v = [
        (x0, y0, z0),
        (x1, y0, z0),
        (x1, y1, z0),
        (x0, y1, z0),
        (x0, y0, z1),
        (x1, y0, z1),
        (x1, y1, z1),
        (x0, y1, z1),
    ]
    idx = [(0, 1, 2, 3), (4, 5, 6, 7), (0, 1, 5, 4), (2, 3, 7, 6), (1, 2, 6, 5), (0, 3, 7, 4)]
    return [[v[i] for i in f] for f in idx]


def plan_figure(plan: Plan, scenario: Scenario) -> Figure:
    """The top view (left) and 3D view (right) of ``plan`` in ``scenario``'s world."""
    sx, sy, sz = scenario.spec.world.size_m
    boxes = [
        (np.clip(lo, 0, (sx, sy, sz)), np.clip(hi, 0, (sx, sy, sz))) for lo, hi in scenario.boxes
    ]
    takeoffs, landings = _transitions(plan)
    pts = plan.points
    start, goal = pts[0], pts[-1]

    fig = Figure(figsize=(13.0, 6.4), layout="constrained")
    gs = fig.add_gridspec(2, 2, width_ratios=[1.0, 1.1], height_ratios=[2.2, 1.0])
    top = fig.add_subplot(gs[0, 0])
    prof = fig.add_subplot(gs[1, 0])
    # computed_zorder off: the route is drawn over the (transparent) obstacles, not behind them
    ax3 = fig.add_subplot(gs[:, 1], projection="3d", computed_zorder=False)

    # ---- top view
    for lo, hi in boxes:
        top.add_patch(
            Rectangle(
                (lo[0], lo[1]),
                hi[0] - lo[0],
                hi[1] - lo[1],
                facecolor=OBSTACLE_COLOUR,
                edgecolor="0.3",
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
            fontsize=7,
            color="white",
            rotation=90 if (hi[1] - lo[1]) > 2.5 * (hi[0] - lo[0]) else 0,
            zorder=2,
        )
    labelled: set[Mode] = set()
    travelled = 0.0
    for seg in plan.segments:
        colour = WALK_COLOUR if seg.mode is Mode.WALK else FLY_COLOUR
        label = None if seg.mode in labelled else seg.mode.value
        labelled.add(seg.mode)
        top.plot(seg.points[:, 0], seg.points[:, 1], color=colour, lw=2.2, label=label, zorder=3)
        steps = np.linalg.norm(np.diff(seg.points, axis=0), axis=1)
        along = travelled + np.concatenate([[0.0], np.cumsum(steps)])
        prof.plot(along, seg.points[:, 2], color=colour, lw=2.0)
        travelled = float(along[-1])
        ax3.plot(
            seg.points[:, 0], seg.points[:, 1], seg.points[:, 2], color=colour, lw=2.2, zorder=3
        )
    markers = [
        (takeoffs, "^", "take-off", "tab:orange"),
        (landings, "v", "landing", "tab:purple"),
        ([start], "o", "start", "tab:green"),
        ([goal], "*", "goal", "gold"),
    ]
    for group, marker, label, colour in markers:
        if not group:
            continue
        arr = np.asarray(group)
        size = 220 if marker == "*" else 80
        top.scatter(
            arr[:, 0],
            arr[:, 1],
            marker=marker,
            s=size,
            c=colour,
            edgecolors="k",
            label=label,
            zorder=4,
        )
        ax3.scatter(
            arr[:, 0],
            arr[:, 1],
            arr[:, 2],
            marker=marker,
            s=size,
            c=colour,
            edgecolors="k",
            depthshade=False,
            zorder=4,
        )
    top.set_xlim(0, sx)
    top.set_ylim(0, sy)
    top.set_aspect("equal")
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    top.grid(True, alpha=0.3)
    top.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=6, fontsize=8, frameon=False)
    top.set_title("top view (obstacle heights in white)", pad=22, fontsize=10)

    # ---- altitude along the route
    wall_tops = [float(hi[2]) for _, hi in boxes]
    for h in sorted(set(wall_tops)):
        prof.axhline(h, color=OBSTACLE_COLOUR, lw=0.8, ls="--")
    prof.set_xlim(0, max(travelled, 1e-9))
    prof.set_ylim(0, sz)
    prof.set_xlabel("distance along the route [m]")
    prof.set_ylabel("z [m]")
    prof.set_title("altitude (dashed: obstacle tops)", fontsize=10)
    prof.grid(True, alpha=0.3)

    # ---- 3D view
    faces = [f for lo, hi in boxes for f in _box_faces(lo, hi)]
    if faces:
        ax3.add_collection3d(
            Poly3DCollection(
                faces, facecolor=OBSTACLE_COLOUR, edgecolor="0.35", alpha=0.3, lw=0.4, zorder=1
            )
        )
    ax3.set_xlim(0, sx)
    ax3.set_ylim(0, sy)
    ax3.set_zlim(0, sz)
    ax3.set_box_aspect((sx, sy, sz), zoom=0.9)  # room for the z label
    ax3.set_xlabel("x [m]")
    ax3.set_ylabel("y [m]")
    ax3.set_zlabel("z [m]")
    ax3.view_init(elev=24, azim=-62)
    for axis in (ax3.xaxis, ax3.yaxis, ax3.zaxis):
        axis.set_major_locator(MaxNLocator(5))
    ax3.set_title("3D view", fontsize=10)

    modes = " \u2192 ".join(plan.modes)
    fig.suptitle(
        f"{scenario.name}: {modes}   length {plan.length_m:.2f} m, "
        f"planning time {plan.planning_time_s * 1e3:.1f} ms, "
        f"{plan.expanded_nodes} expanded nodes (objective {plan.objective})",
        fontsize=12,
    )
    return fig


def save_plan_plot(plan: Plan, scenario: Scenario, path: str | os.PathLike[str]) -> Path:
    """Render :func:`plan_figure` to ``path`` (PNG, PDF... by suffix), whole or not at all."""
    fig = plan_figure(plan, scenario)
    return write_atomic(path, lambda tmp: fig.savefig(tmp, dpi=130))
