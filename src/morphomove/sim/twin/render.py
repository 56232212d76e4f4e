"""Offscreen video of the twin: MuJoCo's ``Renderer`` on a headless OpenGL backend -> mp4.

OpenGL backends: :mod:`morphomove.sim.twin.gl` (:func:`prepare_gl`, :func:`guard_gl`); without
a working backend :class:`VideoRecorder` raises
:class:`~morphomove.errors.SimulatorUnavailableError` with what to install, and the mission
itself is unaffected.

Encoding: :mod:`morphomove.sim.twin.video` (:class:`~morphomove.sim.twin.video.Mp4Writer`):
mp4 (H.264) through the ffmpeg binary of the ``imageio-ffmpeg`` wheel, written whole or not at
all.

What a frame shows (:class:`VideoRecorder`): the robot from a follow camera, obstacles between
the camera and the robot see-through, the planned path as a thin line in the scene, and the
simulated time, the mode (walk / fly) and the height in the top-left corner.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from PIL import Image, ImageDraw, ImageFont

from morphomove.errors import SimulatorUnavailableError
from morphomove.sim.twin.gl import (
    GL_BACKENDS,
    GL_LIBRARIES,
    GL_PACKAGES,
    gl_backend_problem,
    gl_problem,
    guard_gl,
    prepare_gl,
)
from morphomove.sim.twin.video import ENCODER_PARAMS, Mp4Writer, encoder
from morphomove.world.boxes import segment_boxes_entry
from morphomove.world.grid import Box
from morphomove.world.polyline import simplify_polyline

__all__ = [
    "ENCODER_PARAMS",
    "GL_BACKENDS",
    "GL_LIBRARIES",
    "GL_PACKAGES",
    "PATH_RGBA",
    "PATH_TURN_TOL",
    "PATH_WIDTH_M",
    "ROTOR_ON_N",
    "SHADOW_MAP_PX",
    "XRAY_ALPHA",
    "FrameCallback",
    "VideoRecorder",
    "gl_backend_problem",
    "guard_gl",
    "obstacle_boxes",
    "occluding",
    "prepare_gl",
    "video_frames",
]

FrameCallback = Callable[[int], None]
"""Called after every rendered frame with the number of frames so far (a progress bar's step)."""

XRAY_ALPHA = 0.2
"""Opacity of an obstacle that stands between the camera and the robot (see-through)."""

PATH_RGBA = (0.1, 0.75, 0.25, 0.9)
"""Colour of the planned path drawn in the scene."""

PATH_WIDTH_M = 0.012
"""Radius of the path's capsules [m]."""

PATH_TURN_TOL = 1e-6
"""Sine of the turn under which a point of the planned path is on the line of its neighbours
and dropped (:func:`~morphomove.world.polyline.simplify_polyline`): a plan resampled every
5 cm along straight legs is drawn as one capsule per leg, the same line. Each capsule costs a
draw call in the colour and the shadow pass, so a leg drawn as one capsule instead of one per
sample saves most of the path's share of a frame with software OpenGL."""

SHADOW_MAP_PX = 1024
"""Side of the shadow map the recorder renders with [px] (the model asks for 2048): a quarter
of the shadow pass's texels. The map spans the directional light's ``2 * shadowclip *
extent`` (about 10.8 m), so a texel is about 11 mm instead of 5 mm; the shadows' rims are
filtered either way, and the shadows of the feet and of the robot in flight read the same."""

ROTOR_ON_N = 1e-6
"""A rotor thrust above this [N] means the robot is flying (the overlay's mode)."""


def video_frames(duration_s: float, fps: int = 25, speed: float = 8.0) -> int:
    """Frames a :class:`VideoRecorder` renders over ``duration_s`` simulated seconds (one at
    t = 0, then one every ``speed / fps`` s): the total of a progress bar over the frames,
    e.g. from the plan's estimated time ``plan.extras["time_s"]`` (an estimate: frames fall on
    control ticks)."""
    return int(max(duration_s, 0.0) / (speed / fps) + 1e-9) + 1


def obstacle_boxes(model: Any) -> dict[int, Box]:
    """The twin's obstacle boxes by geom id (geoms named ``obstacle_*``), world frame [m]."""
    import mujoco

    out: dict[int, Box] = {}
    for gid in range(model.ngeom):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, gid) or ""
        if name.startswith("obstacle_") and model.geom_type[gid] == mujoco.mjtGeom.mjGEOM_BOX:
            pos, half = model.geom_pos[gid], model.geom_size[gid]
            out[gid] = (tuple(pos - half), tuple(pos + half))
    return out


