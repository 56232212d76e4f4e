"""Reading the twin's MuJoCo state: pure functions of the model, the data and a geom index.

:class:`TwinIndex` names the model's parts once (the base body, the robot / obstacle / foot /
ground geoms); the readers below turn an ``MjData`` into the plant's messages: the body pose
(:func:`body_pose`, z above the standing height), the tilt, the
:class:`~morphomove.control.base.FlightState` a flight controller sees, the feet on the ground.
:func:`composite_inertia` and :func:`robot_radius_m` read the standing robot from a scratch
``MjData`` (the vehicle's inertia for the flight controller, the clearance the plant declares);
:func:`flight_mass_model` reads the bodies' mass properties for a model-based flight controller.

Frames: world z up; rotation matrices map body to world (MuJoCo's ``xmat``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from morphomove.control.base import FlightState
from morphomove.control.commands import BodyPose
from morphomove.robot import LIMB_NAMES, MorphoGearParams
from morphomove.rotations import euler_zyx, quat_yaw, yaw_of
from morphomove.sim.twin.model import TwinLayout
from morphomove.vehicle import MassModel, limb_geometry

__all__ = [
    "TwinIndex",
    "body_pose",
    "composite_com_m",
    "composite_inertia",
    "feet_on_ground",
    "flight_mass_model",
    "flight_state",
    "index_model",
    "quat_yaw",
    "robot_radius_m",
    "rotation",
    "tilt_rad",
    "yaw_of",
]


@dataclass(frozen=True, eq=False)
class TwinIndex:
    """Where the parts of a twin model are (names as :func:`~.model.build_mjcf` writes them).

    Attributes
    ----------
    base_body : id of the ``base`` body (the free joint's body)
    robot_geoms : (ngeom,) bool mask of the robot's geoms (``robot_*``, :class:`~.model.TwinLayout`)
    obstacle_geoms : (ngeom,) bool mask of the obstacle geoms (``obstacle_*``)
    foot_geoms : (4,) int ids of the foot geoms (``*_foot``)
    ground_geom : id of the ``ground`` geom
    """

    base_body: int
    robot_geoms: NDArray[np.bool_]
    obstacle_geoms: NDArray[np.bool_]
    foot_geoms: NDArray[np.int64]
    ground_geom: int


def index_model(model: Any, layout: TwinLayout) -> TwinIndex:
    """The :class:`TwinIndex` of a twin ``MjModel`` built with ``layout``'s geom names."""
    names = [model.geom(i).name for i in range(model.ngeom)]
    return TwinIndex(
        base_body=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "base"),
        robot_geoms=np.array([n.startswith(layout.robot_geom_prefix) for n in names]),
        obstacle_geoms=np.array([n.startswith(layout.obstacle_geom_prefix) for n in names]),
        foot_geoms=np.array([i for i, n in enumerate(names) if n.endswith("_foot")]),
        ground_geom=names.index("ground"),
    )


def rotation(data: Any, index: TwinIndex) -> NDArray[np.float64]:
    """(3, 3) body-to-world rotation of the base (a copy)."""
    return data.xmat[index.base_body].reshape(3, 3).copy()


def body_pose(data: Any, index: TwinIndex, stand_z_m: float) -> BodyPose:
    """The body pose: ``x, y`` of the body centre, ``z`` above the standing height ``stand_z_m``
    [m] (the plan's convention, see :mod:`morphomove.sim.twin.plant`), yaw, roll, pitch [rad]."""
    yaw, roll, pitch = euler_zyx(rotation(data, index))
    return BodyPose(
        t_s=float(data.time),
        x_m=float(data.qpos[0]),
        y_m=float(data.qpos[1]),
        z_m=float(data.qpos[2] - stand_z_m),
        yaw_rad=yaw,
        roll_rad=roll,
        pitch_rad=pitch,
    )


def tilt_rad(data: Any, index: TwinIndex) -> float:
    """Angle between the body z axis and the vertical [rad]."""
    return math.acos(max(-1.0, min(1.0, float(rotation(data, index)[2, 2]))))


def flight_state(data: Any, index: TwinIndex) -> FlightState:
    """What a flight controller sees: position, velocity (world), rotation, body rates."""
    return FlightState(
        position_m=data.qpos[0:3].copy(),
        velocity_m_s=data.qvel[0:3].copy(),
        rotation=rotation(data, index),
        omega_rad_s=data.qvel[3:6].copy(),
    )


