"""Flying a plant: the one flight loop and the one place a flight controller is chosen.

A plant that declares ``flight`` (a :class:`~morphomove.sim.plant.RotorPlant`) steps its physics
under rotor thrusts and reports measurements; this module flies it, the same way for every such
plant. :func:`fly` runs a :class:`~morphomove.control.base.FlightController` on the plant's
*estimated* flight state every control tick
(:attr:`~morphomove.sim.plant.FlightTiming.control_tick_s`) and hands its thrusts to the plant,
the limbs held in the standing pose. The phases are one function each:

1. :func:`follow`: the time-parametrised reference along the path
   (:func:`~morphomove.control.flight.polyline_reference`; its integral frozen until the robot
   is airborne, :func:`is_airborne`);
2. :func:`touchdown`: below the path's end, descend at
   :attr:`~morphomove.sim.plant.FlightTiming.touchdown_speed_m_s` until the robot has landed
   (:class:`LandingDetector`; ``timed_out`` past
   :attr:`~morphomove.sim.plant.FlightTiming.margin_s` beyond the reference);
3. :func:`ramp_down`: the thrust ramps to zero over
   :attr:`~morphomove.sim.plant.FlightTiming.thrust_ramp_s` while the attitude loop keeps the
   body level;
4. rotors off, and the robot settles on its legs (:meth:`~morphomove.sim.plant.RotorPlant.rest`).

:func:`hover` holds a point in the air for a time, optionally while one limb reaches
(:class:`~morphomove.control.commands.ReachCommand`). A plant without rotors (a
:class:`~morphomove.sim.plant.PathPlant`) plays the path exactly instead (:func:`fly`).

Take-off and landing are decided from what the robot measures, never from the simulator's
contacts: the estimated height above the standing datum
(:attr:`~morphomove.sim.plant.RotorPlant.stand_height_m`, itself the estimate's height standing),
the estimated vertical speed and the commanded descent, as a flight stack's land detector
decides from its estimate and its thrust command.

True poses are sampled every :attr:`~morphomove.sim.plant.FlightTiming.sample_period_s` from the
first tick of a flight or hover, and once at its end.
"""

from __future__ import annotations

import contextlib
import math
import weakref
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Protocol, cast

import numpy as np
from numpy.typing import NDArray

from morphomove.control.base import FlightController, FlightState, make_flight_controller
from morphomove.control.commands import BodyPose, FlyCommand, ReachCommand
from morphomove.control.flight import RefPoint, polyline_reference
from morphomove.errors import ParameterError
from morphomove.sim.plant import PathPlant, Plant, PlantFailure, RotorPlant
from morphomove.sim.registry import DEFAULT_FLIGHT_CONTROLLER
from morphomove.status import ExitStatus

AIRBORNE_RISE_M = 0.02
"""The robot is airborne once its estimated height is this far above the standing datum [m]
(the legs hang at full length below a body that rose by more than their compliance). The
commanded thrust alone does not tell: it exceeds the *estimated* weight a few ticks before the
true one (the mass estimate is off by a few per cent), and the integral must not wind up
against the ground."""

LANDED_HEIGHT_M = 0.02
"""Landed: the estimated height within this of the standing datum [m] (a body resting on legs
of slightly unequal length, on two or three feet, sits a few millimetres off the datum)..."""

LANDED_PRESS_M = 0.05
"""...or the descent reference this far below the body [m] while it does not descend: the
ground holds the body up (a land detector's "no descent despite the command"; a landing on a
raised surface)."""

LANDED_SPEED_M_S = 0.05
"""...with the estimated vertical speed below this [m/s] (the twin's touchdown descends at
0.15 m/s)..."""

LANDED_DWELL_S = 0.1
"""...throughout this long [s] (one noisy sample does not land the robot)."""

_DEFAULTS: weakref.WeakKeyDictionary[Plant, FlightController] = weakref.WeakKeyDictionary()
"""Each plant's default flight controller, built on first use (it keeps its state from a flight
to the hover that continues it)."""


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


