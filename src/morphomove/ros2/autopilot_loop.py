"""The autopilot's flight loop: setpoints at 20 Hz, guidance and the flight controller on the
plant's estimate at its control tick, take-off, LAND and the touchdown.

:class:`AutopilotLoop` is the half of :class:`~morphomove.ros2.autopilot.Autopilot` that
flies. Every :attr:`~morphomove.ros2.autopilot_types.AutopilotParams.setpoint_period_s` of
simulated time it does what the authors' flight node does on its 20 Hz timer (confirm or stop
a take-off, stop a lapsed velocity command or one heading out of the fence, stream the
setpoint), and the setpoint becomes the guidance target
(:class:`~morphomove.ros2.guidance.Guidance`). Every control tick of the plant
(:attr:`~morphomove.sim.plant.FlightTiming.control_tick_s`) the plant's flight controller
turns the guidance reference and the robot's *estimated* state into rotor thrusts
(:meth:`~morphomove.sim.plant.RotorPlant.actuate`), the integral frozen until the robot is
airborne as :mod:`morphomove.mission.flight` flies it. LAND descends at
``land_speed_m_s``, then at the plant's touchdown speed, until
:class:`~morphomove.mission.flight.LandingDetector` decides from the estimate that the robot
has landed; the thrust ramps down over the plant's ``thrust_ramp_s``, the rotors stop, the
robot settles on its legs for ``settle_s`` and the autopilot disarms.

A :class:`~morphomove.sim.plant.PlantFailure` (a collision, a fall) or a failed controller
(``control_failed``) ends the flight: the
rotors stop, the autopilot disarms and :attr:`AutopilotLoop.failure` says why; :meth:`step`
never raises it.
"""

from __future__ import annotations

import contextlib
import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from morphomove.control.base import FlightController
from morphomove.control.flight import RefPoint
from morphomove.errors import MorphoMoveError
from morphomove.mission.flight import (
    LandingDetector,
    flight_controller_for,
    height_above_datum_m,
    is_airborne,
)
from morphomove.ros2.autopilot_types import AutopilotParams, Event
from morphomove.ros2.fence import Fence
from morphomove.ros2.guidance import Guidance
from morphomove.sim.plant import PlantFailure, RotorPlant
from morphomove.status import ExitStatus

__all__ = ["FLIGHT_PHASES", "AutopilotLoop"]

FLIGHT_PHASES: tuple[str, ...] = (
    "landed",
    "taking off",
    "flying",
    "landing",
    "ramp",
    "settling",
    "crashed",
)
"""What the robot is doing: on its legs; climbing, not yet airborne; in the air; descending in
LAND; touched down, the thrust ramping down; rotors off, settling on its legs; the flight
ended by a failure."""

_ROTORS_RUN = ("taking off", "flying", "landing", "ramp", "settling")
_MAX_STEP_S = 0.1
"""One :meth:`AutopilotLoop.step` advances at most this much simulated time [s]."""


