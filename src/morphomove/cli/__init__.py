"""The ``morphomove`` command line (contract in ``docs/architecture.md``).

Thin by design: parse, load, call, write. Each sub-command lives in its own module of this
package exposing ``register(subparsers)``, which adds its parser and sets ``func`` to a
``run(args) -> int``. Heavy imports happen inside ``run`` so that ``morphomove --help`` and
``morphomove scenarios`` stay fast.

Exit codes: 0 success; 2 invalid input; 3 no path even by flying; 4 mission did not reach the
goal; 1 any other failure. They come from :attr:`MorphoMoveError.exit_code`. SIGINT (Ctrl-C)
and SIGTERM end a command cleanly (no temporary file or half-written output is left) with a
one-line message and exit code 130 or 143 (128 + the signal's number, as a shell reports them).
"""

from __future__ import annotations

import argparse
import gc
import importlib
import io
import math
import os
import re
import signal
import sys
import threading
import traceback
import warnings
from collections.abc import Callable, Collection, Iterator, Sequence
from contextlib import contextmanager
from types import FrameType
from typing import NoReturn

from morphomove import __version__
from morphomove.errors import MorphoMoveError, ScenarioError
from morphomove.io import FIGURE_SUFFIXES, is_direct_target, output_path_problem
from morphomove.registry import unknown_name_message
from morphomove.sim.hardware import LEVELS

COMMAND_MODULES = (
    "scenarios",
    "list",
    "plan",
    "gait",
    "mission",
    "experiment",
    "compare",
    "sweep",
    "view",
    "export_model",
)
"""Sub-command modules, in help order. A module that does not exist yet is skipped."""


def non_negative_int(text: str) -> int:
    """argparse ``type``: an integer >= 0 (``--seed``, ``--random``); else exit 2 naming the option.

    Seeds feed :func:`numpy.random.default_rng`, which refuses negative integers; catching them
    here turns a late ``ValueError`` (exit 1) into a usage error (exit 2).
    """
    return int_at_least(0)(text)


def positive_int(text: str) -> int:
    """argparse ``type``: an integer >= 1 (``--seeds``)."""
    return int_at_least(1)(text)


def int_at_least(minimum: int, why: str = "") -> Callable[[str], int]:
    """An argparse ``type`` accepting integers ``>= minimum``; ``why`` is added to the message.

    argparse reports an :class:`argparse.ArgumentTypeError` as
    ``argument --NAME: <message>`` with exit code 2, so the option is always named.
    """

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if value < minimum:
            reason = f" ({why})" if why else ""
            raise argparse.ArgumentTypeError(
                f"must be an integer >= {minimum}{reason}, got {value}"
            )
        return value

    parse.__name__ = f"int_at_least_{minimum}"
    return parse


