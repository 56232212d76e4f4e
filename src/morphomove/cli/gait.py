"""``morphomove gait [--step-length M] [--json OUT] [--plot OUT.png]``.

One closed canter foot loop in the leg plane (paper Section V-A) and the joint angles of eqs.
(IK1)-(IK3) for every sample, for the leading limb of a pair (front-left in a sub-step of
length ``a > 0``: its foot retracts along the stance; the trailing limb runs the loop the
other way). Prints a short summary; ``--json`` writes the ``gait --json`` contract, ``--plot``
a figure like the paper's Fig. 5, ``--schedule-plot`` the joint schedule of four sub-steps of
that length from standing to standing (:func:`morphomove.gait.schedule.build_schedule`).
A step length outside ``(0, a_max]`` exits 2 with a message that gives a_max.
"""

from __future__ import annotations

import argparse
import math
from typing import TYPE_CHECKING, Any

from morphomove.versioning import SCHEMA_VERSION

if TYPE_CHECKING:
    from morphomove.gait.kinematics import LegIK
    from morphomove.gait.params import GaitParams
    from morphomove.gait.trajectory import FootLoop, StanceRange
    from morphomove.robot import MorphoGearParams

DEFAULT_STEP_LENGTH_M = 0.15


def register(sub: Any) -> None:
    """Add the ``gait`` sub-command."""
    p = sub.add_parser(
        "gait",
        help="one canter foot loop and its joint angles (eqs. IK1-IK3)",
        description="Compute one closed canter foot loop in the leg plane and its joint angles.",
    )
    p.add_argument(
        "--step-length",
        metavar="M",
        type=float,
        default=DEFAULT_STEP_LENGTH_M,
        help=f"sub-step length a in metres, 0 < a <= a_max (default {DEFAULT_STEP_LENGTH_M})",
    )
    p.add_argument(
        "--samples",
        metavar="N",
        type=int,
        default=100,
        help="samples per half cycle, 2 to 100,000 (100)",
    )
    p.add_argument("--json", metavar="OUT", default=None, help="write the loop as JSON")
    p.add_argument("--plot", metavar="OUT.png", default=None, help="write a figure of the loop")
    p.add_argument(
        "--schedule-plot",
        metavar="OUT.png",
        default=None,
        help="also write the joint schedule of 4 sub-steps of this length (stand to stand)",
    )
    p.set_defaults(func=run)


MIN_STEP_LENGTH_M = 0.001
"""Shortest sub-step ``gait`` draws [m], the robot's ``walk_step_length_m`` lower bound (below
a millimetre the loop's numbers underflow into a degenerate figure)."""
MAX_SAMPLES = 100_000
"""Most samples per half cycle: a loop of 200,000 points is finer than any figure shows and
keeps ``--json`` under ~20 MB (the JSON grows with the samples)."""


def _check(args: argparse.Namespace, a_max_m: float) -> None:
    """Refuse a step length outside ``(0, a_max]`` and fewer than 2 samples (exit 2)."""
    from morphomove.errors import ParameterError

    a = args.step_length
    if not (math.isfinite(a) and MIN_STEP_LENGTH_M <= a <= a_max_m):
        raise ParameterError(
            f"must be in [{MIN_STEP_LENGTH_M}, a_max] with a_max = {a_max_m:.4f} m "
            f"(paper eq. amax, sqrt((l_F + l_T)^2 - H^2)), got {a}",
            "--step-length",
        )
    if not 2 <= args.samples <= MAX_SAMPLES:
        raise ParameterError(
            f"must be between 2 and {MAX_SAMPLES:,} per half cycle, got {args.samples:,}",
            "--samples",
        )


