"""The twin's sensing: what its sensor reads of the physics, the encoder readings, the leg
odometry and the standing datum, kept in one place beside the plant facade.

:class:`TwinSensing` runs once per control tick (:attr:`~.physics.TwinSim.sense`): it hands the
simulator's true state (:class:`~morphomove.sim.truth.TrueState`, read here, inside the
simulator) to the plant's sensor and estimator (:class:`~morphomove.sim.sensors.Sensing`), with
the leg odometry of the tick when the sensor reads the encoders
(:mod:`~morphomove.sim.twin.odometry`: encoder readings on the nominal geometry, stance from the
gait's joint targets, none while the rotors lift the body), and gives a sensor with downward
sensors the scene below (:mod:`~morphomove.sim.twin.ground_ray`). Everything it gives out is what
the robot could measure: the estimated pose and flight state, the encoder readings and the
standing datum, the estimate's height once a reset settled.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from morphomove.control.base import FlightState
from morphomove.control.commands import BodyPose
from morphomove.robot import MorphoGearParams
from morphomove.sim.sensors import PoseSensor, Sensing, TrueState
from morphomove.sim.twin.ground_ray import ground_probe
from morphomove.sim.twin.model import FootModel, TwinLayout, build_model
from morphomove.sim.twin.odometry import LegOdometry, encoder_readings_rad
from morphomove.sim.twin.physics import TwinSim
from morphomove.sim.twin.state import body_pose, index_model, rotation

TOUCHDOWN_HEIGHT_M = 0.05
"""After a lift, the feet may stand again once the estimated height is within this of the
standing datum [m] (the landing's own margin, :mod:`morphomove.mission.flight`)..."""

TOUCHDOWN_HOLD_S = 0.5
"""...or once the thrust has stayed short of the weight this long [s] (the rotors spun down)."""


class TwinSensing:
    """A twin's sensor, estimator, leg odometry and standing datum (module docstring).

    Parameters
    ----------
    sim : the twin's physics
    sensor : what the robot measures (a registered name or a
        :class:`~morphomove.sim.sensors.PoseSensor`)
    rng : the plant's generator (the sensor draws from a child of it)
    params, layout, foot : the robot, its model layout and its feet: the nominal geometry the
        leg odometry computes with (:func:`~morphomove.sim.twin.model.build_model` without a
        draw)
    substep_s : the gait's sub-step duration [s]

    Attributes
    ----------
    sensing : the sensor and its estimator
    datum_z_m : the standing datum [m]: the estimate's height when the last reset settled
        (the nominal body height before any)
    lifting : the thrust commanded carries (nearly) the weight: no foot is taken to stand
        (set by the plant every control tick)

    Once the rotors have lifted, a tick of less thrust is not a touchdown (a descending
    flight controller's thrust dips below the weight as it corrects): the feet are taken to
    stand again only when the thrust has stayed short for :data:`TOUCHDOWN_HOLD_S` or the
    estimated height is within :data:`TOUCHDOWN_HEIGHT_M` of the datum, a land detector's
    rule from what the robot measures.
    """

    def __init__(
        self,
        sim: TwinSim,
        sensor: str | PoseSensor,
        rng: np.random.Generator,
        params: MorphoGearParams,
        layout: TwinLayout,
        foot: FootModel,
        substep_s: float,
    ) -> None:
        self.sim = sim
        self.sensing = Sensing(sensor, rng, params.gravity_m_s2)
        attach = getattr(self.sensing.sensor, "attach_probe", None)
        if callable(attach):  # the downward sensors see the scene below (a ray through it)
            attach(ground_probe(sim))
        self.datum_z_m = params.body_height_m
        self.lifting = False
        self._lifted = False  # lifted since the feet last stood
        self._short_since_s = 0.0  # when the thrust last fell short of the weight
        self.odometry: LegOdometry | None = None
        encoder = self.sensing.sensor.encoder
        if encoder is not None:
            nominal = build_model(params, foot=foot)
            index = index_model(nominal, layout)
            self.odometry = LegOdometry(nominal, index, layout.joint_names, encoder, substep_s)

    def encoder_rad(self) -> NDArray[np.float64]:
        """(12,) the joint angles as the servos' encoders read them [rad]: offset-unaware (a
        servo reads its goal when it holds it), quantised to the servo's pulse
        (:func:`~morphomove.sim.twin.odometry.encoder_readings_rad`)."""
        servos = self.sim.servos
        q = self.sim.data.qpos[servos.qpos_adr]
        return encoder_readings_rad(q, servos.offset_rad, servos.pulse_rad)

    def true_state(self) -> TrueState:
        """The simulator's state of the body now, as the sensor gets it."""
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

    def start(self) -> None:
        """Begin a run where the robot was put down (the estimate starts there, the odometry
        from the feet as they are)."""
        self.sensing.start(self.true_state())
        self.lifting = False
        self._lifted = False
        if self.odometry is not None:
            self.odometry.reset(
                self.encoder_rad(), self.sim.servos.target_rad, float(self.sim.data.time)
            )

    def settled(self) -> None:
        """The robot stands settled after a reset: the estimate's height is the datum."""
        self.datum_z_m = float(self.sensing.pose().z_m)

    def airborne(self, t_s: float) -> bool:
        """Whether no foot is taken to stand at ``t_s`` [s]: the rotors lift, or lifted and
        the land detector (class docstring) has not seen the touchdown yet."""
        if self.lifting:
            self._lifted, self._short_since_s = True, t_s
            return True
        if not self._lifted:
            return False
        down = self.pose().z_m <= TOUCHDOWN_HEIGHT_M
        if down or t_s - self._short_since_s >= TOUCHDOWN_HOLD_S:
            self._lifted = False
        return self._lifted

    def tick(self) -> None:
        """One sensing tick (after every control tick)."""
        odo = None
        if self.odometry is not None:
            t_s = float(self.sim.data.time)
            odo = self.odometry.read(
                self.encoder_rad(),
                self.sim.servos.target_rad,
                t_s,
                lifting=self.airborne(t_s),
            )
        self.sensing.tick(self.true_state(), odo)

    def pose(self) -> BodyPose:
        """The estimated body pose, z above :attr:`datum_z_m`."""
        pose = self.sensing.pose()
        return BodyPose(
            pose.t_s,
            pose.x_m,
            pose.y_m,
            pose.z_m - self.datum_z_m,
            pose.yaw_rad,
            pose.roll_rad,
            pose.pitch_rad,
        )

    def flight_state(self) -> FlightState:
        """The estimated flight state with the encoder readings of the joints."""
        s = self.sensing.flight_state()
        return FlightState(
            s.position_m, s.velocity_m_s, s.rotation, s.omega_rad_s, self.encoder_rad()
        )
