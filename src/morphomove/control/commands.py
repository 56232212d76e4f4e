"""The messages between controllers and plants: the body pose a plant reports and the walk and
fly commands it executes (as the paper's ROS topics between its controller and Unity).

They live in the control layer, below the plants, so that controllers produce them without
importing any plant, and every plant (:mod:`morphomove.sim`) consumes them.

* :class:`WalkCommand`: signed sub-step lengths for consecutive sub-steps (the MPC's first two
  per gait cycle, or the open-loop nominal ones), starting with diagonal pair ``first_pair``
  (see :mod:`morphomove.gait.stepping`). The body yaw is held.
* :class:`FlyCommand`: a 3D polyline to follow by flight, from the current position (take-off
  when standing) to its last point, landing there when ``land`` is set.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class BodyPose:
    """Observed body pose: time [s], position [m] and attitude [rad] in the world frame."""

    t_s: float
    x_m: float
    y_m: float
    z_m: float
    yaw_rad: float
    roll_rad: float = 0.0
    pitch_rad: float = 0.0

    @property
    def xy(self) -> NDArray[np.float64]:
        """``(2,)`` horizontal position [m]."""
        return np.array([self.x_m, self.y_m])

    @property
    def xyz(self) -> NDArray[np.float64]:
        """``(3,)`` position [m]."""
        return np.array([self.x_m, self.y_m, self.z_m])

    def as_row(self) -> list[float]:
        """``[t, x, y, z, yaw]``: one row of the JSON ``trajectory`` contract."""
        return [self.t_s, self.x_m, self.y_m, self.z_m, self.yaw_rad]


@dataclass(frozen=True, eq=False)
class WalkCommand:
    """Walk consecutive sub-steps: ``substeps_m`` (n,) signed lengths, ``first_pair`` 0 or 1.

    ``final`` (default True): the walk ends with this command, so a plant with a gait (the
    MuJoCo twin) ends it standing. ``final=False``: more sub-steps follow, starting with the
    pair after the last one here; the plant may end the command mid-walk (all feet down, the
    last swing landed where a stance of ``next_substep_m`` starts, a prediction; ``None``: the
    plant's own guess) and continue from there with the next command. An empty command with
    ``final=True`` brings such a plant to standing. The kinematic plant ignores both fields.
    """

    substeps_m: NDArray[np.float64]
    first_pair: int = 0
    final: bool = True
    next_substep_m: float | None = None


@dataclass(frozen=True, eq=False)
class FlyCommand:
    """Fly along ``path_m`` (K, 3) [m] and, if ``land``, land at its last point."""

    path_m: NDArray[np.float64]
    land: bool = True
