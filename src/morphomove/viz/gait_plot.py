"""Figure of the canter foot loop, like the paper's Fig. 5 (limb trajectories).

Left: the leg plane (x outward from the hip, z up, hip at the origin) with the ground, the part
of the plane the limb can reach within Table I's joint limits, the loop (stance and swing) and
the limb (femur and tibia) drawn at a few instants. Right: the joint angles theta1, theta2 of
eqs. (IK1)-(IK3) over one cycle, with the joint limits. Stance and swing keep their colours of
:data:`~morphomove.viz.style.PALETTE`; the limbs and the joint angles, series without a fixed
meaning, take :data:`~morphomove.viz.style.SERIES`. Drawn in the project's style
(:mod:`morphomove.viz.style`).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
from matplotlib.figure import Figure

from morphomove.gait.kinematics import LegIK, body_fk, leg_fk, leg_ik
from morphomove.gait.schedule import JointSchedule
from morphomove.gait.trajectory import FootLoop
from morphomove.robot import LIMB_NAMES, MorphoGearParams
from morphomove.viz.style import (
    PALETTE,
    SERIES,
    SMALL_FONT_SIZE_PT,
    THICK_LINE_WIDTH_PT,
    THIN_LINE_WIDTH_PT,
    WIDE_IN,
    WIDE_TALL_IN,
    figure_style,
    figure_title,
    new_figure,
    write_figure,
)

__all__ = ["gait_figure", "save_gait_plot", "save_schedule_plot", "schedule_figure"]

JOINT_COLOURS = (SERIES[1], SERIES[4])
"""Colours of theta1 (hip) and theta2 (knee)."""

LIMB_COLOURS = SERIES[:4]
"""Colour of each limb, in the order of :data:`~morphomove.robot.LIMB_NAMES`."""


def _workspace_mask(
    params: MorphoGearParams, xlim: tuple[float, float], zlim: tuple[float, float]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Grid ``(X, Z, valid)`` of the leg plane: where the IK is valid (reach and limits)."""
    xs = np.linspace(*xlim, 541)
    zs = np.linspace(*zlim, 401)
    X, Z = np.meshgrid(xs, zs)
    valid = leg_ik(np.stack([X, Z], axis=-1), params).valid
    return X, Z, valid.astype(float)


def _draw_ground_and_workspace(
    ax: Any, params: MorphoGearParams, xlim: tuple[float, float], zlim: tuple[float, float]
) -> None:
    """The part of the leg plane the limb can reach (shaded), and the ground at z = -H."""
    H = params.body_height_m
    X, Z, valid = _workspace_mask(params, xlim, zlim)
    ax.contourf(X, Z, valid, levels=[0.5, 1.5], colors=[PALETTE.workspace], zorder=0)
    ax.fill([], [], color=PALETTE.workspace, label="reachable within Table I limits")
    ax.axhline(-H, color=PALETTE.edge, zorder=1)
    ax.fill_between([-0.2, 0.4], -H - 0.05, -H, color=PALETTE.obstacle, zorder=1, lw=0)


def _draw_limb_poses(
    ax: Any, loop: FootLoop, params: MorphoGearParams, ik: LegIK, n_poses: int
) -> None:
    """The limb (hip, knee, foot) at ``n_poses`` instants, coloured by time, each foot labelled
    with its phase."""
    foot = loop.foot_m
    idx = np.linspace(0, len(foot), n_poses, endpoint=False).astype(int)
    cmap = matplotlib.colormaps.get_cmap("viridis")
    for k, j in enumerate(idx):
        # drawn from the angles (forward kinematics), not from the targets
        t1, t2 = float(ik.theta1_rad[j]), float(ik.theta2_rad[j])
        knee = params.femur_m * np.array([np.cos(t1), np.sin(t1)])
        tip = leg_fk(t1, t2, params)
        col = cmap(0.85 * k / max(1, n_poses - 1))
        ax.plot(
            [0, knee[0], tip[0]],
            [0, knee[1], tip[1]],
            "-o",
            color=col,
            lw=THICK_LINE_WIDTH_PT,
            ms=4,
            alpha=0.9,
            zorder=3,
        )
        ax.annotate(
            f"{loop.phase[j]:.2f}",
            foot[j],
            textcoords="offset points",
            xytext=(-8, -13),
            fontsize=SMALL_FONT_SIZE_PT,
            color=col,
        )


