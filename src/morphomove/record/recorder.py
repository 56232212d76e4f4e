"""Recording a run as a ROS 2 bag: the Python API behind ``mission --record`` and
``experiment --record``.

A mission::

    from morphomove.record.recorder import MissionRecorder
    rec = MissionRecorder()
    result = run_mission(
        scenario,
        MissionOptions(plant="twin", walker=rec.wrap_walker(walker)),
        MissionHooks(on_plant=rec.attach),
    )
    rec.write(result, "run1")          # a new rosbag2 directory: run1/run1.mcap, metadata.yaml

or, after the fact (no link poses, joints nor rotors: the pose log only),
``record_mission(result, "run1")``.

:meth:`MissionRecorder.attach` puts a :class:`~morphomove.record.sampler.TwinSampler` on a
plant that declares ``renders`` (the twin: its frame hook runs after every 4 ms control tick);
the sampler only copies numbers into a numpy buffer, everything is serialised when the run is
over (:mod:`morphomove.record.messages`), and written by :mod:`morphomove.record.bag` into a
temporary directory renamed onto the target at the end. A plant that already has a frame hook
(the video recorder) needs both composed by the caller: :attr:`MissionRecorder.frame_hook` is
the recorder's.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from morphomove.control.base import WalkController
from morphomove.mission.experiments import ExperimentRun
from morphomove.mission.results import EventKind, MissionEvent, MissionResult, SegmentRun
from morphomove.planning.plan import Mode, Plan, Segment
from morphomove.record.bag import StagedBag, write_bag
from morphomove.record.messages import Messages, mission_messages
from morphomove.record.sampler import SubstepLog, TwinSampler
from morphomove.record.urdf import robot_urdf
from morphomove.robot import DEFAULT_PARAMS, MorphoGearParams
from morphomove.sim.plant import FrameHook, Plant, RenderingPlant


def robot_model(params: MorphoGearParams) -> Any:
    """The twin's ``MjModel`` of the robot alone (no obstacles): the URDF's source."""
    from morphomove.sim.twin.model import build_model

    return build_model(params)


def nominal_standing_height_m(params: MorphoGearParams) -> float:
    """The body's standing height over the ground on a plant that does not measure it [m]:
    the hip plane at ``body_height_m`` above the foot centres, which sit one foot radius above
    the ground (the radius of :data:`morphomove.sim.twin.model.DEFAULT_FOOT`)."""
    from morphomove.sim.twin.model import DEFAULT_FOOT

    return params.body_height_m + DEFAULT_FOOT.radius_m


class MissionRecorder:
    """Gathers a run's high-rate data while it goes, writes the bag when it is over.

    Attributes
    ----------
    sampler : the twin's tick buffer once :meth:`attach` saw a rendering plant, else ``None``
    substeps : the walk commands once :meth:`wrap_walker` wrapped a controller, else ``None``
    model : the plant's ``MjModel`` (twin), else ``None`` (built from the params when writing)
    """

    def __init__(self) -> None:
        self.sampler: TwinSampler | None = None
        self.substeps: SubstepLog | None = None
        self.model: Any = None

    def attach(self, plant: Plant) -> None:
        """``MissionHooks(on_plant=...)``: sample a rendering plant at every control tick (its
        frame hook is set to :attr:`frame_hook`); other plants are recorded from the pose log."""
        if plant.capabilities.renders and isinstance(plant, RenderingPlant):
            self.model = plant.model
            self.sampler = TwinSampler(plant.model, estimate=plant.observe)
            plant.set_frame_hook(self.sampler)

    @property
    def frame_hook(self) -> FrameHook | None:
        """The recorder's frame hook (``None`` before a rendering plant was attached)."""
        return self.sampler

    def wrap_walker(self, walker: WalkController) -> WalkController:
        """``walker``, logging every command for ``/mpc/substeps`` (pass it to
        ``MissionOptions(walker=...)``)."""
        self.substeps = SubstepLog(walker)
        return self.substeps

    def messages(
        self,
        result: MissionResult,
        commands: Sequence[tuple[float, NDArray[np.float64]]] | None = None,
    ) -> Messages:
        """Every topic of the run, serialised; ``commands`` (``(t_s, substeps_m)``) replace
        the wrapped walker's."""
        params = result.scenario.params if result.scenario is not None else DEFAULT_PARAMS
        model = self.model if self.model is not None else robot_model(params)
        return mission_messages(
            result,
            model=model,
            urdf=robot_urdf(model),
            sampler=self.sampler,
            commands=commands
            if commands is not None
            else (self.substeps.commands if self.substeps is not None else ()),
            default_offset_m=nominal_standing_height_m(params),
        )

    def stage(
        self,
        result: MissionResult,
        path: str | os.PathLike[str],
        commands: Sequence[tuple[float, NDArray[np.float64]]] | None = None,
    ) -> StagedBag:
        """The bag rendered into its temporary directory; :meth:`StagedBag.commit` it."""
        messages = self.messages(result, commands)
        staged = StagedBag(path)
        staged.render(lambda p: write_bag(p, messages))
        return staged

    def write(self, result: MissionResult, path: str | os.PathLike[str]) -> Path:
        """Write the bag of ``result`` at ``path`` (a new directory), whole or not at all."""
        return self.stage(result, path).commit()


