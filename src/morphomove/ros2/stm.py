"""The stm layer of the twin (pure, no ROS import): the real robot's ``stm_node`` between the
12-angle topics and the servos.

On the robot the ``stm_node`` turns each whole-degree angle of ``/angles_control`` and
``/angles_control_mg`` (``Int8MultiArray``, 12 values joint-type-major:
:mod:`morphomove.ros2.joints`) into a servo goal through a per-joint zero and sign, and
forwards ``/speed`` (16 servo speed limits: 12 limb servos, 4 wrist) and ``/wrist`` (4 wrist
angles) to the microcontroller (facts file, "The real robot's control stack"). For the twin
the zero and sign are the identity
(:func:`~morphomove.sim.twin.command_path.stm_goal_rad`: the twin's residual zero errors are
the imperfections' draws, already in its servo chain) and the angles are in the executor's
convention, which is the package's IK convention
(:mod:`~morphomove.sim.twin.command_path`, Convention): :meth:`StmLayer.goals_rad` is the
(4, 3) servo goals [rad] the twin's servos take.

``/speed`` and ``/wrist`` are validated and held (:attr:`StmLayer.speed`,
:attr:`StmLayer.wrist`); the twin has no wrist servos, and its limb servos keep their own
model's speed limit (:mod:`morphomove.sim.servo`), so neither moves the twin.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from morphomove.ros2.joints import limbs_from_angles12
from morphomove.sim.twin.command_path import stm_goal_rad

__all__ = ["N_ANGLES", "N_SPEEDS", "N_WRIST", "StmLayer", "check_int_array"]

N_ANGLES = 12
"""Values of an angle array."""

N_SPEEDS = 16
"""Values of a ``/speed`` array (12 limb servos, 4 wrist)."""

N_WRIST = 4
"""Values of a ``/wrist`` array."""


def check_int_array(
    data: Sequence[int] | NDArray[np.integer],
    size: int,
    topic: str,
    low: int | None = None,
    high: int | None = None,
) -> NDArray[np.int64]:
    """``data`` as ``size`` integers, each within ``[low, high]`` when given.

    Raises
    ------
    ValueError
        A message naming ``topic``: the wrong number of values, or one out of range.
    """
    a = np.asarray(data, dtype=np.int64).reshape(-1)
    if a.size != size:
        raise ValueError(f"{topic}: needs {size} values, got {a.size}")
    if low is not None and np.any(a < low):
        raise ValueError(f"{topic}: value {int(a.min())} below {low}")
    if high is not None and np.any(a > high):
        raise ValueError(f"{topic}: value {int(a.max())} above {high}")
    return a


class StmLayer:
    """The latest angles, speeds and wrist angles the stm layer holds (module docstring).

    Parameters
    ----------
    stand_deg : (4, 3) the angles it holds before any message [whole deg] (the pose the twin
        is put down in)
    """

    def __init__(self, stand_deg: NDArray[np.integer]) -> None:
        self._deg = np.asarray(stand_deg, dtype=np.int64).reshape(4, 3).copy()
        self.speed: NDArray[np.int64] | None = None
        """The last ``/speed`` (16,), held (``None``: none yet)."""
        self.wrist: NDArray[np.int64] | None = None
        """The last ``/wrist`` (4,), held (``None``: none yet)."""
        self.updates = 0
        """Angle arrays taken."""

    def take_angles(self, data: Sequence[int] | NDArray[np.integer], topic: str) -> None:
        """A 12-angle array (``/angles_control`` or ``/angles_control_mg``, named ``topic``).

        Raises
        ------
        ValueError
            Not 12 values (the message names ``topic``); the held angles are kept.
        """
        a = check_int_array(data, N_ANGLES, topic, -128, 127)
        self._deg = limbs_from_angles12(a).astype(np.int64)
        self.updates += 1

    def take_speed(self, data: Sequence[int] | NDArray[np.integer]) -> None:
        """A ``/speed`` array: 16 non-negative values, held.

        Raises
        ------
        ValueError
            Not 16 values, or a negative one.
        """
        self.speed = check_int_array(data, N_SPEEDS, "/speed", 0, None)

    def take_wrist(self, data: Sequence[int] | NDArray[np.integer]) -> None:
        """A ``/wrist`` array: 4 values, held.

        Raises
        ------
        ValueError
            Not 4 values.
        """
        self.wrist = check_int_array(data, N_WRIST, "/wrist")

    @property
    def angles_deg(self) -> NDArray[np.int64]:
        """(4, 3) the held angles [whole deg], package order."""
        return self._deg.copy()

    def goals_rad(self) -> NDArray[np.float64]:
        """(4, 3) the servo goals [rad] of the held angles (the twin's identity zero and
        sign)."""
        return stm_goal_rad(self._deg.astype(np.int8))