def flight_controller_for(
    plant: RotorPlant, controller: FlightController | str | None = None
) -> FlightController:
    """The flight controller that flies ``plant``: ``controller`` itself; the registered one of
    that name built for the plant's :attr:`~morphomove.sim.plant.RotorPlant.vehicle` and
    :attr:`~morphomove.sim.plant.RotorPlant.rotors`; or (``None``) the plant's default, the one
    its capabilities name (:data:`~morphomove.sim.registry.DEFAULT_FLIGHT_CONTROLLER` when they
    name none), built once per plant (every time for a plant that cannot be weakly referenced).

    Raises
    ------
    ScenarioError
        An unknown name (key ``controller.flight``).
    """
    if controller is not None and not isinstance(controller, str):
        return controller
    if isinstance(controller, str):
        return make_flight_controller(controller, plant.vehicle, plant.rotors)
    try:
        built = _DEFAULTS.get(plant)
    except TypeError:  # a plant that cannot be weakly referenced or hashed: built every time
        built = None
    if built is None:
        name = plant.capabilities.flight_controller or DEFAULT_FLIGHT_CONTROLLER
        built = make_flight_controller(name, plant.vehicle, plant.rotors)
        with contextlib.suppress(TypeError):
            _DEFAULTS[plant] = built
    return built


@dataclass
class FlightRun:
    """One flight's loop state: the plant, who controls, the heading it holds, where the samples
    go and when the next one is due [s]."""

    plant: RotorPlant
    controller: FlightController
    yaw_rad: float
    out: list[BodyPose] = field(default_factory=list)
    next_sample_s: float = 0.0

    def control(
        self,
        ref: RefPoint,
        scale: float = 1.0,
        integrate: bool = True,
        what: str = "flying",
        joints_rad: NDArray[np.float64] | None = None,
        state: FlightState | None = None,
    ) -> None:
        """One control tick: the controller's thrusts for ``ref`` (from the estimated state) to
        the rotors, the limbs to ``joints_rad`` if given; sample the pose when a sample is
        due. ``state``: the plant's :meth:`~morphomove.sim.plant.RotorPlant.flight_state`
        when the caller read it this tick (``None``: read here)."""
        plant = self.plant
        timing = plant.flight_timing
        tick = timing.control_tick_s
        if state is None:
            state = plant.flight_state()
        thrusts = self.controller.step(
            state, ref, self.yaw_rad, tick, thrust_scale=scale, integrate=integrate
        )
        plant.actuate(thrusts, tick, joints_rad=joints_rad, what=what)
        if plant.clock_s >= self.next_sample_s:
            self.out.append(plant.sample())
            self.next_sample_s += timing.sample_period_s

    def z_m(self) -> float:
        """Where the robot believes the body is in height [m]."""
        return float(self.plant.flight_state().position_m[2])


def height_above_datum_m(plant: RotorPlant, state: FlightState | None = None) -> float:
    """The estimated body height above the standing datum [m] (0 standing); ``state``: the
    plant's flight state if already read this tick."""
    if state is None:
        state = plant.flight_state()
    return float(state.position_m[2]) - plant.stand_height_m


def is_airborne(plant: RotorPlant, state: FlightState | None = None) -> bool:
    """The robot's estimate says it flies: :data:`AIRBORNE_RISE_M` above the datum
    (``state``: as :func:`height_above_datum_m`)."""
    return height_above_datum_m(plant, state) > AIRBORNE_RISE_M


@dataclass
class LandingDetector:
    """Decides touchdown from the estimate (module docstring): the estimated height near the
    datum (:data:`LANDED_HEIGHT_M`) or the descent reference held off (:data:`LANDED_PRESS_M`),
    the vertical speed below :data:`LANDED_SPEED_M_S`, both throughout
    :data:`LANDED_DWELL_S`."""

    since_s: float | None = None

    def landed(
        self, plant: RotorPlant, reference_z_m: float, state: FlightState | None = None
    ) -> bool:
        """Whether the robot has landed, given the descent reference's height [m] now
        (``state``: the plant's flight state if already read this tick)."""
        if state is None:
            state = plant.flight_state()
        z = float(state.position_m[2])
        down = z - plant.stand_height_m < LANDED_HEIGHT_M or reference_z_m < z - LANDED_PRESS_M
        if not (down and abs(float(state.velocity_m_s[2])) < LANDED_SPEED_M_S):
            self.since_s = None
            return False
        if self.since_s is None:
            self.since_s = plant.clock_s
        return plant.clock_s - self.since_s >= LANDED_DWELL_S - 1e-9


