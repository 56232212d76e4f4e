"""A finished run turned into the recording's messages (:mod:`morphomove.record.topics`).

Everything here is a function of what the run left: the
:class:`~morphomove.mission.results.MissionResult` (poses, events, plans, segments), the
:class:`~morphomove.record.sampler.TwinSampler` buffer (the twin's links at every control
tick) and the :class:`~morphomove.record.sampler.SubstepLog` of the walk commands. The
high-rate topics (``/tf``, ``/joint_states``, ``/rotor_thrust``, ``/estimate``) go through a
:class:`~morphomove.record.cdr.CdrTemplate` and stay arrays, one
:class:`~morphomove.record.blocks.MessageBlock` per topic, up to the MCAP chunks
(:mod:`morphomove.record.bag`); the others are serialised one by one
(:mod:`morphomove.record.cdr_messages`, :mod:`~morphomove.record.paths`,
:mod:`~morphomove.record.markers`).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from morphomove.errors import ScenarioError
from morphomove.mission.results import MissionResult
from morphomove.record import topics as tp
from morphomove.record.blocks import MessageBlock
from morphomove.record.cdr_messages import (
    empty_message,
    float_template,
    joint_state_template,
    multiarray_template,
    ns,
    pose_array_message,
    pose_template,
    ros_multiarray,
    serialize,
    string_message,
    tf_static,
    tf_template,
    transform_template,
    typestore,
)
from morphomove.record.frames import base_tf_values, foot_offsets, link_tf_values, standing_offset_m
from morphomove.record.markers import obstacle_markers
from morphomove.record.paths import EXECUTED_PATH_PERIOD_S, growing_paths, path_message
from morphomove.record.rotations import quat_from_rpy, ros_quat
from morphomove.record.sampler import TwinSampler
from morphomove.record.timeline import pose_modes, walk_errors
from morphomove.sim.registry import plant_declares

VICON_CHILD_FRAME = "morphogear"
"""The rigid body of ``/vicon/morphogear`` (the child frame the lab's mocap bridge names)."""


@dataclass
class Messages:
    """Serialised messages by topic name, each topic's as blocks: the high-rate topics one
    :class:`MessageBlock` of template rows each, the others one message a block; ``custom``
    is the bag's ``custom_data`` (``metadata.yaml``: the run's plant and seed,
    :data:`~morphomove.record.topics.TRUTH_KEY`)."""

    blocks: dict[str, list[MessageBlock]] = field(default_factory=dict)
    custom: dict[str, str] = field(default_factory=dict)
    _singles: dict[str, list[tuple[int, bytes]]] = field(default_factory=dict, repr=False)

    def add(self, topic: tp.Topic, t_ns: int, raw: bytes) -> None:
        """One message at ``t_ns`` [ns]."""
        self._singles.setdefault(topic.name, []).append((int(t_ns), raw))

    def add_rows(self, topic: tp.Topic, t_ns: NDArray[np.int64], rows: NDArray[np.uint8]) -> None:
        """One message per row of a :meth:`CdrTemplate.render` result."""
        self.blocks.setdefault(topic.name, []).append(MessageBlock.rows(t_ns, rows))

    def topic(self, name: str) -> MessageBlock | None:
        """Every message on topic ``name`` in time order (``None``: none)."""
        parts = list(self.blocks.get(name, []))
        if name in self._singles:
            parts.append(MessageBlock.of(self._singles[name]))
        return MessageBlock.concat(parts) if parts else None

    def count(self, name: str) -> int:
        """Messages on topic ``name``."""
        return sum(len(b) for b in self.blocks.get(name, [])) + len(self._singles.get(name, []))


def mission_messages(
    result: MissionResult,
    *,
    model: Any,
    urdf: str,
    sampler: TwinSampler | None = None,
    commands: Sequence[tuple[float, NDArray[np.float64]]] = (),
    default_offset_m: float = 0.0,
) -> Messages:
    """Every topic of :data:`morphomove.record.topics.TOPICS` for one run.

    Parameters
    ----------
    result : the run
    model : the twin's ``MjModel`` of the robot (foot frames)
    urdf : ``/robot_description``
    sampler : the twin's tick buffer; ``None`` (kinematic plant): ``/tf`` is world -> base at
        every pose, and ``/joint_states``, ``/rotor_thrust`` are not written
    commands : ``(t_s, substeps_m)`` of the walk commands (``/mpc/substeps``), e.g.
        :attr:`SubstepLog.commands <morphomove.record.sampler.SubstepLog>`
    default_offset_m : the ``plan`` frame's height when the sampler cannot measure it [m]
    """
    msgs = Messages()
    sampled = sampler if sampler is not None and sampler.n else None
    poses = result.poses
    starts = [p.t_s for p in poses[:1]] + ([float(sampled.t_s[0])] if sampled else [])
    t_first = min(starts) if starts else 0.0
    t0 = int(ns(t_first))
    offset = standing_offset_m(result, sampler, default_offset_m)

    msgs.add(tp.ROBOT_DESCRIPTION, t0, string_message(urdf))
    static = [(tp.WORLD_FRAME, tp.PLAN_FRAME, (0.0, 0.0, offset, 0.0, 0.0, 0.0, 1.0))]
    static += [
        (body, frame, (*off, 0.0, 0.0, 0.0, 1.0)) for body, frame, off in foot_offsets(model)
    ]
    msgs.add(tp.TF_STATIC, t0, tf_static(static, t0))
    msgs.custom = run_custom_data(result)
    if sampled is not None:
        _add_sampled(msgs, sampled, offset)
    elif poses:
        t_ns = ns([p.t_s for p in poses])
        tmpl = tf_template([(tp.WORLD_FRAME, "base")])
        msgs.add_rows(tp.TF, t_ns, tmpl.render(base_tf_values(poses, offset), t_ns))
    _add_plans_and_paths(msgs, result, t_first)
    _add_obstacles(msgs, result, t0)
    _add_modes_and_errors(msgs, result)
    _add_corners_and_cycles(msgs, result, offset)
    T = typestore().types
    for t, steps in commands:
        raw = serialize(ros_multiarray(T, "substep", steps), tp.MPC_SUBSTEPS.msgtype)
        msgs.add(tp.MPC_SUBSTEPS, int(ns(t)), raw)
    _add_events(msgs, result)
    return msgs


def run_custom_data(result: MissionResult) -> dict[str, str]:
    """The bag's ``custom_data``: ``morphomove.sim``, ``morphomove.seed``, and
    :data:`~morphomove.record.topics.TRUTH_KEY` ``simulator`` when the plant kind is a
    registered simulation (it does not run against the wall clock: its pose log is the
    simulator's truth)."""
    config = result.config
    out = {"morphomove.sim": config.sim, "morphomove.seed": str(config.seed)}
    try:
        simulated = not plant_declares(config.sim).realtime
    except ScenarioError:  # a plant kind this registry does not know: no claim of truth
        simulated = False
    if simulated:
        out[tp.TRUTH_KEY] = "simulator"
    return out


def _add_sampled(msgs: Messages, sampler: TwinSampler, offset_m: float) -> None:
    """The twin's high-rate topics from its tick buffer: ``/tf`` (every link in its parent),
    ``/joint_states``, ``/rotor_thrust`` (a robot with rotors), ``/estimate`` and
    ``/vicon/morphogear`` (a sampled pose estimate: frame plan, and world raised by
    ``offset_m``), one template render each."""
    edges = [
        (parent or tp.WORLD_FRAME, name)
        for name, parent in zip(sampler.body_names, sampler.parent_names, strict=True)
    ]
    t_ns = ns(sampler.t_s)
    values = link_tf_values(sampler).reshape(sampler.n, -1)
    msgs.add_rows(tp.TF, t_ns, tf_template(edges).render(values, t_ns))
    joints = np.concatenate(
        [sampler.joint_rad, sampler.joint_rate_rad_s, sampler.joint_torque_nm], axis=1
    )
    msgs.add_rows(
        tp.JOINT_STATES, t_ns, joint_state_template(sampler.joint_names).render(joints, t_ns)
    )
    if sampler.rotor_count:
        tmpl = multiarray_template("rotor", sampler.rotor_count)
        msgs.add_rows(
            tp.ROTOR_THRUST, t_ns, tmpl.render(sampler.rotor_thrust_n, np.zeros((sampler.n, 0)))
        )
    if sampler.estimate_xyz_yaw is not None:
        est = sampler.estimate_xyz_yaw
        q = ros_quat(quat_from_rpy(np.zeros(len(est)), np.zeros(len(est)), est[:, 3]))
        values = np.concatenate([est[:, :3], q], axis=1)
        msgs.add_rows(tp.ESTIMATE, t_ns, pose_template(tp.PLAN_FRAME).render(values, t_ns))
        values[:, 2] += offset_m
        tmpl = transform_template(tp.WORLD_FRAME, VICON_CHILD_FRAME)
        msgs.add_rows(tp.VICON, t_ns, tmpl.render(values, t_ns))


def _add_corners_and_cycles(msgs: Messages, result: MissionResult, offset_m: float) -> None:
    """``/corner_points``: each walk segment's polyline (frame world, raised by ``offset_m``)
    at its first pose; ``/request_angles`` at each of its cycle-end poses."""
    poses = result.poses
    for seg in result.segments:
        if seg.mode != "walk" or seg.reference_m is None or seg.first_pose >= len(poses):
            continue
        pts = np.asarray(seg.reference_m, dtype=float).reshape(-1, 3) + np.array([0, 0, offset_m])
        t = int(ns(poses[seg.first_pose].t_s))
        msgs.add(tp.CORNER_POINTS, t, pose_array_message(pts, t, tp.WORLD_FRAME))
        for i in seg.cycle_end_poses:
            if 0 <= i < len(poses):
                msgs.add(tp.REQUEST_ANGLES, int(ns(poses[i].t_s)), empty_message())


def _add_plans_and_paths(msgs: Messages, result: MissionResult, t_first: float) -> None:
    """``/planned_path``: the first plan at the start, each repair's at its sighting;
    ``/executed_path``: the path so far every :data:`EXECUTED_PATH_PERIOD_S`."""
    times = [t_first] + [r.t_s for r in result.replans]
    for plan, t in zip(result.plans, times, strict=False):
        msgs.add(tp.PLANNED_PATH, int(ns(t)), path_message(plan.points, int(ns(t)), tp.PLAN_FRAME))
    for t_ns_k, raw in growing_paths(result.poses, tp.PLAN_FRAME, EXECUTED_PATH_PERIOD_S):
        msgs.add(tp.EXECUTED_PATH, t_ns_k, raw)


def _add_obstacles(msgs: Messages, result: MissionResult, t0: int) -> None:
    """``/obstacles``: the known and hidden boxes at the start, again at every sighting with
    the boxes revealed so far."""
    known = tuple(result.scenario.boxes) if result.scenario is not None else ()
    hidden = tuple(result.hidden_boxes)
    msgs.add(tp.OBSTACLES, t0, obstacle_markers(known, hidden, set(), t0))
    seen: set[int] = set()
    for r in result.replans:
        seen |= set(r.revealed)
        msgs.add(
            tp.OBSTACLES, int(ns(r.t_s)), obstacle_markers(known, hidden, set(seen), int(ns(r.t_s)))
        )


def _add_modes_and_errors(msgs: Messages, result: MissionResult) -> None:
    """``/mode`` at every change of mode, ``/tracking_error`` at every walk error sample."""
    last = None
    for p, mode in zip(result.poses, pose_modes(result), strict=True):
        if mode != last:
            msgs.add(tp.MODE, int(ns(p.t_s)), string_message(mode))
            last = mode
    errors = np.array(walk_errors(result), dtype=float).reshape(-1, 2)
    if len(errors):
        t_ns = ns(errors[:, 0])
        msgs.add_rows(tp.TRACKING_ERROR, t_ns, float_template().render(errors[:, 1:], t_ns))


def _add_events(msgs: Messages, result: MissionResult) -> None:
    """``/events``: the run's events and sightings as JSON, in time order."""
    events = [(e.t_s, {"kind": e.kind.value, **e.to_json()}) for e in result.events]
    events += [(r.t_s, {"kind": "sighting", **r.to_json()}) for r in result.replans]
    for t, doc in sorted(events, key=lambda e: e[0]):
        msgs.add(tp.EVENTS, int(ns(t)), string_message(json.dumps(doc, sort_keys=True)))
