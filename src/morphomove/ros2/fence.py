"""The flight node's fence: the box the robot may fly in, with a margin for targets.

The authors' flight node (facts file, "The real robot's control stack", the
``flight_controller`` row) refuses motion unless the vehicle is inside a configured ENU box
(default x, y within +-2 m, z -0.2 .. 2.5 m) and refuses every target (a position setpoint,
the take-off height) closer than a margin (default 0.2 m) to a face. :class:`Fence` is that
box; :meth:`Fence.from_world` makes it the scenario's world, :meth:`Fence.from_json` reads
the ``bounds_unity`` message (``{"min": [x, y, z], "max": [x, y, z], "margin": m}``, the
margin optional).

Pure (no ROS import).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from morphomove.errors import ParameterError

__all__ = ["DEFAULT_MARGIN_M", "Fence"]

DEFAULT_MARGIN_M = 0.2
"""The authors' node's boundary margin [m] (facts file)."""


def _vec3(value: Any, key: str) -> tuple[float, float, float]:
    """Three finite floats from ``value``, or a :class:`ParameterError` naming ``key``."""
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence) or len(value) != 3:
        raise ParameterError(f"needs 3 numbers, got {value!r}", key)
    out = []
    for v in value:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ParameterError(f"needs 3 finite numbers, got {value!r}", key)
        out.append(float(v))
    return out[0], out[1], out[2]


@dataclass(frozen=True)
class Fence:
    """An axis-aligned box in the ENU ``map`` frame [m] and the margin targets keep from it.

    Attributes
    ----------
    low, high : (3,) the box's lower and upper corner [m]
    margin_m : how far inside the box a target must be [m]

    Raises
    ------
    ParameterError
        Non-finite corners, a negative margin, or an axis with no room for twice the margin
        (``low + 2 margin >= high``: the authors' node's own check), key ``bounds``.
    """

    low: tuple[float, float, float] = (-2.0, -2.0, -0.2)
    high: tuple[float, float, float] = (2.0, 2.0, 2.5)
    margin_m: float = DEFAULT_MARGIN_M

    def __post_init__(self) -> None:
        lo, hi = _vec3(self.low, "bounds.min"), _vec3(self.high, "bounds.max")
        m = self.margin_m
        if isinstance(m, bool) or not isinstance(m, (int, float)) or not math.isfinite(m) or m < 0:
            raise ParameterError(f"must be a finite number >= 0, got {m!r}", "bounds.margin")
        if any(a + 2.0 * m >= b for a, b in zip(lo, hi, strict=True)):
            raise ParameterError(
                f"needs min < max on each axis with room for twice the margin {m:g} m, "
                f"got min {list(lo)}, max {list(hi)}",
                "bounds",
            )
        object.__setattr__(self, "low", lo)
        object.__setattr__(self, "high", hi)
        object.__setattr__(self, "margin_m", float(m))

    @classmethod
    def from_world(cls, world: Any, margin_m: float = DEFAULT_MARGIN_M) -> Fence:
        """The scenario world's box ``[0, size]`` on each axis, ``margin_m`` inside.

        ``world`` is anything with ``size_m`` (a scenario's ``spec.world``, a voxel grid) or a
        scenario itself (its ``spec.world``).
        """
        size = getattr(world, "size_m", None)
        if size is None:
            size = world.spec.world.size_m
        return cls((0.0, 0.0, 0.0), _vec3(tuple(size), "world.size_m"), margin_m)

    @classmethod
    def from_json(cls, text: str, margin_m: float = DEFAULT_MARGIN_M) -> Fence:
        """The fence of a ``bounds_unity`` message: a JSON object with ``min`` and ``max``
        (three numbers each) and an optional ``margin`` (``margin_m`` when absent).

        Raises
        ------
        ParameterError
            Not JSON, not an object, a missing or malformed key (named in the message), or
            a box the constructor refuses.
        """
        try:
            data = json.loads(text)
        except (ValueError, TypeError) as exc:
            raise ParameterError(f"is not JSON ({exc})", "bounds") from None
        if not isinstance(data, dict):
            raise ParameterError(f"must be a JSON object, got {text!r}", "bounds")
        for key in ("min", "max"):
            if key not in data:
                raise ParameterError("is missing", f"bounds.{key}")
        margin = data.get("margin", margin_m)
        return cls(_vec3(data["min"], "bounds.min"), _vec3(data["max"], "bounds.max"), margin)

    def contains(self, point: Sequence[float] | NDArray[np.float64], margin_m: float = 0.0) -> bool:
        """Whether ``point`` (3,) is finite and inside the box shrunk by ``margin_m``."""
        if len(point) != 3 or not all(math.isfinite(float(v)) for v in point):
            return False
        return all(
            a + margin_m <= float(v) <= b - margin_m
            for v, a, b in zip(point, self.low, self.high, strict=True)
        )

    def allows_target(self, point: Sequence[float] | NDArray[np.float64]) -> bool:
        """Whether ``point`` is a target the node accepts: inside by the margin."""
        return self.contains(point, self.margin_m)

    def as_dict(self) -> dict[str, Any]:
        """``box_min``, ``box_max`` and ``boundary_margin``, as the node's status reports
        them."""
        return {
            "box_min": list(self.low),
            "box_max": list(self.high),
            "boundary_margin": self.margin_m,
        }