def non_negative_float(text: str) -> float:
    """argparse ``type``: a finite number >= 0 (``plan --clearance-m``); else exit 2 naming the
    option."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value) or value < 0:
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0, got {text}")
    return value


HORIZON_MIN = 2
"""Smallest usable MPC horizon: the paper applies two sub-steps (one per diagonal pair) per gait
cycle, and the follower applies the first two of the N predicted ones, so N = 1 would only ever
step pair 0 and could not walk."""

_horizon_at_least_two = int_at_least(
    HORIZON_MIN, "the paper applies two sub-steps, one per diagonal pair, per gait cycle"
)


def horizon_int(text: str) -> int:
    """argparse ``type`` of ``--horizon``: an integer >= :data:`HORIZON_MIN` within the
    scenario file's ``controller.horizon`` range
    (:data:`morphomove.world.schema.HORIZON_RANGE`; a horizon of 500 would run for hours)."""
    from morphomove.world.schema import HORIZON_RANGE  # loads pydantic: only when given

    value = _horizon_at_least_two(text)
    problem = HORIZON_RANGE.problem(value)
    if problem is not None:
        raise argparse.ArgumentTypeError(problem)
    return value


def _registered(text: str, names: list[str], what: str) -> str:
    """``text`` if it is one of a registry's ``names``, else argparse's usage error (exit 2
    naming the option) listing them."""
    if text not in names:
        raise argparse.ArgumentTypeError(unknown_name_message(what, text, names))
    return text


def plant_kind(text: str) -> str:
    """argparse ``type`` of ``--sim``: a plant name known to :mod:`morphomove.sim.registry`."""
    from morphomove.sim.registry import plant_kinds

    return _registered(text, plant_kinds(), "plant")


def sensor_name(text: str) -> str:
    """argparse ``type`` of ``--sensor``: a sensor registered in :mod:`morphomove.sim.sensors`."""
    from morphomove.sim.sensors import sensor_names

    return _registered(text, sensor_names(), "sensor")


def planner_name(text: str) -> str:
    """argparse ``type`` of ``--objective`` (``plan``, ``mission``): a registered planner name
    (:func:`morphomove.planning.base.planner_names`). Looked up only when the option is given,
    so building the parser does not import the planners (numba, scipy)."""
    from morphomove.planning.base import planner_names

    return _registered(text, planner_names(), "planner")


def walk_controller(text: str) -> str:
    """argparse ``type`` of ``--controller``: a walk controller registered in
    :mod:`morphomove.control.base` (the registry is loaded only when the option is given)."""
    from morphomove.control.base import walk_controller_names

    importlib.import_module("morphomove.control")  # registers the built-in controllers
    return _registered(text, walk_controller_names(), "walk controller")


def flight_controller(text: str) -> str:
    """argparse ``type`` of ``--flight-controller``: a flight controller registered in
    :mod:`morphomove.control.base` (the registry is loaded only when the option is given)."""
    from morphomove.control.base import flight_controller_names

    importlib.import_module("morphomove.control")  # registers the built-in controllers
    return _registered(text, flight_controller_names(), "flight controller")


def add_flight_controller_option(parser: argparse.ArgumentParser, help_default: str) -> None:
    """``--flight-controller NAME`` (``mission``, ``experiment``): the flight controller of the
    twin's flights (:func:`flight_controller`); ``help_default`` says what ``None`` means."""
    parser.add_argument(
        "--flight-controller",
        type=flight_controller,
        default=None,
        metavar="NAME",
        help=f"flight controller: cascaded, mpc or another registered one ({help_default})",
    )


def add_scenario_argument(parser: argparse.ArgumentParser, default: str | None = None) -> None:
    """The ``SCENARIO`` argument: a YAML file or a built-in name; optional when ``default``."""
    if default is None:
        parser.add_argument(
            "scenario", metavar="SCENARIO", help="scenario YAML file or built-in name"
        )
    else:
        parser.add_argument(
            "scenario",
            metavar="SCENARIO",
            nargs="?",
            default=default,
            help=f"scenario YAML file or built-in name (default {default})",
        )


def add_objective_option(parser: argparse.ArgumentParser) -> None:
    """``--objective NAME`` (``plan``, ``mission``): the planner (:func:`planner_name`)."""
    parser.add_argument(
        "--objective",
        type=planner_name,
        default=None,
        help="planner: paper, energy, time, distance or another registered one (default: the "
        "scenario's planner.objective)",
    )


def add_plant_options(
    parser: argparse.ArgumentParser, default_sim: str, sim_help: str | None = None
) -> None:
    """The options ``mission`` and ``experiment`` share: ``--sim``, ``--seed``,
    ``--disturbance``, ``--sensor`` and ``--horizon``, each checked by its argparse type (exit 2
    naming the option before any work). ``sim_help`` replaces the help of ``--sim``.

    ``--disturbance`` and ``--sensor`` default to ``None``: the scenario's ``simulator:``
    section (``mission``), or its defaults (``experiment``: ``default``, ``mocap``)."""
    parser.add_argument(
        "--sim",
        type=plant_kind,
        default=default_sim,
        help=sim_help or f"plant: kinematic or twin ({default_sim})",
    )
    parser.add_argument(
        "--seed", type=non_negative_int, default=0, help="seed of the plant's disturbance (0)"
    )
    parser.add_argument(
        "--disturbance",
        choices=LEVELS,
        default="default",
        help="hardware imperfections of the plant (default: default): none, the ideal plant; "
        "default, the nominal robot (servo gain, zero offsets, backlash, latency, tolerances, "
        "foot friction, rotor lag); rough, their worst case, with wind",
    )
    parser.set_defaults(disturbance=None)  # None: the scenario's simulator.disturbance
    parser.add_argument(
        "--sensor",
        type=sensor_name,
        default=None,
        help="what the robot measures of itself: ideal (the simulator's truth), mocap (motion "
        "capture and IMU) or onboard (IMU and leg odometry) (default: the scenario's "
        "simulator.sensor, mocap)",
    )
    parser.add_argument(
        "--horizon",
        type=horizon_int,
        default=None,
        help="MPC horizon N, 2 to 50 (default: the scenario's controller.horizon, 3)",
    )


