"""``morphomove mission --video``: the video of a mission on a plant that renders, checked
before any work, recorded on the plant while it runs, written with the other outputs.
"""

from __future__ import annotations

import logging
from typing import Any

from morphomove.cli import raise_if_interrupted


class MissionVideo:
    """``--video``: checked before any work, recorded on the plant, written with the other
    outputs (:class:`morphomove.io.Outputs`) or dropped.

    The check starts a :class:`~morphomove.sim.twin.render.VideoRecorder` on an empty model,
    exactly as the mission's will start (the OpenGL backend, MuJoCo's offscreen renderer, the
    ffmpeg encoder of ``imageio-ffmpeg``), and drops it: a missing one raises
    :class:`~morphomove.errors.SimulatorUnavailableError` (exit 1) saying what to install,
    before the mission plans anything.
    """

    def __init__(self, path: str) -> None:
        # importing the twin package chooses a headless MUJOCO_GL (egl) before mujoco loads
        from morphomove.io import hold_signals
        from morphomove.sim.twin.render import VideoRecorder, prepare_gl

        prepare_gl()  # a backend without its libraries is switched off (the recorder says so)
        import mujoco

        self.path = path
        self.recorder: Any = None
        self.frames = 0
        self.bar: Any = None
        """A :class:`~morphomove.progress.ProgressReporter` over the frames, when one is set."""
        probe = mujoco.MjModel.from_xml_string("<mujoco/>")
        quiet = logging.getLogger("imageio_ffmpeg")  # its warning about a video of no frames
        level = quiet.level
        quiet.setLevel(logging.ERROR)
        try:
            with hold_signals():  # the recorder's temporary file is dropped, even on Ctrl-C
                VideoRecorder(probe, path).abort()
        finally:
            quiet.setLevel(level)

    def attach(self, plant: Any) -> None:
        """Record ``plant`` (the twin): every frame goes to the recorder's temporary file."""
        from morphomove.errors import SimulatorUnavailableError
        from morphomove.io import hold_signals
        from morphomove.sim.twin.render import VideoRecorder

        if not plant.capabilities.renders:
            raise SimulatorUnavailableError("--video needs the MuJoCo twin (--sim twin)")
        with hold_signals():  # self.recorder holds the temporary file before any interrupt
            self.recorder = VideoRecorder(plant.model, self.path, on_frame=self._count)
        plant.set_frame_hook(self._frame)

    def _count(self, frames: int) -> None:
        if self.bar is not None:
            self.bar.advance()

    def show_plan(self, plan: Any, params: Any) -> None:
        """Draw the first plan in the video; size the progress bar by its estimated time."""
        from morphomove.planning.costs import plan_extras
        from morphomove.sim.twin.render import video_frames

        if self.recorder is not None:
            self.recorder.set_path(plan.points)
            if self.bar is not None:
                duration = plan_extras(plan, params)["time_s"]
                self.bar.set_total(video_frames(duration, self.recorder.fps, self.recorder.speed))

    def _frame(self, model: Any, data: Any) -> None:
        raise_if_interrupted()  # every frame is a safe point (solvers swallow interrupts)
        if self.recorder is not None:
            self.recorder(model, data)

    def write(self, outputs: Any) -> bool:
        """Finish the video into its place in ``outputs``; False when nothing was recorded."""
        if self.recorder is None:
            return False
        outputs.write(self.path, self._finish_into)
        return True

    def _finish_into(self, tmp: Any) -> None:
        recorder, self.recorder = self.recorder, None
        try:
            recorder.close(tmp)
        except BaseException:
            recorder.tmp.unlink(missing_ok=True)
            raise
        self.frames = recorder.frames

    def drop(self) -> None:
        """Remove the partial video, if one is still being recorded (a failure, an interrupt)."""
        if self.recorder is not None:
            recorder, self.recorder = self.recorder, None
            recorder.abort()
