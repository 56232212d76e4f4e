"""``morphomove mission [SCENARIO] [--sim kinematic|twin] [--objective NAME] [--json OUT]
[--plot OUT.png] [--video OUT.mp4] [--seed N] [--disturbance default|none]``: plan and execute a
walk/fly mission.

The default scenario is ``paper-barrier`` (the paper's Unity mission: walk, fly over a wall that
cannot be walked around, land, walk to the goal). Progress (one line per segment and event) goes
to stderr, a summary to stdout. The default plant is the MuJoCo digital twin
(:mod:`morphomove.sim.twin`), while :func:`~morphomove.mission.runner.run_mission` called from
Python defaults to the kinematic plant; ``--video`` records the twin with MuJoCo's offscreen
renderer (twin only; needs an OpenGL backend and the ``video`` extra, else it fails with what to
install while the mission, JSON and plot still run). ``--objective`` picks the planner (default:
the scenario's ``planner.objective``). The outputs are written even when the mission fails
(their ``status`` says how), except when no route exists at all (exit 3): then, as for
``plan``, nothing is written.

A scenario with ``world.hidden_obstacles`` senses them on the way
(:func:`morphomove.mission.runner.run_mission`, the scenario's objective): every sighting and
repair is a progress line, the JSON's ``replans``, ``executed_plan`` and ``plans`` hold them, the
plot draws the hidden obstacles dashed and where they were seen. ``--no-replan`` keeps the first
plan (the robot then meets the hidden obstacles blind).
Exit codes: 0 goal reached; 2 invalid input; 3 no path even by flying;
4 the mission ended without reaching the goal.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from morphomove.cli import add_plant_options, check_output_paths, planner_name, walk_controller

DEFAULT_SCENARIO = "paper-barrier"
DEFAULT_SIM = "twin"
"""The command line's plant: the twin is what ``mission`` is for."""

PYTHON_DEFAULT_SIM = "kinematic"
""":data:`morphomove.mission.setup.DEFAULT_PLANT`, the plant of ``run_mission`` without one,
named in the help (a test keeps them equal; importing ``mission.setup`` to read it would load
CasADi before ``--help`` could print)."""


def register(sub: Any) -> None:
    """Add the ``mission`` sub-command."""
    p = sub.add_parser(
        "mission",
        help="plan and execute a walk/fly mission (MPC walking, flight over obstacles)",
        description="Plan a scenario with Algorithm 1 and execute it on a simulated plant.",
    )
    p.add_argument(
        "scenario",
        metavar="SCENARIO",
        nargs="?",
        default=DEFAULT_SCENARIO,
        help=f"scenario YAML file or built-in name (default {DEFAULT_SCENARIO})",
    )
    add_plant_options(
        p,
        DEFAULT_SIM,
        f"plant: kinematic or twin (default here: {DEFAULT_SIM}, the MuJoCo digital twin; "
        f"run_mission() called from Python defaults to {PYTHON_DEFAULT_SIM}, "
        "morphomove.mission.setup.DEFAULT_PLANT)",
    )
    p.add_argument(
        "--objective",
        type=planner_name,
        default=None,
        help="planner: paper, energy, time, distance or another registered one (default: the "
        "scenario's planner.objective)",
    )
    p.add_argument(
        "--controller",
        type=walk_controller,
        default="mpc",
        help="walk controller: mpc (default), open-loop (the paper's 'without MPC') or "
        "another registered one",
    )
    p.add_argument(
        "--no-replan",
        action="store_true",
        help="with world.hidden_obstacles: keep the first plan instead of repairing it",
    )
    p.add_argument("--json", metavar="OUT", default=None, help="write the mission as JSON")
    p.add_argument("--plot", metavar="OUT.png", default=None, help="write a figure")
    p.add_argument(
        "--video", metavar="OUT.mp4", default=None, help="record the twin to an mp4 (twin only)"
    )
    p.set_defaults(func=run)


