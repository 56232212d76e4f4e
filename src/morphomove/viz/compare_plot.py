"""Figure of ``morphomove compare``: energy and time of each objective relative to the paper.

Left: energy / paper energy per scenario (one marker per objective, scenarios on the x axis,
sorted by the energy objective's ratio). Right: the same for time, on a log scale (flying is
an order of magnitude faster than walking). The line at 1 is the paper's Algorithm 1.
Built without pyplot, so no backend is chosen for the user.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from morphomove.io import write_atomic

__all__ = ["compare_figure", "save_compare_plot"]

MARKERS = {"energy": "o", "time": "s", "distance": "^"}


def _ratios(payload: dict[str, Any], objective: str, key: str) -> np.ndarray:
    out = []
    for row in payload["scenarios"]:
        ref, r = row["results"]["paper"], row["results"].get(objective, {})
        if ref.get("status") == "ok" and r.get("status") == "ok":
            out.append(r[key] / ref[key])
        else:
            out.append(np.nan)
    return np.asarray(out, dtype=float)


def compare_figure(payload: dict[str, Any]) -> Figure:
    """The figure for a ``compare --json`` payload."""
    objectives = [o for o in payload["objectives"] if o != "paper"]
    n = len(payload["scenarios"])
    order = np.arange(n)
    if "energy" in objectives:
        order = np.argsort(np.nan_to_num(_ratios(payload, "energy", "energy_j"), nan=np.inf))
    fig = Figure(figsize=(12, 4.5), constrained_layout=True)
    axes = fig.subplots(1, 2)
    for ax, key, label in (
        (axes[0], "energy_j", "energy / paper"),
        (axes[1], "time_s", "time / paper"),
    ):
        for obj in objectives:
            ax.plot(
                np.arange(n),
                _ratios(payload, obj, key)[order],
                MARKERS.get(obj, "x"),
                label=obj,
                alpha=0.8,
            )
        ax.axhline(1.0, color="k", lw=1, label="paper (Algorithm 1)")
        names = [payload["scenarios"][int(i)]["name"] for i in order]
        ax.set_xticks(np.arange(n), names, rotation=90, fontsize=6)
        ax.set_xlabel("scenario (sorted by energy-objective ratio)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[1].set_yscale("log")
    axes[0].legend(loc="best")
    mode = "with" if payload.get("shortcut", True) else "without"
    fig.suptitle(f"{n} scenarios, objectives vs the paper's planner ({mode} shortcutting)")
    return fig


def save_compare_plot(payload: dict[str, Any], path: str | os.PathLike[str]) -> Path:
    """Write :func:`compare_figure` to ``path`` atomically."""
    fig = compare_figure(payload)

    def _write(tmp: Path) -> None:
        fig.savefig(tmp, dpi=110)

    return write_atomic(path, _write)
