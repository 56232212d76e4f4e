"""The figure style shared by every command's plot: sizes, fonts, line widths, colours, grid,
legend, resolution and the title format, so that figures put side by side (a paper, the docs)
read as one set.

Colours have fixed meanings (:data:`PALETTE`): a walk segment is the same blue in the plan,
mission and compare figures, the MPC run the same green in the experiment figure wherever it
appears. The hues are Okabe and Ito's colour-blind-safe set (M. Okabe, K. Ito, "Color
Universal Design", 2008; the palette recommended by B. Wong, Nature Methods 8:441, 2011), which
stays distinguishable under protanopia, deuteranopia and tritanopia and in greyscale print by
lightness; obstacles are neutral greys so that they never compete with a meaning. Series that
are only "different" (the four limbs, two joint angles) take :data:`SERIES`, the same hues in
a fixed order.

The style is applied through :func:`figure_style`, a ``matplotlib.rc_context``: every figure
function builds (and every ``save_*`` function writes) its figure inside it, so importing or
using :mod:`morphomove.viz` never changes the caller's global ``matplotlib.rcParams``.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, fields
from pathlib import Path
from types import MappingProxyType
from typing import Any

import matplotlib
from cycler import cycler
from matplotlib.figure import Figure

from morphomove.io import write_atomic

__all__ = [
    "DPI",
    "FONT_SIZE_PT",
    "GRID_ALPHA",
    "LEGEND_FONT_SIZE_PT",
    "LINE_WIDTH_PT",
    "PALETTE",
    "RC",
    "SERIES",
    "SINGLE_IN",
    "SMALL_FONT_SIZE_PT",
    "SUPTITLE_FONT_SIZE_PT",
    "THICK_LINE_WIDTH_PT",
    "THIN_LINE_WIDTH_PT",
    "TITLE_FONT_SIZE_PT",
    "WIDE_IN",
    "WIDE_TALL_IN",
    "Palette",
    "figure_style",
    "figure_title",
    "new_figure",
    "save_figure",
    "write_figure",
]


@dataclass(frozen=True)
class Palette:
    """Colours with one meaning each (lower-case ``#rrggbb``, as ``matplotlib.colors.to_hex``
    writes them; Okabe-Ito hues, neutral greys).

    Attributes
    ----------
    walk, fly : a walk / fly segment (planned or executed; also the compare figure's plans
        that only walk / that fly)
    mpc, open_loop : the walk controller with MPC and without it (the paper's Table III)
    reference : the planned path / the reference a controller follows (drawn dashed)
    event : take-off and landing markers (told apart by their shape, ^ and v)
    obstacle : known obstacles (their fill), and the ground under the leg
    edge : outlines (of obstacles) and marks that are not data: joint limits, sub-step starts
    hidden : obstacles not on the map until sighted, and the sightings
    start, goal : the start (o) and goal (*) markers
    failure : where a failed mission ended (X)
    aux : secondary traces behind the main ones (every sample under the cycle ends), shaded
        phases of a schedule
    workspace : the reachable part of the leg plane (a light fill)
    stance, swing : a foot on the ground (the walk's blue: it carries the walk) and in the air
        (gait figures, which show no obstacle, hence the hidden obstacles' purple is free)
    """

    walk: str = "#0072b2"  # Okabe-Ito blue
    fly: str = "#d55e00"  # Okabe-Ito vermillion
    mpc: str = "#009e73"  # Okabe-Ito bluish green
    open_loop: str = "#e69f00"  # Okabe-Ito orange
    reference: str = "#000000"  # black
    event: str = "#000000"  # black
    obstacle: str = "#999999"  # neutral grey
    edge: str = "#4d4d4d"  # dark grey
    hidden: str = "#cc79a7"  # Okabe-Ito reddish purple
    start: str = "#56b4e9"  # Okabe-Ito sky blue
    goal: str = "#f0e442"  # Okabe-Ito yellow (with a black edge)
    failure: str = "#000000"  # black X on a white-edged marker: reads over any segment colour
    aux: str = "#bbbbbb"  # light grey
    workspace: str = "#dde8f3"  # a very light tint of the walk blue
    stance: str = "#0072b2"  # Okabe-Ito blue
    swing: str = "#cc79a7"  # Okabe-Ito reddish purple

    def of(self, name: str) -> str | None:
        """The colour of a mode (``"walk"``, ``"fly"``) or controller (``"mpc"``,
        ``"open-loop"``) by its name in the results, ``None`` for a name without one (a
        registered controller of the user's: matplotlib's colour cycle picks)."""
        return _BY_NAME.get(name)


PALETTE = Palette()
"""The project's colours (:class:`Palette`)."""

_BY_NAME = MappingProxyType(
    {f.name.replace("_", "-"): getattr(PALETTE, f.name) for f in fields(Palette)}
)

SERIES = ("#0072b2", "#009e73", "#d55e00", "#cc79a7", "#e69f00", "#56b4e9", "#000000")
"""Colour cycle of series that carry no fixed meaning (limbs, joint angles), Okabe-Ito order."""

SINGLE_IN = (6.5, 4.8)
"""Size of a one-panel figure [in] (half a page width at the default :data:`DPI`)."""

WIDE_IN = (13.0, 5.2)
"""Size of a figure of two or three panels side by side [in]."""

WIDE_TALL_IN = (13.0, 6.6)
"""Size of a wide figure with a second row (the plan's altitude profile, the schedule) [in]."""

DPI = 130
"""Resolution of every written figure [dots per inch]: a wide figure is 1690 px across."""

FONT_SIZE_PT = 9.0
"""Axis labels and tick labels [pt]."""

TITLE_FONT_SIZE_PT = 10.0
"""Panel titles [pt]."""

SUPTITLE_FONT_SIZE_PT = 12.0
"""The figure's title (:func:`figure_title`) [pt]."""

LEGEND_FONT_SIZE_PT = 8.0
"""Legend entries [pt]."""

SMALL_FONT_SIZE_PT = 7.0
"""Annotations in the data (obstacle heights, sighting times, phases) [pt]."""

LINE_WIDTH_PT = 1.5
"""Data lines [pt]."""

THIN_LINE_WIDTH_PT = 0.7
"""Secondary lines: every sample, obstacle edges, limits [pt]."""

THICK_LINE_WIDTH_PT = 2.2
"""The line a figure is about (a planned route, the foot loop) [pt]."""

GRID_ALPHA = 0.3
"""Opacity of the grid lines (drawn on every 2D panel)."""

RC: MappingProxyType[str, Any] = MappingProxyType(
    {
        "figure.figsize": WIDE_IN,
        "figure.dpi": 100,  # on screen; files use DPI
        "figure.titlesize": SUPTITLE_FONT_SIZE_PT,
        "savefig.dpi": DPI,
        "font.size": FONT_SIZE_PT,
        "axes.titlesize": TITLE_FONT_SIZE_PT,
        "axes.labelsize": FONT_SIZE_PT,
        "xtick.labelsize": FONT_SIZE_PT,
        "ytick.labelsize": FONT_SIZE_PT,
        "legend.fontsize": LEGEND_FONT_SIZE_PT,
        "legend.loc": "best",
        "legend.framealpha": 0.85,
        "lines.linewidth": LINE_WIDTH_PT,
        "lines.markersize": 6.0,
        "axes.prop_cycle": cycler(color=list(SERIES)),
        "axes.grid": True,
        "grid.alpha": GRID_ALPHA,
        "grid.linewidth": 0.6,
        "image.cmap": "viridis",
    }
)
"""The rc settings :func:`figure_style` applies (a read-only mapping)."""


@contextmanager
def figure_style() -> Iterator[None]:
    """Apply the project's style (:data:`RC`) to what is built or saved inside the block;
    the caller's ``matplotlib.rcParams`` are restored on leaving it, also on an error."""
    rc: Any = dict(RC)  # matplotlib types the keys as a Literal of every rc name
    with matplotlib.rc_context(rc):
        yield


def new_figure(size_in: tuple[float, float] = WIDE_IN) -> Figure:
    """A figure of ``size_in`` [in] with constrained layout, built without pyplot (no backend
    is chosen for the user); call inside :func:`figure_style`."""
    return Figure(figsize=size_in, layout="constrained")


def figure_title(command: str, subject: str, detail: str | None = None) -> str:
    """The title every figure carries: ``"<command>: <subject>"`` (the scenario's name, or
    what the figure is of), and ``detail`` on a second line."""
    head = f"{command}: {subject}"
    return head if not detail else f"{head}\n{detail}"


def save_figure(fig: Figure, path: Path) -> None:
    """Write ``fig`` to ``path`` (format by suffix) at :data:`DPI`, inside the style (what
    matplotlib reads at drawing time, e.g. the layout's padding, is the project's too)."""
    with figure_style():
        fig.savefig(path, dpi=DPI)


def write_figure(fig: Figure, path: str | os.PathLike[str]) -> Path:
    """:func:`save_figure` to ``path`` whole or not at all (:func:`morphomove.io.write_atomic`);
    the path written."""
    return write_atomic(path, lambda tmp: save_figure(fig, tmp))
