"""The video recorder: 1280 x 720 frames with the time / mode overlay, the planned path in the
scene, and the robot kept in view (no opaque obstacle between camera and robot) through a
walk-fly-walk mission. Rendering runs in a subprocess (``MUJOCO_GL`` must be set before mujoco
is first imported)."""

from __future__ import annotations

import itertools
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from morphomove.sim.twin.render import VideoRecorder, occluding, video_frames
from morphomove.world.boxes import segment_box_entry

FRAME_SNIPPET = """
import json, sys
import numpy as np
from morphomove.sim.twin.render import prepare_gl
prepare_gl()
import imageio_ffmpeg
from morphomove.control.commands import WalkCommand
from morphomove.robot import DEFAULT_PARAMS
from morphomove.sim.twin.plant import TwinPlant
from morphomove.sim.twin.render import VideoRecorder
from morphomove.sim.twin.render import SHADOW_MAP_PX
plant = TwinPlant(DEFAULT_PARAMS, seed=0)
counted = []
leg = np.linspace([1.0, 2.0, 0.0], [1.4, 2.4, 0.0], 12)  # a plan's leg, resampled
rec = VideoRecorder(plant.model, sys.argv[1], speed=8.0, on_frame=counted.append,
                    plan_points_m=leg)
capsules = len(rec.path_m) - 1
plant.set_frame_hook(rec)
plant.reset(np.array([1.0, 2.0, 0.0]))
plant.walk(WalkCommand(np.array([0.1, 0.1]), 0))
with_overlay = rec.render_frame(plant.data)
rec.overlay = False
without = rec.render_frame(plant.data)
rec.set_path(np.zeros((0, 3)))
no_path = rec.render_frame(plant.data)
rec.close()
reader = imageio_ffmpeg.read_frames(sys.argv[1])
meta = next(reader)
first = np.frombuffer(next(reader), dtype=np.uint8)
h, w = with_overlay.shape[:2]
corner = np.abs(with_overlay[: h // 10, : w // 3].astype(int) - without[: h // 10, : w // 3])
rest = np.abs(with_overlay[h // 5 :].astype(int) - without[h // 5 :])
print(json.dumps({
    "size": list(meta["size"]), "frame_bytes": int(first.size), "shape": list(with_overlay.shape),
    "frames": rec.frames, "callbacks": counted,
    "overlay_changed": int((corner.sum(axis=2) > 60).sum()), "rest_changed": int(rest.max()),
    "path_changed": int((np.abs(without.astype(int) - no_path).sum(axis=2) > 60).sum()),
    "path_points": int(len(leg)), "capsules": capsules,
    "shadow_px": int(plant.model.vis.quality.shadowsize), "shadow_max": SHADOW_MAP_PX,
}))
"""

MISSION_SNIPPET = """
import json, sys
import numpy as np
from morphomove.sim.twin.render import prepare_gl
prepare_gl()
from morphomove.mission.options import MissionHooks, MissionOptions
from morphomove.mission.runner import run_mission
from morphomove.world.scenario import load_scenario
from morphomove.sim.twin.render import XRAY_ALPHA, VideoRecorder, occluding

class Checked(VideoRecorder):
    '''After every frame: each obstacle on the camera -> robot segment was drawn see-through.'''
    opaque_between = 0
    def render_frame(self, data):
        frame = super().render_frame(data)
        base = np.asarray(data.xpos[self.base_id])
        between = set(occluding(self.camera_position_m(), base, self.boxes))
        scene = self.renderer.scene
        for k in range(scene.ngeom):
            g = scene.geoms[k]
            if g.objtype == 5 and g.objid in between and g.rgba[3] > XRAY_ALPHA + 1e-6:
                self.opaque_between += 1
        return frame

recs = {}
def attach(plant):
    kw = dict(width=320, height=180, speed=16.0)
    recs["r"] = r = Checked(plant.model, sys.argv[1], **kw)
    plant.set_frame_hook(r)
result = run_mission(load_scenario("paper-barrier"), MissionOptions(plant="twin", seed=0),
                     MissionHooks(on_plant=attach))
r = recs["r"]
r.close()
print(json.dumps({"status": result.status.value, "modes": result.modes_executed,
                  "frames": r.frames, "xray": r.xray_frames, "occluded": r.occluded_frames,
                  "opaque_between": r.opaque_between}))
"""