def backend_name(text: str) -> str:
    """argparse ``type`` of ``--backend``: a backend of :mod:`morphomove.batch.backends`."""
    from morphomove.batch.backends import backend_names

    return _registered(text, backend_names(), "backend")


def add_batch_options(parser: argparse.ArgumentParser) -> None:
    """The options of the commands that run batches (``experiment paper-table`` and
    ``ablation``, ``compare``, ``sweep``): ``--jobs``, ``--backend`` and ``--address``
    (:mod:`morphomove.batch.backends`)."""
    parser.add_argument(
        "--jobs",
        type=positive_int,
        default=None,
        metavar="N",
        help="trials at once (default: all cores; 1: in this process, no pool); the local "
        "cluster's size with --backend ray or dask and no --address",
    )
    parser.add_argument(
        "--backend",
        type=backend_name,
        default="local",
        help="where the trials run: local (processes on this machine, the default), ray or dask "
        "(the 'ray' / 'dask' extras; a local cluster unless --address)",
    )
    parser.add_argument(
        "--address",
        default=None,
        metavar="ADDR",
        help="a running cluster: Ray (auto, host:6379, ray://host:10001) or Dask scheduler "
        "(tcp://host:8786)",
    )


OUTPUT_SUFFIXES: dict[str, Collection[str]] = {
    "--plot": FIGURE_SUFFIXES,
    "--schedule-plot": FIGURE_SUFFIXES,
    "--video": (".mp4",),
    "--urdf": (".urdf",),
    "--mjcf": (".xml",),
}
"""File endings an output option needs (the writer picks its format from it); an option not
listed here (``--json``) takes any name."""

IN_PLACE_OPTIONS = ("--video",)
"""Outputs that must go to a regular file: ffmpeg finishes an mp4 by seeking back into it, and
the finished file is renamed onto the target, which would replace a device node."""


def check_output_paths(options: dict[str, str | None]) -> None:
    """Check every output path before any work, so no command stops half-way through its outputs.

    Parameters
    ----------
    options : dict
        ``{"--json": path or None, "--plot": ...}``; ``None`` (option not given) is skipped.

    Raises
    ------
    ScenarioError
        (exit 2) naming the option, for every problem of
        :func:`morphomove.io.output_path_problem` (a missing file ending of
        :data:`OUTPUT_SUFFIXES`, a name leaving no room for the temporary file, a link loop, a
        directory, a missing or read-only folder), for a name with no file-system form (a lone
        surrogate such as ``"\\ud800"``), and when two options name the same file.
        Existing non-regular targets (``/dev/stdout``, a FIFO) are fine and need no file ending
        (a figure is then PNG): :func:`morphomove.io.write_atomic` writes into them directly;
        except for :data:`IN_PLACE_OPTIONS`.
    """
    seen: dict[str, str] = {}
    for option, path in options.items():
        if path is None:
            continue
        try:
            os.fsencode(path)
        except UnicodeEncodeError:  # a lone surrogate such as "\ud800": no OS argument has one
            raise ScenarioError(
                f"cannot write {path!r}: the name has a character no file name can hold", option
            ) from None
        direct = bool(path) and is_direct_target(path)
        if direct and option in IN_PLACE_OPTIONS:
            raise ScenarioError(f"cannot write {path!r}: it must be a regular file", option)
        problem = output_path_problem(path, None if direct else OUTPUT_SUFFIXES.get(option))
        if problem is not None:
            raise ScenarioError(f"cannot write {path!r}: {problem}", option)
        real = os.path.realpath(path)
        special = os.path.exists(real) and not os.path.isfile(real)  # /dev/null twice is fine
        if real in seen and not special:
            raise ScenarioError(
                f"{path!r} is also the {seen[real]} output; give each output its own file", option
            )
        seen[real] = option


