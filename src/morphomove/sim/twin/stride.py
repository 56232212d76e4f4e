"""The stride test: how far the body leans over two gait cycles of one sub-step length.

The canter gait's geometric bound a_max (paper eq. (amax)) is what the legs reach; what their
servos carry can be less (docs/models/servo.md, "What the MX-106 carries"). The test walks,
from standing, two gait cycles of sub-steps ``(+a, -a)`` (``sideways``: the zig-zag of the
paper's Fig. 5, each pair stepping back and forth) or ``(+a, +a)``, the second one final (back
to standing), and records the largest angle between the body's z axis and the vertical after
every control tick. ``tools/stride_limit.py`` and ``tools/tune_servo_gain.py`` measure with it,
and the servo tests check it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from morphomove.control.commands import WalkCommand
from morphomove.sim.plant import PlantFailure
from morphomove.sim.twin.plant import TwinPlant

__all__ = ["StrideRun", "stride_run"]

STRIDE_START_M = (1.0, 2.0)
"""Where the stride test stands the robot [m] (inside the default world, clear of walls)."""


@dataclass(frozen=True)
class StrideRun:
    """One stride test's outcome.

    Attributes
    ----------
    tilt_rad : the largest body tilt seen [rad] (up to the fall, if it fell)
    fell : the plant's safety checks ended the walk (a fall or tip-over)
    """

    tilt_rad: float
    fell: bool

    @property
    def tilt_deg(self) -> float:
        """:attr:`tilt_rad` in degrees, ``inf`` after a fall."""
        return math.inf if self.fell else math.degrees(self.tilt_rad)


def stride_run(plant: TwinPlant, substep_m: float, *, sideways: bool = True) -> StrideRun:
    """Stand ``plant`` at :data:`STRIDE_START_M` and walk the stride test (module docstring)
    with sub-steps of ``substep_m`` [m]; the largest tilt and whether it fell."""
    plant.reset(np.array([*STRIDE_START_M, 0.0]))
    tilt = [0.0]
    plant.set_frame_hook(lambda m, d: tilt.__setitem__(0, max(tilt[0], plant.tilt_rad())))
    second = -substep_m if sideways else substep_m
    try:
        for k in range(2):
            plant.walk(WalkCommand(np.array([substep_m, second]), 0, final=k == 1))
    except PlantFailure:
        return StrideRun(tilt[0], True)
    finally:
        plant.set_frame_hook(None)
    return StrideRun(tilt[0], False)
