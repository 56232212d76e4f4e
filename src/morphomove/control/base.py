"""The controller roles: :class:`WalkController` and :class:`FlightController`, one registry each.

A walk controller turns the pose and the path into one gait cycle of sub-steps (a
:class:`~morphomove.control.commands.WalkCommand`); the walk follower
(:func:`morphomove.mission.follower.follow_path`) calls it once per gait cycle, as the paper's
robot ran its MPC once per cycle (Section V-B). A flight controller turns the flight state and a
reference point into rotor thrusts; a plant with rotors calls it at its control rate.

Each registry's names feed the scenario schema (``controller.walk``, ``controller.flight``), the
CLI choices and the experiments, so a new controller is one new module and one
``register_*`` call::

    from morphomove.control.base import register_walk_controller

    class Creep:                      # walks nominal sub-steps straight ahead
        closed_loop = False
        def start(self, path, pose): ...
        def command(self, pose, progress_m): ...

    register_walk_controller("creep", lambda params, settings: Creep())

The built-in controllers register when :mod:`morphomove.control` is imported: ``mpc``
(:mod:`morphomove.control.mpc_walker`), ``open-loop`` (:mod:`morphomove.control.open_loop`)
and ``cascaded`` (:mod:`morphomove.control.flight.cascaded`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from morphomove.control.commands import BodyPose, WalkCommand
from morphomove.errors import ScenarioError

if TYPE_CHECKING:
    from morphomove.control.mpc import MPCConfig
    from morphomove.control.reference import PathReference
    from morphomove.robot import MorphoGearParams


@dataclass(frozen=True)
class WalkSettings:
    """What a walk controller is built with (from the scenario's ``controller:`` section).

    Attributes
    ----------
    mpc : the MPC's settings (horizon, weights, bound, solver)
    step_length_m : nominal sub-step length [m]
    taper_m : distance before the path's end over which the reference slows down [m]
    min_frac : slowest reference progress in the taper, as a fraction of nominal
    stop_tolerance_m : a closed-loop walk stops once this close to the path's end [m]
    goal_tolerance_m : the end counts as reached within this distance [m]
    max_cycles : the cycle budget of the walk
    """

    mpc: MPCConfig
    step_length_m: float
    taper_m: float
    min_frac: float
    stop_tolerance_m: float
    goal_tolerance_m: float
    max_cycles: int


@runtime_checkable
class WalkController(Protocol):
    """One gait cycle at a time: pose and path progress in, a walk command out.

    ``closed_loop`` declares whether the controller uses the pose it is given; an open-loop one
    ends its walk when its plan is exhausted and a walk that ends off the path's end is then
    ``missed_goal`` rather than ``timed_out``.
    """

    closed_loop: bool

    def start(self, path: PathReference, pose: BodyPose, settings: WalkSettings) -> None:
        """Begin a walk along ``path`` from ``pose``."""
        ...

    def command(self, pose: BodyPose, progress_m: float) -> WalkCommand | None:
        """The next gait cycle's command, or ``None`` when the walk is over.

        ``progress_m`` is the pose's projection onto the path [m]. A command with
        ``final=True`` is the walk's last. Raises
        :class:`~morphomove.errors.ControlError` when no command can be computed.
        """
        ...


WalkControllerFactory = Callable[["MorphoGearParams", "MPCConfig"], WalkController]
"""``factory(params, mpc_config) -> WalkController``: built once per mission."""


@dataclass(frozen=True)
class FlightState:
    """What a flight controller sees of the body: position [m], velocity [m/s], rotation
    matrix (3, 3) body to world, angular velocity [rad/s] in the body frame."""

    position_m: NDArray[np.float64]
    velocity_m_s: NDArray[np.float64]
    rotation: NDArray[np.float64]
    omega_rad_s: NDArray[np.float64]


@runtime_checkable
class FlightController(Protocol):
    """Rotor thrusts from the flight state and a reference point, at the plant's control rate."""

    def reset(self) -> None:
        """Forget integrator and filter state (before a new flight)."""
        ...

    def step(
        self,
        state: FlightState,
        ref: object,
        yaw_rad: float,
        dt_s: float,
        *,
        thrust_scale: float = 1.0,
        integrate: bool = True,
    ) -> NDArray[np.float64]:
        """Per-rotor thrusts ``(R,)`` [N] within the rotors' limits."""
        ...


FlightControllerFactory = Callable[..., FlightController]
"""``factory(vehicle, rotors) -> FlightController`` (vehicle and rotor parameters of the plant)."""


_WALK: dict[str, WalkControllerFactory] = {}
_FLIGHT: dict[str, FlightControllerFactory] = {}


def register_walk_controller(name: str, factory: WalkControllerFactory) -> None:
    """Make walk controller ``name`` available (a later registration replaces one)."""
    _WALK[name] = factory


def register_flight_controller(name: str, factory: FlightControllerFactory) -> None:
    """Make flight controller ``name`` available (a later registration replaces one)."""
    _FLIGHT[name] = factory


def walk_controller_names() -> list[str]:
    """Registered walk controllers, sorted."""
    return sorted(_WALK)


def flight_controller_names() -> list[str]:
    """Registered flight controllers, sorted."""
    return sorted(_FLIGHT)


def make_walk_controller(
    name: str, params: MorphoGearParams, mpc_config: MPCConfig
) -> WalkController:
    """Build walk controller ``name``.

    Raises
    ------
    ScenarioError
        On key ``controller`` for an unknown name (CLI exit 2).
    """
    if name not in _WALK:
        raise ScenarioError(
            f"unknown walk controller {name!r}; choose one of {', '.join(walk_controller_names())}",
            "controller",
        )
    return _WALK[name](params, mpc_config)


def make_flight_controller(name: str, *args: object) -> FlightController:
    """Build flight controller ``name`` with the plant's vehicle and rotor parameters.

    Raises
    ------
    ScenarioError
        On key ``controller.flight`` for an unknown name (CLI exit 2).
    """
    if name not in _FLIGHT:
        raise ScenarioError(
            f"unknown flight controller {name!r}; choose one of "
            f"{', '.join(flight_controller_names())}",
            "controller.flight",
        )
    return _FLIGHT[name](*args)