def follow(flight: FlightRun, ref: Reference, t0_s: float) -> None:
    """Track ``ref``, started at ``t0_s`` [s], to its end; the integral runs only once
    airborne (the flight state read once per tick, for both)."""
    plant = flight.plant
    airborne = False
    while plant.clock_s - t0_s < ref.duration_s:
        r = ref.at(plant.clock_s - t0_s)
        state = None
        if not airborne:
            state = plant.flight_state()
            airborne = is_airborne(plant, state)
        flight.control(r, integrate=airborne, state=state)


def touchdown(flight: FlightRun, end_m: NDArray[np.float64], deadline_s: float) -> None:
    """Descend slowly below ``end_m`` (x, y) until the robot has landed
    (:class:`LandingDetector`).

    Raises
    ------
    PlantFailure
        ``timed_out`` when the simulated clock passes ``deadline_s`` first.
    """
    plant = flight.plant
    timing = plant.flight_timing
    speed = timing.touchdown_speed_m_s
    z = flight.z_m()
    detector = LandingDetector()
    while True:
        state = plant.flight_state()  # one read per tick, for the detector and the controller
        if detector.landed(plant, z, state):
            break
        if plant.clock_s > deadline_s:
            raise PlantFailure(
                ExitStatus.TIMED_OUT,
                f"no touchdown within {timing.margin_s:.0f} s after the end of the flight path",
            )
        z -= speed * timing.control_tick_s
        r = RefPoint(np.array([end_m[0], end_m[1], z]), np.array([0.0, 0.0, -speed]), np.zeros(3))
        flight.control(r, what="landing", state=state)


def ramp_down(flight: FlightRun, end_m: NDArray[np.float64]) -> None:
    """Ramp the thrust down to zero while the attitude loop keeps the body level (the position
    target 5 cm below the body keeps it pressed onto its feet)."""
    plant = flight.plant
    ramp_s = plant.flight_timing.thrust_ramp_s
    hold = RefPoint(np.array([end_m[0], end_m[1], flight.z_m() - 0.05]), np.zeros(3), np.zeros(3))
    t_touch = plant.clock_s
    while plant.clock_s - t_touch < ramp_s:
        scale = max(0.0, 1.0 - (plant.clock_s - t_touch) / ramp_s)
        flight.control(hold, scale=scale, integrate=False, what="landing")


def hold_at(
    flight: FlightRun,
    position_m: NDArray[np.float64],
    duration_s: float,
    joints: Callable[[float], NDArray[np.float64]] | None = None,
) -> None:
    """Hold the body at ``position_m`` (3,) [m] for ``duration_s`` [s] of simulated time; with
    ``joints``, command the limbs ``joints(t)`` (4, 3) [rad] every tick, ``t`` since the hold
    began (a limb reaching while the flight controller holds the body)."""
    plant = flight.plant
    ref = RefPoint(np.asarray(position_m, dtype=float).copy(), np.zeros(3), np.zeros(3))
    t0 = plant.clock_s
    while plant.clock_s - t0 < duration_s - 1e-9:
        target = None if joints is None else joints(plant.clock_s - t0)
        flight.control(ref, what="hovering", joints_rad=target)


def fly_path(
    plant: RotorPlant,
    controller: FlightController,
    body_path_m: NDArray[np.float64],
    *,
    land: bool,
) -> list[BodyPose]:
    """Fly the body along ``body_path_m`` (N, 3) [m] (body-centre heights, the first point
    where the robot believes the body is) holding the plant's heading, and land if ``land``;
    return the sampled true poses.

    The controller is used as it is (reset it before a new flight).
    """
    ref = polyline_reference(body_path_m, plant.flight_limits)
    t0 = plant.clock_s
    flight = FlightRun(plant, controller, plant.heading_hold_rad, next_sample_s=t0)
    deadline = t0 + ref.duration_s + plant.flight_timing.margin_s
    follow(flight, ref, t0)
    if land:
        end = ref.at(ref.duration_s).position_m.copy()
        touchdown(flight, end, deadline)
        ramp_down(flight, end)
        plant.rest(plant.flight_timing.settle_s, "settling after landing")
    flight.out.append(plant.sample())
    return flight.out


