"""How a run ended: one named status shared by plants, the mission runner and the CLI."""

from __future__ import annotations

from enum import StrEnum


class ExitStatus(StrEnum):
    """The end of a mission or experiment run (``"status"`` in the JSON outputs)."""

    REACHED = "reached"
    """The goal was reached within tolerance."""
    NO_PATH = "no_path"
    """The planner found no route, not even by flying."""
    FELL = "fell"
    """The body tilted beyond the fall limit (twin)."""
    DIVERGED = "diverged"
    """NaN or exploding state in the simulation."""
    COLLIDED = "collided"
    """The robot touched an obstacle."""
    TIMED_OUT = "timed_out"
    """The run exceeded its time budget."""
    CONTROL_FAILED = "control_failed"
    """A controller could not produce a command."""
    MISSED_GOAL = "missed_goal"
    """An open-loop walk executed all its commands but ended away from the goal."""
    ABORTED = "aborted"
    """The run was stopped before its end: a live robot stopped answering (its pose or
    executor fell silent), stood away from the start, or the user interrupted it."""

    @property
    def ok(self) -> bool:
        """True only for :attr:`REACHED`."""
        return self is ExitStatus.REACHED
