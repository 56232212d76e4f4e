"""``morphomove mission [SCENARIO] [--sim kinematic|twin] [--objective NAME] [--json OUT]
[--plot OUT.png] [--video OUT.mp4] [--seed N] [--disturbance none|default|rough]
[--set KEY=VALUE ...]``: plan and execute a walk/fly mission.

The default scenario is ``paper-barrier`` (the paper's Unity mission: walk, fly over a wall that
cannot be walked around, land, walk to the goal). Progress (one line per segment and event) goes
to stderr, a summary to stdout. The default plant is the MuJoCo digital twin
(:mod:`morphomove.sim.twin`), as for :func:`~morphomove.mission.runner.run_mission`; ``--video``
records a plant that declares it renders (the twin, with MuJoCo's offscreen renderer;
:mod:`morphomove.cli.mission_video`; needs an OpenGL backend and the ``video`` extra: both are
checked before any work, and a missing one exits 1 with what to install). ``--record OUT``
writes a ROS 2 bag of the run (a new rosbag2 directory; :mod:`morphomove.record`), rendered
beside the target and renamed after the other outputs; ``--live`` serves the run over the
Foxglove WebSocket protocol on 127.0.0.1 while it goes (a plant that renders). ``--objective``
picks the planner (default: the scenario's ``planner.objective``). ``--set KEY=VALUE`` sets
any scenario key before planning (:meth:`~morphomove.world.scenario.Scenario.with_overrides`;
the JSON's ``overrides`` records them). The options become one
:class:`~morphomove.mission.options.MissionOptions` (:func:`mission_options`). The outputs are
written even when the mission fails (their ``status`` says how), except when no route exists at
all (exit 3): then, as for ``plan``, nothing is written. They are rendered first and renamed
together (:class:`morphomove.io.Outputs`): all of them or none; an interrupt (Ctrl-C, SIGTERM)
leaves none and no temporary file.

A scenario with ``world.hidden_obstacles`` senses them on the way
(:func:`morphomove.mission.runner.run_mission`, the scenario's objective): every sighting and
repair is a progress line, the JSON's ``replans``, ``executed_plan`` and ``plans`` hold them, the
plot draws the hidden obstacles dashed and where they were seen. ``--no-replan`` keeps the first
plan (the robot then meets the hidden obstacles blind).
Exit codes: 0 goal reached; 2 invalid input; 3 no path even by flying;
4 the mission ended without reaching the goal; 1 another failure, e.g. ``--video`` without an
OpenGL backend or encoder.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from morphomove.cli import (
    add_flight_controller_option,
    add_objective_option,
    add_plant_options,
    add_scenario_argument,
    check_output_paths,
    raise_if_interrupted,
    walk_controller,
)
from morphomove.cli.counts import add_live_options, live_port
from morphomove.cli.mission_video import MissionVideo
from morphomove.cli.options import OPTION_KEYS, add_set_option, set_overrides
from morphomove.mission.options import DEFAULT_PLANT, DEFAULT_WALKER, MissionHooks, MissionOptions

DEFAULT_SCENARIO = "paper-barrier"
DEFAULT_SIM = DEFAULT_PLANT
"""The command line's plant: ``run_mission``'s default, the twin (what ``mission`` is for)."""

_Video = MissionVideo
"""The ``--video`` output (:class:`~morphomove.cli.mission_video.MissionVideo`), by its
earlier name."""


def register(sub: Any) -> None:
    """Add the ``mission`` sub-command."""
    p = sub.add_parser(
        "mission",
        help="plan and execute a walk/fly mission (MPC walking, flight over obstacles)",
        description="Plan a scenario with Algorithm 1 and execute it on a simulated plant.",
    )
    add_scenario_argument(p, DEFAULT_SCENARIO)
    add_plant_options(
        p,
        DEFAULT_SIM,
        f"plant: kinematic or twin (default {DEFAULT_SIM}, the MuJoCo digital twin, as for "
        "run_mission() in Python; kinematic is the fast stand-in)",
    )
    add_objective_option(p)
    p.add_argument(
        "--controller",
        type=walk_controller,
        default=DEFAULT_WALKER,
        help="walk controller: mpc (default), open-loop (the paper's 'without MPC') or "
        "another registered one",
    )
    add_flight_controller_option(p, "default: the scenario's controller.flight, cascaded")
    add_set_option(p, "applied to the scenario before planning; not with the option that sets "
                   "the same key (--horizon, --sensor, --disturbance, --objective, "
                   "--flight-controller)")  # fmt: skip
    p.add_argument(
        "--no-replan",
        action="store_true",
        help="with world.hidden_obstacles: keep the first plan instead of repairing it",
    )
    p.add_argument("--json", metavar="OUT", default=None, help="write the mission as JSON")
    p.add_argument("--plot", metavar="OUT.png", default=None, help="write a figure")
    p.add_argument(
        "--video",
        metavar="OUT.mp4",
        default=None,
        help="record the twin to an mp4 (twin only; an OpenGL backend and the 'video' extra "
        "are checked before any work, exit 1 when missing)",
    )
    p.add_argument(
        "--record",
        metavar="OUT",
        default=None,
        help="write a ROS 2 bag of the run (a new rosbag2 directory, MCAP storage): tf of "
        "every link, joint states, plan and path, obstacles, mode, rotor thrusts (the "
        "'record' extra; docs: Recording)",
    )
    add_live_options(p)
    p.set_defaults(func=run)


def summary(result: Any) -> str:
    """A few lines about a mission result."""
    lines = [f"status: {result.status.value}" + (f" ({result.message})" if result.message else "")]
    if result.trace.modes:
        lines.append("modes executed: " + " -> ".join(result.trace.modes))
    m = result.metrics.walk
    if m is None:
        lines.append(f"walk tracking: none ({result.metrics.reason})")
    else:
        lines.append(
            f"walk tracking (cross-track, cycle ends): RMSE {m.rmse_m * 100:.2f} cm, "
            f"max {m.max_error_m * 100:.2f} cm, final {m.final_error_m * 100:.2f} cm; "
            f"last walk ended {m.along_track_final_m * 100:+.2f} cm along its end; "
            f"goal distance {m.goal_distance_m * 100:.2f} cm"
        )
    poses, config = result.trace.poses, result.config
    if poses:
        lines.append(
            f"mission time {poses[-1].t_s:.1f} s simulated, {len(poses)} samples, "
            f"wall {config.wall_time_s:.2f} s ({config.sim} plant, seed {config.seed})"
        )
    return "\n".join(lines)


def replan_summary(result: Any) -> str:
    """One line about the sightings of a mission on a map with hidden obstacles."""
    from morphomove.mission.results import describe_legs

    plan = result.plan
    if not plan.replan:
        return f"replanning off: {len(plan.hidden_boxes)} hidden obstacles met blind"
    if not plan.replans:
        return "hidden obstacles: none came within sensor range"
    times = ", ".join(f"{e.method} {e.time_s * 1e3:.2f} ms" for e in plan.replans)
    return f"sightings: {len(plan.replans)} ({times}); executed: " + describe_legs(
        plan.executed.segments
    )


def _write_outputs(
    args: argparse.Namespace, result: Any, scenario: Any, video: _Video | None, sets: Any = ()
) -> list[str]:
    """Write ``--video``, ``--plot`` and ``--json``, all or none; a ``wrote`` line for each."""
    from morphomove.io import Outputs, write_json
    from morphomove.world.overrides import thaw

    lines = []
    with Outputs() as outputs:
        if video is not None and video.write(outputs):
            lines.append(f"wrote {Path(args.video)} ({video.frames} frames)")
        if args.plot:
            from morphomove.viz.mission_plot import save_mission_plot

            save_mission_plot(result, scenario, args.plot)
            lines.append(f"wrote {args.plot}")
        if args.json:
            overrides = {key: thaw(value) for key, value in sets}  # --set, as it ran
            write_json(args.json, {**result.to_json(), "overrides": overrides})
            lines.append(f"wrote {args.json}")
    return lines


def run(args: argparse.Namespace) -> int:
    """Plan, execute, report, write; exit 0 / 3 / 4 by the mission's status."""
    from morphomove.errors import ScenarioError
    from morphomove.world.overrides import attributed
    from morphomove.world.scenario import load_scenario

    sets = set_overrides(args, OPTION_KEYS)
    renders = _renders(args.sim)
    if args.video and not renders:
        raise ScenarioError(f"recording needs a plant that renders, not {args.sim!r}", "--video")
    args.live_port = live_port(args)  # --live-port without --live: exit 2
    if args.live:
        from morphomove.record.live import require_live

        if not renders:
            raise ScenarioError(
                f"the live view needs a plant that renders, not {args.sim!r}", "--live"
            )
        require_live()
    outputs = {"--json": args.json, "--plot": args.plot, "--video": args.video}
    check_output_paths(outputs, inputs={"SCENARIO": args.scenario})
    if args.record is not None:
        from morphomove.record.bag import check_record_path

        check_record_path(args.record, outputs)
    scenario = load_scenario(args.scenario)
    if sets:
        scenario = attributed(scenario.with_overrides, sets)
    video = _Video(args.video) if getattr(args, "video", None) else None
    try:
        return _execute(args, scenario, video, sets)
    finally:
        if video is not None:
            video.drop()