def _run_snippet(snippet: str, out: Path) -> str:
    """Run ``snippet`` (rendering needs a fresh process: MUJOCO_GL is read at mujoco's import)
    with the output path as its argument; its stdout."""
    pytest.importorskip("imageio_ffmpeg")
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    proc = subprocess.run(
        [sys.executable, "-c", snippet, str(out)],
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc.stdout


def _run(snippet: str, out: Path) -> dict:
    return json.loads(_run_snippet(snippet, out).splitlines()[-1])


@pytest.mark.slow
def test_video_is_1280x720_with_an_overlay_and_the_path(tmp_path: Path) -> None:
    got = _run(FRAME_SNIPPET, tmp_path / "walk.mp4")
    assert got["size"] == [1280, 720] and got["frame_bytes"] == 1280 * 720 * 3
    assert got["shape"] == [720, 1280, 3]
    assert got["callbacks"] == list(range(1, got["frames"] + 1))  # one call per frame
    assert got["overlay_changed"] > 500  # the text box in the top-left corner
    assert got["rest_changed"] == 0  # and nothing else
    assert got["path_changed"] > 100  # the planned path is drawn
    assert got["path_points"] == 12 and got["capsules"] == 1  # as one capsule per straight leg
    assert got["shadow_px"] <= got["shadow_max"]


@pytest.mark.slow
def test_the_robot_stays_in_view_through_walk_fly_walk(tmp_path: Path) -> None:
    got = _run(MISSION_SNIPPET, tmp_path / "m.mp4")
    assert got["status"] == "reached" and got["modes"] == ["walk", "fly", "walk"]
    assert got["frames"] > 100
    assert got["xray"] > 0  # the wall came between camera and robot (the landing) ...
    assert got["opaque_between"] == 0 and got["occluded"] == 0  # ... and was see-through


def test_the_occlusion_check_finds_a_wall_between() -> None:
    wall = {7: ((3.0, 0.0, 0.0), (3.2, 4.0, 1.0))}
    assert occluding(np.array([2.0, 2.0, 0.5]), np.array([4.0, 2.0, 0.3]), wall) == [7]
    assert occluding(np.array([2.0, 2.0, 2.0]), np.array([4.0, 2.0, 1.5]), wall) == []
    assert occluding(np.array([1.0, 2.0, 0.5]), np.array([2.5, 2.0, 0.3]), wall) == []


def test_the_vectorised_occlusion_check_agrees_with_the_one_box_test() -> None:
    rng = np.random.default_rng(3)
    lo = rng.uniform(0.0, 8.0, size=(300, 3))
    boxes = {
        int(k) + 10: (tuple(a), tuple(a + rng.uniform(0.05, 2.0, 3))) for k, a in enumerate(lo)
    }
    for _ in range(20):
        p, q = rng.uniform(-1.0, 9.0, 3), rng.uniform(-1.0, 9.0, 3)
        want = [g for g, b in boxes.items() if segment_box_entry(p, q, b, 0.0) is not None]
        assert occluding(p, q, boxes) == want
    assert occluding(np.zeros(3), np.ones(3), {}) == []


def test_the_path_is_drawn_as_one_capsule_per_straight_leg() -> None:
    from morphomove.planning.base import plan as make_plan
    from morphomove.world.scenario import load_scenario

    pts = make_plan(load_scenario("paper-barrier"), "paper").points  # resampled every 5 cm
    rec = VideoRecorder.__new__(VideoRecorder)  # set_path needs no renderer
    rec.set_path(pts)
    assert len(pts) > 100 and len(rec.path_m) == 6  # walk, climb, cross, descend, walk
    # the same line: every point of the plan lies on the drawn polyline
    assert _gap_m(pts, rec.path_m) < 1e-9
    assert all(any(np.array_equal(p, q) for q in pts) for p in rec.path_m)
    np.testing.assert_array_equal(rec.path_m[[0, -1]], pts[[0, -1]])
    rec.set_path(np.zeros((0, 3)))
    assert rec.path_m.shape == (0, 3)


def _gap_m(points: np.ndarray, line: np.ndarray) -> float:
    """Largest distance of ``points`` from the polyline ``line`` [m]."""
    best = np.full(len(points), np.inf)
    for a, b in itertools.pairwise(line):
        d = b - a
        t = np.clip((points - a) @ d / max(float(d @ d), 1e-30), 0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(points - (a + t[:, None] * d), axis=1))
    return float(best.max())


def test_frames_of_a_duration() -> None:
    assert video_frames(0.0) == 1
    assert video_frames(79.3) == 248  # the default mission: 248 frames at 25 fps, 8x
    assert video_frames(4.0, fps=25, speed=4.0) == 26


VIDEO_SNIPPET = """
import sys, numpy as np
from morphomove.sim.twin.render import prepare_gl
prepare_gl()
from morphomove.robot import DEFAULT_PARAMS
from morphomove.control.commands import WalkCommand
from morphomove.sim.twin.plant import TwinPlant
from morphomove.sim.twin.render import VideoRecorder
plant = TwinPlant(DEFAULT_PARAMS, seed=0)
rec = VideoRecorder(plant.model, sys.argv[1], width=320, height=180, speed=4.0)
plant.set_frame_hook(rec)
plant.reset(np.array([1.0, 2.0, 0.0]))
plant.walk(WalkCommand(np.array([0.1, 0.1]), 0))
print(rec.close(), rec.frames)
"""


@pytest.mark.slow
def test_video_recorder_writes_an_mp4(tmp_path):
    out = tmp_path / "walk.mp4"
    frames = int(_run_snippet(VIDEO_SNIPPET, out).split()[-1])
    assert frames >= 20  # 4.6 s simulated at 4x and 25 fps
    data = out.read_bytes()
    assert data[4:8] == b"ftyp" and len(data) > 1000
    # x264 writes its settings into the stream: the veryfast preset (ENCODER_PARAMS: one
    # reference frame, sub-pixel level 2) at the quality of before (constant rate factor 20)
    settings = data[data.find(b"options:") :][:2000]
    assert b" ref=1 " in settings and b" subme=2 " in settings and b" crf=20.0 " in settings


def test_video_without_an_encoder_is_a_clear_error(monkeypatch):
    from morphomove.errors import MissingExtraError
    from morphomove.sim.twin import render

    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # import fails
    with pytest.raises(MissingExtraError, match=r"pip install 'morphomove\[video\]'"):
        render.VideoRecorder(None, "x.mp4")