def summary(result: Any) -> str:
    """A few lines about a mission result."""
    lines = [f"status: {result.status.value}" + (f" ({result.message})" if result.message else "")]
    if result.modes_executed:
        lines.append("modes executed: " + " -> ".join(result.modes_executed))
    m = result.metrics
    if m is not None:
        lines.append(
            f"walk tracking (cycle ends): RMSE {m.rmse_m * 100:.2f} cm, "
            f"max {m.max_error_m * 100:.2f} cm, final {m.final_error_m * 100:.2f} cm; "
            f"goal distance {m.goal_distance_m * 100:.2f} cm"
        )
    if result.poses:
        lines.append(
            f"mission time {result.poses[-1].t_s:.1f} s simulated, {len(result.poses)} samples, "
            f"wall {result.wall_time_s:.2f} s ({result.sim} plant, seed {result.seed})"
        )
    return "\n".join(lines)


def replan_summary(result: Any) -> str:
    """One line about the sightings of a mission on a map with hidden obstacles."""
    from morphomove.mission.results import describe_legs

    if not result.replan:
        return f"replanning off: {len(result.hidden_boxes)} hidden obstacles met blind"
    ev = result.replans
    if not ev:
        return "hidden obstacles: none came within sensor range"
    times = ", ".join(f"{e.method} {e.time_s * 1e3:.2f} ms" for e in ev)
    return f"sightings: {len(ev)} ({times}); executed: " + describe_legs(result.executed.segments)


class _Video:
    """``--video``: attach a :class:`~morphomove.sim.twin.render.VideoRecorder` to the plant.

    A missing backend or encoder is remembered (and said on stderr) instead of stopping the
    mission; the command then fails with that message after the other outputs are written.
    """

    def __init__(self, path: str, say: Any) -> None:
        from morphomove.sim.twin.render import prepare_gl

        prepare_gl()  # before anything imports mujoco
        self.path = path
        self.say = say
        self.recorder: Any = None
        self.error: Exception | None = None

    def attach(self, plant: Any) -> None:
        from morphomove.errors import SimulatorUnavailableError
        from morphomove.sim.twin.render import VideoRecorder

        if not plant.capabilities.renders:
            self.error = SimulatorUnavailableError("--video needs the MuJoCo twin (--sim twin)")
        else:
            try:
                self.recorder = VideoRecorder(plant.model, self.path)
                plant.set_frame_hook(self.recorder)
            except SimulatorUnavailableError as exc:
                self.error = exc
        if self.error is not None:
            self.say(f"video: {self.error}")

    def finish(self) -> None:
        if self.recorder is not None:
            print(f"wrote {self.recorder.close()} ({self.recorder.frames} frames)")


def run(args: argparse.Namespace) -> int:
    """Plan, execute, report, write; exit 0 / 3 / 4 by the mission's status."""
    from morphomove.errors import MissionFailedError, NoPathError, ScenarioError
    from morphomove.io import write_json
    from morphomove.mission.runner import run_mission
    from morphomove.mission.sensing import NullObstacleSensor
    from morphomove.status import ExitStatus
    from morphomove.world.scenario import load_scenario

    if args.video and args.sim != "twin":
        raise ScenarioError("recording needs the MuJoCo twin (--sim twin)", "--video")
    check_output_paths({"--json": args.json, "--plot": args.plot, "--video": args.video})
    scenario = load_scenario(args.scenario)

    def progress(text: str) -> None:
        print(text, file=sys.stderr, flush=True)

    video = _Video(args.video, progress) if getattr(args, "video", None) else None
    result = run_mission(
        scenario,
        args.sim,
        planner=getattr(args, "objective", None),
        walker=args.controller,
        obstacle_sensor=NullObstacleSensor() if args.no_replan else None,
        seed=args.seed,
        disturbance=args.disturbance,
        horizon=args.horizon,
        progress=progress,
        on_plant=video.attach if video else None,
    )
    if result.status is ExitStatus.NO_PATH:
        # as `plan`: no route, no output files (a JSON without a plan would break the contract)
        raise NoPathError(result.message)
    print(summary(result))
    if scenario.hidden_boxes:
        print(replan_summary(result))
    if video is not None:
        video.finish()
    if args.plot:
        from morphomove.viz.mission_plot import save_mission_plot

        save_mission_plot(result, scenario, args.plot)
        print(f"wrote {args.plot}")
    if args.json:
        write_json(args.json, result.to_json())
        print(f"wrote {args.json}")
    if video is not None and video.error is not None:
        raise video.error
    if not result.status.ok:
        raise MissionFailedError(f"{result.status.value}: {result.message}")
    return 0
