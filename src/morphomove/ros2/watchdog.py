"""Pose staleness on a live robot: when to hold, when to give up (pure, no ROS).

A mission on the live graph decides from the motion-capture pose. The flight node refuses
motion once its pose is older than 0.5 s (facts file, "The real robot's control stack": the
``flight_controller`` row), and the mission side keeps the same bound:

* **fresh**: a pose arrived within :attr:`WatchdogParams.stale_s` (0.5 s): go on;
* **hold**: no pose for longer than that: walking, no new gait cycle is sent; flying, the
  setpoint stops advancing (position hold). One clear status line says so, and another when
  the pose is back (:meth:`PoseWatchdog.check` reports each change once);
* **lost**: still no pose :attr:`WatchdogParams.grace_s` after the last one (2.5 s): the robot
  did not answer. The mission ends ``aborted`` and the command exits 5
  (:class:`~morphomove.errors.RobotUnavailableError`, naming the stale topic).

The grace time is long enough to ride out a dropped second of mocap (a paused stream, a Wi-Fi
hiccup) and short enough that a robot killed mid-walk ends the mission within 5 s of its last
pose. Times are on whatever clock the caller feeds (the mission node's: sim time when the
robot runs lockstep, else the wall clock), as long as ``feed`` and ``check`` share it.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

__all__ = [
    "DEFAULT_WATCHDOG",
    "PoseWatchdog",
    "Staleness",
    "WatchdogParams",
    "WatchdogReport",
]


class Staleness(StrEnum):
    """How old the latest pose is (module docstring)."""

    FRESH = "fresh"
    HOLD = "hold"
    LOST = "lost"


@dataclass(frozen=True)
class WatchdogParams:
    """Bounds of the pose watchdog.

    Attributes
    ----------
    stale_s : no pose for longer than this [s] holds the robot (the flight node's own 0.5 s)
    grace_s : no pose for longer than this [s] after the last one ends the mission (exit 5);
        more than ``stale_s``
    """

    stale_s: float = 0.5
    grace_s: float = 2.5

    def __post_init__(self) -> None:
        if not 0.0 < self.stale_s < self.grace_s:
            raise ValueError(
                f"the watchdog needs 0 < stale_s < grace_s, got stale_s {self.stale_s}, "
                f"grace_s {self.grace_s}"
            )


DEFAULT_WATCHDOG = WatchdogParams()
"""0.5 s to hold, 2.5 s to give up."""


@dataclass(frozen=True)
class WatchdogReport:
    """One :meth:`PoseWatchdog.check`.

    Attributes
    ----------
    state : :class:`Staleness` now
    age_s : time since the last pose [s] (since the watch started when none came yet)
    changed : the state differs from the previous check's (say so once)
    line : a status line for a change (empty when nothing changed)
    """

    state: Staleness
    age_s: float
    changed: bool
    line: str


class PoseWatchdog:
    """Watches one pose topic: :meth:`feed` on every pose, :meth:`check` before each decision.

    Parameters
    ----------
    topic : the watched topic's name (named in the status lines and the abort)
    started_s : the clock when watching starts (the age before the first pose counts from it)
    params : :class:`WatchdogParams`
    """

    def __init__(
        self, topic: str, started_s: float, params: WatchdogParams = DEFAULT_WATCHDOG
    ) -> None:
        self.topic, self.params = topic, params
        self.last_s = float(started_s)
        self.state = Staleness.FRESH

    def feed(self, t_s: float) -> None:
        """A pose arrived at ``t_s`` (an older time than the last one is ignored)."""
        self.last_s = max(self.last_s, float(t_s))

    def restart(self, t_s: float) -> None:
        """Count the age from ``t_s`` again (after a wait that was not the robot's fault,
        e.g. planning), the state fresh."""
        self.last_s, self.state = float(t_s), Staleness.FRESH

    def age_s(self, now_s: float) -> float:
        """Time since the last pose [s] (never negative)."""
        return max(0.0, float(now_s) - self.last_s)

    def classify(self, now_s: float) -> Staleness:
        """The state at ``now_s`` without recording it."""
        age = self.age_s(now_s)
        if age > self.params.grace_s:
            return Staleness.LOST
        if age > self.params.stale_s:
            return Staleness.HOLD
        return Staleness.FRESH

    def check(self, now_s: float, doing: str = "walking") -> WatchdogReport:
        """The state at ``now_s``, recorded; ``doing`` names the activity in the status line
        (``walking``: no new gait cycle; ``flying``: position hold)."""
        state, age = self.classify(now_s), self.age_s(now_s)
        changed = state is not self.state
        self.state = state
        line = self._line(state, age, doing) if changed else ""
        return WatchdogReport(state, age, changed, line)

    def _line(self, state: Staleness, age: float, doing: str) -> str:
        hold = "position hold" if doing == "flying" else "holding: no new gait cycle"
        if state is Staleness.HOLD:
            return f"pose stale: no {self.topic} for {age:.2f} s; {hold}"
        if state is Staleness.LOST:
            return f"pose lost: no {self.topic} for {age:.2f} s (grace {self.params.grace_s} s)"
        return f"pose back on {self.topic}: {doing} on"

    def lost_message(self, now_s: float) -> str:
        """What the abort says: the stale topic and how long it has been silent."""
        return (
            f"the robot did not answer: no pose on {self.topic} for {self.age_s(now_s):.1f} s "
            f"(hold after {self.params.stale_s} s, abort after {self.params.grace_s} s)"
        )
