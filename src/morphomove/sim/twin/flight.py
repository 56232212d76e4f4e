"""Flying the twin: take-off and path following, touchdown, thrust ramp-down, settling.

:func:`fly_path` runs a :class:`~morphomove.control.base.FlightController` on the robot's
*estimated* state (the plant's sensor through its estimator, :mod:`morphomove.sim.sensors`;
never the simulator's own) every
:attr:`~.physics.TwinConfig.fly_tick_s` and sends its thrusts to the six rotors, legs held in
the standing pose. The phases are one function each:

1. :func:`follow`: the time-parametrised reference along the path (its integral frozen until
   the feet leave the ground);
2. :func:`touchdown`: below the path's end, descend at
   :attr:`~.physics.TwinConfig.touchdown_speed_m_s` until all four feet touch the ground
   (``timed_out`` past :attr:`~.physics.TwinConfig.fly_margin_s` beyond the reference);
3. :func:`ramp_down`: the thrust ramps to zero over :attr:`~.physics.TwinConfig.thrust_ramp_s`
   while the attitude loop keeps the body level;
4. rotors off, and the robot settles on its legs.

:func:`hover` holds a point in the air for a time, optionally moving the limbs (a reach) while
the controller holds the body.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from morphomove.control.base import FlightController, FlightState
from morphomove.control.commands import BodyPose
from morphomove.control.flight import ReferenceLimits, RefPoint, polyline_reference
from morphomove.sim.plant import PlantFailure
from morphomove.sim.twin.physics import TwinSim
from morphomove.sim.twin.state import feet_on_ground
from morphomove.status import ExitStatus


class Reference(Protocol):
    """A time-parametrised flight reference (as
    :func:`~morphomove.control.flight.polyline_reference` builds)."""

    @property
    def duration_s(self) -> float:
        """Time to the reference's end [s]."""
        ...

    def at(self, t_s: float) -> RefPoint:
        """Position, velocity, acceleration at ``t_s`` after its start."""
        ...


@dataclass
class FlightRun:
    """One flight's loop state: who controls, what heading it holds, what it knows of the
    body (``state``: the estimate), where the samples go."""

    sim: TwinSim
    controller: FlightController
    yaw_rad: float
    state: Callable[[], FlightState]
    out: list[BodyPose] = field(default_factory=list)
    next_sample_s: float = 0.0

    def control(self, ref: RefPoint, scale: float = 1.0, integrate: bool = True) -> None:
        """Send the controller's thrusts for ``ref`` to the rotors."""
        tick = self.sim.config.fly_tick_s
        thrusts = self.controller.step(
            self.state(),
            ref,
            self.yaw_rad,
            tick,
            thrust_scale=scale,
            integrate=integrate,
        )
        self.sim.rotors.command(thrusts)

    def tick(self, what: str) -> None:
        """Advance one flight tick; sample the pose when a sample is due."""
        sim = self.sim
        sim.advance(sim.config.fly_tick_s, what)
        if sim.data.time >= self.next_sample_s:
            sim.record(self.out)
            self.next_sample_s += sim.config.sample_period_s


def follow(flight: FlightRun, ref: Reference, t0_s: float) -> None:
    """Track ``ref``, started at ``t0_s`` [s], to its end; the integral runs only once
    airborne."""
    d = flight.sim.data
    airborne = False
    while d.time - t0_s < ref.duration_s:
        r = ref.at(d.time - t0_s)
        airborne = airborne or feet_on_ground(d, flight.sim.index) == 0
        flight.control(r, integrate=airborne)
        flight.tick("flying")


LANDED_PRESS_M = 0.05
"""Touchdown also ends when two or more feet are down and the descent reference has run this
far below the body [m]: the ground holds the body up (a land detector's "no descent despite the
command"). A robot on legs of slightly unequal length (link tolerances, servo zero offsets,
:mod:`morphomove.sim.twin.imperfections`) rests on two or three feet, never on four at once."""


