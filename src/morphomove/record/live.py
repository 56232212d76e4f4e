"""The live view: the recording's scene served over the Foxglove WebSocket protocol while the
mission runs (``mission --live``, the ``live`` extra: ``foxglove-sdk``).

:class:`LiveView` starts a WebSocket server on the loopback interface (``127.0.0.1``, never
another address) and advertises the recording's topics with their ROS 2 message definitions
(``ros2msg`` schemas, ``cdr`` messages: the same bytes the bag holds). Foxglove connects to
``ws://127.0.0.1:PORT`` (*Open connection* -> *Foxglove WebSocket*) and the shipped layout
works as on a recording. What is served live:

* from the twin's frame hook, every :data:`LIVE_EVERY_TICKS` control ticks: ``/tf`` (every
  link, from the simulator's body poses ``xpos``/``xquat``), ``/joint_states``,
  ``/rotor_thrust``, and every :data:`LIVE_PATH_PERIOD_S` of simulated time ``/executed_path``
  (the base's path so far, frame ``plan``);
* at the start and again every :data:`LIVE_LATCH_PERIOD_S` (a viewer that connects late still
  gets them): ``/robot_description``, ``/tf_static``, ``/obstacles``, and ``/planned_path``
  once the plan is known (:meth:`LiveView.show_plan`).

The mission-level topics (``/mode``, ``/tracking_error``, ``/mpc/substeps``,
``/mission/events``) follow from the finished result and are in the bag (``--record``).
Messages carry the simulated time (stamps and log time); the twin runs faster than real time,
so the live scene plays at the twin's pace.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from morphomove.errors import MissingExtraError, ScenarioError
from morphomove.record import topics as tp
from morphomove.record.cdr_messages import (
    joint_state_template,
    multiarray_template,
    ns,
    string_message,
    tf_static,
    tf_template,
    typestore,
)
from morphomove.record.markers import obstacle_markers
from morphomove.record.paths import growing_paths_from_points, path_message
from morphomove.record.rotations import quat_conj, quat_mul, quat_rotate, ros_quat
from morphomove.record.sampler import TwinSampler
from morphomove.record.urdf import foot_frames, robot_urdf
from morphomove.world.grid import Box

LIVE_HOST = "127.0.0.1"
"""The only interface the live view listens on (loopback)."""

LIVE_EVERY_TICKS = 10
"""Control ticks between two live samples: 25 Hz of simulated time at the twin's 4 ms tick,
a smooth scene without flooding a viewer (the bag keeps 125 Hz)."""

LIVE_PATH_PERIOD_S = 0.5
"""Simulated time between two live ``/executed_path`` messages [s]."""

LIVE_LATCH_PERIOD_S = 1.0
"""Simulated time between two repetitions of the latched topics [s]."""

LIVE_TOPICS = (
    tp.TF,
    tp.TF_STATIC,
    tp.JOINT_STATES,
    tp.ROBOT_DESCRIPTION,
    tp.PLANNED_PATH,
    tp.EXECUTED_PATH,
    tp.OBSTACLES,
    tp.ROTOR_THRUST,
)
"""The topics the live view serves."""


MAX_PORT = 65_535
"""The largest TCP port."""


def check_port(port: object) -> int:
    """``port`` when it is a TCP port, 0 to :data:`MAX_PORT` (0: any free one).

    Raises
    ------
    ScenarioError
        (exit 2) On ``--live-port`` for anything else (the server would raise
        ``OverflowError`` on a port past 65535).
    """
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= MAX_PORT:
        raise ScenarioError(f"must be a TCP port from 0 to {MAX_PORT}, got {port!r}", "--live-port")
    return port


def require_live() -> None:
    """Raise :class:`~morphomove.errors.MissingExtraError` (exit 2, with the pip command) when
    ``foxglove-sdk`` (the 'live' extra) is not installed."""
    if live_available() is not None:
        raise MissingExtraError("--live", "live")


def live_available() -> str | None:
    """Why the live view cannot start here (``foxglove-sdk`` missing), or ``None``."""
    try:
        import foxglove  # noqa: F401
    except ImportError:
        return "--live needs foxglove-sdk: pip install 'morphomove[live]'"
    return None


class LiveView:
    """A Foxglove WebSocket server publishing a twin's run as it goes (module docstring).

    Parameters
    ----------
    port : TCP port on ``127.0.0.1``, 0 to :data:`MAX_PORT` (0: any free one; :attr:`port`
        tells which; else a ScenarioError on ``--live-port``, :func:`check_port`)
    boxes, hidden : the scenario's obstacles and its hidden ones (drawn apart)
    standing_height_m : the ``plan`` frame's height over ``world`` [m]
    """

    def __init__(
        self,
        port: int = 8765,
        boxes: tuple[Box, ...] = (),
        hidden: tuple[Box, ...] = (),
        standing_height_m: float = 0.0,
    ) -> None:
        check_port(port)
        import foxglove

        self._foxglove = foxglove
        self.context = foxglove.Context()
        self.server = foxglove.start_server(
            name="morphomove", host=LIVE_HOST, port=port, context=self.context
        )
        store = typestore()
        self.channels: dict[str, Any] = {}
        for topic in LIVE_TOPICS:
            msgdef, _ = store.generate_msgdef(topic.msgtype, ros_version=2)
            schema = foxglove.Schema(
                name=topic.msgtype, encoding="ros2msg", data=msgdef.encode("utf-8")
            )
            self.channels[topic.name] = foxglove.Channel(
                topic.name, schema=schema, message_encoding="cdr", context=self.context
            )
        self.boxes, self.hidden = boxes, hidden
        self.offset_m = standing_height_m
        self.sampler: TwinSampler | None = None
        self._latched: dict[str, bytes] = {}
        self._calls = 0
        self._path: list[NDArray[np.float64]] = []
        self._next_path_s = 0.0
        self._next_latch_s = 0.0
        self._templates: dict[str, Any] = {}

    @property
    def port(self) -> int:
        """The port the server listens on."""
        return int(self.server.port)

    def publish(self, topic: tp.Topic, t_ns: int, raw: bytes) -> None:
        """Log one CDR message on ``topic`` at simulated time ``t_ns``."""
        self.channels[topic.name].log(raw, log_time=int(t_ns))

    def _latch(self, topic: tp.Topic, raw: bytes, t_ns: int) -> None:
        self._latched[topic.name] = raw
        self.publish(topic, t_ns, raw)

    def attach(self, plant: Any) -> None:
        """Serve a rendering plant: the scene now, the links from its frame hook on (the
        caller composes hooks, as for the recorder: :attr:`frame_hook`)."""
        if not plant.capabilities.renders:
            return
        model = plant.model
        self.sampler = TwinSampler(model, every=1)  # its layout only: nothing is buffered
        names = self.sampler.body_names
        edges = [
            (parent or tp.WORLD_FRAME, name)
            for name, parent in zip(names, self.sampler.parent_names, strict=True)
        ]
        self._templates = {
            "tf": tf_template(edges),
            "js": joint_state_template(self.sampler.joint_names),
            "rotor": multiarray_template("rotor", self.sampler.rotor_count),
        }
        self._parents = np.array(
            [names.index(p) if p in names else -1 for p in self.sampler.parent_names]
        )
        self._latch(tp.ROBOT_DESCRIPTION, string_message(robot_urdf(model)), 0)
        static = [(tp.WORLD_FRAME, tp.PLAN_FRAME, (0.0, 0.0, self.offset_m, 0.0, 0.0, 0.0, 1.0))]
        for geom, frame in foot_frames(model).items():
            g = model.geom(geom)
            body = model.body(int(g.bodyid[0])).name
            static.append((body, frame, (*np.asarray(g.pos, dtype=float), 0.0, 0.0, 0.0, 1.0)))
        self._latch(tp.TF_STATIC, tf_static(static, 0), 0)
        self._latch(tp.OBSTACLES, obstacle_markers(self.boxes, self.hidden, set(), 0), 0)
        plant.set_frame_hook(self.frame_hook)

    def show_plan(self, plan: Any) -> None:
        """``run_mission(on_plan=...)``: serve the first plan (latched)."""
        self._latch(tp.PLANNED_PATH, path_message(plan.points, 0, tp.PLAN_FRAME), 0)

    def frame_hook(self, model: Any, data: Any) -> None:
        """Publish the links, joints and rotors every :data:`LIVE_EVERY_TICKS` calls."""
        self._calls += 1
        if (self._calls - 1) % LIVE_EVERY_TICKS or self.sampler is None:
            return
        t_s = float(data.time)
        t = int(ns(t_s))
        bodies = self.sampler.bodies
        x, q = np.array(data.xpos[bodies]), np.array(data.xquat[bodies])
        par = self._parents
        values = np.empty((len(bodies), 7))
        root = par < 0
        values[root, :3], values[root, 3:] = x[root], ros_quat(q[root])
        child = ~root
        qp = q[par[child]]
        values[child, :3] = quat_rotate(quat_conj(qp), x[child] - x[par[child]])
        values[child, 3:] = ros_quat(quat_mul(quat_conj(qp), q[child]))
        stamp = np.array([t])
        self.publish(
            tp.TF, t, self._templates["tf"].render(values.reshape(1, -1), stamp)[0].tobytes()
        )
        js = self.sampler.joint_state(data).reshape(1, -1)
        self.publish(tp.JOINT_STATES, t, self._templates["js"].render(js, stamp)[0].tobytes())
        rotors = self.sampler.rotor_thrust(data).reshape(1, -1)
        no_stamp = np.zeros((1, 0), dtype=np.int64)
        self.publish(
            tp.ROTOR_THRUST, t, self._templates["rotor"].render(rotors, no_stamp)[0].tobytes()
        )
        if t_s >= self._next_path_s:
            self._next_path_s = t_s + LIVE_PATH_PERIOD_S
            self._path.append(np.array([t_s, *x[0, :2], x[0, 2] - self.offset_m]))
            rows = np.array(self._path)
            self.publish(tp.EXECUTED_PATH, t, growing_paths_from_points(rows, tp.PLAN_FRAME))
        if t_s >= self._next_latch_s:
            self._next_latch_s = t_s + LIVE_LATCH_PERIOD_S
            for name, raw in self._latched.items():
                self.channels[name].log(raw, log_time=t)

    def close(self) -> None:
        """Stop the server."""
        self.server.stop()