def _draw_direction_arrows(ax: Any, loop: FootLoop) -> None:
    """An arrow along the loop in the middle of the stance and at 60 % of the swing."""
    foot, st = loop.foot_m, loop.in_stance
    j_st = int(np.flatnonzero(st)[len(np.flatnonzero(st)) // 2])
    j_sw = int(np.flatnonzero(~st)[int(len(np.flatnonzero(~st)) * 0.6)])
    for j, arrow_colour in ((j_st, PALETTE.stance), (j_sw, PALETTE.swing)):
        ax.annotate(
            "",
            foot[j + 1],
            foot[j - 1],
            arrowprops={"arrowstyle": "-|>", "color": arrow_colour, "lw": 2},
        )


def _draw_leg_plane(
    ax: Any, loop: FootLoop, params: MorphoGearParams, ik: LegIK, n_poses: int
) -> None:
    """Left panel: workspace, ground, the loop (swing and stance), limb poses, hip, arrows."""
    H = params.body_height_m
    foot = loop.foot_m
    st = loop.in_stance
    xlim, zlim = (-0.16, 0.38), (-H - 0.04, 0.04)
    _draw_ground_and_workspace(ax, params, xlim, zlim)
    ring = np.vstack([foot, foot[:1]])
    ax.plot(
        ring[:, 0],
        ring[:, 1],
        color=PALETTE.swing,
        lw=THICK_LINE_WIDTH_PT,
        label="swing (Archimedes spiral)",
    )
    ax.plot(
        foot[st, 0],
        foot[st, 1],
        color=PALETTE.stance,
        lw=1.5 * THICK_LINE_WIDTH_PT,
        label="stance (z = -H)",
    )
    _draw_limb_poses(ax, loop, params, ik, n_poses)
    ax.plot(0, 0, "ks", ms=8, zorder=4)
    ax.annotate("hip", (0, 0), textcoords="offset points", xytext=(6, 4))
    _draw_direction_arrows(ax, loop)
    ax.set_aspect("equal")
    ax.set_xlim(*xlim)
    ax.set_ylim(*zlim)
    ax.set_xlabel("x outward from the hip [m]   (numbers: phase of the limb poses)")
    ax.set_ylabel("z [m]")
    ax.set_title(
        f"foot loop, a = {loop.step_length_m:.3f} m (a_max = {params.a_max_m:.4f} m), "
        f"apex {loop.clearance_m * 100:.1f} cm"
    )
    ax.legend(loc="upper right")


def _draw_joint_angles(ax2: Any, loop: FootLoop, params: MorphoGearParams, ik: LegIK) -> None:
    """Right panel: theta1 and theta2 over the cycle, the joint limits, stance / swing shaded."""
    ph = loop.phase
    st = loop.in_stance
    for vals, name, line_colour in (
        (ik.theta1_rad, "theta1 (hip)", JOINT_COLOURS[0]),
        (ik.theta2_rad, "theta2 (knee)", JOINT_COLOURS[1]),
    ):
        ax2.plot(ph, np.degrees(vals), color=line_colour, lw=THICK_LINE_WIDTH_PT, label=name)
    for lo, hi in (params.theta1_range_rad, params.theta2_range_rad):
        for v in (lo, hi):
            ax2.axhline(np.degrees(v), color=PALETTE.edge, ls="--", lw=THIN_LINE_WIDTH_PT)
    sw0 = float(ph[np.argmax(~st)])
    ax2.axvspan(0, sw0, color=PALETTE.stance, alpha=0.08, label="stance")
    ax2.axvspan(sw0, 1, color=PALETTE.swing, alpha=0.08, label="swing")
    ax2.set_xlim(0, 1)
    ax2.set_ylim(-100, 10)
    ax2.set_xlabel("phase of the cycle [-]")
    ax2.set_ylabel("joint angle [deg]")
    ax2.set_title("joint angles, eqs. (IK1)-(IK3); dashed: Table I limits")
    ax2.legend(loc="lower right")


def gait_figure(
    loop: FootLoop, params: MorphoGearParams, ik: LegIK | None = None, n_poses: int = 6
) -> Figure:
    """The loop in the leg plane with the limb at ``n_poses`` instants, and the joint angles.

    Parameters
    ----------
    loop : the foot loop (:func:`morphomove.gait.trajectory.foot_loop`)
    params : robot geometry and joint limits
    ik : the loop's inverse kinematics (computed if not given)
    n_poses : instants at which the limb is drawn
    """
    if ik is None:
        ik = leg_ik(loop.foot_m, params)
    with figure_style():
        fig = new_figure(WIDE_IN)
        ax, ax2 = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.15, 1.0]})
        _draw_leg_plane(ax, loop, params, ik, n_poses)
        _draw_joint_angles(ax2, loop, params, ik)
        fig.suptitle(
            figure_title("gait", f"canter foot loop, step length {loop.step_length_m:.3f} m")
        )
    return fig


def save_gait_plot(
    path: str | os.PathLike[str], loop: FootLoop, params: MorphoGearParams, ik: LegIK | None = None
) -> Path:
    """Render :func:`gait_figure` to ``path`` (PNG, SVG, PDF by suffix), atomically."""
    fig = gait_figure(loop, params, ik)
    return write_figure(fig, path)


