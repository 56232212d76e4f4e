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
        solve_times_s: list[float] = []
        def start(self, path, pose, settings): ...
        def command(self, pose, progress_m): ...

    register_walk_controller("creep", lambda params, mpc_config: Creep())

The built-in controllers are registered in :mod:`morphomove.roles` by ``"module:attribute"``
(:class:`~morphomove.registry.Registry`) and imported when first built: ``mpc``
(:mod:`morphomove.control.mpc_walker`) and ``open-loop`` (:mod:`morphomove.control.open_loop`)
walking, ``cascaded`` (:mod:`morphomove.control.flight.cascaded`) and ``mpc``
(:mod:`morphomove.control.flight.mpc`) flying. Listing the names imports none of them: a walk
batch never loads the flight controllers. The walk MPC's settings
(:class:`~morphomove.control.mpc_config.MPCConfig`) come from a CasADi-free module, so this
protocol module imports no implementation.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from morphomove import roles
from morphomove.control.commands import BodyPose, WalkCommand
from morphomove.control.mpc_config import MPCConfig
from morphomove.control.reference import PathReference
from morphomove.errors import ParameterError
from morphomove.registry import Registry
from morphomove.robot import MorphoGearParams

if TYPE_CHECKING:  # for the annotation only: control.flight imports this module
    from morphomove.control.flight.reference import RefPoint