def occluding(camera_m: ArrayLike, target_m: ArrayLike, boxes: dict[int, Box]) -> list[int]:
    """Ids of the ``boxes`` that the straight segment camera -> target passes through (all
    boxes at once, :func:`~morphomove.world.boxes.segment_boxes_entry`)."""
    return _Boxes.of(boxes).occluding(camera_m, target_m)


class _Boxes:
    """Obstacle boxes as arrays, for the per-frame occlusion test (one vectorised slab test
    over every box instead of a Python loop over them)."""

    def __init__(self, ids: NDArray[np.int64], lo: NDArray[np.float64], hi: NDArray[np.float64]):
        self.ids, self.lo, self.hi = ids, lo, hi

    @classmethod
    def of(cls, boxes: dict[int, Box]) -> _Boxes:
        ids = np.fromiter(boxes, dtype=np.int64, count=len(boxes))
        lo = np.array([boxes[int(i)][0] for i in ids], dtype=float).reshape(-1, 3)
        hi = np.array([boxes[int(i)][1] for i in ids], dtype=float).reshape(-1, 3)
        return cls(ids, lo, hi)

    def occluding(self, camera_m: ArrayLike, target_m: ArrayLike) -> list[int]:
        if len(self.ids) == 0:
            return []
        p, q = np.asarray(camera_m, dtype=float), np.asarray(target_m, dtype=float)
        entry = segment_boxes_entry(p, q, self.lo, self.hi, 0.0)
        return [int(i) for i in self.ids[np.isfinite(entry)]]


def _renderer(model: Any, width: int, height: int, backend: str) -> Any:
    """MuJoCo's offscreen ``Renderer`` for ``model`` at ``width x height`` [px], its offscreen
    buffer enlarged to fit, the shadow map at :data:`SHADOW_MAP_PX`, the floor's reflection off
    (a second pass over the scene that adds nothing readable; shadows stay: they show the feet's
    contact and the height in flight).

    Raises
    ------
    SimulatorUnavailableError
        When the renderer cannot start on ``backend``.
    """
    import mujoco

    model.vis.global_.offwidth = max(int(model.vis.global_.offwidth), width)
    model.vis.global_.offheight = max(int(model.vis.global_.offheight), height)
    model.vis.quality.shadowsize = min(int(model.vis.quality.shadowsize), SHADOW_MAP_PX)
    try:
        renderer = mujoco.Renderer(model, height, width)
    except Exception as exc:  # any GL failure means: no usable backend here
        raise SimulatorUnavailableError(
            f"--video: MuJoCo's offscreen renderer could not start (MUJOCO_GL={backend}): "
            f"{exc}. Install an OpenGL backend, e.g. Debian 'libegl1 libegl-mesa0' "
            "(MUJOCO_GL=egl) or 'libosmesa6' (MUJOCO_GL=osmesa)"
        ) from None
    renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
    return renderer


def _body_id(model: Any, name: str) -> int:
    import mujoco

    return int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name))