def record_mission(
    result: MissionResult,
    path: str | os.PathLike[str],
    recorder: MissionRecorder | None = None,
) -> Path:
    """Write ``result`` as a rosbag2 directory at ``path``; returns the path.

    ``recorder``: the :class:`MissionRecorder` attached to the run (link poses, joints,
    rotors, sub-steps); ``None``: the pose log alone (``/tf`` world -> base).
    """
    return (recorder or MissionRecorder()).write(result, path)


def experiment_result(
    run: ExperimentRun, params: MorphoGearParams = DEFAULT_PARAMS
) -> MissionResult:
    """One experiment run as a one-segment walk mission (its reference the plan)."""
    log = run.log
    poses = list(log.poses)
    ref = np.asarray(run.reference_m, dtype=float)
    plan = Plan((Segment(Mode.WALK, ref),), 0, 0.0, run.controller)
    first, last = poses[0], poses[-1]
    ends = tuple(int(i) for i in log.cycle_end_index[1:])
    events = [
        MissionEvent(first.t_s, EventKind.WALK_START, tuple(first.xyz), 0, run.name),
        MissionEvent(last.t_s, EventKind.WALK_END, tuple(last.xyz), 0, log.status.value),
    ]
    return MissionResult.from_flat(
        status=log.status,
        plan=plan,
        poses=poses,
        events=events,
        modes_executed=["walk"],
        segments=[SegmentRun(0, "walk", 0, len(poses) - 1, run.metrics, log.status, ends, ref)],
        metrics=run.metrics,
        sim=run.sim,
        seed=run.seed,
        message=log.message,
        objective=run.controller,
        replan=False,
        plans=(plan,),
        executed=plan,
    )


def experiment_commands(run: ExperimentRun) -> list[tuple[float, NDArray[np.float64]]]:
    """``(t_s, substeps_m)`` of every gait cycle of an experiment run, at the cycle's start."""
    starts = run.log.cycle_end_index[:-1]
    return [
        (run.log.poses[int(i)].t_s, np.asarray(s, dtype=float))
        for i, s in zip(starts, run.log.substeps_m, strict=False)
    ]


def record_experiments(
    runs: Sequence[ExperimentRun],
    path: str | os.PathLike[str],
    params: MorphoGearParams = DEFAULT_PARAMS,
) -> StagedBag:
    """The bags of experiment runs in one new directory at ``path``, one bag per run named by
    its controller (``path/mpc/mpc.mcap``...), staged: :meth:`StagedBag.commit` it.

    Each bag holds the run's pose log (``/tf`` world -> base), its reference as the plan, the
    tracking error and the sub-steps of every gait cycle at the cycle's start.
    ``run_experiment`` builds its plant itself, so the twin's links are not sampled here.
    """
    recorder = MissionRecorder()
    bags = [
        (
            run.controller,
            recorder.messages(experiment_result(run, params), experiment_commands(run)),
        )
        for run in runs
    ]

    def write_all(folder: Path) -> None:
        folder.mkdir()
        for name, messages in bags:
            write_bag(folder / name, messages)

    staged = StagedBag(path)
    staged.render(write_all)
    return staged
