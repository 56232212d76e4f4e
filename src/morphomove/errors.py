"""The error hierarchy. Every failure MorphoMove reports on purpose is a :class:`MorphoMoveError`.

Messages say what was wrong and what would be right, e.g. ``"goal (5.2, 9.0, 0.0) is outside
the world bounds x 0..6, y 0..4"``. The CLI maps each class onto an exit code
(:data:`EXIT_CODES`), so callers never have to parse messages.
"""

from __future__ import annotations


class MorphoMoveError(Exception):
    """Root of all MorphoMove errors. CLI exit code 1 unless a subclass says otherwise."""

    exit_code: int = 1


class ScenarioError(MorphoMoveError, ValueError):
    """Invalid input: a bad scenario file, key or value. CLI exit code 2.

    Parameters
    ----------
    message:
        What is wrong and what would be right.
    key:
        Dotted path of the offending key (``"world.resolution_m"``), when there is one.
    """

    exit_code = 2

    def __init__(self, message: str, key: str | None = None) -> None:
        self.key = key
        super().__init__(f"{key}: {message}" if key else message)


class ArgumentError(ScenarioError):
    """A bad argument to a Python API function (``paper_table(seeds=0)``,
    ``register_planner("", None)``). CLI exit code 2. ``key`` is the argument's name; it is
    also a ``ValueError``, as before."""


class ParameterError(ScenarioError):
    """Impossible robot or controller parameters (e.g. H >= l_F + l_T). CLI exit code 2."""


class GridTooLargeError(ScenarioError):
    """The voxel grid would exceed the configured cell limit. CLI exit code 2."""


class NoPathError(MorphoMoveError):
    """No path exists between start and goal, not even by flying. CLI exit code 3."""

    exit_code = 3


class KinematicsError(MorphoMoveError, ValueError):
    """A foot target is unreachable or needs joint angles outside the limits. Exit code 2."""

    exit_code = 2


class ControlError(MorphoMoveError):
    """A controller failed (e.g. the MPC solver reported an infeasible problem). Exit code 1."""


class MissionFailedError(MorphoMoveError):
    """A mission ended without reaching its goal (fell, diverged, timed out...). Exit code 4."""

    exit_code = 4


class SimulatorUnavailableError(MorphoMoveError):
    """An optional simulator capability is missing (e.g. no OpenGL backend for video). Exit 1."""


class InvalidPlanError(MorphoMoveError):
    """A plan breaks a validity rule (collision, wrong end points, broken junctions...). Exit 1.

    Raised by :func:`morphomove.planning.validate.validate_plan`; a planner bug, not bad input.
    """


class MissingExtraError(MorphoMoveError):
    """An optional dependency (a ``morphomove[EXTRA]`` extra) is not installed. CLI exit code 2.

    The message names what needs it and the pip command that installs it.

    Parameters
    ----------
    what:
        What needs the extra (``"morphomove ros2"``, ``"--record"``).
    extra:
        The extra's name (``"ros2"``).
    """

    exit_code = 2

    def __init__(self, what: str, extra: str) -> None:
        self.extra = extra
        super().__init__(
            f"{what} needs the {extra!r} extra, which is not installed: "
            f"pip install 'morphomove[{extra}]'"
        )


class RobotUnavailableError(MorphoMoveError):
    """The robot did not answer: a topic it needs is absent or stale. CLI exit code 5.

    Parameters
    ----------
    message:
        What was waited for and for how long.
    topics:
        The topics that were missing or stale, by name.
    """

    exit_code = 5

    def __init__(self, message: str, topics: tuple[str, ...] = ()) -> None:
        self.topics = topics
        super().__init__(message)


class OutputError(MorphoMoveError):
    """An output file could not be written (disk full, device error...). Exit code 1.

    The message names the file and the operating system's reason; nothing half-written is left
    (:func:`morphomove.io.write_atomic`).
    """
