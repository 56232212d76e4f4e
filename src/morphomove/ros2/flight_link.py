"""What the mission says to the flight node and reads back from it (pure, no ROS).

The flight node (facts file, "The real robot's control stack", the ``flight_controller`` row)
takes GUIDED-mode position setpoints at 20 Hz, refuses motion above 0.5 m/s or outside its
fence box, and reports its state on ``/state_info`` at 2 Hz. This module holds the mission
side of that conversation:

* :func:`setpoint_track`: the planned flight path as setpoints every ``1 / rate`` seconds at a
  constant speed below the node's limit, from where the robot is;
* :func:`fence_json`: the world's box as the ``bounds_unity`` JSON, sent before arming (the
  keys the flight node reads, ``min``, ``max``, ``margin``:
  :meth:`~morphomove.ros2.fence.Fence.from_json`);
* :func:`parse_state_info`: a ``/state_info`` message as a :class:`FlightStatus`, whether the
  node sends JSON (the twin's flight node: ``armed``, ``mode``, ``grounded``, ``operation``,
  ``flight``, ``last_event``; or ``state``, ``flying``, ``refusal``) or, as the authors' older
  node does, the bare state word (``arm done``, ``takeoff done``, ``hover``, ``land done``).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "FLIGHT_SPEED_M_S",
    "SETPOINT_RATE_HZ",
    "FlightStatus",
    "fence_json",
    "parse_state_info",
    "setpoint_track",
]

SETPOINT_RATE_HZ = 20.0
"""Setpoints per second, as the flight node streams them to the autopilot."""

FLIGHT_SPEED_M_S = 0.4
"""The speed of the setpoint track [m/s]: below the flight node's 0.5 m/s limit, with room
for the autopilot's lag."""


def setpoint_track(
    path_m: ArrayLike,
    start_m: ArrayLike,
    speed_m_s: float = FLIGHT_SPEED_M_S,
    rate_hz: float = SETPOINT_RATE_HZ,
) -> NDArray[np.float64]:
    """(M, 3) setpoints [m] along the polyline ``path_m`` (K, 3), its first point replaced by
    ``start_m`` (where the robot is), one every ``1 / rate_hz`` s at ``speed_m_s``; the last
    one is the path's end. Consecutive setpoints are at most ``speed_m_s / rate_hz`` apart.

    Raises
    ------
    ValueError
        A non-positive speed or rate, or a path that is not (K, 3) with K >= 1.
    """
    if speed_m_s <= 0 or rate_hz <= 0:
        raise ValueError(f"speed and rate must be positive, got {speed_m_s}, {rate_hz}")
    pts = np.array(path_m, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) == 0:
        raise ValueError(f"a flight path is (K, 3), got shape {pts.shape}")
    pts[0] = np.asarray(start_m, dtype=float).reshape(3)
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    total = float(s[-1])
    step = speed_m_s / rate_hz
    n = max(1, math.ceil(total / step - 1e-9))
    at = np.minimum(np.arange(1, n + 1) * step, total)
    out = np.column_stack([np.interp(at, s, pts[:, k]) for k in range(3)])
    out[-1] = pts[-1]
    return out


def fence_json(size_m: ArrayLike, z_min_m: float = -0.5, margin_m: float = 0.2) -> str:
    """The ``bounds_unity`` JSON of a world ``[0, size]`` on each axis [m] (the scenario's
    world box, the frame the motion capture publishes in), as the flight node reads it
    (:meth:`~morphomove.ros2.fence.Fence.from_json`): ``min``, ``max``, ``margin``;
    ``z_min_m`` below the ground so that a robot standing is inside."""
    sx, sy, sz = (float(v) for v in np.asarray(size_m, dtype=float).reshape(3))
    return json.dumps(
        {"min": [0.0, 0.0, float(z_min_m)], "max": [sx, sy, sz], "margin": float(margin_m)}
    )


@dataclass(frozen=True)
class FlightStatus:
    """The flight node's state as ``/state_info`` reports it.

    Attributes
    ----------
    state : its state word (``arm done``, ``takeoff done``, ``flying``, ``hover``, ``land
        done``...; lower case)
    armed, flying : what it says, ``None`` when it does not say
    mode : the autopilot mode (``GUIDED``...), empty when it does not say
    refusal : the last command it refused and why (empty: none)
    operation : the request it is still carrying out (``takeoff``; empty: none, or it does
        not say)
    event : the command its last event answered (``bounds``, ``arm``...; empty: none yet)
    has_events : it reports its events (``last_event``), so a command can be confirmed
    raw : the message text
    """

    state: str = ""
    armed: bool | None = None
    flying: bool | None = None
    mode: str = ""
    refusal: str = ""
    operation: str = ""
    event: str = ""
    has_events: bool = False
    raw: str = ""

    @property
    def took_off(self) -> bool:
        """The take-off is over: it flies and carries out no request any more."""
        return self.airborne and not self.operation

    @property
    def airborne(self) -> bool:
        """It says it flies (``flying`` or a take-off / hover state)."""
        if self.flying is not None:
            return self.flying
        return self.state in ("takeoff done", "flying", "hover")

    @property
    def is_armed(self) -> bool:
        """It says it is armed (``armed``, or a state only an armed vehicle reaches)."""
        if self.armed is not None:
            return self.armed
        return self.state in ("arm done", "taking off", "takeoff done", "flying", "hover")

    @property
    def landed(self) -> bool:
        """It says it is on the ground after a landing."""
        if self.flying is not None and self.state != "landing":
            return not self.flying
        return self.state in ("land done", "landed", "disarmed")


def _text(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, list | tuple):
        return "; ".join(str(v) for v in value if v)
    return str(value)


def _bool(value: Any) -> bool | None:
    return value if isinstance(value, bool) else None


def parse_state_info(text: str) -> FlightStatus:
    """``/state_info``'s ``text`` as a :class:`FlightStatus` (module docstring); never raises:
    text that is not a JSON object is taken for the bare state word."""
    try:
        data = json.loads(text)
    except (ValueError, TypeError):
        data = None
    if not isinstance(data, dict):
        return FlightStatus(state=str(text).strip().lower(), raw=str(text))
    refusal = data.get("refusal", data.get("refused", data.get("refusals", data.get("error"))))
    event = data.get("last_event")
    if (
        refusal is None
        and isinstance(event, dict)
        and event.get("result") in ("rejected", "failed")
    ):
        refusal = f"{event.get('command', '')}: {event.get('detail', '')}"
    flying = _bool(data.get("flying"))
    grounded = _bool(data.get("grounded"))
    if flying is None and grounded is not None:  # the twin's flight node: rotors running
        flying = not grounded
    return FlightStatus(
        state=_text(data.get("state", data.get("flight", ""))).strip().lower(),
        armed=_bool(data.get("armed")),
        flying=flying,
        mode=_text(data.get("mode", "")).strip().upper(),
        refusal=_text(refusal),
        operation=_text(data.get("operation", "")).strip().lower(),
        event=_text(event.get("command", "")).strip().lower() if isinstance(event, dict) else "",
        has_events=isinstance(event, dict),
        raw=str(text),
    )