def schedule_figure(schedule: JointSchedule, params: MorphoGearParams) -> Figure:
    """A joint schedule over time: hip and knee targets, foot heights, and a top view.

    Left column: ``theta1`` (solid) and ``theta2`` (dashed) of every limb, and each foot's
    height above the ground, with the lead-in / walk / lead-out phases shaded. Right: the top
    view in the frame of the body at the start: the expected body path (the stepping model)
    and where each foot stands on the ground.
    """
    with figure_style():
        fig = new_figure(WIDE_TALL_IN)
        gs = fig.add_gridspec(2, 2, width_ratios=[1.5, 1.0])
        ax_q = fig.add_subplot(gs[0, 0])
        ax_h = fig.add_subplot(gs[1, 0], sharex=ax_q)
        ax_top = fig.add_subplot(gs[:, 1])
        feet = body_fk(schedule.angles_rad, params)
        _draw_schedule_angles(ax_q, ax_h, schedule, params, feet)
        _draw_schedule_top(ax_top, schedule, feet)
        fig.suptitle(
            figure_title(
                "gait",
                "joint schedule",
                f"{len(schedule.step_lengths_m)} sub-steps, pairs "
                f"{list(map(int, schedule.pairs))}, {schedule.duration_s:.1f} s",
            )
        )
    return fig


def _draw_schedule_angles(
    ax_q: Any, ax_h: Any, schedule: JointSchedule, params: MorphoGearParams, feet: np.ndarray
) -> None:
    """Left column: joint targets and foot heights of every limb, the phases shaded and the
    sub-step starts marked."""
    t = schedule.times_s
    q = np.degrees(schedule.angles_rad)
    for i, name in enumerate(LIMB_NAMES):
        c = LIMB_COLOURS[i]
        ax_q.plot(t, q[:, i, 1], color=c, label=f"{name} theta1")
        ax_q.plot(t, q[:, i, 2], color=c, lw=THIN_LINE_WIDTH_PT * 1.5, ls="--")
        ax_h.plot(t, (feet[:, i, 2] + params.body_height_m) * 100, color=c, label=name)
    shades = {"lead_in": 0.6, "lead_out": 0.6, "stand": 0.25}  # opacity of PALETTE.aux
    labels = schedule.phase
    starts = np.flatnonzero(np.r_[True, labels[1:] != labels[:-1]])
    for k, j in enumerate(starts):
        end = starts[k + 1] if k + 1 < len(starts) else len(t) - 1
        shade = shades.get(str(labels[j]))
        for ax in (ax_q, ax_h):
            if shade:
                ax.axvspan(t[j], t[end], color=PALETTE.aux, alpha=shade, lw=0)
    for ts in schedule.substep_start_s:
        for ax in (ax_q, ax_h):
            ax.axvline(ts, color=PALETTE.edge, lw=THIN_LINE_WIDTH_PT, ls=":")
    ax_q.set_ylabel("joint target [deg]\n(solid theta1, dashed theta2)")
    ax_q.set_ylim(-95, 0)
    ax_q.set_title("joint targets; grey: stand / lead-in / lead-out")
    ax_h.set_ylabel("foot height [cm]")
    ax_h.set_xlabel("time [s]")
    ax_h.legend(loc="upper right", ncol=2)


def _draw_schedule_top(ax_top: Any, schedule: JointSchedule, feet: np.ndarray) -> None:
    """Right: the body path and where each foot stands, in the body frame at the start."""
    world = feet[..., :2] + schedule.body_xy_m[:, None, :]
    on = schedule.on_ground
    for i, name in enumerate(LIMB_NAMES):
        c = LIMB_COLOURS[i]
        ax_top.plot(world[:, i, 0], world[:, i, 1], color=c, lw=THIN_LINE_WIDTH_PT, alpha=0.5)
        ax_top.plot(world[on[:, i], i, 0], world[on[:, i], i, 1], "o", color=c, ms=3, label=name)
    ax_top.plot(
        schedule.body_xy_m[:, 0],
        schedule.body_xy_m[:, 1],
        "-",
        color=PALETTE.reference,
        lw=THICK_LINE_WIDTH_PT,
        label="body",
    )
    ax_top.set_aspect("equal")
    ax_top.set_xlabel("x [m] (body frame at the start)")
    ax_top.set_ylabel("y [m]")
    ax_top.set_title("top view: body path and feet on the ground")
    ax_top.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=3)


def save_schedule_plot(
    path: str | os.PathLike[str], schedule: JointSchedule, params: MorphoGearParams
) -> Path:
    """Render :func:`schedule_figure` to ``path``, atomically."""
    fig = schedule_figure(schedule, params)
    return write_figure(fig, path)
