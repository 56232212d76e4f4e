"""How the problems of a scenario become one readable error.

A :class:`Problem` is one bad key (its dotted path, what is wrong, its YAML line);
:func:`scenario_error` folds many into one :class:`~morphomove.errors.ScenarioError` whose
message stays under :data:`MESSAGE_LIMIT_CHARS`, however many there are. The schema's problems
(pydantic's) and the ``robot:`` keys' are turned into problems here, each unknown key with a
"did you mean"; offending values are shown cut short (:func:`shown`).
"""

from __future__ import annotations

import difflib
import reprlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any

from pydantic import ValidationError

from morphomove.errors import ScenarioError
from morphomove.robot import DEFAULT_PARAMS, MorphoGearParams
from morphomove.world.schema import allowed_keys

Lines = Mapping[str, int]
"""YAML line (1-based) of each key and list element, by dotted path (``world.obstacles.2``)."""

MESSAGE_LIMIT_CHARS = 900
"""Longest message of a :class:`ScenarioError` listing several problems: the problems that do
not fit are counted (``(and 12 more problems)``), so a file with thousands of bad values still
gives a message a person can read."""

_SHORT = reprlib.Repr()
_SHORT.maxstring = _SHORT.maxother = _SHORT.maxlong = 40
_SHORT.maxlist = _SHORT.maxtuple = _SHORT.maxset = 6
_SHORT.maxdict = 3
_SHORT.maxlevel = 2
SHOWN_VALUE_CHARS = 60
"""Longest offending input value shown in a message (:func:`shown`)."""


def shown(value: object) -> str:
    """``repr(value)`` cut to at most :data:`SHOWN_VALUE_CHARS` characters, in bounded time
    (:mod:`reprlib`: a few elements and levels of a list or mapping, however large it is)."""
    text = _SHORT.repr(value)
    return text if len(text) <= SHOWN_VALUE_CHARS else text[: SHOWN_VALUE_CHARS - 3] + "..."


@dataclass(frozen=True)
class Problem:
    """One problem of a scenario: the dotted key path, what is wrong, the YAML line."""

    key: str
    message: str
    line: int | None = None
    unknown: bool = False
    """An unknown key: listed first, it explains the other problems of its mapping best."""

    def text(self, with_key: bool = True) -> str:
        where = f" (line {self.line})" if self.line is not None else ""
        return f"{self.key}: {self.message}{where}" if with_key else f"{self.message}{where}"


def format_loc(loc: Sequence[int | str]) -> str:
    parts = (str(p) if len(str(p)) <= 40 else str(p)[:37] + "..." for p in loc)
    return ".".join(parts) or "<root>"


def line_of(lines: Lines | None, loc: Sequence[int | str]) -> int | None:
    """The line of ``loc``, else of its nearest ancestor in ``lines`` (a missing key: the
    mapping that lacks it), else None."""
    if not lines:
        return None
    for n in range(len(loc), 0, -1):
        line = lines.get(".".join(str(p) for p in loc[:n]))
        if line is not None:
            return line
    return None


LISTED_PROBLEMS = 50
"""Problems of each kind (unknown keys, other schema problems, robot keys) worked out in full;
the others are only counted, so a list of 100,000 bad values costs no more than 50."""


def scenario_error(
    problems: Sequence[Problem], unlisted: int = 0, kind: type[ScenarioError] = ScenarioError
) -> ScenarioError:
    """One error of class ``kind`` for all ``problems`` (and ``unlisted`` more, only counted).

    The message is ``KEY: problem (line N)``, then the other problems one per line, indented,
    as many as fit in :data:`MESSAGE_LIMIT_CHARS`, then how many were left out. Unknown keys
    come first (they explain the other problems of their mapping best), then the others, each
    group by line; ``key`` is the first problem's.
    """
    problems = sorted(problems, key=lambda p: (not p.unknown, p.line or 0))
    first = problems[0]
    parts = [first.text(with_key=False)]
    size = len(first.text())
    left = unlisted
    for n, problem in enumerate(problems[1:], start=1):
        entry = "  " + problem.text()
        if size + len(entry) + 40 > MESSAGE_LIMIT_CHARS:
            left += len(problems) - n
            break
        parts.append(entry)
        size += len(entry) + 1
    if left:
        parts.append(f"  (and {left} more problem{'s' if left > 1 else ''})")
    return kind("\n".join(parts), first.key)


def _unknown_key(
    loc: tuple[int | str, ...], allowed: Sequence[str], what: str, listed: str = ""
) -> tuple[str, str | None]:
    """``what`` with a "did you mean" over ``allowed`` (and that name); with no close name,
    the allowed names, or ``listed`` (where to find them) when it is given."""
    close = difflib.get_close_matches(str(loc[-1]), allowed, n=1)
    if close:
        return f"{what}; did you mean {close[0]!r}?", close[0]
    return f"{what}; {listed or 'expected one of ' + ', '.join(allowed)}", None


