"""Figure of a path-following experiment, with and without MPC in one figure (paper Figs. 7-8).

Left: top view of the reference and of each controller's trajectory (every sample, thin: the
gait's zig-zag; cycle ends as dots). Right: cross-track error at the cycle ends against the
progress along the reference, in centimetres, with the RMSE and max error in the legend.
The controllers keep their colours of :data:`~morphomove.viz.style.PALETTE` (MPC, open loop),
the reference is the plans' black dashed line. Built without pyplot (no backend is chosen for
the user) in the project's style (:mod:`morphomove.viz.style`); written atomically.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from morphomove.control.reference import make_path, project
from morphomove.mission.experiments import ExperimentRun
from morphomove.mission.metrics import cross_track_errors
from morphomove.viz.style import (
    PALETTE,
    THIN_LINE_WIDTH_PT,
    WIDE_IN,
    figure_style,
    figure_title,
    new_figure,
    write_figure,
)

__all__ = ["experiment_figure", "save_experiment_plot"]

LABELS = {"mpc": "with MPC", "open-loop": "without MPC"}


def experiment_figure(runs: Sequence[ExperimentRun], title: str | None = None) -> Figure:
    """Trajectory vs reference and error along the path for every run; ``title`` replaces
    the second line of the figure's title (under ``"experiment: <name>"``)."""
    r0 = runs[0]
    with figure_style():
        fig = new_figure(WIDE_IN)
        (ax_top, ax_err) = fig.subplots(1, 2)
        ref = r0.reference_m
        ax_top.plot(ref[:, 0], ref[:, 1], "--", color=PALETTE.reference, label="reference")
        for run in runs:
            _draw_run(ax_top, ax_err, run, ref)
        _finish(ax_top, ax_err, ref)
        detail = title or f"{r0.sim} plant, seed {r0.seed}, disturbance {r0.disturbance}"
        fig.suptitle(figure_title("experiment", r0.name, detail))
    return fig


def _draw_run(ax_top: Any, ax_err: Any, run: ExperimentRun, ref: np.ndarray) -> None:
    """One controller's run: every sample (thin) and the cycle ends in the top view, the
    cross-track error at the cycle ends against the progress along ``ref``."""
    c = PALETTE.of(run.controller)
    name = LABELS.get(run.controller, run.controller)
    xy = run.log.xy
    ends = run.log.cycle_end_index
    ax_top.plot(xy[:, 0], xy[:, 1], "-", color=c, lw=THIN_LINE_WIDTH_PT, alpha=0.5)
    ax_top.plot(xy[ends, 0], xy[ends, 1], ".-", color=c, ms=4, label=f"{name} (cycle ends)")
    path = make_path(ref)
    s, prev = [], 0.0
    for p in xy[ends]:
        prev = project(path, p, s_hint_m=prev)
        s.append(prev)
    m = run.metrics
    ax_err.plot(
        s,
        cross_track_errors(xy[ends], ref) * 100,
        ".-",
        color=c,
        ms=4,
        label=f"{name}: RMSE {m.rmse_m * 100:.2f} cm, max {m.max_error_m * 100:.2f} cm",
    )


def _finish(ax_top: Any, ax_err: Any, ref: np.ndarray) -> None:
    """Aspect, labels, legends and titles of the two panels."""
    ax_top.set_xlabel("x [m]")
    ax_top.set_ylabel("y [m]")
    span = np.ptp(ref[:, :2], axis=0)
    if span.min() > 0.2 * span.max():
        ax_top.set_aspect("equal", adjustable="datalim")
        ax_top.set_title("top view")
    else:  # a straight line: stretch the cross-track axis to show the drift
        ax_top.set_title("top view (cross-track axis stretched)")
    ax_top.legend(loc="best")
    ax_err.set_xlabel("progress along the reference [m]")
    ax_err.set_ylabel("cross-track error [cm]")
    ax_err.legend(loc="upper left")
    ax_err.set_title("error at the end of each gait cycle")


def save_experiment_plot(
    runs: Sequence[ExperimentRun], path: str | os.PathLike[str], title: str | None = None
) -> Path:
    """Write :func:`experiment_figure` to ``path`` (PNG, atomically)."""
    fig = experiment_figure(runs, title)
    return write_figure(fig, path)