@dataclass(frozen=True)
class WalkSettings:
    """What a walk controller is built with (from the scenario's ``controller:`` section).

    Built by :func:`walk_settings`, which holds the defaults.

    Attributes
    ----------
    mpc : the MPC's settings (horizon, weights, bound, solver)
    step_length_m : nominal sub-step length [m]
    substep_progress_m : nominal progress along the path per sub-step,
        ``step_length_m cos(theta)`` [m] (theta: the robot's diagonal angle)
    taper_m : distance before the path's end over which the reference slows down [m]
    min_frac : slowest reference progress in the taper, as a fraction of nominal
    stop_tolerance_m : a closed-loop walk stops once this close to the path's end [m]
    goal_tolerance_m : the end counts as reached within this distance [m]
    max_cycles : the cycle budget of the walk; ``None``: 3x the nominal cycles of the path,
        plus 20 (the follower resolves it per path before it starts the controller)

    Raises
    ------
    ParameterError
        On ``controller.NAME`` for a non-positive step length, tolerance or ``min_frac``.
    """

    mpc: MPCConfig
    step_length_m: float
    substep_progress_m: float
    taper_m: float
    min_frac: float = 0.25
    stop_tolerance_m: float = 0.01
    goal_tolerance_m: float = 0.05
    max_cycles: int | None = None

    def __post_init__(self) -> None:
        for name in ("step_length_m", "goal_tolerance_m", "stop_tolerance_m", "min_frac"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ParameterError(f"must be positive, got {v!r}", f"controller.{name}")

    def cycle_budget(self, path_length_m: float) -> int:
        """:attr:`max_cycles`, or when unset 3x the nominal gait cycles over the path plus 20."""
        if self.max_cycles is not None:
            return self.max_cycles
        return 3 * math.ceil(path_length_m / (2 * self.substep_progress_m)) + 20


def walk_settings(
    spec: Any,
    params: MorphoGearParams,
    horizon: int | None = None,
    stride_limit_m: float | None = None,
) -> WalkSettings:
    """The walk settings of a scenario's ``controller:`` section (a ``ControllerSpec``).

    ``stride_limit_m``: the longest sub-step the robot's joint servos carry
    (:meth:`morphomove.sim.servo.ServoModel.carried_stride_m`); with ``controller.bound_m``
    unset the MPC's sub-steps are bounded by it where it is below a_max (eq. amax: what the legs
    reach; the servos may carry less). ``None``: a_max.

    ``horizon`` (the CLI's ``--horizon``) overrides ``controller.horizon``. An unset
    ``controller.step_length_m`` walks the robot's ``walk_step_length_m`` (a scenario's
    ``Scenario.params`` already carries an explicit ``controller.step_length_m`` there, see
    :func:`morphomove.world.scenario.parse_scenario`). The taper is two nominal gait cycles of
    progress; the cycle budget is left to the follower (:attr:`WalkSettings.max_cycles`).

    Raises
    ------
    ParameterError
        On ``controller.NAME`` for an invalid MPC setting or a non-positive step length or
        tolerance, and on ``controller.step_length_m`` for a nominal sub-step beyond the
        sub-step bound (``controller.bound_m``, else a_max, eq. amax).
    """
    kw: dict[str, Any] = {}
    for name in ("bound_m", "penalise", "solver", "on_failure"):
        value = getattr(spec, name, None)
        if value is not None:
            kw[name] = value
    if "bound_m" not in kw and stride_limit_m is not None and stride_limit_m < params.a_max_m:
        kw["bound_m"] = stride_limit_m
    mpc = MPCConfig(
        horizon=int(horizon if horizon is not None else spec.horizon),
        q_diag=(float(spec.q_diag[0]), float(spec.q_diag[1])),
        r=float(spec.r),
        **kw,
    )
    step_length_m = getattr(spec, "step_length_m", None)
    if step_length_m is None:
        step_length_m = params.walk_step_length_m
    tolerance = getattr(spec, "goal_tolerance_m", None)
    progress_m = step_length_m * math.cos(params.diagonal_angle_rad)
    settings = WalkSettings(
        mpc=mpc,
        step_length_m=step_length_m,
        substep_progress_m=progress_m,
        taper_m=2 * 2 * progress_m,
        **({} if tolerance is None else {"goal_tolerance_m": tolerance}),
    )
    bound_m = mpc.bound_m if mpc.bound_m is not None else params.a_max_m
    if step_length_m > bound_m:
        raise ParameterError(
            f"nominal sub-step {step_length_m} m exceeds the sub-step bound {bound_m:.4f} m "
            "(a_max, eq. amax)",
            "controller.step_length_m",
        )
    return settings


@runtime_checkable
class WalkController(Protocol):
    """One gait cycle at a time: pose and path progress in, a walk command out.

    ``closed_loop`` declares whether the controller uses the pose it is given; an open-loop one
    ends its walk when its plan is exhausted and a walk that ends off the path's end is then
    ``missed_goal`` rather than ``timed_out``. ``solve_times_s`` holds the wall time of each
    optimisation of the current walk [s], for the experiments' solve-time figures (empty for
    a controller that solves nothing); :meth:`start` clears it.
    """

    closed_loop: bool

    @property
    def solve_times_s(self) -> Sequence[float]:
        """Wall time of each optimisation since :meth:`start` [s] (empty if none)."""
        ...

    def start(self, path: PathReference, pose: BodyPose, settings: WalkSettings) -> None:
        """Begin a walk along ``path`` from ``pose`` (``settings.max_cycles`` resolved)."""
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
    matrix (3, 3) body to world, angular velocity [rad/s] in the body frame, and the limbs'
    joint angles ``(12,)`` [rad] (limb-major, as the twin's actuators; ``None``: the standing
    pose) so that a model-based controller sees where the centre of mass is."""

    position_m: NDArray[np.float64]
    velocity_m_s: NDArray[np.float64]
    rotation: NDArray[np.float64]
    omega_rad_s: NDArray[np.float64]
    joint_angles_rad: NDArray[np.float64] | None = None


@runtime_checkable
class FlightController(Protocol):
    """Rotor thrusts from the flight state and a reference point, at the plant's control rate."""

    def reset(self) -> None:
        """Forget integrator and filter state (before a new flight)."""
        ...

    def step(
        self,
        state: FlightState,
        ref: RefPoint,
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


_WALK: Registry[WalkControllerFactory] = roles.WALK_CONTROLLERS
_FLIGHT: Registry[FlightControllerFactory] = roles.FLIGHT_CONTROLLERS


def register_walk_controller(
    name: str, factory: WalkControllerFactory | str, *, replace: bool = False
) -> None:
    """Make walk controller ``name`` available: ``factory(params, mpc_config)``, or its
    ``"module:attribute"`` (imported on first use); a later registration replaces one."""
    _WALK.register(name, factory, replace=replace)


def register_flight_controller(
    name: str, factory: FlightControllerFactory | str, *, replace: bool = False
) -> None:
    """Make flight controller ``name`` available: ``factory(vehicle, rotors)``, or its
    ``"module:attribute"`` (imported on first use); a later registration replaces one."""
    _FLIGHT.register(name, factory, replace=replace)


def walk_controller_names() -> list[str]:
    """Registered walk controllers, sorted."""
    return _WALK.names()


def flight_controller_names() -> list[str]:
    """Registered flight controllers, sorted."""
    return _FLIGHT.names()


def make_walk_controller(
    name: str, params: MorphoGearParams, mpc_config: MPCConfig
) -> WalkController:
    """Build walk controller ``name``.

    Raises
    ------
    ScenarioError
        On key ``controller`` for an unknown name (CLI exit 2).
    """
    return _WALK.get(name)(params, mpc_config)


def make_flight_controller(name: str, *args: object) -> FlightController:
    """Build flight controller ``name`` with the plant's vehicle and rotor parameters.

    Raises
    ------
    ScenarioError
        On key ``controller.flight`` for an unknown name (CLI exit 2).
    """
    return _FLIGHT.get(name)(*args)


def check_flight_controller(name: str, key: str = "controller.flight") -> None:
    """Check that ``name`` is a registered flight controller, importing none.

    Raises
    ------
    ScenarioError
        On ``key`` for an unknown name, listing the registered ones (CLI exit 2).
    """
    _FLIGHT.check(name, key)
