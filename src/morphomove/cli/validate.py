"""``morphomove validate BAG [--path 'x,y;x,y;...' | --path PLAN.json] [--marker-yaw-deg D]
[--reference-yaw-deg D] [--json [OUT]]``: the walking figures of paper Table III from a ROS 2
recording.

``BAG`` is a rosbag2 directory (MCAP or sqlite3 storage) or a bare ``.mcap`` file: the real
robot's (``ros2 bag record`` of ``/vicon/morphogear`` or ``/mavros/vision_pose/pose`` and
``/corner_points``) or MorphoMove's own (``morphomove mission --record``). The poses, the
path, the gait-cycle ends and the walks are read as :mod:`morphomove.record.bag_poses` says;
the figures (:func:`morphomove.record.validate.validate_bag`) are the mission's own metric
functions, once per pose source, each labelled ``measured`` or ``true`` (a simulation's
truth). The text goes to stdout; ``--json`` writes the figures as JSON instead (the mission
JSON's metric keys, with ``source``, per source; ``schema_version``): to stdout, or to the file
OUT. Exit codes: 0 done; 2 invalid input (a missing bag, a file that is not a bag, no pose
topic, no path, a bad ``--path``, the ``record`` extra not installed).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from morphomove.cli.options import finite_float
from morphomove.errors import ScenarioError


def register(sub: Any) -> None:
    """Add the ``validate`` sub-command."""
    p = sub.add_parser(
        "validate",
        help="the walking figures of Table III from a ROS 2 recording (real robot or twin)",
        description=(
            "Read a ROS 2 bag (MCAP or sqlite3) with the body's poses and the path, and print "
            "the cross-track, heading and time figures of paper Table III, from the measured "
            "poses and, for a simulation's own recording, the true ones."
        ),
    )
    p.add_argument("bag", metavar="BAG", help="a rosbag2 directory or an .mcap file")
    p.add_argument(
        "--path",
        metavar="PATH",
        default=None,
        help="the path's corners 'x,y;x,y;...' [m], or a plan or mission JSON file (its walk "
        "points; default: the bag's /corner_points, else /planned_path)",
    )
    p.add_argument(
        "--marker-yaw-deg",
        type=finite_float,
        default=0.0,
        metavar="D",
        help="the mocap rigid body's yaw relative to the robot body [deg], subtracted (default 0)",
    )
    p.add_argument(
        "--reference-yaw-deg",
        type=finite_float,
        default=0.0,
        metavar="D",
        help="the yaw the walk keeps, for the heading figures [deg] (default 0)",
    )
    p.add_argument(
        "--json",
        nargs="?",
        const="-",
        default=None,
        metavar="OUT",
        help="write JSON instead of text: to standard output, or to the file OUT",
    )
    p.set_defaults(func=run)


def parse_path(text: str) -> NDArray[np.float64]:
    """``(K, 2)`` corners [m] of ``--path``: ``'x,y;x,y;...'``, or a JSON file: a plan
    (``morphomove plan --json``: its walk segments' points, joined) or a mission
    (``morphomove mission --json``: its ``reference``).

    Raises
    ------
    ScenarioError
        (key ``--path``) unreadable, not numbers, fewer than one corner, a non-finite value.
    """
    if text.endswith(".json") or Path(text).is_file():
        rows = _path_from_json(text)
    else:
        try:
            rows = [[float(v) for v in pair.split(",")] for pair in text.split(";") if pair.strip()]
        except ValueError:
            raise ScenarioError(
                f"{text!r} is not a list of corners 'x,y;x,y;...' in metres", "--path"
            ) from None
    if not rows or any(len(r) not in (2, 3) for r in rows):
        raise ScenarioError(f"{text!r}: give each corner as x,y (metres), ';' between", "--path")
    xy = np.array([r[:2] for r in rows], dtype=float)
    if not np.isfinite(xy).all():
        raise ScenarioError(f"{text!r} has a non-finite coordinate", "--path")
    return xy


def _path_from_json(name: str) -> list[list[float]]:
    """The corners of a plan or mission JSON file."""
    try:
        doc = json.loads(Path(name).read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise ScenarioError(f"cannot read {name!r}: {exc}", "--path") from None
    if isinstance(doc, dict) and isinstance(doc.get("reference"), list) and doc["reference"]:
        return [list(map(float, p)) for p in doc["reference"]]
    segments = doc.get("segments") if isinstance(doc, dict) else None
    if isinstance(segments, list):
        pts: list[list[float]] = []
        for seg in segments:
            if isinstance(seg, dict) and seg.get("mode") == "walk":
                new = [list(map(float, p)) for p in seg.get("points", [])]
                pts += new[1:] if pts and new and new[0] == pts[-1] else new
        if pts:
            return pts
    raise ScenarioError(
        f"{name!r} is neither a plan JSON with walk segments nor a mission JSON", "--path"
    )


def run(args: argparse.Namespace) -> int:
    """Validate the bag; print the text table or write the JSON. 0, or exit 2."""
    from morphomove.record.bag_reader import require_reader
    from morphomove.record.validate import ValidateOptions, validate_bag

    require_reader()
    out = args.json if args.json not in (None, "-") else None
    if out is not None:
        from morphomove.cli import check_output_paths

        check_output_paths({"--json": out}, inputs={"BAG": args.bag})
    options = ValidateOptions(
        path_m=parse_path(args.path) if args.path is not None else None,
        marker_yaw_deg=args.marker_yaw_deg,
        reference_yaw_deg=args.reference_yaw_deg,
    )
    result = validate_bag(args.bag, options)
    if args.json is None:
        print(format_validation(result))
    elif out is None:
        print(json.dumps(result.to_json(), indent=2))
    else:
        from morphomove.io import write_json

        write_json(out, result.to_json())
    return 0


ROWS = (
    ("cross-track RMSE, cycle ends", "rmse_m", 100.0, "cm"),
    ("cross-track max, cycle ends", "max_error_m", 100.0, "cm"),
    ("cross-track final, cycle end", "final_error_m", 100.0, "cm"),
    ("cross-track RMSE, every sample", "substep_rmse_m", 100.0, "cm"),
    ("cross-track max, every sample", "substep_max_error_m", 100.0, "cm"),
    ("along-track at the end", "along_track_final_m", 100.0, "cm"),
    ("distance to the path's end", "goal_distance_m", 100.0, "cm"),
    ("heading drift", "heading_drift_deg_per_m", 1.0, "deg/m"),
    ("max |heading|", "max_abs_heading_deg", 1.0, "deg"),
    ("time to goal", "time_to_goal_s", 1.0, "s"),
    ("cycle-end samples", "samples", 1.0, ""),
)
"""The text table's rows: label, JSON key, scale, unit."""


def format_validation(result: Any) -> str:
    """The text table of a :class:`~morphomove.record.validate.Validation`: one column per
    pose source."""
    docs = [r.to_json() for r in result.results]
    lines = [
        f"bag: {result.bag} ({result.storage})",
        f"path: {result.path_source}, {len(result.walks)} walk(s); gait-cycle ends: "
        f"{result.cycle_source or 'none in the bag (cycle-end figures absent)'}",
        f"{'':<32}" + "".join(f"{d['source'] + ' (' + d['topic'] + ')':>30}" for d in docs),
    ]
    for label, key, scale, unit in ROWS:
        cells = []
        for d in docs:
            v = d.get(key)
            if v is None:
                cells.append(f"{'-':>30}")
            elif key == "samples":
                cells.append(f"{int(v):>30d}")
            else:
                cells.append(f"{f'{v * scale:.2f} {unit}':>30}")
        lines.append(f"{label:<32}" + "".join(cells))
    reasons = {d["metrics_reason"] for d in docs if d.get("metrics_reason")}
    lines += [f"note: {r}" for r in sorted(reasons)]
    return "\n".join(lines)