def touchdown(flight: FlightRun, end_m: NDArray[np.float64], deadline_s: float) -> None:
    """Descend slowly below ``end_m`` (x, y) until all four feet are down, or two or more feet
    hold the body against the descent (:data:`LANDED_PRESS_M`).

    Raises
    ------
    PlantFailure
        ``timed_out`` when the simulated clock passes ``deadline_s`` first.
    """
    sim = flight.sim
    cfg, d = sim.config, sim.data
    z = float(flight.state().position_m[2])
    while True:
        feet = feet_on_ground(d, sim.index)
        # the reference LANDED_PRESS_M below where the robot believes it is: the legs hold it
        if feet == 4 or (feet >= 2 and z < float(flight.state().position_m[2]) - LANDED_PRESS_M):
            break
        if d.time > deadline_s:
            raise PlantFailure(
                ExitStatus.TIMED_OUT,
                f"no touchdown within {cfg.fly_margin_s:.0f} s after the end of the flight path",
            )
        z -= cfg.touchdown_speed_m_s * cfg.fly_tick_s
        r = RefPoint(
            np.array([end_m[0], end_m[1], z]),
            np.array([0.0, 0.0, -cfg.touchdown_speed_m_s]),
            np.zeros(3),
        )
        flight.control(r)
        flight.tick("landing")


def ramp_down(flight: FlightRun, end_m: NDArray[np.float64]) -> None:
    """Ramp the thrust down to zero while the attitude loop keeps the body level (the position
    target 5 cm below the body keeps it pressed onto its feet)."""
    sim = flight.sim
    cfg, d = sim.config, sim.data
    hold = RefPoint(
        np.array([end_m[0], end_m[1], float(flight.state().position_m[2]) - 0.05]),
        np.zeros(3),
        np.zeros(3),
    )
    t_touch = float(d.time)
    while d.time - t_touch < cfg.thrust_ramp_s:
        scale = max(0.0, 1.0 - (d.time - t_touch) / cfg.thrust_ramp_s)
        flight.control(hold, scale=scale, integrate=False)
        flight.tick("landing")


def hover(
    flight: FlightRun,
    position_m: NDArray[np.float64],
    duration_s: float,
    joints: Callable[[float], NDArray[np.float64]] | None = None,
) -> None:
    """Hold the body at ``position_m`` (3,) [m] for ``duration_s`` [s] of simulated time; with
    ``joints``, command the servos ``joints(t)`` (4, 3) [rad] every tick, ``t`` since the
    hover began (a limb reaching while the flight controller holds the body)."""
    sim = flight.sim
    d = sim.data
    ref = RefPoint(np.asarray(position_m, dtype=float).copy(), np.zeros(3), np.zeros(3))
    t0 = float(d.time)
    while d.time - t0 < duration_s - 1e-9:
        if joints is not None:
            sim.servos.command(joints(float(d.time) - t0))
        flight.control(ref)
        flight.tick("hovering")


def fly_path(
    sim: TwinSim,
    controller: FlightController,
    body_path_m: NDArray[np.float64],
    *,
    land: bool,
    yaw_rad: float,
    limits: ReferenceLimits,
    state: Callable[[], FlightState],
) -> list[BodyPose]:
    """Fly the body along ``body_path_m`` (N, 3) [m] (body-centre heights, the first point
    where the robot believes the body is) holding ``yaw_rad``, and land if ``land``; return
    the sampled true poses. ``state`` gives the estimated flight state the controller uses.

    The controller is used as it is (reset it before a new flight).
    """
    cfg, d = sim.config, sim.data
    ref = polyline_reference(body_path_m, limits)
    t0 = float(d.time)
    flight = FlightRun(sim, controller, yaw_rad, state, next_sample_s=t0)
    deadline = t0 + ref.duration_s + cfg.fly_margin_s
    follow(flight, ref, t0)
    if not land:
        sim.record(flight.out)
        return flight.out
    end = ref.at(ref.duration_s).position_m.copy()
    touchdown(flight, end, deadline)
    ramp_down(flight, end)
    sim.rotors.off()
    sim.settle(cfg.settle_s, "settling after landing")
    sim.record(flight.out)
    return flight.out