def body_path(plant: RotorPlant, path_m: NDArray[np.float64]) -> NDArray[np.float64]:
    """The (N, 3) body-centre path [m] of the plan path ``path_m``, its first point replaced
    by where the robot believes the body is (the climb starts where the robot stands)."""
    path = np.array(path_m, dtype=float).reshape(-1, 3)
    out = path + np.array([0.0, 0.0, plant.stand_height_m])
    out[0] = plant.flight_state().position_m
    return out


def fly(
    plant: Plant, command: FlyCommand, controller: FlightController | str | None = None
) -> list[BodyPose]:
    """Fly ``command`` on ``plant``: take off, follow ``command.path_m`` (plan coordinates) and
    land if asked; return the sampled true poses.

    A plant that declares ``flight`` is flown by :func:`fly_path` with
    :func:`flight_controller_for` ``(plant, controller)``, reset before the flight; the first
    path point is replaced by where the robot believes it is. Any other plant plays the path
    exactly (:meth:`~morphomove.sim.plant.PathPlant.fly`; ``controller`` is not used).

    Raises
    ------
    PlantFailure
        The run ended (fell, diverged, collided, no touchdown in time).
    """
    if not plant.capabilities.flight:
        return cast(PathPlant, plant).fly(command)
    rotor = cast(RotorPlant, plant)
    ctrl = flight_controller_for(rotor, controller)
    out = rotor.prepare_flight()
    path = body_path(rotor, command.path_m)
    ctrl.reset()
    return out + fly_path(rotor, ctrl, path, land=command.land)


def hover(
    plant: RotorPlant,
    duration_s: float,
    position_m: Sequence[float] | None = None,
    *,
    reach: ReachCommand | None = None,
    controller: FlightController | str | None = None,
) -> list[BodyPose]:
    """Hover in the air for ``duration_s`` [s], a limb reaching if asked.

    The robot must be airborne (after :func:`fly` with ``land=False``). The body is held at
    ``position_m`` (plan coordinates, z above the standing height; ``None``: where the robot
    believes it is). ``reach``: the limb moves as the command says from the pose it holds (the
    standing pose after a flight), its joint targets streamed every tick; a reach longer than
    the hover is cut off where the hover ends. ``controller``
    (:func:`flight_controller_for`) is *not* reset: the hover continues the flight. Returns
    the sampled true poses.

    Raises
    ------
    ParameterError
        A reach outside the joint ranges (:meth:`ReachCommand.check`) or a non-positive
        ``duration_s`` (key ``hover.duration_s``).
    PlantFailure
        ``fell`` / ``diverged`` / ``collided`` as every flight; a robot standing on the
        ground (``control_failed``).
    """
    if not (math.isfinite(duration_s) and duration_s > 0):
        raise ParameterError(f"must be positive, got {duration_s}", "hover.duration_s")
    if reach is not None:
        reach.check(plant.params)
    if not is_airborne(plant):
        raise PlantFailure(ExitStatus.CONTROL_FAILED, "hover needs the robot airborne (fly first)")
    ctrl = flight_controller_for(plant, controller)
    if position_m is None:
        hold = plant.flight_state().position_m
    else:
        hold = np.asarray(position_m, dtype=float) + np.array([0.0, 0.0, plant.stand_height_m])
    joints = None
    if reach is not None:
        start, cmd = plant.joint_targets_rad(), reach

        def joints(t_s: float) -> NDArray[np.float64]:
            return cmd.joints_at(t_s, start)

    flight = FlightRun(plant, ctrl, plant.heading_hold_rad, next_sample_s=plant.clock_s)
    hold_at(flight, hold, duration_s, joints)
    flight.out.append(plant.sample())
    return flight.out