def _renders(sim: str) -> bool:
    """Whether the plant kind ``sim`` declares that it renders (the twin does)."""
    from morphomove.sim.registry import plant_declares

    return plant_declares(sim).renders


def mission_options(args: argparse.Namespace, walker: Any = None) -> MissionOptions:
    """The :class:`~morphomove.mission.options.MissionOptions` of the command line (``walker``:
    a walk controller object in the place of ``--controller``, e.g. one a recorder wraps)."""
    from morphomove.mission.sensing import NullObstacleSensor

    return MissionOptions(
        plant=args.sim,
        planner=getattr(args, "objective", None),
        walker=walker if walker is not None else args.controller,
        obstacle_sensor=NullObstacleSensor() if args.no_replan else None,
        seed=args.seed,
        disturbance=args.disturbance,
        sensor=args.sensor,
        horizon=args.horizon,
        flight_controller=args.flight_controller,
    )


def _execute(args: argparse.Namespace, scenario: Any, video: _Video | None, sets: Any) -> int:
    from morphomove.errors import MissionFailedError
    from morphomove.mission.runner import run_mission
    from morphomove.progress import ProgressReporter, notice_first_compile

    # with --video, a bar over the frames (on a terminal) and the event lines above it
    notice_first_compile()
    bar = ProgressReporter("video frames") if video is not None else None
    if video is not None:
        video.bar = bar

    def progress(text: str) -> None:
        if bar is not None:
            bar.say(text)
        else:
            print(text, file=sys.stderr, flush=True)
        raise_if_interrupted()  # an interrupt a solver swallowed ends the mission here

    recorder = _recorder(args)
    live = _live(args, scenario)
    try:
        walker = recorder.wrap_walker(_walker(args, scenario)) if recorder else None
        hooks = MissionHooks(
            progress=progress,
            on_plant=_on_plant(video, recorder, live),
            on_plan=_on_plan(video, live, scenario),
        )
        result = run_mission(scenario, mission_options(args, walker), hooks)
    finally:
        if bar is not None:
            bar.close()
        if live is not None:
            live.close()
    report_mission(args, result, scenario, sets, recorder, video)
    if not result.status.ok:
        raise MissionFailedError(f"{result.status.value}: {result.message}")
    return 0