def _summary(
    a: float,
    loop: FootLoop,
    ik: LegIK,
    rng: StanceRange,
    params: MorphoGearParams,
    samples: int,
) -> list[str]:
    """The four summary lines of the loop of step length ``a`` [m]: its size, its stance, its
    swing and the joint-angle ranges."""
    t1, t2 = [math.degrees(v) for v in ik.theta1_rad], [math.degrees(v) for v in ik.theta2_rad]
    x = loop.foot_m[:, 0]
    return [
        f"canter foot loop: a = {a:.4f} m (a_max = {params.a_max_m:.4f} m), "
        f"{len(x)} samples ({samples} per half cycle)",
        f"stance z = -{params.body_height_m:.3f} m, x {loop.stance_center_m - a / 2:+.4f} .. "
        f"{loop.stance_center_m + a / 2:+.4f} m around x_c = {loop.stance_center_m:+.4f} m "
        f"(feasible x_c {rng.lo_m:+.4f} .. {rng.hi_m:+.4f} m)",
        f"swing: Archimedes spiral, apex {loop.clearance_m * 100:.1f} cm above ground, "
        f"height factor {loop.height_factor:.3f}, x {x.min():+.4f} .. {x.max():+.4f} m",
        f"theta1 {min(t1):.2f} .. {max(t1):.2f} deg, theta2 {min(t2):.2f} .. {max(t2):.2f} deg "
        f"(limits -90 .. 0 deg)",
    ]


def _gait_json(
    a: float, loop: FootLoop, ik: LegIK, rng: StanceRange, params: MorphoGearParams
) -> dict[str, Any]:
    """The ``gait --json`` contract of the loop of step length ``a`` [m]."""
    return {
        "schema_version": SCHEMA_VERSION,
        "a_max_m": params.a_max_m,
        "step_length_m": a,
        "foot": loop.foot_m.tolist(),
        "theta1_rad": ik.theta1_rad.tolist(),
        "theta2_rad": ik.theta2_rad.tolist(),
        "limb": "front_left (leading limb of pair 0; a > 0 retracts it in stance)",
        "phase": loop.phase.tolist(),
        "in_stance": loop.in_stance.tolist(),
        "stance_center_m": loop.stance_center_m,
        "stance_center_range_m": [rng.lo_m, rng.hi_m],
        "swing_clearance_m": loop.clearance_m,
        "height_factor": loop.height_factor,
        "body_height_m": params.body_height_m,
    }


def _write_outputs(
    args: argparse.Namespace,
    loop: FootLoop,
    ik: LegIK,
    rng: StanceRange,
    params: MorphoGearParams,
    gait: GaitParams,
) -> list[str]:
    """Write ``--plot``, ``--schedule-plot`` and ``--json``, all or none
    (:class:`morphomove.io.Outputs`); a ``wrote`` line for each."""
    from morphomove.io import Outputs, write_json

    a = args.step_length
    lines = []
    with Outputs():
        if args.plot:
            from morphomove.viz.gait_plot import save_gait_plot

            save_gait_plot(args.plot, loop, params, ik)
            lines.append(f"wrote {args.plot}")
        if args.schedule_plot:
            from morphomove.gait.schedule import build_schedule
            from morphomove.viz.gait_plot import save_schedule_plot

            sched = build_schedule([a] * 4, 0, params, gait)
            save_schedule_plot(args.schedule_plot, sched, params)
            lines.append(f"wrote {args.schedule_plot} (4 sub-steps, {sched.duration_s:.1f} s)")
        if args.json:
            write_json(args.json, _gait_json(a, loop, ik, rng, params))
            lines.append(f"wrote {args.json}")
    return lines


def run(args: argparse.Namespace) -> int:
    """Compute, print, write; errors propagate as MorphoMoveError (exit 2 for bad input)."""
    from morphomove.cli import check_output_paths
    from morphomove.gait.kinematics import leg_ik
    from morphomove.gait.params import DEFAULT_GAIT
    from morphomove.gait.trajectory import foot_loop, stance_range
    from morphomove.robot import DEFAULT_PARAMS

    check_output_paths(
        {"--plot": args.plot, "--schedule-plot": args.schedule_plot, "--json": args.json}
    )
    params, gait = DEFAULT_PARAMS, DEFAULT_GAIT
    _check(args, params.a_max_m)
    a = args.step_length
    loop = foot_loop(a, params, gait, samples_per_half=args.samples, leading=True)
    ik = leg_ik(loop.foot_m, params).require_valid(params, "foot loop")
    rng = stance_range(params, gait)
    lines = _summary(a, loop, ik, rng, params, args.samples)
    lines += _write_outputs(args, loop, ik, rng, params, gait)
    print("\n".join(lines))
    return 0
