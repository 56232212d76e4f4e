"""The flight node and its ArduPilot, emulated on the twin: GUIDED-mode semantics without ROS.

The real MorphoGear flies under ArduPilot; the authors' flight node (facts file, "The real
robot's control stack", the ``flight_controller`` row) turns the ``*_unity`` commands into
MAVROS requests and refuses what is unsafe. :class:`Autopilot` is both in one pure object:

* the node's checks, with the node's own wording (the ``detail`` of the returned
  :class:`~morphomove.ros2.autopilot_types.Event`): motion needs an armed vehicle in GUIDED
  (``Movement needs armed GUIDED``), a pose no older than 0.5 s (``Pose missing, stale, or
  wrong frame``) and the vehicle inside the fence (``Outside bounding box``); a target (a
  position setpoint, the take-off height) must lie the fence's margin inside it; a velocity
  is scaled down to 0.5 m/s and a yaw rate clamped to 0.5 rad/s, never refused for its size;
  one request at a time (``Wait for current operation: takeoff``), except LAND; the fence
  changes only while disarmed and idle; a velocity command lapses after 0.5 s and stops
  before the fence (the position 0.5 s ahead);
* ArduPilot's answers: arming and the position modes need a position estimate (a fresh
  pose; ``PreArm: Need Position Estimate``); a take-off needs the vehicle on the ground and
  climbs to its altitude above where it armed; disarming in the air is refused; LAND
  descends, detects the touchdown from the estimate and disarms; POSHOLD and STABILIZE hold
  the position with the sticks centred (no pilot in the twin);
* the flight itself (:mod:`~morphomove.ros2.autopilot_loop`): the node's setpoints taken
  at 20 Hz, a :class:`~morphomove.ros2.guidance.Guidance` reference toward them and the
  plant's own flight controller (the cascaded one by default) on the robot's *estimated*
  state at the plant's flight control tick.

Positions are the body centre's in the ENU ``map`` frame of the world [m], the frame of
:meth:`~morphomove.sim.plant.RotorPlant.flight_state` (the mocap pose of
``/mavros/vision_pose/pose``). Commands are answered at once (the real node confirms arm
and mode changes from telemetry, a tick or more later); :meth:`Autopilot.status` is the
node's ``/state_info`` JSON object, with a few keys of the twin's own (``flight``,
``failure``, ``time_s``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from morphomove.control.base import FlightController
from morphomove.ros2.autopilot_loop import AutopilotLoop
from morphomove.ros2.autopilot_types import MODES, AutopilotParams, Event
from morphomove.ros2.fence import Fence
from morphomove.ros2.guidance import Guidance, wrap_angle
from morphomove.sim.plant import RotorPlant

__all__ = ["MODES", "Autopilot", "AutopilotParams", "Event", "Fence"]

_BAD_TARGET = "Invalid frame, quaternion or target bounds"
_BAD_MOTION = "Invalid frame, flags or four finite numeric values"
_BAD_VELOCITY = "Need ENU linear velocity and yaw rate only"
_BOUNDS_BUSY = "Apply bounds while connected, disarmed and idle"
_BOUNDS_APPLIED = "Runtime ENU bounds applied; not persisted across restart"


def _finite(values: Sequence[float]) -> bool:
    return all(math.isfinite(float(v)) for v in values)


class Autopilot(AutopilotLoop):
    """The twin's flight node and autopilot (module docstring).

    Parameters
    ----------
    plant : the twin (a :class:`~morphomove.sim.plant.RotorPlant`, e.g.
        :class:`~morphomove.sim.twin.plant.TwinPlant`), standing
    fence : the box motion is allowed in (:meth:`Fence.from_world` of the scenario)
    params : :class:`AutopilotParams`
    pose_age_s : how old the last pose is [s] (the robot node's mocap; ``None``: always
        fresh); the flight node sets it
    controller : the flight controller (``None``: the plant's default,
        :func:`~morphomove.mission.flight.flight_controller_for`)
    """

    def __init__(
        self,
        plant: RotorPlant,
        fence: Fence | None = None,
        params: AutopilotParams | None = None,
        *,
        pose_age_s: Callable[[], float] | None = None,
        controller: FlightController | str | None = None,
    ) -> None:
        super().__init__(plant, params or AutopilotParams(), controller)
        self.fence = fence if fence is not None else Fence()
        self.pose_age_s: Callable[[], float] = pose_age_s or (lambda: 0.0)
        self.armed = False
        self.mode = "STABILIZE"
        self._goal_yaw = 0.0
        self._sequence = 0
        self.last_event = Event(0, "", "ready")
        self.fcu_text = ""

    # ------------------------------------------------------------------ checks
    def pose_fresh(self) -> bool:
        """Whether the last pose is at most ``pose_timeout_s`` old."""
        try:
            age = float(self.pose_age_s())
        except Exception:  # a broken pose source is no pose: never an exception out
            return False
        return math.isfinite(age) and age <= self.params.pose_timeout_s

    def motion_reason(self) -> str:
        """Why motion is refused now (``""``: it is allowed)."""
        if not self.armed or self.mode != "GUIDED":
            return "Movement needs armed GUIDED"
        if not self.pose_fresh():
            return "Pose missing, stale, or wrong frame"
        if not self.fence.contains(self.position()):
            return "Outside bounding box"
        return ""

    def event(self, command: str, result: str, detail: str = "") -> Event:
        """Record what became of ``command``; the event."""
        self._sequence += 1
        self.last_event = Event(self._sequence, command, result, detail)
        return self.last_event

    def refuse(self, command: str, detail: str) -> Event:
        """Record a refusal decided outside (a malformed message); the event."""
        return self.event(command, "rejected", detail)

    def _busy(self, command: str, priority: bool = False) -> Event | None:
        """The refusal of a new request while one is pending (``None``: free); a priority
        request supersedes it."""
        if self.operation is None:
            return None
        if not priority:
            return self.event(command, "rejected", f"Wait for current operation: {self.operation}")
        self.finish("superseded", "New command; already delivered FCU request cannot be undone")
        return None

    def _fcu_refuses(self, command: str, text: str) -> Event:
        self.fcu_text = text
        self.stop("FCU rejected request")
        return self.event(command, "rejected", text)

    # ------------------------------------------------------------------ commands
    def arm(self, value: bool) -> Event:
        """``arm_unity``: arm (``True``) or disarm; no node-side prerequisite, the
        autopilot's own: a position estimate to arm, the vehicle on the ground to disarm."""
        name = "arm" if value else "disarm"
        busy = self._busy(name)
        if busy is not None:
            return busy
        self.stop(brake=False)
        if value and not self.armed:
            if not self.pose_fresh():
                return self._fcu_refuses(name, "PreArm: Need Position Estimate")
            self.armed = True
            self.fcu_home_z_m = self.position()[2]
        elif not value and self.armed:
            if self.owns_rotors:
                return self._fcu_refuses(name, "Disarm refused: vehicle not landed")
            self.armed = False
        return self.event(name, "confirmed")

    def set_mode(self, mode: str) -> Event:
        """``mode_unity``: STABILIZE, POSHOLD or GUIDED (any case, spaces stripped); the
        position modes need a position estimate."""
        want = str(mode).strip().upper()
        if want not in MODES:
            return self.event("mode", "rejected", "Use STABILIZE, POSHOLD, or GUIDED")
        busy = self._busy(want)
        if busy is not None:
            return busy
        self.stop(brake=False)
        if want != "STABILIZE" and not self.pose_fresh():
            return self._fcu_refuses(want, f"Flight mode change failed: {want} needs position")
        self.mode = want
        if self.phase == "landing":
            self.resume_flight()
        return self.event(want, "confirmed")

    def land(self) -> Event:
        """``land_unity``: LAND mode, without pose, fence or ground checks; supersedes a
        pending take-off. LAND descends where the robot is, lands and disarms."""
        self._busy("LAND", priority=True)
        self.stop(brake=False)
        self.mode = "LAND"
        if self.owns_rotors:
            self.begin_landing()
        else:
            self.armed = False  # on the ground: LAND's land detector disarms at once
        return self.event("LAND", "confirmed", "LAND confirmation means mode LAND, not touchdown")

    def takeoff(self, height_m: float | None = None) -> Event:
        """``takeoff_unity``: climb to ``height_m`` (``None``: ``takeoff_altitude_m``) above
        ``home_z_m`` as the node checks it (motion allowed, the target above the robot and the
        fence's margin inside); the autopilot climbs that height above where it armed and
        refuses when already flying. Confirmed once the robot is within
        ``position_tolerance_m`` below the node's target; it then brakes and holds. A robot
        left mid-gait first walks out to standing
        (:meth:`~morphomove.sim.plant.RotorPlant.prepare_flight`)."""
        p = self.params
        reason = self.motion_reason()
        if reason:
            return self.event("takeoff", "rejected", reason)
        alt = p.takeoff_altitude_m if height_m is None else float(height_m)
        here = self.position()
        target_z = p.home_z_m + alt
        if not math.isfinite(target_z) or target_z <= here[2] + p.position_tolerance_m:
            return self.event(
                "takeoff",
                "rejected",
                "Takeoff target is not above current altitude; check home_z and takeoff_altitude",
            )
        if not self.fence.allows_target((here[0], here[1], target_z)):
            return self.event(
                "takeoff", "rejected", "Takeoff target is outside bounding box with margin"
            )
        busy = self._busy("takeoff")
        if busy is not None:
            return busy
        self.stop(brake=False)
        if self.owns_rotors:
            return self._fcu_refuses("takeoff", "Takeoff refused: already flying")
        self.begin_takeoff(alt, target_z - p.position_tolerance_m)
        return self.event("takeoff", "accepted", "Awaiting telemetry, not completion")

    def _allow_motion(self, command: str) -> Event | None:
        reason = "Operation pending" if self.operation else self.motion_reason()
        return self.event(command, "rejected", reason) if reason else None

    def set_position(self, position_m: Sequence[float], yaw_rad: float) -> Event:
        """``setpose_unity``: fly to ``position_m`` (3,) [m] and face ``yaw_rad``; the target
        must be finite and the fence's margin inside; held until replaced."""
        refused = self._allow_motion("position")
        if refused is not None:
            return refused
        target = tuple(float(v) for v in position_m)
        if len(target) != 3 or not _finite((*target, yaw_rad)):
            return self.event("position", "rejected", _BAD_TARGET)
        if not self.fence.allows_target(target):
            return self.event("position", "rejected", _BAD_TARGET)
        self.goal = (target[0], target[1], target[2])
        self._goal_yaw = wrap_angle(float(yaw_rad))
        self.control, self.stop_reason = "position", ""
        return self.event("position", "accepted", "Holding target until replaced")

    def set_velocity(self, velocity_m_s: Sequence[float], yaw_rate_rad_s: float) -> Event:
        """``setvel_unity``: move at ``velocity_m_s`` (3,) [m/s, ENU] turning at
        ``yaw_rate_rad_s``; scaled down to ``max_speed_m_s``, the rate clamped to
        ``max_yaw_rate_rad_s``."""
        refused = self._allow_motion("velocity")
        if refused is not None:
            return refused
        v = tuple(float(x) for x in velocity_m_s)
        if len(v) != 3 or not _finite((*v, yaw_rate_rad_s)):
            return self.event("velocity", "rejected", _BAD_VELOCITY)
        return self._accept_velocity((*v, float(yaw_rate_rad_s)), False, True)

    def set_motion(self, values: Sequence[float], is_body_frame: bool, use_yaw_rate: bool) -> Event:
        """``motion_unity``: ``values`` ``[vx, vy, vz, r]``, the velocity in the world (ENU)
        or, ``is_body_frame``, heading-relative (forward, left, up); ``r`` a yaw rate
        (``use_yaw_rate``) or a heading [rad]; limits as :meth:`set_velocity`."""
        vals = tuple(float(x) for x in values)
        if len(vals) != 4 or not _finite(vals):
            return self.event("velocity", "rejected", _BAD_MOTION)
        refused = self._allow_motion("velocity")
        if refused is not None:
            return refused
        return self._accept_velocity(vals, bool(is_body_frame), bool(use_yaw_rate))

    def _accept_velocity(
        self, values: tuple[float, ...], is_body_frame: bool, use_yaw_rate: bool
    ) -> Event:
        p = self.params
        v = np.array(values[:3])
        speed = float(np.linalg.norm(v))
        if speed > p.max_speed_m_s:
            v *= p.max_speed_m_s / speed
        r = values[3]
        limit = p.max_yaw_rate_rad_s
        r = max(-limit, min(limit, r)) if use_yaw_rate else wrap_angle(r)
        first = (
            self.control != "velocity"
            or self.is_body_frame != is_body_frame
            or self.use_yaw_rate != use_yaw_rate
        )
        self.velocity = (float(v[0]), float(v[1]), float(v[2]), float(r))
        self.is_body_frame, self.use_yaw_rate = is_body_frame, use_yaw_rate
        self.control, self.goal, self.stop_reason = "velocity", None, ""
        self.velocity_time_s = self.plant.clock_s
        if first:
            return self.event("velocity", "accepted")
        return Event(self._sequence, "velocity", "accepted", "streaming")

    def set_fence(self, fence: Fence) -> Event:
        """``bounds_unity``: a new fence, only while disarmed and idle."""
        if self.armed or self.operation:
            return self.event("bounds", "rejected", _BOUNDS_BUSY)
        self.fence = fence
        self.stop(brake=False)
        return self.event("bounds", "applied", _BOUNDS_APPLIED)

    def set_motion_limits(
        self, max_speed_m_s: float | None = None, max_yaw_rate_rad_s: float | None = None
    ) -> Event:
        """The node's ``max_speed`` and ``max_yaw_rate`` parameters (positive, finite)."""
        try:
            self.params = replace(
                self.params,
                max_speed_m_s=self.params.max_speed_m_s if max_speed_m_s is None else max_speed_m_s,
                max_yaw_rate_rad_s=(
                    self.params.max_yaw_rate_rad_s
                    if max_yaw_rate_rad_s is None
                    else max_yaw_rate_rad_s
                ),
            )
        except ValueError as exc:
            return self.event("limits", "rejected", str(exc))
        return self.event("limits", "applied")

    # ------------------------------------------------------------------ status
    def status(self) -> dict[str, Any]:
        """The ``/state_info`` object: the authors' node's keys (``armed``, ``mode``,
        ``control``, ``position``, ``goal``, ``safety``, ``last_event``, the fence and limits,
        ...) and the twin's ``flight`` phase, ``failure`` and ``time_s``. JSON-ready."""
        p = self.params
        return {
            "connected": True,
            "state_fresh": True,
            "armed": self.armed,
            "mode": self.mode,
            "control": self.control,
            "yaw_enu": self.yaw(),
            "yaw_valid": True,
            "is_body_frame": self.is_body_frame,
            "use_yaw_rate": self.use_yaw_rate,
            "operation": self.operation or "",
            "position": list(self.position()),
            "goal": None if self.goal is None else list(self.goal),
            "safety": self.motion_reason(),
            "stop_reason": self.stop_reason,
            "last_event": self.last_event.as_dict(),
            "fcu_text": self.fcu_text,
            "frame_id": p.frame_id,
            **self.fence.as_dict(),
            "bounds_configured": True,
            "takeoff_altitude": p.takeoff_altitude_m,
            "max_speed": p.max_speed_m_s,
            "max_yaw_rate": p.max_yaw_rate_rad_s,
            "grounded": not self.owns_rotors,
            "flight": self.phase,
            "failure": self.failure,
            "time_s": self.plant.clock_s,
        }

    # ------------------------------------------------------------------ loop hooks
    def position_goal(self) -> tuple[np.ndarray, float] | None:
        """The GUIDED position target and heading, if one is held."""
        if self.goal is None:
            return None
        return np.array(self.goal), self._goal_yaw

    def new_guidance(self) -> Guidance:
        """A guidance reference at rest where the robot believes it is."""
        return Guidance.at_rest(np.array(self.position()), self.yaw())
