"""The MuJoCo digital twin behind the :class:`~morphomove.sim.plant.Plant` protocol.

It plays the part of the paper's Unity twin (Section VI-A, Fig. 6): the controllers send
sub-step lengths (the MPC of Section V-B, turned into joint angles by eqs. IK1-IK3 through the
gait schedule) and flight paths (Algorithm 1's 3D segments), and read back the body pose.

The twin executes commands *physically*: walking streams the gait's joint targets
(:mod:`morphomove.gait.schedule`) to the twelve position servos at :attr:`TwinConfig.walk_tick_s`
(250 Hz) and the body moves only through foot contacts — the base is never moved or corrected
by hand. Flying runs a flight controller (the one :meth:`TwinPlant.fly` is given, by default the
cascaded controller of :mod:`morphomove.control.flight`, or the registered one named by
``flight_controller``) on the measured state at :attr:`TwinConfig.fly_tick_s` and sends six
rotor thrusts, legs held in the standing pose; :meth:`TwinPlant.hover` holds the body in the
air, optionally while one limb reaches (:class:`~morphomove.control.commands.ReachCommand`),
and the flight state the controller gets carries the limbs' joint angles.
Between control ticks ``mj_step(model, data, nstep=k)`` advances the physics.

This module is the facade; the concepts live beside it: :mod:`~morphomove.sim.twin.model`
(the MJCF builder), :mod:`~morphomove.sim.twin.actuators` (servos and rotors),
:mod:`~morphomove.sim.twin.state` (reading the ``MjData``), :mod:`~morphomove.sim.twin.safety`
(the checks that end a run), :mod:`~morphomove.sim.twin.physics` (stepping in control ticks),
:mod:`~morphomove.sim.twin.walk` and :mod:`~morphomove.sim.twin.flight` (the control loops),
:mod:`~morphomove.sim.twin.render` (video).

Coordinates of the reported :class:`BodyPose`: ``x, y`` of the body centre (hip plane) and
``z`` = the body's height **above its standing height** (0 while standing or walking on flat
ground), the same convention as the plan, where walk points have ``z = 0`` and a fly point at
``z`` means the robot's feet are ``z`` above the ground. ``FlyCommand`` paths are read the same
way: the body flies ``standing height + z``.

End of a run (raises :class:`PlantFailure`): tilt beyond :attr:`TwinConfig.fall_tilt_rad`
(``fell``), a non-finite or exploding state (``diverged``), any contact between a robot geom and
an obstacle geom (``collided``), a command that overruns its simulated-time budget
(``timed_out``).

Walking on: a walk command with ``final=False`` ends mid-gait, all four feet down, the last
swing landed where the next stance is predicted to start (``WalkCommand.next_substep_m``); the
next command continues from there with no stop in between
(:func:`~morphomove.sim.twin.walk.walk_schedule`),
as the paper's robot walked on while its MPC ran once per gait cycle. Only the first command of
a walk has the gait's lead-in and only the final one (or an empty final command, or a take-off)
the lead-out to standing.

The twin declares its :attr:`TwinPlant.capabilities`: kind ``"twin"``, the clearance its body
needs from obstacles (which the mission runner uses as the planner's inflation), and that it
renders (:meth:`TwinPlant.set_frame_hook`).

Sensing: the plant runs its sensor (``sensor``, default ``mocap``;
:mod:`morphomove.sim.sensors`) and the estimator it names after every control tick, walking,
flying and settling alike (the motion-capture pose at its own rate, the IMU every tick, leg
odometry for ``onboard`` from the joint encoders, :mod:`~morphomove.sim.twin.odometry`).
:meth:`TwinPlant.observe` and the flight controller's state are that estimate; the flight's
reference starts where the robot believes it is. :meth:`TwinPlant.truth`, the returned samples
and :attr:`TwinPlant.history` are the simulator's truth. The sensor draws from a child of the
plant's generator, so its noise leaves the seeded perturbations below as they were.

Hardware imperfections and seeding: the physics itself is deterministic. The ``disturbance``
level (:data:`~morphomove.sim.registry.DISTURBANCES`) picks the magnitudes
(:meth:`~morphomove.sim.twin.imperfections.Imperfections.level`: ``none`` the ideal twin,
``default`` the nominal hardware of :mod:`morphomove.sim.hardware`, ``rough`` its worst case;
an explicit ``imperfections=`` replaces the level, e.g. one cause alone) and the ``seed``
draws them once per plant (:func:`~morphomove.sim.twin.imperfections.draw`): the model is built
with the drawn link lengths, mounting tilts, battery placement and foot friction, the servos
and rotors carry their drawn offsets and factors, the wind (:mod:`morphomove.sim.wind`) its
seed, and the flight controller
is built with the drawn mass and inertia *estimates* (the true values times the drawn factors).
Every :meth:`TwinPlant.reset` then sets the robot down with the level's initial-pose error,
from the same generator.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from functools import lru_cache
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from morphomove.control.base import FlightController, FlightState, make_flight_controller
from morphomove.control.commands import BodyPose, FlyCommand, ReachCommand, WalkCommand
from morphomove.control.flight import ReferenceLimits, VehicleParams
from morphomove.errors import ParameterError
from morphomove.gait.params import DEFAULT_GAIT, GaitParams
from morphomove.gait.schedule import GaitState, standing_pose_rad
from morphomove.robot import MorphoGearParams
from morphomove.sim.hardware import LEVELS, MOTOR_TIME_CONSTANT_S
from morphomove.sim.plant import FrameHook, PlantCapabilities, PlantFailure
from morphomove.sim.sensors import PoseSensor, Sensing, TrueState
from morphomove.sim.twin.actuators import rotor_layout
from morphomove.sim.twin.flight import FlightRun, fly_path, hover
from morphomove.sim.twin.imperfections import Imperfections, draw
from morphomove.sim.twin.model import DEFAULT_FOOT, FootModel, build_model, layout
from morphomove.sim.twin.odometry import LegOdometry
from morphomove.sim.twin.physics import TwinConfig, TwinSim, Wind
from morphomove.sim.twin.state import (
    body_pose,
    composite_com_m,
    composite_inertia,
    feet_on_ground,
    flight_mass_model,
    index_model,
    quat_yaw,
    robot_radius_m,
    rotation,
    tilt_rad,
)
from morphomove.sim.twin.walk import stream, walk_schedule
from morphomove.status import ExitStatus
from morphomove.vehicle import MassModel
from morphomove.world.grid import Box

TWIN_STANCE_CENTER_M = 0.055
"""Leg-plane ``x`` of the middle of every stance [m] the twin walks with (the gait's default is
the middle of the feasible range, 0.016 m for Table I, i.e. feet nearly under the hips).

