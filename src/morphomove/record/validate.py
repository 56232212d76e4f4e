"""The walking figures of paper Table III from any ROS 2 recording: the real robot's or the
twin's (``morphomove validate BAG``).

The bag's poses, path, gait-cycle ends and walk ends are read as
:mod:`morphomove.record.bag_poses` says; the figures are the package's own
(:mod:`morphomove.mission.metrics`), computed as a mission computes them
(:func:`morphomove.mission.segments.execute_walk`): per walk, the cross-track errors of the
cycle-end samples (the state x(k) of eq. (X)) and of every sample after the walk's first, the
along-track end of the last sample; over the walks together
:func:`~morphomove.mission.metrics.mission_metrics` with the distance from the last pose to the
last walk's end as the goal distance; and the heading and timing figures
(:func:`~morphomove.mission.metrics.walk_figures`) over every walk sample along the walks'
corners joined. Each set of figures is labelled by its poses' source: ``measured`` (the motion
capture) and, where a simulation recorded its truth, ``true``. On a recording of
``morphomove mission --record`` the ``true`` figures are the mission JSON's.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from morphomove.errors import ScenarioError
from morphomove.mission.metrics import (
    MissionMetrics,
    TrackingMetrics,
    WalkFigures,
    along_track_m,
    cross_track_errors,
    metrics_from_errors,
    mission_metrics,
    walk_figures,
)
from morphomove.record.bag_poses import (
    ALL_TOPICS,
    TIME_TOLERANCE_S,
    PoseSeries,
    WalkSpan,
    bag_paths,
    cycle_times,
    end_times,
    measured_poses,
    true_poses,
    walk_spans,
)
from morphomove.record.bag_reader import BAG_KEY, read_bag
from morphomove.versioning import SCHEMA_VERSION


@dataclass(frozen=True)
class ValidateOptions:
    """How to read a bag.

    Attributes
    ----------
    path_m : ``(K, 2)`` corners [m] to use instead of the bag's path: one walk, from the bag's
        first path message or first ``/theta_angles`` cycle (else its first pose) to the first
        walk end; ``None``: the bag's ``/corner_points`` or ``/planned_path``
    marker_yaw_deg : the motion-capture rigid body's yaw relative to the robot's body [deg]
        (the published yaw minus the body's), subtracted from the measured yaw
    reference_yaw_deg : the yaw the walk was asked to keep [deg] (the heading figures'
        reference)
    """

    path_m: NDArray[np.float64] | None = None
    marker_yaw_deg: float = 0.0
    reference_yaw_deg: float = 0.0


FIGURE_KEYS = (
    "heading_drift_deg_per_m",
    "max_abs_heading_deg",
    "final_heading_deg",
    "time_to_goal_s",
)
"""The heading and timing keys (:class:`~morphomove.mission.metrics.WalkFigures`)."""

CYCLE_KEYS = ("rmse_m", "max_error_m", "final_error_m")
"""The keys measured at the gait-cycle ends."""

NO_CYCLE_SOURCE = "the bag has no gait-cycle ends (/request_angles or /theta_angles)"
"""Why the cycle-end figures are absent while the every-sample ones are given."""


@dataclass(frozen=True)
class SourceFigures:
    """The figures from one pose source.

    Attributes
    ----------
    source : ``measured`` or ``true``
    topic : the poses' topic
    metrics : the tracking figures over the walks (the mission JSON's keys)
    figures : heading drift, largest heading, final heading, time to goal (``None``: no walk)
    walks : each walk's own tracking figures (``None``: it had no sample)
    cycle_ends : the bag has gait-cycle ends; without them the cycle-end keys are ``null``
        (:data:`NO_CYCLE_SOURCE`) and only the every-sample figures are given
    """

    source: str
    topic: str
    metrics: MissionMetrics
    figures: WalkFigures | None
    walks: tuple[TrackingMetrics | None, ...]
    cycle_ends: bool = True

    def to_json(self) -> dict[str, Any]:
        """The mission JSON's metric keys, the heading and time keys
        (:data:`FIGURE_KEYS`), ``source``, ``topic``, ``walks``."""
        out: dict[str, Any] = {"source": self.source, "topic": self.topic}
        out.update(self.metrics.to_json())
        figures = self.figures.to_json() if self.figures is not None else {}
        out.update({k: figures.get(k) for k in FIGURE_KEYS})
        walks = [w.to_json() if w is not None else None for w in self.walks]
        if not self.cycle_ends:
            for doc in [out, *(w for w in walks if w is not None)]:
                doc.update(dict.fromkeys(CYCLE_KEYS), samples=0)
            out["metrics_reason"] = NO_CYCLE_SOURCE
        out["walks"] = walks
        return out


@dataclass(frozen=True)
class Validation:
    """What ``morphomove validate`` found in a bag.

    Attributes
    ----------
    bag : the bag's path as given
    storage : ``mcap`` or ``sqlite3``
    path_source : the path's topic, or ``--path``
    cycle_source : the gait-cycle ends' topic (``""``: none, the cycle-end figures are absent)
    walks : the walks found
    results : the figures of each pose source, measured first
    """

    bag: str
    storage: str
    path_source: str
    cycle_source: str
    walks: tuple[WalkSpan, ...]
    results: tuple[SourceFigures, ...]

    def to_json(self) -> dict[str, Any]:
        """``schema_version``, the sources, ``walks`` and ``results`` (one entry per source)."""
        return {
            "schema_version": SCHEMA_VERSION,
            "bag": self.bag,
            "storage": self.storage,
            "path_source": self.path_source,
            "cycle_source": self.cycle_source or None,
            "walks": [
                {
                    "start_s": round(w.start_s, 9),  # the bag's times are whole nanoseconds
                    "end_s": round(w.end_s, 9),
                    "corners_m": w.corners_m.tolist(),
                }
                for w in self.walks
            ],
            "results": [r.to_json() for r in self.results],
        }


def validate_bag(
    path: str | os.PathLike[str], options: ValidateOptions | None = None
) -> Validation:
    """The Table III figures of the bag at ``path`` (module docstring).

    Raises
    ------
    ScenarioError
        (exit 2, key ``BAG``) not a bag (:func:`~morphomove.record.bag_reader.read_bag`), no
        pose topic, no path (and none given), no walk sample.
    """
    opts = options if options is not None else ValidateOptions()
    bag = read_bag(path, ALL_TOPICS)
    sources = [
        s
        for s in (measured_poses(bag, np.radians(opts.marker_yaw_deg)), true_poses(bag))
        if s is not None
    ]
    if not sources:
        raise ScenarioError(
            f"{str(path)!r} has no pose: none of /vicon/morphogear (TransformStamped), "
            "/mavros/vision_pose/pose (PoseStamped), /executed_path or /tf world -> base has "
            "a message",
            BAG_KEY,
        )
    last_s = max(float(s.t_s[-1]) for s in sources)
    first_s = min(float(s.t_s[0]) for s in sources)
    path_source, starts = bag_paths(bag)
    if opts.path_m is not None:  # one walk, from when the bag's own path or first cycle came
        begun = [starts[0][0]] if starts else []
        begun += [t * 1e-9 for t, _ in bag.messages.get("/theta_angles", [])[:1]]
        path_source = "--path"
        starts = [(min(begun) if begun else first_s, np.asarray(opts.path_m, dtype=float))]
    if not starts:
        raise ScenarioError(
            f"{str(path)!r} has no path: neither /corner_points nor /planned_path has a "
            "message; give one with --path 'x,y;x,y;...'",
            BAG_KEY,
        )
    spans = walk_spans(starts, end_times(bag), last_s)
    cycle_source, cycles, are_ends = cycle_times(bag)
    results = tuple(
        source_figures(s, spans, cycles if cycle_source else None, are_ends, opts) for s in sources
    )
    if all(not any(w is not None for w in r.walks) for r in results):
        raise ScenarioError(f"{str(path)!r} has no pose during its walks", BAG_KEY)
    return Validation(str(path), bag.storage, path_source, cycle_source, tuple(spans), results)


def _walk_indices(t_s: NDArray[np.float64], span: WalkSpan) -> NDArray[np.int64]:
    """Indices of the samples of ``span``: from the last one at or before its start (the
    walk's first pose) to the last one at or before its end."""
    lo = max(int(np.searchsorted(t_s, span.start_s + TIME_TOLERANCE_S, side="right")) - 1, 0)
    hi = int(np.searchsorted(t_s, span.end_s + TIME_TOLERANCE_S, side="right"))
    return np.arange(lo, hi, dtype=np.int64)


def _cycle_ends(
    t_s: NDArray[np.float64],
    idx: NDArray[np.int64],
    span: WalkSpan,
    cycles: NDArray[np.float64],
    are_ends: bool,
) -> NDArray[np.int64]:
    """Indices (into the series) of the walk's cycle-end samples: the last sample at or before
    each cycle end in the walk (for cycle starts: each start after the walk's first, and the
    walk's end when a cycle began in it)."""
    inside = cycles[
        (cycles > span.start_s + TIME_TOLERANCE_S) & (cycles <= span.end_s + TIME_TOLERANCE_S)
    ]
    if not are_ends:  # the first start begins the first cycle; each later one ends one
        inside = np.r_[inside[1:], span.end_s] if len(inside) else inside
    at = np.searchsorted(t_s, inside + TIME_TOLERANCE_S, side="right") - 1
    return at[(at > idx[0]) & (at <= idx[-1])].astype(np.int64)


def _joined(corners: list[NDArray[np.float64]]) -> NDArray[np.float64]:
    """The walks' corners as one polyline, a shared junction once."""
    out = [corners[0]]
    for c in corners[1:]:
        out.append(c[1:] if np.allclose(c[0], out[-1][-1]) else c)
    return np.concatenate(out, axis=0)


def source_figures(
    poses: PoseSeries,
    spans: list[WalkSpan],
    cycles: NDArray[np.float64] | None,
    are_ends: bool,
    options: ValidateOptions,
) -> SourceFigures:
    """The figures of one pose series over the walks ``spans`` (module docstring); ``cycles``
    the gait-cycle times (ends if ``are_ends``, else starts), ``None`` when the bag has none:
    the cycle-end figures are then absent and the every-sample ones kept."""
    t, xy = poses.t_s, poses.xy_m
    cycle_err: list[NDArray[np.float64]] = []
    all_err: list[NDArray[np.float64]] = []
    walks: list[TrackingMetrics | None] = []
    used: list[tuple[NDArray[np.int64], WalkSpan]] = []
    along = 0.0
    for span in spans:
        idx = _walk_indices(t, span)
        if len(idx) == 0:
            walks.append(None)
            continue
        ends = _cycle_ends(t, idx, span, cycles, are_ends) if cycles is not None else idx[:0]
        ce = cross_track_errors(xy[ends], span.corners_m) if len(ends) else np.zeros(0)
        ae = cross_track_errors(xy[idx[1:]], span.corners_m) if len(idx) > 1 else np.zeros(0)
        along = float(along_track_m(xy[idx[-1]], span.corners_m)[0])
        goal = float(np.linalg.norm(xy[idx[-1]] - span.corners_m[-1, :2]))
        walks.append(metrics_from_errors([ce], [ae], goal, along))
        cycle_err.append(ce)
        all_err.append(ae)
        used.append((idx, span))
    goal_m = float(np.linalg.norm(xy[-1] - spans[-1].corners_m[-1, :2]))
    if cycles is None:  # every sample stands in for the cycle ends; to_json drops those keys
        metrics = mission_metrics(all_err, all_err, goal_m, along)
    else:
        metrics = mission_metrics(cycle_err, all_err, goal_m, along)
    figures = None
    if used:
        idx = np.concatenate([i for i, _ in used])
        figures = walk_figures(
            t[idx],
            xy[idx],
            poses.yaw_rad[idx],
            _joined([s.corners_m for _, s in used]),
            np.radians(options.reference_yaw_deg),
        )
    return SourceFigures(
        poses.source, poses.topic, metrics, figures, tuple(walks), cycles is not None
    )
