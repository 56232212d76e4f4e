"""The autopilot's parameters and the events its commands return.

The defaults are the authors' flight node's (facts file, "The real robot's control stack",
the ``flight_controller`` row: pose fresh within 0.5 s, at most 0.5 m/s and 0.5 rad/s,
setpoints at 20 Hz, a take-off to 1 m) and ArduPilot's where the node leaves the choice to
the autopilot (``LAND_SPEED`` 0.5 m/s); the GUIDED approach and climb speeds are the lab's
0.5 m/s limit rather than ArduPilot's multi-metre-per-second defaults.

Pure (no ROS import).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

from morphomove.errors import ParameterError

__all__ = ["MODES", "AutopilotParams", "Event"]

MODES: tuple[str, ...] = ("STABILIZE", "POSHOLD", "GUIDED")
"""The modes ``mode_unity`` may ask for (``LAND`` is ``land_unity``'s)."""


@dataclass(frozen=True)
class AutopilotParams:
    """How the twin's flight node and autopilot behave.

    Attributes
    ----------
    pose_timeout_s : a pose older than this is stale: motion is refused [s]
    command_timeout_s : a velocity command older than this stops the motion [s]
    prediction_s : a velocity command is stopped when the position this far ahead leaves the
        fence [s]
    max_speed_m_s : velocity commands are scaled down to this speed [m/s]
    max_yaw_rate_rad_s : yaw-rate commands are clamped to this [rad/s]
    takeoff_altitude_m : the take-off height above ``home_z_m`` [m]
    home_z_m : the height the node's take-off target is taken from [m]
    position_tolerance_m : take-off is confirmed this close below its target [m]
    action_timeout_s : a take-off not confirmed within this ends as ``timeout`` [s]
    setpoint_period_s : the node's setpoint stream period, 20 Hz [s]
    guided_speed_m_s : GUIDED approach speed to a position target [m/s]
    climb_speed_m_s : take-off climb speed [m/s]
    land_speed_m_s : LAND descent speed above ``touchdown_height_m`` [m/s]
    touchdown_height_m : below this height above the standing datum the descent slows to
        the plant's touchdown speed [m]
    accel_m_s2 : acceleration limit of the guidance reference [m/s^2]
    frame_id : the frame every pose and velocity must be stamped with
    """

    pose_timeout_s: float = 0.5
    command_timeout_s: float = 0.5
    prediction_s: float = 0.5
    max_speed_m_s: float = 0.5
    max_yaw_rate_rad_s: float = 0.5
    takeoff_altitude_m: float = 1.0
    home_z_m: float = 0.0
    position_tolerance_m: float = 0.15
    action_timeout_s: float = 30.0
    setpoint_period_s: float = 0.05
    guided_speed_m_s: float = 0.5
    climb_speed_m_s: float = 0.5
    land_speed_m_s: float = 0.5
    touchdown_height_m: float = 0.3
    accel_m_s2: float = 0.6
    frame_id: str = "map"

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "frame_id":
                if not isinstance(value, str) or not value:
                    raise ParameterError("must be a non-empty string", "autopilot.frame_id")
                continue
            ok = isinstance(value, (int, float)) and not isinstance(value, bool)
            ok = ok and math.isfinite(value) and (f.name == "home_z_m" or value > 0)
            if not ok:
                raise ParameterError(
                    f"must be a finite positive number, got {value!r}", f"autopilot.{f.name}"
                )


@dataclass(frozen=True)
class Event:
    """What became of one command, as the node's ``last_event`` reports it.

    Attributes
    ----------
    sequence : the event's number (1, 2, ... in the order they happened)
    command : ``arm``, ``disarm``, ``GUIDED``, ``LAND``, ``takeoff``, ``position``,
        ``velocity``, ``bounds``, ``limits``, ``motion``, ``mode``
    result : ``confirmed``, ``accepted``, ``applied``, ``pending`` (a take-off climbing),
        ``rejected``, ``stopped``, ``superseded``, ``timeout``, ``failed``
    detail : why, in a sentence (the refusal's reason)
    """

    sequence: int
    command: str
    result: str
    detail: str = ""

    @property
    def refused(self) -> bool:
        """Whether the command was refused (``rejected`` or ``failed``)."""
        return self.result in ("rejected", "failed")

    def as_dict(self) -> dict[str, Any]:
        """The JSON form: ``sequence``, ``command``, ``result``, ``detail``."""
        return {
            "sequence": self.sequence,
            "command": self.command,
            "result": self.result,
            "detail": self.detail,
        }