def _describe(error: Any) -> tuple[tuple[int | str, ...], str]:
    """The location and the message of one pydantic error (not an unknown key)."""
    loc = tuple(p for p in error["loc"] if not (isinstance(p, str) and p.startswith("function-")))
    msg, kind = error["msg"], error["type"]
    if kind == "missing" and loc and isinstance(loc[-1], int):
        # a list that is too short: name the list, not the absent element
        got = error.get("input")
        n = len(got) if isinstance(got, list | tuple) else "?"
        return loc[:-1], (
            f"too few values: got {n} ({shown(got)}), value number {loc[-1] + 1} is missing"
        )
    if kind == "missing":
        return loc, "required key is missing"
    if kind == "value_error":
        return loc, msg.removeprefix("Value error, ")
    if "input" in error:
        msg = msg.replace("a valid tuple", "a list").replace("a valid dictionary", "a mapping")
        return loc, f"{msg} (got {shown(error['input'])})"
    return loc, msg


def schema_problems(exc: ValidationError, lines: Lines | None) -> tuple[list[Problem], int]:
    """The problems pydantic found (the first :data:`LISTED_PROBLEMS` unknown keys and others)
    and how many more there are. Each unknown key has a "did you mean" over the keys its
    mapping allows; a required key reported missing because it was misspelt is not repeated."""
    errors = exc.errors(include_url=False, include_context=False)
    extra = [e for e in errors if e["type"] == "extra_forbidden"]
    rest = [e for e in errors if e["type"] != "extra_forbidden"]
    problems: list[Problem] = []
    suggested: set[tuple[int | str, ...]] = set()
    for error in extra[:LISTED_PROBLEMS]:
        loc = tuple(error["loc"])
        message, close = _unknown_key(loc, allowed_keys(loc[:-1]), "unknown key")
        if close is not None:
            suggested.add((*loc[:-1], close))
        problems.append(Problem(format_loc(loc), message, line_of(lines, loc), unknown=True))
    for error in rest[:LISTED_PROBLEMS]:
        if error["type"] == "missing" and tuple(error["loc"]) in suggested:
            continue
        loc, message = _describe(error)
        problems.append(Problem(format_loc(loc), message, line_of(lines, loc)))
    unlisted = max(0, len(extra) - LISTED_PROBLEMS) + max(0, len(rest) - LISTED_PROBLEMS)
    return problems, unlisted


_ROBOT_FIELDS: dict[str, object] = {
    f.name: getattr(DEFAULT_PARAMS, f.name) for f in fields(MorphoGearParams)
}


def robot_problems(robot: Any, lines: Lines | None) -> tuple[list[Problem], int]:
    """Unknown ``robot:`` keys (with a "did you mean") and values of the wrong shape (a list
    where a number is due, a list of the wrong length), the first :data:`LISTED_PROBLEMS`, and
    how many more there are. The values themselves are checked by
    :meth:`MorphoGearParams.with_overrides`; checking the shapes first keeps nested or huge
    inputs out of its messages."""
    if not isinstance(robot, dict):
        return [], 0  # the schema reports it
    problems: list[Problem] = []
    unlisted = 0
    for key, value in robot.items():
        default = _ROBOT_FIELDS.get(key) if isinstance(key, str) else None
        if default is None:
            problem = "unknown"
        elif isinstance(default, tuple):
            flat = isinstance(value, list) and not any(isinstance(v, list | dict) for v in value)
            if flat and len(value) == len(default):
                continue
            problem = f"must be a list of {len(default)} numbers, got "
        elif isinstance(value, list | dict):
            problem = "must be a number, got "
        else:
            continue
        if len(problems) == LISTED_PROBLEMS:
            unlisted += 1
            continue
        loc = ("robot", key)
        if problem == "unknown":
            message, _ = _unknown_key(
                loc, sorted(_ROBOT_FIELDS), "unknown robot parameter",
                "see morphomove.robot.MorphoGearParams",
            )  # fmt: skip
        else:
            message = problem + shown(value)
        problems.append(Problem(format_loc(loc), message, line_of(lines, loc), default is None))
    return problems, unlisted


def with_line(exc: ScenarioError, lines: Lines | None) -> ScenarioError:
    """``exc`` (same class) with the YAML line of its key appended, when known."""
    line = line_of(lines, exc.key.split(".")) if exc.key else None
    if line is None:
        return exc
    message = str(exc).removeprefix(f"{exc.key}: ")
    return type(exc)(f"{message} (line {line})", exc.key)
