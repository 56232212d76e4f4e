"""The command line's counts and ports: argparse types with a documented upper bound each
(:mod:`morphomove.batch.limits`), checked on the text before anything is allocated, and the
``--live`` / ``--live-port`` pair."""

from __future__ import annotations

import argparse
from collections.abc import Callable

from morphomove.batch.limits import MAX_JOBS, MAX_RANDOM_WORLDS, MAX_SEEDS
from morphomove.errors import ScenarioError

__all__ = ["MAX_JOBS", "MAX_RANDOM_WORLDS", "MAX_SEEDS"]


def _integer(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None


def int_between(minimum: int, maximum: int, why: str = "") -> Callable[[str], int]:
    """An argparse ``type`` accepting integers in ``[minimum, maximum]`` (a count's documented
    bound, :mod:`morphomove.batch.limits`), checked on the text's value before anything
    is allocated; ``why`` is added to the message of a value above ``maximum``."""

    def parse(text: str) -> int:
        if len(text.strip()) > 40:  # int() of a long digit string is itself slow
            raise argparse.ArgumentTypeError(
                f"must be an integer <= {maximum:,}, got {text[:40]}..."
            )
        value = _integer(text)
        if value < minimum:
            raise argparse.ArgumentTypeError(f"must be an integer >= {minimum}, got {value}")
        if value > maximum:
            reason = f" ({why})" if why else ""
            raise argparse.ArgumentTypeError(
                f"must be an integer <= {maximum:,}{reason}, got {value:,}"
            )
        return value

    parse.__name__ = f"int_between_{minimum}_{maximum}"
    return parse


MAX_PORT = 65_535
"""The largest TCP port (``--live-port``; 0: any free one)."""

LIVE_PORT_DEFAULT = 8765
"""``--live-port`` when not given: Foxglove's default."""

jobs_count = int_between(1, MAX_JOBS)
"""argparse ``type`` of ``--jobs``."""

seeds_count = int_between(1, MAX_SEEDS, "the bound of --seeds")
"""argparse ``type`` of ``experiment --seeds``."""

random_worlds_count = int_between(0, MAX_RANDOM_WORLDS, "the bound of --random")
"""argparse ``type`` of ``compare --random``."""

port_number = int_between(0, MAX_PORT, "a TCP port; 0: any free one")
"""argparse ``type`` of ``--live-port``."""


def add_live_options(parser: argparse.ArgumentParser) -> None:
    """``--live`` and ``--live-port N`` (:func:`port_number`; read it with :func:`live_port`,
    which refuses ``--live-port`` without ``--live``)."""
    parser.add_argument(
        "--live",
        action="store_true",
        help="serve the run live over the Foxglove WebSocket protocol on 127.0.0.1 (twin "
        "only; the 'live' extra)",
    )
    parser.add_argument(
        "--live-port",
        type=port_number,
        metavar="N",
        default=None,
        help=f"--live: the port on 127.0.0.1, 0 to {MAX_PORT} (0: any free one; default "
        f"{LIVE_PORT_DEFAULT}, Foxglove's)",
    )


def live_port(args: argparse.Namespace) -> int | None:
    """The port of ``--live`` (:data:`LIVE_PORT_DEFAULT` when ``--live-port`` is not given),
    ``None`` without ``--live``.

    Raises
    ------
    ScenarioError
        (exit 2) On ``--live-port`` given without ``--live`` (it would be ignored).
    """
    port = getattr(args, "live_port", None)
    if not getattr(args, "live", False):
        if port is not None:
            raise ScenarioError("serves nothing without --live; add --live", "--live-port")
        return None
    return LIVE_PORT_DEFAULT if port is None else int(port)