def report_mission(
    args: argparse.Namespace,
    result: Any,
    scenario: Any,
    sets: Any,
    recorder: Any = None,
    video: Any = None,
    *,
    interrupted_writes: bool = False,
) -> None:
    """After a mission ran (here or over ROS 2): no route is exit 3 with no output (as
    ``plan``: a JSON without a plan would break the contract); else the summary printed and
    every output written (``--json``, ``--plot``, the video, the bag: renamed last), each
    named in a ``wrote`` line. An interrupt a solver swallowed ends the command before the
    outputs, unless ``interrupted_writes`` (``ros2 mission`` writes its run ``aborted``)."""
    from morphomove.errors import NoPathError
    from morphomove.status import ExitStatus

    if result.status is ExitStatus.NO_PATH:
        raise NoPathError(result.message)
    print(summary(result))
    if scenario.hidden_boxes:
        print(replan_summary(result))
    if not interrupted_writes:
        raise_if_interrupted()
    bag = recorder.stage(result, args.record) if recorder else None  # a directory, renamed last
    try:
        lines = _write_outputs(args, result, scenario, video, sets)
        if bag is not None:
            lines.append(f"wrote {bag.commit()} (rosbag2, MCAP)")
    finally:
        if bag is not None:
            bag.discard()
    if lines:
        print("\n".join(lines))


