"""The one small interface between controllers and plants (as the paper's ROS topics to Unity).

A plant executes commands and reports the body pose; it never knows which controller drives it,
and controllers never reach into it. Two implementations: the kinematic plant
(:mod:`morphomove.sim.kinematic`) and the MuJoCo digital twin (:mod:`morphomove.sim.twin`).

Two poses, kept apart: :meth:`Plant.observe` is the **estimate**, what the robot believes from
its sensor (:mod:`morphomove.sim.sensors`: ``ideal``, ``mocap``, ``onboard``) through its
estimator (:mod:`morphomove.control.estimation`), run by the plant at its sample or control
rate; the walk controller, the mission's decisions and the flight controller get only that.
:meth:`Plant.truth` is the simulator's true pose, and the pose lists that :meth:`Plant.walk` and
:meth:`Plant.fly` return (and a plant's ``history``) are true poses too: they are for records
and metrics, which always score the truth.

The commands and the pose are the messages of :mod:`morphomove.control.commands`. A plant with
rotors flies with the :class:`~morphomove.control.base.FlightController` it is given.

What a plant can do beyond the protocol is *declared*, not probed: :attr:`Plant.capabilities`
(a :class:`PlantCapabilities`) says the registry kind, the clearance its body needs from
obstacles (the planner inflates them by it) and whether it renders; a plant that renders is a
:class:`RenderingPlant`.

A plant that ends the run (fall, divergence, collision, time-out) raises :class:`PlantFailure`
with the :class:`~morphomove.status.ExitStatus`; the pose history up to then stays available.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from morphomove.control.base import FlightController
from morphomove.control.commands import BodyPose, FlyCommand, WalkCommand
from morphomove.errors import MorphoMoveError
from morphomove.status import ExitStatus


class PlantFailure(MorphoMoveError):
    """The plant ended the run; ``status`` says how (fell, diverged, collided, timed out).

    ``str(exc)`` is the message alone: callers keep it as a result's ``message`` beside its
    ``status``, and the CLI shows them as ``"<status>: <message>"``; a status prefix here
    appeared twice there (``control_failed: control_failed: ...``).
    """

    def __init__(self, status: ExitStatus, message: str) -> None:
        self.status = status
        super().__init__(message)


@dataclass(frozen=True)
class PlantCapabilities:
    """What a plant declares about itself, read by the mission runner and the CLI.

    Attributes
    ----------
    name : the registry kind the plant is built by (``"kinematic"``, ``"twin"``)
    clearance_m : distance the body must keep from obstacles [m]; the planner's grid is a point
        robot's, so the mission plans with obstacles inflated by this much (0: none needed)
    renders : the plant can record video: it is a :class:`RenderingPlant`
    sensor : the registered name of the sensor its :meth:`Plant.observe` estimate comes from
        (:mod:`morphomove.sim.sensors`; empty: not declared)
    disturbance : see the attribute
    flight_controller : the registered name of the flight controller its flights use when given
        none (:func:`~morphomove.control.base.flight_controller_names`; empty: it flies without
        one, as the kinematic plant flies its paths exactly)
    physics, flight, servos, realtime : what kind of plant it is (each attribute says). A kind
        declares these before it is built (``register_plant(..., declares=)``, read by
        :func:`~morphomove.sim.registry.plant_declares`), so callers ask for a capability
        instead of comparing plant names
    """

    name: str
    clearance_m: float = 0.0
    renders: bool = False
    sensor: str = ""
    disturbance: str = ""
    """The disturbance level its hardware model is (``none``, ``default``, ``rough``;
    ``custom`` for other magnitudes, e.g. one cause alone; empty: not declared)."""
    flight_controller: str = ""
    physics: bool = False
    """It simulates rigid-body physics (contacts, inertia), not a kinematic model."""
    flight: bool = False
    """It flies on its own rotors under a flight controller (not a path played exactly):
    the flight experiments need it."""
    servos: bool = False
    """Its joints are driven by servo models (a joint-level command path)."""
    realtime: bool = False
    """It runs against the wall clock (a live robot), not as fast as it can."""


FrameHook = Callable[[Any, Any], None]
"""Called by a rendering plant as ``hook(model, data)`` after every control tick (video)."""


@runtime_checkable
class Plant(Protocol):
    """What every plant offers to controllers and the mission runner."""

    @property
    def capabilities(self) -> PlantCapabilities:
        """What the plant declares about itself (kind, clearance, rendering)."""
        ...

    def reset(self, position_m: NDArray[np.float64], yaw_rad: float = 0.0) -> BodyPose:
        """Place the robot standing at ``position_m`` (z = 0: on the ground); return the pose."""
        ...

    def walk(self, command: WalkCommand) -> list[BodyPose]:
        """Execute the sub-steps; return the true poses sampled at least once per sub-step (the
        last one at the end of the command)."""
        ...

    def fly(
        self, command: FlyCommand, controller: FlightController | None = None
    ) -> list[BodyPose]:
        """Fly the path (taking off if standing, landing if asked); return the sampled true
        poses.

        ``controller`` computes the rotor thrusts of a plant with rotors (``None``: the plant's
        default); a plant without a flight model may ignore it and say so.
        """
        ...

    def observe(self) -> BodyPose:
        """The estimated body pose: what the robot believes (its sensor through its estimator);
        what controllers and mission decisions get."""
        ...

    def truth(self) -> BodyPose:
        """The simulator's true body pose (for metrics and records, never for control)."""
        ...


@runtime_checkable
class RenderingPlant(Plant, Protocol):
    """A plant that declares ``capabilities.renders``: its scene can be recorded.

    ``model`` is what a renderer is built for (the MuJoCo ``MjModel`` of the twin).
    """

    @property
    def model(self) -> Any:
        """The simulator model a renderer draws."""
        ...

    def set_frame_hook(self, hook: FrameHook | None) -> None:
        """Call ``hook(model, data)`` after every control tick from now on (``None``: stop)."""
        ...
