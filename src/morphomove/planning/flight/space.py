"""OMPL's state space over the world and its exact validity checks.

OMPL plans in ``[0, X] x [0, Y] x [z_min, Z]`` (a ``RealVectorStateSpace(3)``; ``z_min`` is the
lowest flight altitude, one cell edge above the ground): states are valid when free of every
grown box (boundary included, :meth:`BoxIndex.point_free`), motions when the segment enters no
box (:meth:`BoxIndex.segment_free`, exact: a custom ``MotionValidator``, no sampling along the
motion).
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np
from numpy.typing import NDArray

from morphomove.errors import ScenarioError
from morphomove.world.spatial import BoxIndex

__all__ = ["require_ompl", "space_information", "state", "xyz"]


def require_ompl() -> Any:
    """Import OMPL's Python bindings (``ompl.base``, ``ompl.geometric``, ``ompl.util``).

    Raises
    ------
    ScenarioError
        On key ``planner.flight`` when OMPL is not installed.
    """
    try:
        import ompl  # noqa: F401 - the package, for the submodules below
        from ompl import base, geometric, util
    except ImportError:
        raise ScenarioError(
            "a sampling-based flight planner needs OMPL, which is not installed; install it "
            "with `pip install morphomove[aerial]` (or `pip install ompl`), or use "
            "flight: astar",
            "planner.flight",
        ) from None
    util.setLogLevel(util.LOG_NONE)
    return base, geometric, util


@functools.cache
def _motion_class(base: Any) -> Any:
    """The exact motion validator as a subclass of OMPL's, defined once per process: nanobind
    reports instances of Python subclasses still alive at exit as leaks, and classes defined
    per call live in reference cycles that only the garbage collector frees."""

    class ExactMotion(base.MotionValidator):
        """Motions checked exactly: the segment enters no grown box."""

        def __init__(self, si: Any, index: BoxIndex) -> None:
            super().__init__(si)
            self.index = index

        def checkMotion(self, a: Any, b: Any, *rest: Any) -> bool:
            return self.index.segment_free(xyz(a), xyz(b))

    return ExactMotion


def xyz(s: Any) -> NDArray[np.float64]:
    """An OMPL 3D state as a ``(3,)`` array [m]."""
    return np.array([s[0], s[1], s[2]])


def state(space: Any, p: NDArray[np.float64]) -> Any:
    """A new state of ``space`` at ``p`` (3,) [m]."""
    s = space.allocState()
    s[0], s[1], s[2] = float(p[0]), float(p[1]), float(p[2])
    return s


def space_information(
    base: Any, index: BoxIndex, size_m: tuple[float, float, float], z_min_m: float
) -> tuple[Any, Any]:
    """``(space, si)``: the state space ``[0, X] x [0, Y] x [z_min, Z]`` [m] and its space
    information with the exact state and motion checks against ``index``, set up."""
    space = base.RealVectorStateSpace(3)
    bounds = base.RealVectorBounds(3)
    for axis, (low, high) in enumerate(((0.0, size_m[0]), (0.0, size_m[1]), (z_min_m, size_m[2]))):
        bounds.setLow(axis, low)
        bounds.setHigh(axis, high)
    space.setBounds(bounds)
    si = base.SpaceInformation(space)

    def valid(s: Any) -> bool:
        return index.point_free(xyz(s))

    si.setStateValidityChecker(valid)
    si.setMotionValidator(_motion_class(base)(si, index))
    si.setup()
    return space, si