class Terminated(BaseException):
    """SIGTERM, raised by the handler :func:`main` installs: a ``BaseException`` like
    ``KeyboardInterrupt``, so that no ``except Exception`` swallows it and every cleanup on the
    way out (temporary output files, the video's partial file) runs."""


@contextmanager
def _signals_end_the_command(caught: list[int]) -> Iterator[None]:
    """In the block, SIGTERM raises :class:`Terminated` and SIGINT ``KeyboardInterrupt`` (when
    its handler is Python's default; an ignored SIGINT stays ignored), each recorded in
    ``caught`` first; the previous handlers are restored after. Main thread only.

    The record tells :func:`main` that an error raised while unwinding came from the signal:
    CasADi turns an interrupt during a solve into its own exception, for one.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def on_sigterm(signum: int, frame: FrameType | None) -> None:
        caught.append(signum)
        raise Terminated

    def on_sigint(signum: int, frame: FrameType | None) -> None:
        caught.append(signum)
        raise KeyboardInterrupt

    previous = {signal.SIGTERM: signal.signal(signal.SIGTERM, on_sigterm)}
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        previous[signal.SIGINT] = signal.signal(signal.SIGINT, on_sigint)
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, signal.SIG_DFL if handler is None else handler)


_caught: list[int] = []
"""Signals caught while the running command runs (by :func:`main`'s handlers), first first."""


def raise_if_interrupted() -> None:
    """Raise again the interrupt of a signal caught but swallowed on the way: CasADi's solvers
    catch the exception raised in a solve and return a solution; the command then carried on.
    ``KeyboardInterrupt`` for SIGINT, :class:`Terminated` for SIGTERM. Commands call it at their
    safe points (a progress line, before writing outputs)."""
    if _caught:
        raise Terminated if _caught[0] == signal.SIGTERM else KeyboardInterrupt


EXIT_SIGINT = 128 + signal.SIGINT
"""Exit code after SIGINT (130)."""

EXIT_SIGTERM = 128 + signal.SIGTERM
"""Exit code after SIGTERM (143)."""


MESSAGE_LIMIT_CHARS = 900
"""Longest error message the command line prints (a few lines a person reads)."""

_LONG_QUOTED = re.compile(r"(?<![\w'\"])(?:'[^'\n]{60,}'|\"[^\"\n]{60,}\")")
"""A quoted value of 60 characters or more; its opening quote follows no letter or quote, so
the text between two short quoted names (``'rrt': known are ...; did you mean 'rrt-connect'``)
is not taken for one."""


def bounded_message(text: str) -> str:
    """``text`` with every quoted value over 60 characters cut to its first 50 (an option's
    value of thousands of characters, echoed by argparse or a check), and at most
    :data:`MESSAGE_LIMIT_CHARS` characters in all."""
    text = _LONG_QUOTED.sub(lambda m: m.group(0)[:51] + "..." + m.group(0)[0], text)
    return text if len(text) <= MESSAGE_LIMIT_CHARS else text[: MESSAGE_LIMIT_CHARS - 3] + "..."


class _Parser(argparse.ArgumentParser):
    """argparse's parser, whose usage errors quote long values short (:func:`bounded_message`);
    its sub-command parsers are of the same class."""

    def error(self, message: str) -> NoReturn:
        super().error(bounded_message(message))


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The top-level parser with every available sub-command registered, or only
    ``command``'s when it names one (the others' modules are then not imported: a command
    starts 40 ms sooner; help and usage errors of the top level list them all)."""
    parser = _Parser(
        prog="morphomove",
        description="Plan, follow and simulate walk/fly missions for the MorphoGear robot.",
    )
    parser.add_argument("--version", action="version", version=f"morphomove {__version__}")
    parser.add_argument(
        "--debug", action="store_true", help="show the full traceback on unexpected errors"
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    wanted = command.replace("-", "_") if command is not None else None
    for name in COMMAND_MODULES if wanted not in COMMAND_MODULES else (wanted,):
        try:
            module = importlib.import_module(f"morphomove.cli.{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"morphomove.cli.{name}":
                continue
            raise
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``morphomove`` console script; returns the exit code.

    Run as the console script (``argv`` None), the command prints no Python warnings of its
    dependencies (:func:`_quiet_warnings`) unless ``--debug`` or a ``-W`` / ``PYTHONWARNINGS``
    option asks for them; called with ``argv`` (the tests, a Python caller), warnings stay as
    the caller's filters have them, so a numerical fault still shows. The console script also
    ends its process without the final garbage collections (:func:`_quick_exit`).
    """
    _printable_stdout()
    # no list(): importing the sub-command module morphomove.cli.list binds the name ``list``
    # in this package's namespace
    given = [*(sys.argv[1:] if argv is None else argv)]
    parser = build_parser(next((a for a in given if not a.startswith("-")), None))
    args = parser.parse_args(given)
    with _quiet_warnings(argv is None and not args.debug and not sys.warnoptions):
        code = _run(args)
    if argv is None:
        _quick_exit()
    return code


