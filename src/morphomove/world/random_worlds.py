"""Seeded random scenarios for comparing planners: walls, gaps, pens, barriers and clutter.

Each generator returns a plain scenario mapping (the YAML contract), ready for
:func:`~morphomove.world.scenario.parse_scenario`; randomness comes only from the
:class:`numpy.random.Generator` passed in, so a seed fixes the whole suite.

Kinds
-----
``wall``
    One wall across the world with a door somewhere: walk through the door (a detour) or hop
    over the wall. The wall height varies, so hopping is sometimes cheap.
``gaps``
    Two parallel walls with doors at opposite ends: a long zig-zag walk or a short flight.
``pen``
    The start (or the goal) inside a closed pen with an open top: flying is unavoidable, and
    where to take off and land decides the cost.
``barrier``
    A wall across the whole world (as the paper's Fig. 4), plus a few boxes.
``clutter``
    Random boxes of random heights between start and goal.
"""

from __future__ import annotations

from typing import Any

import numpy as np

KINDS = ("wall", "gaps", "pen", "barrier", "clutter")
"""The kinds of random world, in suite order."""


def _box(lo: tuple[float, float, float], hi: tuple[float, float, float]) -> dict[str, Any]:
    return {
        "box": {
            "min": [round(float(v), 3) for v in lo],
            "max": [round(float(v), 3) for v in hi],
        }
    }


def _inside(p: tuple[float, float, float], boxes: list[dict[str, Any]], margin: float) -> bool:
    for b in boxes:
        lo, hi = b["box"]["min"], b["box"]["max"]
        if all(lo[a] - margin <= p[a] <= hi[a] + margin for a in range(2)) and lo[2] <= 0.0:
            return True
    return False


def _wall(
    rng: np.random.Generator,
    sx: float,
    sy: float,
    start: tuple[float, float],
    goal: tuple[float, float],
) -> list[dict[str, Any]]:
    """A wall across the world with one door."""
    boxes: list[dict[str, Any]] = []
    x = float(rng.uniform(0.35, 0.65) * sx)
    h = float(rng.uniform(0.4, 2.2))
    door_w = float(rng.uniform(0.6, 1.2))
    door_y = float(rng.uniform(0.0, sy - door_w))
    t = 0.2
    if door_y > 0.05:
        boxes.append(_box((x, 0.0, 0.0), (x + t, door_y, h)))
    if door_y + door_w < sy - 0.05:
        boxes.append(_box((x, door_y + door_w, 0.0), (x + t, sy, h)))
    return boxes


def _gaps(
    rng: np.random.Generator,
    sx: float,
    sy: float,
    start: tuple[float, float],
    goal: tuple[float, float],
) -> list[dict[str, Any]]:
    """Two walls, their doors at opposite sides."""
    boxes: list[dict[str, Any]] = []
    t = 0.2
    h = float(rng.uniform(0.6, 2.0))
    door = float(rng.uniform(0.6, 1.0))
    x1, x2 = float(0.33 * sx), float(0.66 * sx)
    boxes.append(_box((x1, 0.0, 0.0), (x1 + t, sy - door, h)))
    boxes.append(_box((x2, door, 0.0), (x2 + t, sy, h)))
    return boxes


def _pen(
    rng: np.random.Generator,
    sx: float,
    sy: float,
    start: tuple[float, float],
    goal: tuple[float, float],
) -> list[dict[str, Any]]:
    """A pen round the start or the goal, and a few blocks."""
    boxes: list[dict[str, Any]] = []
    cx, cy = start if rng.random() < 0.5 else goal
    half = float(rng.uniform(0.5, 0.9))
    h = float(rng.uniform(0.5, 1.5))
    t = 0.15
    lo_x, hi_x = max(0.0, cx - half), min(sx, cx + half)
    lo_y, hi_y = max(0.0, cy - half), min(sy, cy + half)
    boxes.append(_box((lo_x - t, lo_y - t, 0.0), (hi_x + t, lo_y, h)))
    boxes.append(_box((lo_x - t, hi_y, 0.0), (hi_x + t, hi_y + t, h)))
    boxes.append(_box((lo_x - t, lo_y, 0.0), (lo_x, hi_y, h)))
    boxes.append(_box((hi_x, lo_y, 0.0), (hi_x + t, hi_y, h)))
    for _ in range(int(rng.integers(0, 4))):
        bx, by = float(rng.uniform(2.0, sx - 2.0)), float(rng.uniform(0.0, sy - 1.0))
        boxes.append(_box((bx, by, 0.0), (bx + 0.8, by + 0.8, float(rng.uniform(0.3, 1.5)))))
    return boxes


