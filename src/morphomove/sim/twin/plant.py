"""The MuJoCo digital twin behind the :class:`~morphomove.sim.plant.Plant` protocol.

It plays the part of the paper's Unity twin (Section VI-A, Fig. 6): the controllers send
sub-step lengths (the MPC of Section V-B, turned into joint angles by eqs. IK1-IK3 through the
gait schedule) and flight paths (Algorithm 1's 3D segments), and read back the body pose.

The twin executes commands *physically*: walking streams the gait's joint targets
(:mod:`morphomove.gait.schedule`) to the twelve position servos at :attr:`TwinConfig.walk_tick_s`
(250 Hz) and the body moves only through foot contacts — the base is never moved or corrected
by hand. Flying runs the cascaded controller of :mod:`morphomove.control.flight` on the measured
state at :attr:`TwinConfig.fly_tick_s` and sends six rotor thrusts, legs held in the standing
pose. Between control ticks ``mj_step(model, data, nstep=k)`` advances the physics.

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
next command continues from there with no stop in between (:meth:`TwinPlant.walk_schedule`),
as the paper's robot walked on while its MPC ran once per gait cycle. Only the first command of
a walk has the gait's lead-in and only the final one (or an empty final command, or a take-off)
the lead-out to standing.

The twin also declares :attr:`TwinPlant.clearance_m`, the distance its body needs from
obstacles, which the mission runner uses as the planner's inflation.

Seeding: the physics itself is deterministic. The ``seed`` (with ``disturbance="default"``)
perturbs the foot friction (+-10 %) and the initial pose (+-2 mm, +-0.3 deg of yaw), which is
enough to make runs differ; ``disturbance="none"`` turns the perturbation off.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from morphomove.control.base import make_flight_controller
from morphomove.control.commands import BodyPose, FlyCommand, WalkCommand
from morphomove.control.flight import (
    FlightState,
    ReferenceLimits,
    RefPoint,
    RotorLayout,
    VehicleParams,
    polyline_reference,
)
from morphomove.gait.params import DEFAULT_GAIT, GaitParams
from morphomove.gait.schedule import (
    GaitState,
    JointSchedule,
    build_schedule,
    standing_pose_rad,
)
from morphomove.gait.trajectory import gait_max_step_m
from morphomove.robot import MorphoGearParams
from morphomove.sim.plant import PlantFailure
from morphomove.sim.twin.model import TIMESTEP_S, TwinLayout, build_model, layout
from morphomove.status import ExitStatus
from morphomove.world.grid import Box

FrameHook = Callable[[Any, Any], None]
"""Called as ``hook(model, data)`` after every control tick (video recording)."""


@dataclass(frozen=True)
class TwinConfig:
    """Run settings of the twin (timing, limits, landing).

    Attributes
    ----------
    walk_tick_s, fly_tick_s : control periods while walking / flying [s]
    settle_s : standing still after reset and after landing [s]
    sample_period_s : pose samples returned by walk/fly (plus one at every sub-step end) [s]
    fall_tilt_rad : body tilt that counts as a fall
    max_speed_m_s : a body faster than this has diverged
    walk_margin_s, fly_margin_s : simulated-time budget beyond the nominal duration [s]
    touchdown_speed_m_s : descent speed of the final touchdown [m/s]
    thrust_ramp_s : thrust ramp-down after touchdown [s]
    friction_jitter : relative foot-friction perturbation (seeded)
    pose_jitter_m, yaw_jitter_rad : initial pose perturbation (seeded)
    """

    walk_tick_s: float = 0.004
    fly_tick_s: float = 0.004
    settle_s: float = 0.6
    sample_period_s: float = 0.1
    fall_tilt_rad: float = math.radians(45.0)
    max_speed_m_s: float = 20.0
    walk_margin_s: float = 2.0
    fly_margin_s: float = 20.0
    touchdown_speed_m_s: float = 0.15
    thrust_ramp_s: float = 1.0
    friction_jitter: float = 0.1
    pose_jitter_m: float = 0.002
    yaw_jitter_rad: float = math.radians(0.3)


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


def _yaw_of(rot: NDArray[np.float64]) -> float:
    return math.atan2(rot[1, 0], rot[0, 0])


def _quat_yaw(yaw: float) -> NDArray[np.float64]:
    return np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])


CLEARANCE_MARGIN_M = 0.10
"""Margin added to the robot's own radius for :attr:`TwinPlant.clearance_m` [m]: the canter
gait zig-zags ``a sin 45 deg`` = 8.5 cm off its path between gait-cycle ends (0.12 m
sub-steps), and the flight controller overshoots corners by ~2.5 cm."""

TWIN_GAIT = replace(DEFAULT_GAIT, stance_center_m=TWIN_STANCE_CENTER_M)
"""The gait the twin walks with the default robot: the default canter gait with the stance at
:data:`TWIN_STANCE_CENTER_M` (for other params see :func:`twin_gait`)."""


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
    seed : seeds the perturbations (see the module docstring)
    disturbance : ``"default"`` (seeded perturbations) or ``"none"``
    config : :class:`TwinConfig`
    gait : gait timing and shape (:class:`~morphomove.gait.params.GaitParams`); ``None``
        (default): :func:`twin_gait` of ``params`` (:data:`TWIN_GAIT` with the robot's
        ``walk_substep_time_s``); an explicit gait is used as given. The twin always uses it
        with ``stand_s = 0`` (see :meth:`walk`)
    """

    def __init__(
        self,
        params: MorphoGearParams,
        boxes: Sequence[Box] = (),
        world_size_m: Sequence[float] = (8.0, 4.0, 3.0),
        *,
        seed: int = 0,
        disturbance: str = "default",
        config: TwinConfig = TwinConfig(),
        gait: GaitParams | None = None,
    ) -> None:
        self.params = params
        self.gait = replace(gait if gait is not None else twin_gait(params), stand_s=0.0)
        self.config = config
        self.model = build_model(params, boxes, world_size_m)
        self.data = mujoco.MjData(self.model)
        self.layout: TwinLayout = layout(params)
        self.rng = np.random.default_rng(seed)
        self.disturbance = disturbance
        self.frame_hook: FrameHook | None = None
        self.history: list[BodyPose] = []
        m = self.model
        self._base = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "base")
        names = [m.geom(i).name for i in range(m.ngeom)]
        self._robot_geom = np.array([n.startswith("robot_") for n in names])
        self._obstacle_geom = np.array([n.startswith("obstacle_") for n in names])
        self._foot_geoms = np.array([i for i, n in enumerate(names) if n.endswith("_foot")])
        self._ground = names.index("ground")
        self._n_joint = 12
        self._stand = standing_pose_rad(params, self.gait)
        self._stand_z = params.body_height_m
        self._yaw_hold = 0.0
        self.gait_state: GaitState | None = None
        """Where the feet are after a non-final walk command (``None``: standing)."""
        if disturbance == "default" and config.friction_jitter > 0:
            scale = 1.0 + config.friction_jitter * self.rng.uniform(-1, 1, len(self._foot_geoms))
            m.geom_friction[self._foot_geoms, 0] *= scale
        rot = RotorLayout(
            xy_m=np.array(self.layout.rotor_xy_m),
            spin=np.array(self.layout.rotor_spin),
            torque_per_thrust_m=self.layout.torque_per_thrust_m,
            thrust_max_n=self.layout.thrust_max_n,
        )
        self.rotors = rot
        self.vehicle = VehicleParams(
            mass_kg=float(mujoco.mj_getTotalmass(m)),
            inertia_kg_m2=self._composite_inertia(),
            gravity_m_s2=params.gravity_m_s2,
        )
        self.flight = make_flight_controller("cascaded", self.vehicle, rot)
        self.clearance_m = self._robot_radius() + CLEARANCE_MARGIN_M
        """Clearance the twin's body needs from obstacles [m]: its horizontal radius (the
        propeller tips, 0.565 m for MorphoGear) plus :data:`CLEARANCE_MARGIN_M`, 0.665 m in
        all. The planner's grid is a point robot's; the mission runner plans with obstacles
        inflated by this much for a plant that declares it (``planner.inflation_m`` is the
        footprint)."""
        self.flight_limits = ReferenceLimits()

    # ------------------------------------------------------------------ state access
    def _robot_radius(self) -> float:
        """Largest horizontal distance of any robot geom's surface from the body axis [m]."""
        m, d = self.model, mujoco.MjData(self.model)
        d.qpos[3:7] = [1, 0, 0, 0]
        d.qpos[7:19] = self._stand.reshape(-1)
        mujoco.mj_forward(m, d)
        reach = 0.0
        for g in np.flatnonzero(self._robot_geom):
            centre = float(np.linalg.norm(d.geom_xpos[g][:2] - d.qpos[:2]))
            reach = max(reach, centre + float(m.geom_rbound[g]))
        return reach

    def _composite_inertia(self) -> NDArray[np.float64]:
        """Principal moments of the whole robot (standing pose) about its COM, body axes."""
        m, d = self.model, mujoco.MjData(self.model)
        d.qpos[3:7] = [1, 0, 0, 0]
        d.qpos[7:19] = self._stand.reshape(-1)
        mujoco.mj_forward(m, d)
        masses = m.body_mass
        com = (masses[:, None] * d.xipos).sum(0) / masses.sum()
        total = np.zeros((3, 3))
        for b in range(1, m.nbody):
            r = d.ximat[b].reshape(3, 3)
            inert = r @ np.diag(m.body_inertia[b]) @ r.T
            dv = d.xipos[b] - com
            total += inert + masses[b] * (dv @ dv * np.eye(3) - np.outer(dv, dv))
        return np.diag(total).copy()

    def _rotation(self) -> NDArray[np.float64]:
        return self.data.xmat[self._base].reshape(3, 3).copy()

    def observe(self) -> BodyPose:
        """Current body pose (z above the standing height, see the module docstring)."""
        d = self.data
        rot = self._rotation()
        roll = math.atan2(rot[2, 1], rot[2, 2])
        pitch = -math.asin(max(-1.0, min(1.0, rot[2, 0])))
        return BodyPose(
            t_s=float(d.time),
            x_m=float(d.qpos[0]),
            y_m=float(d.qpos[1]),
            z_m=float(d.qpos[2] - self._stand_z),
            yaw_rad=_yaw_of(rot),
            roll_rad=roll,
            pitch_rad=pitch,
        )

    def tilt_rad(self) -> float:
        """Angle between the body z axis and the vertical [rad]."""
        return math.acos(max(-1.0, min(1.0, float(self._rotation()[2, 2]))))

    def _flight_state(self) -> FlightState:
        d = self.data
        return FlightState(
            position_m=d.qpos[0:3].copy(),
            velocity_m_s=d.qvel[0:3].copy(),
            rotation=self._rotation(),
            omega_rad_s=d.qvel[3:6].copy(),
        )

    def feet_on_ground(self) -> int:
        """Number of feet touching the ground."""
        d = self.data
        n = d.ncon
        if n == 0:
            return 0
        g = d.contact.geom[:n]
        feet = set(self._foot_geoms.tolist())
        return len(
            {
                int(a if a in feet else b)
                for a, b in g
                if self._ground in (a, b) and (a in feet or b in feet)
            }
        )

    # ------------------------------------------------------------------ checks
    def _check(self, what: str) -> None:
        d = self.data
        if not (np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))):
            raise PlantFailure(
                ExitStatus.DIVERGED, f"non-finite state while {what} at t = {d.time:.2f} s"
            )
        if float(np.linalg.norm(d.qvel[0:3])) > self.config.max_speed_m_s:
            raise PlantFailure(
                ExitStatus.DIVERGED,
                f"body speed {np.linalg.norm(d.qvel[0:3]):.1f} m/s while {what} "
                f"at t = {d.time:.2f} s",
            )
        n = d.ncon
        if n:
            g = d.contact.geom[:n]
            rob = self._robot_geom[g]
            obs = self._obstacle_geom[g]
            hit = (rob[:, 0] & obs[:, 1]) | (rob[:, 1] & obs[:, 0])
            if np.any(hit):
                k = int(np.flatnonzero(hit)[0])
                a, b = (self.model.geom(int(i)).name for i in g[k])
                raise PlantFailure(
                    ExitStatus.COLLIDED,
                    f"{a} touched {b} while {what} at t = {d.time:.2f} s, "
                    f"body at ({d.qpos[0]:.2f}, {d.qpos[1]:.2f}, {d.qpos[2]:.2f}) m",
                )
        tilt = self.tilt_rad()
        if tilt > self.config.fall_tilt_rad:
            raise PlantFailure(
                ExitStatus.FELL,
                f"body tilted {math.degrees(tilt):.0f} deg (limit "
                f"{math.degrees(self.config.fall_tilt_rad):.0f}) while {what} "
                f"at t = {d.time:.2f} s",
            )

    def _advance(self, tick_s: float, what: str) -> None:
        nstep = max(1, round(tick_s / TIMESTEP_S))
        mujoco.mj_step(self.model, self.data, nstep=nstep)
        self._check(what)
        if self.frame_hook is not None:
            self.frame_hook(self.model, self.data)

    def _record(self, out: list[BodyPose]) -> BodyPose:
        pose = self.observe()
        out.append(pose)
        self.history.append(pose)
        return pose

    # ------------------------------------------------------------------ protocol
    def reset(self, position_m: NDArray[np.float64], yaw_rad: float = 0.0) -> BodyPose:
        """Stand the robot at ``position_m`` (xy; z = 0 on the ground), settle, return the pose."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        p = np.asarray(position_m, dtype=float).reshape(-1)
        jitter = self.disturbance == "default"
        dxy = self.rng.uniform(-1, 1, 2) * self.config.pose_jitter_m if jitter else np.zeros(2)
        dyaw = float(self.rng.uniform(-1, 1)) * self.config.yaw_jitter_rad if jitter else 0.0
        self._yaw_hold = float(yaw_rad)
        d.qpos[0:2] = p[:2] + dxy
        d.qpos[3:7] = _quat_yaw(yaw_rad + dyaw)
        d.qpos[7:19] = self._stand.reshape(-1)
        d.ctrl[:12] = self._stand.reshape(-1)
        d.ctrl[12:] = 0.0
        # drop height: the lowest foot just touches the ground
        d.qpos[2] = 1.0
        mujoco.mj_forward(m, d)
        lowest = min(float(d.geom_xpos[g][2]) for g in self._foot_geoms)
        r_foot = float(m.geom_size[self._foot_geoms[0]][0])
        d.qpos[2] = 1.0 - (lowest - r_foot) + 1e-4
        mujoco.mj_forward(m, d)
        settle: list[BodyPose] = []
        t_end = d.time + self.config.settle_s
        while d.time < t_end - 1e-9:
            self._advance(self.config.walk_tick_s, "settling")
        self._stand_z = float(d.qpos[2])
        self.history = []
        self.gait_state = None
        return self._record(settle)

    def fly(self, command: FlyCommand) -> list[BodyPose]:
        """Take off, follow ``command.path_m`` (plan coordinates) and land if asked.

        The first path point is replaced by the current position, so the climb starts where
        the robot actually stands. After the reference ends, a touchdown descent at
        :attr:`TwinConfig.touchdown_speed_m_s` runs until all four feet touch the ground, then
        the thrust ramps down to zero and the robot settles on its legs.
        """
        cfg, d = self.config, self.data
        path = np.array(command.path_m, dtype=float).reshape(-1, 3)
        body_path = path + np.array([0.0, 0.0, self._stand_z])
        body_path[0] = d.qpos[0:3]
        ref = polyline_reference(body_path, self.flight_limits)
        out: list[BodyPose] = []
        if self.gait_state is not None:  # a walk left mid-gait: stand first (lead-out)
            out += self.walk(WalkCommand(np.zeros(0), final=True))
            body_path[0] = d.qpos[0:3]
            ref = polyline_reference(body_path, self.flight_limits)
        self.data.ctrl[:12] = self._stand.reshape(-1)
        self.flight.reset()
        t0 = float(d.time)
        next_sample = t0
        yaw = self._yaw_hold
        deadline = t0 + ref.duration_s + cfg.fly_margin_s
        tick = cfg.fly_tick_s
        airborne = False

        def control(r: RefPoint, scale: float = 1.0, integrate: bool = True) -> None:
            d.ctrl[12:] = self.flight.step(
                self._flight_state(), r, yaw, tick, thrust_scale=scale, integrate=integrate
            )

        # follow the path
        while d.time - t0 < ref.duration_s:
            r = ref.at(d.time - t0)
            airborne = airborne or self.feet_on_ground() == 0
            control(r, integrate=airborne)
            self._advance(tick, "flying")
            if d.time >= next_sample:
                self._record(out)
                next_sample += cfg.sample_period_s
        if not command.land:
            self._record(out)
            return out
        # touchdown: keep descending slowly until all feet are down
        end = ref.at(ref.duration_s).position_m.copy()
        z = float(d.qpos[2])
        while self.feet_on_ground() < 4:
            if d.time > deadline:
                raise PlantFailure(
                    ExitStatus.TIMED_OUT,
                    f"no touchdown within {cfg.fly_margin_s:.0f} s "
                    "after the end of the flight path",
                )
            z -= cfg.touchdown_speed_m_s * tick
            r = RefPoint(
                np.array([end[0], end[1], z]),
                np.array([0.0, 0.0, -cfg.touchdown_speed_m_s]),
                np.zeros(3),
            )
            control(r)
            self._advance(tick, "landing")
            if d.time >= next_sample:
                self._record(out)
                next_sample += cfg.sample_period_s
        # ramp the thrust down while the attitude loop keeps the body level
        hold = RefPoint(
            np.array([end[0], end[1], float(d.qpos[2]) - 0.05]), np.zeros(3), np.zeros(3)
        )
        t_touch = float(d.time)
        while d.time - t_touch < cfg.thrust_ramp_s:
            scale = max(0.0, 1.0 - (d.time - t_touch) / cfg.thrust_ramp_s)
            control(hold, scale=scale, integrate=False)
            self._advance(tick, "landing")
            if d.time >= next_sample:
                self._record(out)
                next_sample += cfg.sample_period_s
        d.ctrl[12:] = 0.0
        t_end = d.time + cfg.settle_s
        while d.time < t_end:
            self._advance(cfg.walk_tick_s, "settling after landing")
        self._record(out)
        return out

    def walk_schedule(self, command: WalkCommand, start: GaitState | None = None) -> JointSchedule:
        """The joint schedule the twin streams for ``command`` from the gait state ``start``.

        ``start=None``: from standing, with the gait's lead-in sub-step (the first pair swings
        to the start of its stance while the other pair stands). A :class:`GaitState` (the
        previous non-final command's end): walking on from where the feet are, with no
        lead-in unless the first stance would not fit from there
        (:func:`morphomove.gait.schedule.build_schedule`). A ``final`` command ends with the
        lead-out sub-step back to standing; a non-final one ends walking, its last swing
        landing where a stance of ``command.next_substep_m`` starts (default: the next pair
        repeats its last sub-step), clipped to the gait's sub-step limit. An empty final
        command from a walking state is the lead-out alone.
        """
        steps = np.asarray(command.substeps_m, dtype=float).reshape(-1)
        next_step: float | None = None
        if not command.final:
            limit = gait_max_step_m(self.params, self.gait)
            if command.next_substep_m is not None and math.isfinite(command.next_substep_m):
                next_step = float(command.next_substep_m)
            elif steps.size >= 2:
                next_step = float(steps[-2])
            else:
                nxt = (int(command.first_pair) + steps.size) % 2
                next_step = float(start.last_step_m[nxt]) if start is not None else 0.0
            next_step = max(-limit, min(limit, next_step))
        return build_schedule(
            steps,
            int(command.first_pair),
            self.params,
            self.gait,
            start=start,
            next_step_m=next_step,
        )

    def walk(self, command: WalkCommand) -> list[BodyPose]:
        """Execute the sub-steps by streaming the gait's joint targets to the servos.

        Targets are set every :attr:`TwinConfig.walk_tick_s` (250 Hz) from
        :meth:`JointSchedule.at` at the end of the tick; the rotors are off; the body moves only
        through the feet. Poses are sampled every :attr:`TwinConfig.sample_period_s` and at the
        end of every sub-step.

        Consecutive commands walk on without stopping (:meth:`walk_schedule`): a non-final
        command leaves the robot mid-gait (:attr:`gait_state`) at the end of its last
        sub-step, and the next one continues from there, as the paper's robot walked on while
        its MPC ran once per gait cycle. A command whose ``first_pair`` is not the pair due
        next first brings the robot to standing.
        """
        d = self.data
        steps = np.asarray(command.substeps_m, dtype=float).reshape(-1)
        start = self.gait_state
        out: list[BodyPose] = []
        if steps.size == 0:
            if command.final and start is not None:
                self._stream(self.walk_schedule(command, start), out)
                self.gait_state = None
            if not out:
                self._record(out)
            return out
        if start is not None and start.next_pair != int(command.first_pair):
            self._stream(self.walk_schedule(WalkCommand(np.zeros(0)), start), out)
            start = self.gait_state = None
        sched = self.walk_schedule(command, start)
        d.ctrl[12:] = 0.0
        self._stream(sched, out)
        self.gait_state = None if command.final else sched.end_state
        if command.final:
            d.ctrl[:12] = self._stand.reshape(-1)
        if not out or out[-1].t_s < d.time:
            self._record(out)
        return out

    def _stream(self, sched: JointSchedule, out: list[BodyPose]) -> None:
        """Stream ``sched`` to the servos from now on; append the sampled poses to ``out``."""
        cfg, d = self.config, self.data
        t0 = float(d.time)
        duration = sched.duration_s
        ends = [float(e) - float(sched.times_s[0]) for e in sched.substep_end_s]
        next_sample = t0 + cfg.sample_period_s
        deadline = t0 + duration + cfg.walk_margin_s
        while d.time - t0 < duration - 1e-9:
            t = d.time - t0 + cfg.walk_tick_s  # the target for the end of this tick
            d.ctrl[:12] = sched.at(float(sched.times_s[0]) + min(t, duration)).reshape(-1)
            self._advance(cfg.walk_tick_s, "walking")
            if d.time > deadline:  # pragma: no cover - the loop is bounded by duration
                raise PlantFailure(ExitStatus.TIMED_OUT, "walk overran its time budget")
            if ends and d.time - t0 >= ends[0] - 1e-9:
                ends.pop(0)
                self._record(out)
                next_sample = d.time + cfg.sample_period_s
            elif d.time >= next_sample:
                self._record(out)
                next_sample += cfg.sample_period_s
        if duration > 0 and (not out or out[-1].t_s < d.time - 1e-9):
            self._record(out)
