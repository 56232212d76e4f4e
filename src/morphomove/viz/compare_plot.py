"""Figure of ``morphomove compare``: energy and time of each objective relative to the paper.

Left: energy / paper energy per scenario (one marker per objective, scenarios on the x axis,
sorted by the energy objective's ratio). Right: the same for time, on a log scale (flying is
an order of magnitude faster than walking). The line at 1 is the paper's Algorithm 1. The
marker's shape tells the objective, its colour the plan's modes: the walk colour for a plan
that only walks, the fly colour for one that flies (the colours of the plan and mission
figures, :data:`~morphomove.viz.style.PALETTE`). Built without pyplot (no backend is chosen
for the user) in the project's style (:mod:`morphomove.viz.style`).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from morphomove.viz.style import (
    PALETTE,
    SMALL_FONT_SIZE_PT,
    WIDE_IN,
    figure_style,
    figure_title,
    new_figure,
    write_figure,
)

__all__ = ["compare_figure", "save_compare_plot"]

MARKERS = {"energy": "o", "time": "s", "distance": "^"}
"""Marker of each objective's plans (``x`` for another registered objective)."""


def _ratios(payload: dict[str, Any], objective: str, key: str) -> np.ndarray:
    out = []
    for row in payload["scenarios"]:
        ref, r = row["results"]["paper"], row["results"].get(objective, {})
        if ref.get("status") == "ok" and r.get("status") == "ok":
            out.append(r[key] / ref[key])
        else:
            out.append(np.nan)
    return np.asarray(out, dtype=float)


def _mode_colours(payload: dict[str, Any], objective: str) -> list[str]:
    """Per scenario: the fly colour if ``objective``'s plan flies, else the walk colour."""
    colours = []
    for row in payload["scenarios"]:
        modes = row["results"].get(objective, {}).get("modes", [])
        colours.append(PALETTE.fly if "fly" in modes else PALETTE.walk)
    return colours


def compare_figure(payload: dict[str, Any]) -> Figure:
    """The figure for a ``compare --json`` payload."""
    objectives = [o for o in payload["objectives"] if o != "paper"]
    n = len(payload["scenarios"])
    order = np.arange(n)
    if "energy" in objectives:
        order = np.argsort(np.nan_to_num(_ratios(payload, "energy", "energy_j"), nan=np.inf))
    names = [payload["scenarios"][int(i)]["name"] for i in order]
    with figure_style():
        fig = new_figure(WIDE_IN)
        axes = fig.subplots(1, 2)
        for ax, key, label in (
            (axes[0], "energy_j", "energy / paper's energy [-]"),
            (axes[1], "time_s", "time / paper's time [-]"),
        ):
            for obj in objectives:
                colours = np.asarray(_mode_colours(payload, obj))[order]
                ax.scatter(
                    np.arange(n),
                    _ratios(payload, obj, key)[order],
                    c=list(colours),
                    marker=MARKERS.get(obj, "x"),
                    edgecolors="k",
                    linewidths=0.4,
                    alpha=0.85,
                    label=obj,
                    zorder=3,
                )
            ax.axhline(1.0, color=PALETTE.reference, lw=1.0)
            ax.set_xticks(np.arange(n), names, rotation=90, fontsize=SMALL_FONT_SIZE_PT - 1)
            ax.set_xlabel("scenario (sorted by energy-objective ratio)")
            ax.set_ylabel(label)
        axes[1].set_yscale("log")
        axes[0].legend(handles=_legend_handles(objectives), loc="best")
        mode = "with" if payload.get("shortcut", True) else "without"
        fig.suptitle(
            figure_title(
                "compare",
                f"{n} scenarios",
                f"objectives vs the paper's planner ({mode} shortcutting)",
            )
        )
    return fig


def _legend_handles(objectives: list[str]) -> list[Line2D]:
    """One entry per objective (its marker, neutral), the two mode colours, the paper's line."""
    handles = [
        Line2D([], [], ls="", marker=MARKERS.get(o, "x"), color="white", mec="k", label=o)
        for o in objectives
    ]
    handles += [
        Line2D([], [], ls="", marker="s", color=PALETTE.walk, label="plan walks only"),
        Line2D([], [], ls="", marker="s", color=PALETTE.fly, label="plan flies"),
        Line2D([], [], color=PALETTE.reference, lw=1.0, label="paper (Algorithm 1)"),
    ]
    return handles


def save_compare_plot(payload: dict[str, Any], path: str | os.PathLike[str]) -> Path:
    """Write :func:`compare_figure` to ``path`` atomically."""
    fig = compare_figure(payload)
    return write_figure(fig, path)
