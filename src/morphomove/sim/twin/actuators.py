"""The twin's actuators: twelve position servos, then six rotors (the model's ``ctrl`` order).

The servos take joint targets [rad] (:func:`set_servo_targets`), the rotors thrusts [N] along
the body z axis (:func:`set_rotor_thrusts`); :func:`rotor_layout` describes the rotors to a
flight controller (:class:`~morphomove.control.flight.RotorLayout`: positions, spin, yaw
reaction, thrust limit), read from the same :class:`~.model.TwinLayout` the model is built from.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from morphomove.control.flight import RotorLayout
from morphomove.sim.twin.model import TwinLayout

N_SERVOS = 12
"""Servo actuators come first in ``ctrl`` (limb by limb, theta0..theta2); the rotors follow."""


def set_servo_targets(data: Any, joints_rad: NDArray[np.float64]) -> None:
    """Command the servos to the (4, 3) or (12,) joint angles ``joints_rad`` [rad]."""
    data.ctrl[:N_SERVOS] = joints_rad.reshape(-1)


def set_rotor_thrusts(data: Any, thrusts_n: NDArray[np.float64]) -> None:
    """Command the rotors to the (R,) thrusts ``thrusts_n`` [N]."""
    data.ctrl[N_SERVOS:] = thrusts_n


def rotors_off(data: Any) -> None:
    """Zero thrust on every rotor."""
    data.ctrl[N_SERVOS:] = 0.0


def rotor_layout(layout: TwinLayout) -> RotorLayout:
    """The twin's rotors as a flight controller sees them."""
    return RotorLayout(
        xy_m=np.array(layout.rotor_xy_m),
        spin=np.array(layout.rotor_spin),
        torque_per_thrust_m=layout.torque_per_thrust_m,
        thrust_max_n=layout.thrust_max_n,
    )