def _quick_exit() -> None:
    """Let the command's process end in milliseconds: the objects alive now (the imported
    libraries, mostly) are frozen out of the garbage collector, so the interpreter's last
    collections at exit do not traverse them (measured: 0.14 s -> 0.03 s after a sweep's
    imports). Exit handlers and finalizers still run; every output is already closed."""
    sys.stdout.flush()
    sys.stderr.flush()
    gc.freeze()


@contextmanager
def _quiet_warnings(quiet: bool) -> Iterator[None]:
    """In the block, no Python warning is printed when ``quiet`` (the command line's users
    cannot act on a dependency's deprecation notice or a numerical warning; the library keeps
    issuing them, and the test suite sees them)."""
    with warnings.catch_warnings():
        if quiet:
            warnings.simplefilter("ignore")
        yield


def _printable_stdout() -> None:
    """Standard output prints any text: a file name that is not valid UTF-8 (the byte 0xff
    reaches Python as ``"\\udcff"``) is written escaped, where a strict encoder would end the
    command with an internal error after its outputs were written."""
    stream = sys.stdout
    if isinstance(stream, io.TextIOWrapper) and stream.errors == "strict":
        stream.reconfigure(errors="backslashreplace")


def _run(args: argparse.Namespace) -> int:
    """Run the parsed command: its exit code, every error reported as :func:`main` says."""
    caught = _caught
    caught.clear()
    try:
        with _signals_end_the_command(caught):
            code = int(args.func(args))
        if caught:  # swallowed on the way and never raised again: still an interrupted run
            return _interrupted(args.command, caught[0])
        return code
    except KeyboardInterrupt:
        return _interrupted(args.command, caught[0] if caught else signal.SIGINT)
    except Terminated:
        return _interrupted(args.command, signal.SIGTERM)
    except MorphoMoveError as exc:
        if caught:
            return _interrupted(args.command, caught[0])
        print(f"morphomove {args.command}: error: {bounded_message(str(exc))}", file=sys.stderr)
        return exc.exit_code
    except BrokenPipeError:  # e.g. `morphomove scenarios | head`: the reader left, not a bug
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except Exception as exc:  # a bug, not bad input: say so briefly, traceback on --debug
        if args.debug:
            traceback.print_exc()
        if caught:  # raised while unwinding from the signal (e.g. CasADi's own interrupt)
            return _interrupted(args.command, caught[0])
        print(
            f"morphomove {args.command}: internal error: {type(exc).__name__}: "
            f"{bounded_message(str(exc))} (run with --debug for the traceback)",
            file=sys.stderr,
        )
        return 1


def _interrupted(command: str, signum: int) -> int:
    """Say which signal ended ``command``; its exit code (130 or 143)."""
    name = signal.Signals(signum).name
    print(f"morphomove {command}: interrupted ({name})", file=sys.stderr)
    return EXIT_SIGTERM if signum == signal.SIGTERM else EXIT_SIGINT


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
