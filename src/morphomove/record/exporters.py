"""Robot model exporters (``roles.EXPORTERS``): one function per format, one signature.

An exporter is ``export(params, boxes, world_size_m) -> str``: the text of the model the MuJoCo
twin runs for the robot ``params`` in a world of ``world_size_m`` with the obstacle ``boxes``.
``urdf`` is the robot alone (:mod:`morphomove.record.urdf`: links, inertials, joints with axes
and ranges, primitive geoms, the feet as frames; what a recording's ``/robot_description``
carries); ``mjcf`` is the XML the twin generates (:func:`morphomove.sim.twin.model.build_mjcf`:
the robot, its obstacles as static boxes, the ground). A new format is one function and one
``roles.EXPORTERS.register(name, function, description)``; ``morphomove export-model`` offers
``--NAME OUT`` for each.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from morphomove.record.urdf import robot_urdf
from morphomove.robot import MorphoGearParams
from morphomove.world.grid import Box

ModelExporter = Callable[[MorphoGearParams, Sequence[Box], Sequence[float]], str]
"""``export(params, boxes, world_size_m) -> text``."""

SUFFIXES: dict[str, tuple[str, ...]] = {"urdf": (".urdf",), "mjcf": (".xml",)}
"""File endings of the built-in formats' outputs (an exporter not listed takes any name)."""


def export_urdf(
    params: MorphoGearParams, boxes: Sequence[Box] = (), world_size_m: Sequence[float] = (8, 4, 3)
) -> str:
    """The twin robot's URDF for ``params`` (no world: ``boxes`` shape only the MJCF it is
    read from)."""
    from morphomove.sim.twin.model import build_model  # MuJoCo: only when a model is exported

    return robot_urdf(build_model(params, boxes, world_size_m))


def export_mjcf(
    params: MorphoGearParams, boxes: Sequence[Box] = (), world_size_m: Sequence[float] = (8, 4, 3)
) -> str:
    """The twin's MJCF XML for ``params``: the robot, the obstacle ``boxes``, the ground."""
    from morphomove.sim.twin.model import build_mjcf  # MuJoCo: only when a model is exported

    return build_mjcf(params, boxes, world_size_m)
