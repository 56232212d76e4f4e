"""Figure of ``morphomove sweep --plot``: the headline metric against a swept parameter.

The x axis is the first swept key whose values are all numbers (else the first key, its
values as categories). One line per controller (walk sweeps; its colour, where it has one, from
:data:`~morphomove.viz.style.PALETTE`) and per value of the other swept keys (a line style and
marker each): the marker is the mean over the cell's completed trials, the band its 25th to
75th percentile. Walk metrics in metres are shown in cm. Built without pyplot in the project's
style."""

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

__all__ = ["save_sweep_plot", "sweep_figure"]

STYLES = ("-", "--", ":", "-.")
"""Line styles telling apart the values of the other swept keys (the colour is the
controller's)."""
MARKERS = ("o", "s", "^", "D", "v", "P")
"""Markers, cycled with :data:`STYLES`."""


def _numeric(values: list[Any]) -> bool:
    return all(isinstance(v, int | float) and not isinstance(v, bool) for v in values)


def sweep_figure(summary: dict[str, Any], metric: str | None = None) -> Figure:
    """The figure of a sweep's ``summary.json`` document (``metric``: default its own)."""
    metric = metric or summary["metric"]
    keys: list[str] = summary["keys"]
    cells: list[dict[str, Any]] = summary["cells"]
    x_key = next((k for k in keys if _numeric([c["params"][k] for c in cells])), None)
    if x_key is None and keys:
        x_key = keys[0]
    others = [k for k in keys if k != x_key]
    scale, unit = (100.0, "cm") if metric.endswith("_m") else (1.0, "")
    lines: dict[tuple[Any, ...], list[dict[str, Any]]] = {}
    for c in cells:
        label = (c["controller"], *(str(c["params"][k]) for k in others))
        lines.setdefault(label, []).append(c)
    controllers = list(dict.fromkeys(label[0] for label in lines))
    variants = list(dict.fromkeys(label[1:] for label in lines))
    categories: list[str] = []
    if x_key is not None and not _numeric([c["params"][x_key] for c in cells]):
        categories = list(dict.fromkeys(str(c["params"][x_key]) for c in cells))
    with figure_style():
        fig = new_figure((SINGLE_IN[0] * 1.3, SINGLE_IN[1]))
        ax = fig.add_subplot()
        for label, these in lines.items():
            pts = [c for c in these if metric in c["metrics"]]
            if not pts:
                continue
            if x_key is None:
                x = np.zeros(len(pts))
            elif categories:
                x = np.array([categories.index(str(c["params"][x_key])) for c in pts], float)
            else:
                x = np.array([float(c["params"][x_key]) for c in pts])
            order = np.argsort(x, kind="stable")
            stats = [pts[i]["metrics"][metric] for i in order]
            mean = np.array([s["mean"] for s in stats]) * scale
            lo = np.array([s["p25"] for s in stats]) * scale
            hi = np.array([s["p75"] for s in stats]) * scale
            ci = controllers.index(label[0])
            colour = PALETTE.of(label[0]) or SERIES[ci % len(SERIES)]
            vi = variants.index(label[1:])
            style = STYLES[vi % len(STYLES)]
            marker = MARKERS[vi % len(MARKERS)]
            name = ", ".join(
                [
                    *([label[0]] if label[0] else []),
                    *(f"{o}={v}" for o, v in zip(others, label[1:], strict=True)),
                ]
            )
            ax.plot(x[order], mean, ls=style, marker=marker, color=colour, label=name or metric)
            ax.fill_between(x[order], lo, hi, color=colour, alpha=0.15, linewidth=0)
        if categories:
            ax.set_xticks(range(len(categories)), categories)
        ax.set_xlabel(x_key or "cell")
        ax.set_ylabel(f"{metric} [{unit}] (mean; band: 25-75 %)" if unit else f"{metric} (mean)")
        if len(lines) > 1 or (lines and next(iter(lines))[0]):
            ax.legend()
        what = summary.get("experiment") or summary.get("scenario") or ""
        fig.suptitle(
            figure_title(
                "sweep",
                f"{summary['kind']} {what}".strip(),
                f"{summary['trials']} trials, {summary['failed']} failed, "
                f"{summary['seeds']} seeds per cell (root seed {summary['seed']})",
            )
        )
    return fig


def save_sweep_plot(
    summary: dict[str, Any], path: str | os.PathLike[str], metric: str | None = None
) -> Path:
    """Write :func:`sweep_figure` to ``path`` atomically."""
    fig = sweep_figure(summary, metric)
    return write_figure(fig, path)