The smallest change that keeps the physical gait upright at every stride up to a_max: with the
feet 1.6 cm outward of the hips, a full 0.183 m stride puts the leading foot of the stance
pair 4.4 cm from the body centre and the trailing one 22.7 cm, so the leading knee carries 84 %
of the weight, saturates its servo, and the robot rolls over (measured: 40 deg tilt within two
cycles). At 0.055 m (still inside the feasible range, so every loop stays reachable and inside
Table I's limits) the same strides walk within 0.1 deg of level, with the heading drifting
< 0.3 deg per cycle."""


CLEARANCE_MARGIN_M = 0.10
"""Margin added to the robot's own radius for the twin's declared clearance [m]: the canter
gait zig-zags ``a sin 45 deg`` = 8.5 cm off its path between gait-cycle ends (0.12 m
sub-steps), and the flight controller overshoots corners by ~2.5 cm."""

TWIN_GAIT = replace(DEFAULT_GAIT, stance_center_m=TWIN_STANCE_CENTER_M)
"""The gait the twin walks with the default robot: the default canter gait with the stance at
:data:`TWIN_STANCE_CENTER_M` (for other params see :func:`twin_gait`)."""


@lru_cache(maxsize=4)
def twin_mass_model(params: MorphoGearParams) -> MassModel:
    """The :class:`~morphomove.control.flight.dynamics.MassModel` of the nominal twin of
    ``params`` (no drawn imperfections: what a controller designed for the robot knows),
    standing in the twin's pose; built once per parameters."""
    stand = standing_pose_rad(params, twin_gait(params))
    return flight_mass_model(build_model(params), params, stand)


def twin_gait(params: MorphoGearParams) -> GaitParams:
    """:data:`TWIN_GAIT` timed by the robot: ``substep_s = params.walk_substep_time_s``.

    The robot's nominal gait has one source, :class:`~morphomove.robot.MorphoGearParams`
    (``walk_substep_time_s``), so a scenario's ``robot: {walk_substep_time_s: ...}`` times the
    twin's sub-steps as it times the energy model and the kinematic plant.
    """
    return TWIN_GAIT.for_robot(params)


class TwinPlant:
    """MuJoCo twin of MorphoGear (model built once; state in its ``MjData``).

    Parameters
    ----------
    params : robot parameters
    boxes : obstacle boxes (static geoms; any robot contact with them ends the run)
    world_size_m : (3,) world extent [m]
    seed : seeds the imperfections' draw and the initial-pose errors (module docstring)
    disturbance : ``"none"``, ``"default"`` or ``"rough"``: the level of the hardware
        imperfections (:meth:`~morphomove.sim.twin.imperfections.Imperfections.level`)
    imperfections : the magnitudes to draw from, replacing the level's (e.g.
        :meth:`~morphomove.sim.twin.imperfections.Imperfections.only`); ``None``: the level's
    config : :class:`~morphomove.sim.twin.physics.TwinConfig` (``None``: the defaults)
    gait : gait timing and shape (:class:`~morphomove.gait.params.GaitParams`); ``None``
        (default): :func:`twin_gait` of ``params`` (:data:`TWIN_GAIT` with the robot's
        ``walk_substep_time_s``); an explicit gait is used as given. The twin always uses it
        with ``stand_s = 0`` (see :meth:`walk`)
    sensor : what the robot measures (a registered name of
        :func:`~morphomove.sim.sensors.sensor_names` or a
        :class:`~morphomove.sim.sensors.PoseSensor`; module docstring, Sensing)
    foot : the feet's geometry (:class:`~morphomove.sim.twin.model.FootModel`; default
        :data:`~morphomove.sim.twin.model.DEFAULT_FOOT`); their sliding friction is the draw's
        per-foot value (``imperfections.foot_friction_range``)
    flight_controller : the registered flight controller :meth:`fly` and :meth:`hover` use
        when given none (:func:`~morphomove.control.base.flight_controller_names`)

    Raises
    ------
    ScenarioError
        An unknown ``flight_controller`` (key ``controller.flight``).

    Attributes
    ----------
    sim : the physics (:class:`~morphomove.sim.twin.physics.TwinSim`: ``data``, ``index``,
        ``advance``, ``history``)
    vehicle, rotors : what a flight controller for this twin is built with
    flight_controller : the controller :meth:`fly` and :meth:`hover` use when given none
    flight_limits : speed and acceleration limits of the flight reference
    imperfections, draw : the magnitudes and this plant's draw of them
    foot : the feet it was built with
    gait_state : where the feet are after a non-final walk command (``None``: standing)
    sensing : the sensor and its estimator (:class:`~morphomove.sim.sensors.Sensing`)
    """

    def __init__(
        self,
        params: MorphoGearParams,
        boxes: Sequence[Box] = (),
        world_size_m: Sequence[float] = (8.0, 4.0, 3.0),
        *,
        seed: int = 0,
        disturbance: str = "default",
        config: TwinConfig | None = None,
        gait: GaitParams | None = None,
        imperfections: Imperfections | None = None,
        sensor: str | PoseSensor = "mocap",
        foot: FootModel = DEFAULT_FOOT,
        flight_controller: str = "cascaded",
    ) -> None:
        self.params = params
        self.foot = foot
        self.gait = replace(gait if gait is not None else twin_gait(params), stand_s=0.0)
        self.config = config = config if config is not None else TwinConfig()
        self.disturbance = disturbance
        self.imperfections = imp = (
            imperfections if imperfections is not None else Imperfections.level(disturbance)
        )
        self.rng = np.random.default_rng(seed)
        self.draw = drawn = draw(imp, self.rng, params.rotor_count)
        model = build_model(params, boxes, world_size_m, drawn, foot)
        self.layout = layout(params)
        wind_params = imp.wind()
        wind = None
        if not wind_params.calm:  # still air: no drag at all (the ideal twin is unchanged)
            wind = Wind(wind_params, params.drag_area_m2, params.air_density_kg_m3, drawn.gust_seed)
        index = index_model(model, self.layout)
        self.sim = TwinSim(model, index, config, params.body_height_m, drawn, wind)
        self.gait_state: GaitState | None = None
        self._stand = standing_pose_rad(params, self.gait)
        self._yaw_hold = 0.0
        # what the flight controller believes the robot to be: the nominal motor lag and mass
        # model, the mass and inertia estimate (with its drawn errors)
        self.rotors = rotor_layout(self.layout, MOTOR_TIME_CONSTANT_S)
        self.vehicle = VehicleParams(
            mass_kg=float(mujoco.mj_getTotalmass(model)) * drawn.mass_factor,
            inertia_kg_m2=composite_inertia(model, self._stand) * drawn.inertia_factor,
            gravity_m_s2=params.gravity_m_s2,
            mass_model=twin_mass_model(params),
        )
        self.flight_controller = make_flight_controller(
            flight_controller, self.vehicle, self.rotors
        )
        # the propeller tips (0.565 m for MorphoGear) plus the margin, 0.665 m in all
        clearance = robot_radius_m(model, self.sim.index, self._stand) + CLEARANCE_MARGIN_M
        self.flight_limits = ReferenceLimits()
        self.sensing = Sensing(sensor, self.rng, params.gravity_m_s2)
        encoder = self.sensing.sensor.encoder
        self._odometry = (
            None
            if encoder is None
            else LegOdometry(
                model, self.sim.index, self.layout.joint_names, encoder, self.gait.substep_s
            )
        )
        self.sim.sense = self._sense
        mujoco.mj_forward(model, self.sim.data)
        self.sensing.start(self._true_state())  # until the first reset
        level = next((n for n in LEVELS if Imperfections.level(n) == imp), "custom")
        self._capabilities = PlantCapabilities(
            name="twin",
            clearance_m=clearance,
            renders=True,
            sensor=self.sensing.name,
            disturbance=level,
            flight_controller=flight_controller,
            physics=True,
            flight=True,
            servos=True,
        )

    # ------------------------------------------------------------------ declared
    @property
    def capabilities(self) -> PlantCapabilities:
        """Kind ``"twin"``; clearance: the robot's horizontal radius (the propeller tips)
        plus :data:`CLEARANCE_MARGIN_M`, 0.665 m for MorphoGear (the planner's grid is a
        point robot's; ``planner.inflation_m`` is the footprint); renders video."""
        return self._capabilities

    @property
    def model(self) -> Any:
        """The ``MjModel`` (built once)."""
        return self.sim.model

    @property
    def data(self) -> Any:
        """The ``MjData`` (the physics state)."""
        return self.sim.data

    @property
    def history(self) -> list[BodyPose]:
        """Every pose returned since the last reset (the reset's pose first)."""
        return self.sim.history

    def set_frame_hook(self, hook: FrameHook | None) -> None:
        """Call ``hook(model, data)`` after every control tick (video recording)."""
        self.sim.frame_hook = hook

    # ------------------------------------------------------------------ state
    def _true_state(self) -> TrueState:
        d, index = self.sim.data, self.sim.index
        p = body_pose(d, index, 0.0)
        return TrueState(
            float(d.time),
            d.qpos[0:3].copy(),
            rotation(d, index),
            d.qvel[0:3].copy(),
            d.qvel[3:6].copy(),
            attitude_rad=(p.yaw_rad, p.roll_rad, p.pitch_rad),
        )

    def _sense(self) -> None:
        """One sensing tick (after every control tick, :attr:`TwinSim.sense`)."""
        odo = self._odometry.read(self.sim.data) if self._odometry is not None else None
        self.sensing.tick(self._true_state(), odo)

    def flight_state(self) -> FlightState:
        """What the flight controller sees: the estimated state, with the limbs' joint angles
        (12,) [rad] as the servo encoders read them (so a model-based controller sees the
        centre of mass move when a limb does)."""
        s = self.sensing.flight_state()
        joints = self.sim.data.qpos[self.sim.servos.qpos_adr]  # fancy indexing: a copy
        return FlightState(s.position_m, s.velocity_m_s, s.rotation, s.omega_rad_s, joints)

    def joint_angles_rad(self) -> NDArray[np.float64]:
        """(4, 3) the limbs' joint angles now [rad] (the servo encoders)."""
        return np.array(self.sim.data.qpos[self.sim.servos.qpos_adr]).reshape(4, 3)

    def com_offset_m(self) -> NDArray[np.float64]:
        """(3,) where the robot's centre of mass is in the body frame now, from the model in
        the current joint pose [m] (:func:`~morphomove.sim.twin.state.composite_com_m`)."""
        return composite_com_m(self.sim.model, self.joint_angles_rad())

    def observe(self) -> BodyPose:
        """The estimated body pose (z above the standing height, see the module docstring):
        what the robot believes, from its sensor through its estimator."""
        pose = self.sensing.pose()
        return replace(pose, z_m=pose.z_m - self.sim.stand_z_m)

    def truth(self) -> BodyPose:
        """The simulator's true body pose (z above the standing height)."""
        return self.sim.pose()

    def tilt_rad(self) -> float:
        """Angle between the body z axis and the vertical [rad]."""
        return tilt_rad(self.sim.data, self.sim.index)

    def feet_on_ground(self) -> int:
        """Number of feet touching the ground."""
        return feet_on_ground(self.sim.data, self.sim.index)

    # ------------------------------------------------------------------ protocol
    def reset(self, position_m: NDArray[np.float64], yaw_rad: float = 0.0) -> BodyPose:
        """Stand the robot at ``position_m`` (xy; z = 0 on the ground), settle, return the true
        pose (the estimate starts there: the robot is put down where it is known to be)."""
        sim = self.sim
        m, d = sim.model, sim.data
        mujoco.mj_resetData(m, d)
        p = np.asarray(position_m, dtype=float).reshape(-1)
        imp = self.imperfections
        dxy, dyaw = np.zeros(2), 0.0
        if imp.pose_jitter_m > 0 or imp.yaw_jitter_rad > 0:
            dxy = self.rng.uniform(-1, 1, 2) * imp.pose_jitter_m
            dyaw = float(self.rng.uniform(-1, 1)) * imp.yaw_jitter_rad
        self._yaw_hold = float(yaw_rad)
        d.qpos[0:2] = p[:2] + dxy
        d.qpos[3:7] = quat_yaw(yaw_rad + dyaw)
        d.qpos[7:19] = self._stand.reshape(-1)
        sim.servos.hold(self._stand)
        sim.rotors.off()
        if sim.wind is not None:
            sim.wind.reset()
        # drop height: the lowest foot just touches the ground
        feet = sim.index.foot_geoms
        d.qpos[2] = 1.0
        mujoco.mj_forward(m, d)
        lowest = min(float(d.geom_xpos[g][2]) for g in feet)
        r_foot = float(m.geom_size[feet[0]][0])
        d.qpos[2] = 1.0 - (lowest - r_foot) + 1e-4
        mujoco.mj_forward(m, d)
        self.sensing.start(self._true_state())  # the robot is put down where it is known to be
        if self._odometry is not None:
            self._odometry.reset(d)
        sim.settle(self.config.settle_s, "settling", tol_s=1e-9)
        sim.stand_z_m = float(d.qpos[2])
        sim.history = []
        self.gait_state = None
        return sim.record([])

    def fly(
        self, command: FlyCommand, controller: FlightController | None = None
    ) -> list[BodyPose]:
        """Take off, follow ``command.path_m`` (plan coordinates) and land if asked.

        ``controller`` gives the rotor thrusts (``None``: :attr:`flight_controller`, the
        cascaded controller); it is reset before the flight. The first path point is replaced
        by the current position, so the climb starts where the robot actually stands. After
        the reference ends, a touchdown descent at :attr:`TwinConfig.touchdown_speed_m_s` runs
        until all four feet touch the ground, then the thrust ramps down to zero and the robot
        settles on its legs (:mod:`morphomove.sim.twin.flight`).
        """
        ctrl = controller if controller is not None else self.flight_controller
        out: list[BodyPose] = []
        if self.gait_state is not None:  # a walk left mid-gait: stand first (lead-out)
            out += self.walk(WalkCommand(np.zeros(0), final=True))
        path = np.array(command.path_m, dtype=float).reshape(-1, 3)
        body_path = path + np.array([0.0, 0.0, self.sim.stand_z_m])
        body_path[0] = self.sensing.flight_state().position_m  # where the robot believes it is
        self.sim.servos.command(self._stand)
        ctrl.reset()
        out += fly_path(
            self.sim,
            ctrl,
            body_path,
            land=command.land,
            yaw_rad=self._yaw_hold,
            limits=self.flight_limits,
            state=self.flight_state,
        )
        return out

    def hover(
        self,
        duration_s: float,
        position_m: Sequence[float] | None = None,
        *,
        reach: ReachCommand | None = None,
        controller: FlightController | None = None,
    ) -> list[BodyPose]:
        """Hover in the air for ``duration_s`` [s], a limb reaching if asked.

        The robot must be airborne (after ``fly`` with ``land=False``). The body is held at
        ``position_m`` (plan coordinates, z above the standing height; ``None``: where the
        robot believes it is). ``reach``: the limb moves as the command says from the pose it
        holds (the standing pose after a flight), the servos streaming its joint targets every
        tick; a reach longer than the hover is cut off where the hover ends. ``controller``:
        ``None``: :attr:`flight_controller`; it is *not* reset, the hover continues the
        flight. Returns the sampled true poses.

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
            reach.check(self.params)
        if self.feet_on_ground() > 0:
            raise PlantFailure(
                ExitStatus.CONTROL_FAILED, "hover needs the robot airborne (fly first)"
            )
        ctrl = controller if controller is not None else self.flight_controller
        if position_m is None:
            hold = self.flight_state().position_m
        else:
            hold = np.asarray(position_m, dtype=float) + np.array([0.0, 0.0, self.sim.stand_z_m])
        joints = None
        if reach is not None:
            start = self.sim.servos.target_rad.reshape(4, 3)
            cmd = reach

            def joints(t_s: float) -> NDArray[np.float64]:
                return cmd.joints_at(t_s, start)

        flight = FlightRun(
            self.sim, ctrl, self._yaw_hold, self.flight_state, next_sample_s=float(self.data.time)
        )
        hover(flight, hold, duration_s, joints)
        self.sim.record(flight.out)
        return flight.out

    def walk(self, command: WalkCommand) -> list[BodyPose]:
        """Execute the sub-steps by streaming the gait's joint targets to the servos.

        Targets are set every :attr:`TwinConfig.walk_tick_s` (250 Hz) from
        :meth:`JointSchedule.at` at the end of the tick; the rotors are off; the body moves only
        through the feet (:func:`morphomove.sim.twin.walk.stream`). Poses are sampled every
        :attr:`TwinConfig.sample_period_s` and at the end of every sub-step.

        Consecutive commands walk on without stopping
        (:func:`~morphomove.sim.twin.walk.walk_schedule`): a non-final command leaves the robot
        mid-gait (:attr:`gait_state`) at the end of its last sub-step, and the next one
        continues from there, as the paper's robot walked on while its MPC ran once per gait
        cycle. A command whose ``first_pair`` is not the pair due next first brings the robot
        to standing.
        """
        sim, d = self.sim, self.sim.data
        steps = np.asarray(command.substeps_m, dtype=float).reshape(-1)
        start = self.gait_state
        out: list[BodyPose] = []
        if steps.size == 0:
            if command.final and start is not None:
                stream(sim, walk_schedule(command, start, self.params, self.gait), out)
                self.gait_state = None
            if not out:
                sim.record(out)
            return out
        if start is not None and start.next_pair != int(command.first_pair):
            stand_up = WalkCommand(np.zeros(0))
            stream(sim, walk_schedule(stand_up, start, self.params, self.gait), out)
            start = self.gait_state = None
        sched = walk_schedule(command, start, self.params, self.gait)
        sim.rotors.off()
        stream(sim, sched, out)
        self.gait_state = None if command.final else sched.end_state
        if command.final:
            sim.servos.command(self._stand)
        if not out or out[-1].t_s < d.time:
            sim.record(out)
        return out
