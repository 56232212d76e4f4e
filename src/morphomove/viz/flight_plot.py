"""Figure of a flight experiment (``morphomove experiment flight-* --plot``).

Left: the 3D position error ``|p - p_ref(t)|`` of every true sample against time, in
centimetres, one line per flight controller (RMSE and max in the legend). Right: the rotor
thrusts each controller commanded (the last command before each sample), one thin line per
rotor in the controller's colour, with the rotors' limits as grey lines. A reach
(``flight-reach``) is shaded in both panels. Built without pyplot in the project's style
(:mod:`morphomove.viz.style`); written atomically.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from morphomove.mission.flight_experiments import FlightExperimentRun
from morphomove.viz.style import (
    PALETTE,
    SERIES,
    THIN_LINE_WIDTH_PT,
    WIDE_IN,
    figure_style,
    figure_title,
    new_figure,
    write_figure,
)

__all__ = ["flight_figure", "save_flight_plot"]


def _colour(controller: str, i: int) -> str:
    return PALETTE.of(controller) or SERIES[i % len(SERIES)]


def flight_figure(runs: Sequence[FlightExperimentRun], title: str | None = None) -> Figure:
    """Position error over time and rotor thrusts of every run (module docstring); ``title``
    replaces the second line of the figure's title."""
    r0 = runs[0]
    with figure_style():
        fig = new_figure(WIDE_IN)
        ax_err, ax_thr = fig.subplots(1, 2)
        for i, run in enumerate(runs):
            c = _colour(run.controller, i)
            t = np.array([p.t_s for p in run.poses])
            m = run.metrics
            ax_err.plot(
                t,
                run.errors_m * 100,
                "-",
                color=c,
                label=f"{run.controller}: RMSE {m.rmse_m * 100:.2f} cm, "
                f"max {m.max_error_m * 100:.2f} cm ({run.status.value})",
            )
            if run.thrusts_n.size:
                lines = ax_thr.plot(t, run.thrusts_n, "-", color=c, lw=THIN_LINE_WIDTH_PT)
                lines[0].set_label(f"{run.controller} (each rotor)")
        for ax in (ax_err, ax_thr):
            if r0.reach_window_s is not None:
                ax.axvspan(*r0.reach_window_s, color=PALETTE.aux, alpha=0.4, label="reach")
            ax.set_xlabel("time [s]")
        ax_thr.axhline(0.0, color=PALETTE.edge, lw=THIN_LINE_WIDTH_PT)
        if r0.thrust_max_n > 0:
            ax_thr.axhline(
                r0.thrust_max_n, color=PALETTE.edge, lw=THIN_LINE_WIDTH_PT, label="thrust limit"
            )
        ax_err.set_ylabel("position error [cm] (true pose, every sample)")
        ax_err.set_title("position error against the reference")
        ax_err.legend(loc="upper right")
        ax_thr.set_ylabel("rotor thrust command [N]")
        ax_thr.set_title("rotor commands")
        ax_thr.legend(loc="upper right")
        detail = title or f"{r0.sim} plant, seed {r0.seed}, disturbance {r0.disturbance}"
        fig.suptitle(figure_title("experiment", r0.name, detail))
    return fig


def save_flight_plot(
    runs: Sequence[FlightExperimentRun], path: str | os.PathLike[str], title: str | None = None
) -> Path:
    """Write :func:`flight_figure` to ``path`` (PNG, atomically)."""
    fig = flight_figure(runs, title)
    return write_figure(fig, path)