def feet_on_ground(data: Any, index: TwinIndex) -> int:
    """Number of feet touching the ground."""
    n = data.ncon
    if n == 0:
        return 0
    g = data.contact.geom[:n]
    feet = set(index.foot_geoms.tolist())
    ground = index.ground_geom
    return len(
        {int(a if a in feet else b) for a, b in g if ground in (a, b) and (a in feet or b in feet)}
    )


def _standing_data(model: Any, standing_rad: NDArray[np.float64]) -> Any:
    """A scratch ``MjData`` of the robot standing level at the origin (forward kinematics)."""
    d = mujoco.MjData(model)
    d.qpos[3:7] = [1, 0, 0, 0]
    d.qpos[7:19] = standing_rad.reshape(-1)
    mujoco.mj_forward(model, d)
    return d


def composite_com_m(model: Any, joints_rad: NDArray[np.float64]) -> NDArray[np.float64]:
    """(3,) centre of mass of the whole robot, level at the origin in the joint pose
    ``joints_rad`` (4, 3) [rad], body axes [m] (forward kinematics of the model)."""
    d = _standing_data(model, joints_rad)
    masses = model.body_mass
    return np.asarray((masses[:, None] * d.xipos).sum(0) / masses.sum() - d.qpos[0:3])


def composite_inertia(model: Any, standing_rad: NDArray[np.float64]) -> NDArray[np.float64]:
    """(3,) principal moments of the whole robot standing in the joint pose ``standing_rad``
    (4, 3) [rad], about its centre of mass, body axes [kg m^2]."""
    d = _standing_data(model, standing_rad)
    masses = model.body_mass
    com = (masses[:, None] * d.xipos).sum(0) / masses.sum()
    total = np.zeros((3, 3))
    for b in range(1, model.nbody):
        r = d.ximat[b].reshape(3, 3)
        inert = r @ np.diag(model.body_inertia[b]) @ r.T
        dv = d.xipos[b] - com
        total += inert + masses[b] * (dv @ dv * np.eye(3) - np.outer(dv, dv))
    return np.diag(total).copy()


def robot_radius_m(model: Any, index: TwinIndex, standing_rad: NDArray[np.float64]) -> float:
    """Largest horizontal distance of any robot geom's surface from the body axis [m], standing
    in the joint pose ``standing_rad`` (the propeller tips, 0.565 m for MorphoGear)."""
    d = _standing_data(model, standing_rad)
    reach = 0.0
    for g in np.flatnonzero(index.robot_geoms):
        centre = float(np.linalg.norm(d.geom_xpos[g][:2] - d.qpos[:2]))
        reach = max(reach, centre + float(model.geom_rbound[g]))
    return reach


def _body_inertia(model: Any, body: int) -> NDArray[np.float64]:
    """(3, 3) inertia of ``body`` about its centre of mass in the body's own axes [kg m^2]."""
    r = np.zeros(9)
    mujoco.mju_quat2Mat(r, model.body_iquat[body])
    rot = r.reshape(3, 3)
    return np.asarray(rot @ np.diag(model.body_inertia[body]) @ rot.T)


def flight_mass_model(
    model: Any, params: MorphoGearParams, standing_rad: NDArray[np.float64]
) -> MassModel:
    """The :class:`~morphomove.vehicle.MassModel` of a twin ``MjModel``: the
    base's and every link's mass, centre of mass and inertia as MuJoCo compiled them (from the
    geoms :mod:`~morphomove.sim.twin.model` writes), the chain's geometry from ``params``
    (:func:`~morphomove.vehicle.limb_geometry`), ``standing_rad`` (4, 3) [rad]
    the pose assumed when a flight state carries no joint angles. A drawn model's link-length
    and mounting errors are not in the chain (the controller knows the nominal robot)."""
    base = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "base")
    names = [[f"{limb}_{link}" for link in ("shoulder", "femur", "tibia")] for limb in LIMB_NAMES]
    ids = [[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, n) for n in row] for row in names]
    return MassModel(
        base_mass_kg=float(model.body_mass[base]),
        base_com_m=np.array(model.body_ipos[base], dtype=float),
        base_inertia_kg_m2=_body_inertia(model, base),
        link_mass_kg=np.array([[model.body_mass[b] for b in row] for row in ids], dtype=float),
        link_com_m=np.array([[model.body_ipos[b] for b in row] for row in ids], dtype=float),
        link_inertia_kg_m2=np.array([[_body_inertia(model, b) for b in row] for row in ids]),
        standing_rad=np.asarray(standing_rad, dtype=float).reshape(4, 3).copy(),
        gravity_m_s2=params.gravity_m_s2,
        **limb_geometry(params),
    )