def _recorder(args: argparse.Namespace) -> Any:
    """``--record``: a :class:`~morphomove.record.recorder.MissionRecorder`, else ``None``."""
    if args.record is None:
        return None
    from morphomove.record.recorder import MissionRecorder

    return MissionRecorder()


def _walker(args: argparse.Namespace, scenario: Any) -> Any:
    """The ``--controller`` built as ``run_mission`` builds it (so a recorder can wrap it)."""
    from morphomove.mission.setup import resolve_walker
    from morphomove.mission.walk_setup import scenario_walk_settings

    settings = scenario_walk_settings(scenario, args.horizon)
    return resolve_walker(args.controller, scenario, settings.mpc)


def _live(args: argparse.Namespace, scenario: Any) -> Any:
    """``--live``: a started :class:`~morphomove.record.live.LiveView`, else ``None``."""
    if not args.live:
        return None
    from morphomove.errors import ScenarioError
    from morphomove.record.live import LiveView
    from morphomove.record.recorder import nominal_standing_height_m

    try:
        live = LiveView(
            args.live_port,
            tuple(scenario.boxes),
            tuple(scenario.hidden_boxes),
            nominal_standing_height_m(scenario.params),
        )
    except RuntimeError as exc:  # the port is taken
        raise ScenarioError(
            f"cannot serve on port {args.live_port}: {exc}", "--live-port"
        ) from None
    print(
        f"live view: ws://127.0.0.1:{live.port} (Foxglove: Open connection, Foxglove WebSocket)",
        file=sys.stderr,
        flush=True,
    )
    return live


def _on_plan(video: _Video | None, live: Any, scenario: Any) -> Any:
    """``run_mission(on_plan=...)``: the first plan into the video and the live view."""
    if video is None and live is None:
        return None

    def show(plan: Any) -> None:
        if video is not None:
            video.show_plan(plan, scenario.params)
        if live is not None:
            live.show_plan(plan)

    return show


def _on_plant(video: _Video | None, recorder: Any, live: Any = None) -> Any:
    """``run_mission(on_plant=...)``: attach the video, the recorder and the live view; with
    more than one, one frame hook calling each (the video's first: it is the safe point that
    checks for an interrupt)."""
    if video is None and recorder is None and live is None:
        return None

    def attach(plant: Any) -> None:
        hooks = []
        if video is not None:
            video.attach(plant)
            hooks.append(video._frame)
        if recorder is not None:
            recorder.attach(plant)
            if recorder.frame_hook is not None:
                hooks.append(recorder.frame_hook)
        if live is not None:
            live.attach(plant)
            hooks.append(live.frame_hook)
        if len(hooks) > 1:

            def both(model: Any, data: Any) -> None:
                for hook in hooks:
                    hook(model, data)

            plant.set_frame_hook(both)

    return attach
