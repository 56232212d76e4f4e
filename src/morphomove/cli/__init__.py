"""The ``morphomove`` command line (contract in ``docs/architecture.md``).

Thin by design: parse, load, call, write. Each sub-command lives in its own module of this
package exposing ``register(subparsers)``, which adds its parser and sets ``func`` to a
``run(args) -> int``. Heavy imports happen inside ``run`` so that ``morphomove --help`` and
``morphomove scenarios`` stay fast.

Exit codes: 0 success; 2 invalid input; 3 no path even by flying; 4 mission did not reach the
goal; 5 the robot did not answer (``morphomove ros2``: a needed topic absent or stale); 1 any
other failure. They come from :attr:`MorphoMoveError.exit_code`. SIGINT (Ctrl-C)
and SIGTERM end a command cleanly (no temporary file or half-written output is left) with a
one-line message and exit code 130 or 143 (128 + the signal's number, as a shell reports them).
"""

from __future__ import annotations

import argparse
import atexit
import gc
import importlib
import io
import os
import re
import signal
import sys
import threading
import traceback
import warnings
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from types import FrameType
from typing import NoReturn

from morphomove import __version__
from morphomove.cli.options import (
    HORIZON_MIN,
    IN_PLACE_OPTIONS,
    OUTPUT_SUFFIXES,
    add_batch_options,
    add_flight_controller_option,
    add_objective_option,
    add_plant_options,
    add_scenario_argument,
    backend_name,
    check_output_paths,
    disturbance_name,
    flight_controller,
    horizon_int,
    int_at_least,
    non_negative_float,
    non_negative_int,
    planner_name,
    plant_kind,
    positive_int,
    registered_in,
    sensor_name,
    walk_controller,
)
from morphomove.errors import MorphoMoveError

__all__ = [
    "COMMAND_MODULES",
    "EXIT_SIGINT",
    "EXIT_SIGTERM",
    "HORIZON_MIN",
    "IN_PLACE_OPTIONS",
    "MESSAGE_LIMIT_CHARS",
    "OUTPUT_SUFFIXES",
    "Terminated",
    "add_batch_options",
    "add_flight_controller_option",
    "add_objective_option",
    "add_plant_options",
    "add_scenario_argument",
    "backend_name",
    "bounded_message",
    "build_parser",
    "check_output_paths",
    "disturbance_name",
    "flight_controller",
    "horizon_int",
    "int_at_least",
    "main",
    "non_negative_float",
    "non_negative_int",
    "planner_name",
    "plant_kind",
    "positive_int",
    "raise_if_interrupted",
    "registered_in",
    "sensor_name",
    "walk_controller",
]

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
    "validate",
    "ros2",
)
"""Sub-command modules, in help order. A module that does not exist yet is skipped."""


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

_LONG_QUOTED = re.compile(r"(?<![\w'\"])(?:'(?=\S)[^'\n]{60,}'|\"(?=\S)[^\"\n]{60,}\")(?![\w'\"])")
"""A quoted value of 60 characters or more. Its opening quote follows no letter or quote and
comes before a non-space; its closing quote comes before no letter or quote: so neither the
text between two short quoted names (``'rrt': known are ...; did you mean 'rrt-connect'``)
nor a span that ends at an apostrophe (``got '(0.5, 1)' ... (MuJoCo's range ...)``) is taken
for one."""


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
    ``command``'s when it names one (the others' modules are then not imported, so a command
    starts sooner; help and usage errors of the top level list them all)."""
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
        if not args.debug:
            _quiet_binding_leak_report()
    return code


def _quiet_binding_leak_report() -> None:
    """When OMPL was loaded, the console script's standard error is closed once the exit
    handlers start (every output is written and flushed by then): OMPL's nanobind bindings keep
    a few instances of their own alive to the end (default values of their functions) and
    report them, with every type they hold, as ~26 lines of ``nanobind: leaked ...`` during the
    interpreter's finalization, which read as a crash. ``--debug`` keeps them."""
    if "ompl._ompl" not in sys.modules:
        return

    def close_stderr() -> None:
        sys.stderr.flush()
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 2)

    atexit.register(close_stderr)


def _quick_exit() -> None:
    """Let the command's process end quickly: the objects alive now (the imported libraries,
    mostly) are frozen out of the garbage collector, so the interpreter's last collections at
    exit do not traverse them. Exit handlers and finalizers still run; every output is already
    closed."""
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