class VideoRecorder:
    """Frame hook for :meth:`TwinPlant.set_frame_hook`: renders every ``speed / fps`` simulated
    seconds and streams the frames into ``path`` (mp4).

    The camera. ``camera=None`` (default) is a free camera that follows the robot's base from
    behind and above (``distance_m`` away, looking down by ``elevation_deg``, from the -x -y
    side as the model's ``chase`` camera). Keeping the robot in view: every frame, each
    obstacle box that the segment from the camera to the robot's base passes through is drawn
    see-through (its scene geom's alpha set to :data:`XRAY_ALPHA`; the model and the physics
    are untouched). We chose see-through obstacles over a camera that rises over them because
    the view then stays steady (no jump of the camera when a wall comes between) and the robot
    stays the same size on screen; the wall is still drawn, faintly, so the landing behind it
    reads as such. Those frames are counted in :attr:`xray_frames`; frames where an opaque
    obstacle hides the base cannot occur with ``xray=True`` (:attr:`occluded_frames`, which
    counts them when ``xray=False``, e.g. for the model's cameras).

    Parameters
    ----------
    model : the plant's ``MjModel`` (its offscreen buffer is enlarged to the frame size)
    path : output ``.mp4``
    fps : frames per second of the video
    speed : simulated seconds per video second (8: the video plays 8x faster than real time;
        every frame is rendered, in software (llvmpipe) without a GPU, so fewer frames per
        simulated second cost less CPU)
    width, height : frame size [px] (1280 x 720: the legs stay visible)
    camera : a camera name in the model (``"chase"``, ``"side"``), or ``None``: the follow
        camera described above
    distance_m, elevation_deg, azimuth_deg : the follow camera's placement
    xray : draw obstacles between camera and robot see-through
    plan_points_m : ``(K, 3)`` planned path (the plan's points, ``z`` = the feet's height as
        in the plan), drawn as a line of thin capsules; :meth:`set_path` replaces it
    overlay : write time, mode and height into the frame's top-left corner
    on_frame : called with the frame count after every frame (e.g. a progress bar's step)
    """

    def __init__(
        self,
        model: Any,
        path: str | os.PathLike[str],
        *,
        fps: int = 25,
        speed: float = 8.0,
        width: int = 1280,
        height: int = 720,
        camera: str | None = None,
        distance_m: float = 2.6,
        elevation_deg: float = -24.0,
        azimuth_deg: float = 45.0,
        xray: bool = True,
        plan_points_m: ArrayLike | None = None,
        overlay: bool = True,
        on_frame: FrameCallback | None = None,
    ) -> None:
        backend = prepare_gl()
        problem = gl_problem()
        if problem is not None:
            raise SimulatorUnavailableError(
                f"--video: no OpenGL backend for MuJoCo's offscreen renderer: {problem}. "
                "Install one, e.g. Debian 'libegl1 libegl-mesa0' (MUJOCO_GL=egl) or "
                "'libosmesa6' (MUJOCO_GL=osmesa)"
            )
        ffmpeg = encoder()
        self.renderer = _renderer(model, width, height, backend)
        self.model = model
        self.camera = self._camera(model, camera, distance_m, elevation_deg, azimuth_deg)
        self.base_id = _body_id(model, "base")
        self.boxes = obstacle_boxes(model)
        self._box_arrays = _Boxes.of(self.boxes)
        self.xray = xray
        self.overlay = overlay
        self.on_frame = on_frame
        self.path_m: NDArray[np.float64] = np.zeros((0, 3))
        if plan_points_m is not None:
            self.set_path(plan_points_m)
        self.font = ImageFont.load_default(size=max(12, height // 30))
        self.xray_frames = 0
        self.occluded_frames = 0
        self.fps, self.speed = fps, speed
        self.period_s = speed / fps
        self.next_t_s = 0.0
        self.frames = 0
        self.video = Mp4Writer(path, (width, height), fps, ffmpeg)
        self.target, self.tmp = self.video.target, self.video.tmp

    @staticmethod
    def _camera(
        model: Any, name: str | None, distance_m: float, elevation_deg: float, azimuth_deg: float
    ) -> Any:
        """A model camera's name, or a free ``MjvCamera`` placed as the follow camera."""
        import mujoco

        if name is not None:
            return name
        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        cam.distance = distance_m
        cam.elevation = elevation_deg
        cam.azimuth = azimuth_deg
        return cam

    def set_path(self, points_m: ArrayLike) -> None:
        """Draw the polyline ``points_m`` ``(K, 3)`` [m] (plan coordinates) from now on, one
        capsule per straight leg (points on the line of their neighbours dropped,
        :data:`PATH_TURN_TOL`)."""
        pts = np.asarray(points_m, dtype=float).reshape(-1, 3)
        self.path_m = simplify_polyline(pts, PATH_TURN_TOL) if len(pts) else pts

    def camera_position_m(self) -> NDArray[np.float64]:
        """Where the last rendered frame's camera stood [m] (the mean of the scene's two eyes)."""
        cams = self.renderer.scene.camera
        return np.mean([np.asarray(cams[0].pos), np.asarray(cams[1].pos)], axis=0)

    def render_frame(self, data: Any) -> NDArray[np.uint8]:
        """One frame of ``data`` as an ``(height, width, 3)`` image (no encoding, no count)."""
        import mujoco

        base_m = np.asarray(data.xpos[self.base_id], dtype=float)
        if not isinstance(self.camera, str):
            self.camera.lookat[:] = base_m
        self.renderer.update_scene(data, camera=self.camera)
        scene = self.renderer.scene
        hidden = self._box_arrays.occluding(self.camera_position_m(), base_m)
        if hidden and self.xray:
            self.xray_frames += 1
            wanted = set(hidden)
            for k in range(scene.ngeom):
                g = scene.geoms[k]
                if g.objtype == mujoco.mjtObj.mjOBJ_GEOM and g.objid in wanted:
                    g.rgba[3] = XRAY_ALPHA
        elif hidden:
            self.occluded_frames += 1
        self._add_path(scene)
        frame = self.renderer.render()
        if self.overlay:
            frame = self._draw_overlay(frame, data, base_m)
        return frame

    def _add_path(self, scene: Any) -> None:
        """Append the path's segments to the scene as thin capsules (user geoms)."""
        import mujoco

        rgba = np.array(PATH_RGBA, dtype=np.float32)
        for a, b in zip(self.path_m[:-1], self.path_m[1:], strict=True):
            if scene.ngeom >= scene.maxgeom:
                return
            g = scene.geoms[scene.ngeom]
            mujoco.mjv_initGeom(
                g, mujoco.mjtGeom.mjGEOM_CAPSULE, np.zeros(3), np.zeros(3), np.eye(3).ravel(), rgba
            )
            mujoco.mjv_connector(g, mujoco.mjtGeom.mjGEOM_CAPSULE, PATH_WIDTH_M, a, b)
            scene.ngeom += 1

    def _draw_overlay(
        self, frame: NDArray[np.uint8], data: Any, base_m: NDArray[np.float64]
    ) -> NDArray[np.uint8]:
        """Write time, mode and height into the frame's top-left corner, in place.

        Only the text's box is drawn (Pillow, on an image of the box's size) and copied into
        the frame, not the whole 1280 x 720 frame converted to an image and back."""
        flying = bool(np.any(np.asarray(data.ctrl)[12:] > ROTOR_ON_N))
        text = (
            f"t = {data.time:6.2f} s   {'fly ' if flying else 'walk'}   "
            f"x {base_m[0]:5.2f}  y {base_m[1]:5.2f}  z {base_m[2]:4.2f} m"
        )
        pad = self.font.size // 2 if hasattr(self.font, "size") else 6
        left, top, right, bottom = ImageDraw.Draw(Image.new("L", (1, 1))).textbbox(
            (2 * pad, 2 * pad), text, font=self.font
        )
        x0, y0 = max(int(left) - pad, 0), max(int(top) - pad, 0)
        x1 = min(int(right) + pad, frame.shape[1] - 1)
        y1 = min(int(bottom) + pad, frame.shape[0] - 1)
        box = Image.new("RGB", (x1 - x0 + 1, y1 - y0 + 1), (0, 0, 0))
        ImageDraw.Draw(box).text(
            (2 * pad - x0, 2 * pad - y0), text, font=self.font, fill=(255, 255, 255)
        )
        frame[y0 : y1 + 1, x0 : x1 + 1] = np.asarray(box)
        return frame

    def __call__(self, model: Any, data: Any) -> None:
        """Render a frame if the simulated time reached the next frame's time."""
        if data.time + 1e-9 < self.next_t_s:
            return
        self.video.send(self.render_frame(data))
        self.frames += 1
        self.next_t_s = data.time + self.period_s
        if self.on_frame is not None:
            self.on_frame(self.frames)

    def close(self, target: str | os.PathLike[str] | None = None) -> Path:
        """Finish the file and rename it onto ``target`` (default: the recorder's path; a
        rename, so in the same file system); return the path written."""
        try:
            return self.video.close(self.frames, target)
        finally:
            self.renderer.close()

    def abort(self) -> None:
        """Drop the partial file (the target is left untouched)."""
        try:
            self.video.abort()
        finally:
            self.renderer.close()
