"""Mission recorders (``roles.RECORDERS``): what ``--record OUT`` writes a run with.

A recorder describes its format and opens the object that gathers a run
(:meth:`Rosbag2McapRecorder.open`), then writes a mission or a set of experiment runs. The
built-in :data:`ROSBAG2_MCAP` is a thin adapter over :mod:`morphomove.record.recorder`: a
rosbag2 directory with one MCAP file (``OUT/OUT.mcap`` and ``metadata.yaml``).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from morphomove.mission.experiments import ExperimentRun
from morphomove.mission.results import MissionResult
from morphomove.record.bag import StagedBag
from morphomove.record.recorder import MissionRecorder, record_experiments, record_mission
from morphomove.robot import DEFAULT_PARAMS, MorphoGearParams


@dataclass(frozen=True)
class Rosbag2McapRecorder:
    """A ROS 2 bag: a rosbag2 directory with MCAP storage.

    Attributes
    ----------
    name : the registry name
    storage : the rosbag2 storage identifier
    directory : whether the output is a directory (a new one, written whole or not at all)
    """

    name: str = "rosbag2-mcap"
    storage: str = "mcap"
    directory: bool = True

    def open(self) -> MissionRecorder:
        """A recorder to attach to a run (``run_mission(on_plant=rec.attach, walker=...)``)."""
        return MissionRecorder()

    def write_mission(
        self,
        result: MissionResult,
        path: str | os.PathLike[str],
        recorder: MissionRecorder | None = None,
    ) -> Path:
        """Write ``result`` at ``path`` (:func:`~morphomove.record.recorder.record_mission`)."""
        return record_mission(result, path, recorder)

    def stage_experiments(
        self,
        runs: Sequence[ExperimentRun],
        path: str | os.PathLike[str],
        params: MorphoGearParams = DEFAULT_PARAMS,
    ) -> StagedBag:
        """The bags of experiment runs, staged in one new directory
        (:func:`~morphomove.record.recorder.record_experiments`)."""
        return record_experiments(runs, path, params)


ROSBAG2_MCAP = Rosbag2McapRecorder()
"""The built-in recorder, ``rosbag2-mcap``."""
