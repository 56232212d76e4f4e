"""Figure of ``morphomove experiment ablation``: the sideways drift each disturbance cause gives
alone.

One horizontal bar per row of the table (the ideal plant, every cause on, then each cause
alone, sorted by its RMSE), the bar the mean cycle-end cross-track RMSE over the seeds and the
whisker its standard deviation, the max error as a marker beside it; one group of bars per
controller, in the controllers' colours of the experiment figure
(:data:`~morphomove.viz.style.PALETTE`). Built without pyplot in the project's style.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from morphomove.viz.style import (
    PALETTE,
    SERIES,
    SINGLE_IN,
    figure_style,
    figure_title,
    new_figure,
    write_figure,
)

__all__ = ["ablation_figure", "save_ablation_plot"]


def ablation_figure(payload: dict[str, Any]) -> Figure:
    """The figure for an ``experiment ablation --json`` payload."""
    rows: dict[str, dict[str, Any]] = payload["rows"]
    controllers: list[str] = payload["controllers"]
    first = controllers[0]
    fixed = [r for r in ("none", "all") if r in rows]
    causes = sorted(
        (r for r in rows if r not in fixed), key=lambda r: rows[r][first]["rmse_m"]["mean"]
    )
    order = [*fixed, *causes]
    y = np.arange(len(order))[::-1]
    height = 0.8 / len(controllers)
    with figure_style():
        fig = new_figure((SINGLE_IN[0] * 1.3, max(SINGLE_IN[1], 0.32 * len(order) + 1.5)))
        ax = fig.add_subplot()
        for k, ctl in enumerate(controllers):
            colour = PALETTE.of(ctl) or SERIES[k % len(SERIES)]
            mean = np.array([rows[r][ctl]["rmse_m"]["mean"] for r in order]) * 100
            std = np.array([rows[r][ctl]["rmse_m"]["std"] for r in order]) * 100
            worst = np.array([rows[r][ctl]["max_error_m"]["mean"] for r in order]) * 100
            yk = y + (len(controllers) - 1 - 2 * k) * height / 2
            ax.barh(yk, mean, height=height, xerr=std, color=colour, label=f"{ctl}: RMSE")
            ax.plot(worst, yk, ls="", marker="|", ms=9, color=PALETTE.reference)
        ax.plot([], [], ls="", marker="|", ms=9, color=PALETTE.reference, label="max (mean)")
        ax.set_yticks(y, [f"{r} (alone)" if r in causes else r for r in order])
        ax.set_xlabel("sideways error at the gait-cycle ends [cm] (mean ± std over the seeds)")
        ax.legend(loc="lower right")
        ax.grid(True, axis="x")
        seeds = payload["seeds"]
        fig.suptitle(
            figure_title(
                "experiment",
                "ablation",
                f"straight line, {payload['sim']} plant, disturbance {payload['disturbance']}, "
                f"{payload['sensor']} sensing, seeds {seeds[0]}-{seeds[-1]}",
            )
        )
    return fig


def save_ablation_plot(payload: dict[str, Any], path: str | os.PathLike[str]) -> Path:
    """Write :func:`ablation_figure` to ``path`` atomically."""
    fig = ablation_figure(payload)
    return write_figure(fig, path)