def _barrier(
    rng: np.random.Generator,
    sx: float,
    sy: float,
    start: tuple[float, float],
    goal: tuple[float, float],
) -> list[dict[str, Any]]:
    """A barrier across the whole world and a few blocks."""
    boxes: list[dict[str, Any]] = []
    x = float(rng.uniform(0.35, 0.65) * sx)
    h = float(rng.uniform(0.5, 1.8))
    boxes.append(_box((x, 0.0, 0.0), (x + 0.3, sy, h)))
    for _ in range(int(rng.integers(1, 4))):
        bx, by = float(rng.uniform(1.5, sx - 2.0)), float(rng.uniform(0.0, sy - 1.0))
        w = float(rng.uniform(0.4, 1.2))
        boxes.append(_box((bx, by, 0.0), (bx + w, by + w, float(rng.uniform(0.3, 2.0)))))
    return boxes


def _clutter(
    rng: np.random.Generator,
    sx: float,
    sy: float,
    start: tuple[float, float],
    goal: tuple[float, float],
) -> list[dict[str, Any]]:
    """Blocks scattered between start and goal."""
    boxes: list[dict[str, Any]] = []
    for _ in range(int(rng.integers(6, 16))):
        bx = float(rng.uniform(1.8, sx - 2.2))
        by = float(rng.uniform(0.0, sy - 0.4))
        w, d = float(rng.uniform(0.3, 1.5)), float(rng.uniform(0.3, 1.5))
        boxes.append(_box((bx, by, 0.0), (bx + w, by + d, float(rng.uniform(0.3, 2.5)))))
    return boxes


_KIND_BOXES = {
    "wall": _wall,
    "gaps": _gaps,
    "pen": _pen,
    "barrier": _barrier,
    "clutter": _clutter,
}
"""The obstacles of each kind of world (drawn from ``rng`` after the size, start and goal)."""


def random_scenario(
    rng: np.random.Generator,
    kind: str,
    name: str | None = None,
    resolution_m: float = 0.1,
) -> dict[str, Any]:
    """One random scenario mapping of ``kind`` (see the module docstring).

    Parameters
    ----------
    rng : numpy.random.Generator
    kind : one of :data:`KINDS`
    name : str, optional
        ``name:`` of the scenario (default ``random-<kind>``).
    resolution_m : float
        Cell size [m].

    Raises
    ------
    ValueError
        For an unknown kind.
    """
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {', '.join(KINDS)}, got {kind!r}")
    sx = float(rng.uniform(6.0, 12.0))
    sy = float(rng.uniform(4.0, 8.0))
    sz = 3.0
    # whole cells only: a last cell sticking out of the world would put cell centres outside it
    sx = round(round(sx / resolution_m) * resolution_m, 6)
    sy = round(round(sy / resolution_m) * resolution_m, 6)
    start = (round(float(rng.uniform(0.5, 1.5)), 2), round(float(rng.uniform(0.5, sy - 0.5)), 2))
    goal = (
        round(float(rng.uniform(sx - 1.5, sx - 0.5)), 2),
        round(float(rng.uniform(0.5, sy - 0.5)), 2),
    )
    boxes = _KIND_BOXES[kind](rng, sx, sy, start, goal)
    # keep start and goal clear of every box (pens keep theirs inside by construction)
    boxes = [
        b
        for b in boxes
        if not _inside((start[0], start[1], 0.0), [b], 0.25)
        and not _inside((goal[0], goal[1], 0.0), [b], 0.25)
    ]
    return {
        "name": name or f"random-{kind}",
        "description": f"seeded random {kind} world",
        "world": {
            "size_m": [sx, sy, sz],
            "resolution_m": resolution_m,
            "obstacles": boxes,
        },
        "start": [start[0], start[1], 0.0],
        "goal": [goal[0], goal[1], 0.0],
    }


def random_suite(count: int, seed: int = 0, resolution_m: float = 0.1) -> list[dict[str, Any]]:
    """``count`` random scenarios cycling through :data:`KINDS`, from one seed.

    Names are ``random-<kind>-<index>``; the same ``(count, seed)`` gives the same suite.
    """
    rng = np.random.default_rng(seed)
    out = []
    for n in range(count):
        kind = KINDS[n % len(KINDS)]
        out.append(random_scenario(rng, kind, f"random-{kind}-{n:02d}", resolution_m))
    return out