class AutopilotLoop:
    """Flight state and loop shared by :class:`~morphomove.ros2.autopilot.Autopilot`
    (module docstring). The command half sets ``armed``, ``mode``, ``fence`` and ``goal``."""

    armed: bool
    mode: str
    fence: Fence

    def __init__(
        self,
        plant: RotorPlant,
        params: AutopilotParams,
        controller: FlightController | str | None,
    ) -> None:
        self.plant = plant
        self.params = params
        self.controller = flight_controller_for(plant, controller)
        self.phase = "landed"
        self.control = "idle"
        self.operation: str | None = None
        self.velocity: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
        self.velocity_time_s = -math.inf
        self.is_body_frame, self.use_yaw_rate = False, True
        self.goal: tuple[float, float, float] | None = None
        self.stop_reason = ""
        self.failure: dict[str, str] | None = None
        self.fcu_home_z_m = 0.0
        self.guidance = Guidance()
        self._inner: tuple[Any, ...] = ("hold",)
        self._op_started_s = 0.0
        self._confirm_z_m = math.inf
        self._next_setpoint_s = 0.0
        self._airborne = False
        self._detector = LandingDetector()
        self._phase_since_s = 0.0
        self._ramp_hold: NDArray[np.float64] = np.zeros(3)

    # ------------------------------------------------------------------ hooks
    def motion_reason(self) -> str:  # pragma: no cover - the command half's
        """Why motion is refused now (``""``: allowed)."""
        raise NotImplementedError

    def event(self, command: str, result: str, detail: str = "") -> Event:  # pragma: no cover
        """Record what became of ``command``."""
        raise NotImplementedError

    def position_goal(self) -> tuple[NDArray[np.float64], float] | None:  # pragma: no cover
        """The GUIDED position target and heading, if one is held."""
        raise NotImplementedError

    def new_guidance(self) -> Guidance:  # pragma: no cover
        """A guidance reference at rest where the robot believes it is."""
        raise NotImplementedError

    # ------------------------------------------------------------------ state
    @property
    def owns_rotors(self) -> bool:
        """Whether the rotors run (from a take-off until the robot rests on its legs after
        the touchdown): :meth:`step` then drives the plant, otherwise the legs are the
        caller's."""
        return self.phase in _ROTORS_RUN

    def position(self) -> tuple[float, float, float]:
        """Where the robot believes the body centre is [m]."""
        p = self.plant.flight_state().position_m
        return float(p[0]), float(p[1]), float(p[2])

    def yaw(self) -> float:
        """The estimated heading [rad] (ENU, from the x axis)."""
        r = self.plant.flight_state().rotation
        return float(math.atan2(r[1, 0], r[0, 0]))

    def stop(self, reason: str = "", brake: bool = True) -> None:
        """Drop the motion command: ``brake`` (a zero-velocity setpoint) or ``idle``."""
        self.control = "brake" if brake else "idle"
        self.goal = None
        self.velocity = (0.0, 0.0, 0.0, 0.0)
        self.stop_reason = reason

    def finish(self, result: str, detail: str = "") -> None:
        """End the pending operation with ``result``."""
        name, self.operation = self.operation, None
        if name is not None:
            self.event(name, result, detail)

    def _set_phase(self, phase: str) -> None:
        self.phase = phase
        self._phase_since_s = self.plant.clock_s

    # ------------------------------------------------------------------ transitions
    def begin_takeoff(self, altitude_m: float, confirm_z_m: float) -> None:
        """Start the rotors and climb ``altitude_m`` above where the robot armed; the node
        confirms at ``confirm_z_m``."""
        plant = self.plant
        plant.prepare_flight()
        self.controller.reset()
        self.guidance = self.new_guidance()
        x, y, _ = self.position()
        climb = np.array([x, y, self.fcu_home_z_m + altitude_m])
        self._inner = ("goto", climb, self.params.climb_speed_m_s, self.guidance.yaw_rad)
        self._airborne = False
        self.operation = "takeoff"
        self._op_started_s = plant.clock_s
        self._confirm_z_m = confirm_z_m
        self._next_setpoint_s = plant.clock_s
        self._set_phase("taking off")

    def begin_landing(self) -> None:
        """Descend in LAND from wherever the robot is."""
        self._detector = LandingDetector()
        self._set_phase("landing")

    def resume_flight(self) -> None:
        """Leave LAND's descent (a new mode): hold where the reference is."""
        self._inner = ("hold",)
        self._set_phase("flying")

    # ------------------------------------------------------------------ loop
    def step(self, now_s: float) -> None:
        """Fly until the plant's clock reaches ``now_s`` [s] (the simulated time; at most
        0.1 s at once): the 20 Hz setpoint tick when due, then one flight control tick at a
        time. Does nothing unless :attr:`owns_rotors`; a plant failure ends the flight
        (:attr:`failure`)."""
        plant = self.plant
        tick = plant.flight_timing.control_tick_s
        end_s = min(now_s, plant.clock_s + _MAX_STEP_S)
        try:
            while self.owns_rotors and plant.clock_s < end_s - 0.5 * tick:
                if plant.clock_s >= self._next_setpoint_s - 1e-9:
                    self._setpoint_tick()
                    self._next_setpoint_s += self.params.setpoint_period_s
                self._fly_tick(tick)
        except PlantFailure as exc:
            self._crash(exc)
        except MorphoMoveError as exc:  # a controller that failed: the flight ends too
            self._crash(PlantFailure(ExitStatus.CONTROL_FAILED, str(exc)))

    def supervise(self) -> None:
        """The node's 20 Hz checks while the rotors are off (:meth:`step` runs them in the
        air): a velocity command given on the ground lapses there too."""
        if self.owns_rotors or self.plant.clock_s < self._next_setpoint_s - 1e-9:
            return
        self._setpoint_tick()
        self._next_setpoint_s = self.plant.clock_s + self.params.setpoint_period_s

    def _crash(self, exc: PlantFailure) -> None:
        self.failure = {"status": str(exc.status.value), "message": str(exc)}
        self.stop(f"{exc.status.value}: {exc}", brake=False)
        self.operation = None
        self.armed = False
        self._set_phase("crashed")
        self.event("flight", "failed", f"{exc.status.value}: {exc}")
        with contextlib.suppress(PlantFailure):
            self.plant.rest(0.0, "rotors off after a failure")

    def _setpoint_tick(self) -> None:
        """The node's 20 Hz timer: take-off confirmation, motion checks, the setpoint."""
        p, plant = self.params, self.plant
        if self.operation == "takeoff":
            reason = self.motion_reason()
            if reason:
                self.stop(reason)
                self.finish("stopped", reason + "; FCU request may already have executed")
            elif self.position()[2] >= self._confirm_z_m:
                self.stop("Takeoff altitude reached")
                self.finish("confirmed")
            elif plant.clock_s - self._op_started_s > p.action_timeout_s:
                self.stop("Request timeout")
                self.finish("timeout", "FCU outcome unknown; verify telemetry before retrying")
        if self.operation is not None:
            return
        if self.control in ("position", "velocity"):
            reason = self.motion_reason() or self._velocity_reason()
            if reason:
                self.stop(reason)
                self.event("motion", "stopped", reason)
        if self.mode != "GUIDED" or not self.armed:
            self.stop(brake=False)
            self._inner = ("hold",)  # POSHOLD, STABILIZE with centred sticks
            return
        goal = self.position_goal()
        if self.control == "position" and goal is not None:
            self._inner = ("goto", goal[0], p.guided_speed_m_s, goal[1])
        elif self.control == "velocity":
            self._inner = ("velocity", self._world_velocity(), self.velocity[3], self.use_yaw_rate)
        elif self.control == "brake":
            self._inner = ("hold",)

    def _world_velocity(self) -> NDArray[np.float64]:
        v = np.array(self.velocity[:3])
        if self.is_body_frame:
            c, s = math.cos(self.yaw()), math.sin(self.yaw())
            v = np.array([c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]])
        return v

    def _velocity_reason(self) -> str:
        """Why the velocity command stops: lapsed, or heading out of the fence."""
        if self.control != "velocity":
            return ""
        p = self.params
        if self.plant.clock_s - self.velocity_time_s > p.command_timeout_s:
            return "Velocity command timeout"
        here, v = np.array(self.position()), self._world_velocity()
        lo, hi, m = np.array(self.fence.low), np.array(self.fence.high), self.fence.margin_m
        outward = bool(np.any(((here <= lo + m) & (v < 0)) | ((here >= hi - m) & (v > 0))))
        if outward or not self.fence.contains(here + v * p.prediction_s):
            return "Predicted bounding-box violation"
        return ""

    def _guide(self, dt_s: float) -> RefPoint:
        """One tick of the guidance toward the latched setpoint."""
        g, p, kind = self.guidance, self.params, self._inner[0]
        if kind == "goto":
            _, target, speed, yaw = self._inner
            g.turn_to(yaw, p.max_yaw_rate_rad_s, dt_s)
            return g.toward(target, speed, p.accel_m_s2, dt_s)
        if kind == "velocity":
            _, v, r, rate = self._inner
            if rate:
                g.turn_at(r, dt_s)
            else:
                g.turn_to(r, p.max_yaw_rate_rad_s, dt_s)
            return g.at_velocity(v, p.accel_m_s2, dt_s)
        return g.at_velocity(np.zeros(3), p.accel_m_s2, dt_s)

    def _fly_tick(self, dt_s: float) -> None:
        """One flight control tick of the current phase."""
        plant, timing = self.plant, self.plant.flight_timing
        since = plant.clock_s - self._phase_since_s
        if self.phase == "settling":
            plant.rest(dt_s, "settling after landing")
            if since + dt_s >= timing.settle_s - 1e-9:
                self.armed = False
                self._set_phase("landed")
            return
        scale, what = 1.0, "flying"
        if self.phase == "ramp":
            scale, what = max(0.0, 1.0 - since / timing.thrust_ramp_s), "landing"
            ref = RefPoint(self._ramp_hold.copy(), np.zeros(3), np.zeros(3))
            if scale <= 0.0:
                self._set_phase("settling")
                plant.rest(dt_s, "settling after landing")
                return
        elif self.phase == "landing":
            what = "landing"
            fast = height_above_datum_m(plant) > self.params.touchdown_height_m
            speed = self.params.land_speed_m_s if fast else timing.touchdown_speed_m_s
            ref = self.guidance.at_velocity(
                np.array([0.0, 0.0, -speed]), self.params.accel_m_s2, dt_s
            )
            if self._detector.landed(plant, float(ref.position_m[2])):
                x, y, z = self.position()
                self._ramp_hold = np.array([x, y, z - 0.05])
                self._set_phase("ramp")
        else:
            ref = self._guide(dt_s)
        self._airborne = self._airborne or is_airborne(plant)
        if self.phase == "taking off" and self._airborne:
            self._set_phase("flying")
        thrusts = self.controller.step(
            plant.flight_state(),
            ref,
            self.guidance.yaw_rad,
            dt_s,
            thrust_scale=scale,
            integrate=self._airborne and self.phase != "ramp",
        )
        plant.actuate(thrusts, dt_s, what=what)
