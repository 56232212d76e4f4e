"""Figure of a path-following experiment, with and without MPC in one figure (paper Figs. 7-8).

Left: top view of the reference and of each controller's trajectory (every sample, thin: the
gait's zig-zag; cycle ends as dots). Right: cross-track error at the cycle ends against the
progress along the reference, in centimetres, with the RMSE and max error in the legend.
Built without pyplot (no backend is chosen for the user); written atomically.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from morphomove.control.reference import make_path, project
from morphomove.io import write_atomic
from morphomove.mission.experiments import ExperimentRun
from morphomove.mission.metrics import cross_track_errors

__all__ = ["experiment_figure", "save_experiment_plot"]

COLOURS = {"mpc": "tab:blue", "open-loop": "tab:orange"}
LABELS = {"mpc": "with MPC", "open-loop": "without MPC"}


def experiment_figure(runs: Sequence[ExperimentRun], title: str | None = None) -> Figure:
    """Trajectory vs reference and error along the path for every run."""
    fig = Figure(figsize=(13, 5.2))
    (ax_top, ax_err) = fig.subplots(1, 2)
    ref = runs[0].reference_m
    ax_top.plot(ref[:, 0], ref[:, 1], "k--", lw=1.5, label="reference")
    path = make_path(ref)
    for run in runs:
        c = COLOURS.get(run.controller)
        xy = run.log.xy
        ends = run.log.cycle_end_index
        ax_top.plot(xy[:, 0], xy[:, 1], "-", color=c, lw=0.6, alpha=0.5)
        ax_top.plot(
            xy[ends, 0],
            xy[ends, 1],
            ".-",
            color=c,
            ms=4,
            lw=1.2,
            label=f"{LABELS.get(run.controller, run.controller)} (cycle ends)",
        )
        e = cross_track_errors(xy[ends], ref)
        s, prev = [], 0.0
        for p in xy[ends]:
            prev = project(path, p, s_hint_m=prev)
            s.append(prev)
        m = run.metrics
        ax_err.plot(
            s,
            e * 100,
            ".-",
            color=c,
            ms=4,
            label=(
                f"{LABELS.get(run.controller, run.controller)}: RMSE {m.rmse_m * 100:.2f} cm, "
                f"max {m.max_error_m * 100:.2f} cm"
            ),
        )
    ax_top.set_xlabel("x [m]")
    ax_top.set_ylabel("y [m]")
    span = np.ptp(ref[:, :2], axis=0)
    if span.min() > 0.2 * span.max():
        ax_top.set_aspect("equal", adjustable="datalim")
    else:  # a straight line: stretch the cross-track axis to show the drift
        ax_top.set_title("top view (cross-track axis stretched)")
    ax_top.grid(True, alpha=0.3)
    ax_top.legend(loc="best", fontsize=8)
    if not ax_top.get_title():
        ax_top.set_title("top view")
    ax_err.set_xlabel("progress along the reference [m]")
    ax_err.set_ylabel("cross-track error [cm]")
    ax_err.grid(True, alpha=0.3)
    ax_err.legend(loc="upper left", fontsize=8)
    ax_err.set_title("error at the end of each gait cycle")
    r0 = runs[0]
    fig.suptitle(
        title or f"{r0.name}: {r0.sim} plant, seed {r0.seed}, disturbance {r0.disturbance}"
    )
    fig.tight_layout()
    return fig


def save_experiment_plot(
    runs: Sequence[ExperimentRun], path: str | os.PathLike[str], title: str | None = None
) -> Path:
    """Write :func:`experiment_figure` to ``path`` (PNG, atomically)."""
    fig = experiment_figure(runs, title)
    return write_atomic(path, lambda tmp: fig.savefig(tmp, dpi=110))
