"""Fuzzing ``morphomove plan``: no scenario file makes it crash or hang.

A hypothesis property over mutated scenarios: the built-in ``paper-barrier`` with a few fields
(or sections, or new keys) replaced by hostile values (huge and tiny floats, NaN and infinities,
integers of hundreds of digits, negative numbers, wrong types, unhashable keys, deep nesting,
aliases and alias bombs, merge keys, lone surrogates), written as a YAML file and planned
in-process. Every example must end, within a few seconds, with exit code 0 (planned), 2 (bad
input) or 3 (no path), a message under 1 KB and no "internal error" (a traceback). Derandomised,
so CI runs the same examples every time.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import signal
from collections.abc import Iterator
from dataclasses import dataclass, fields
from importlib import resources
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from morphomove.cli import main
from morphomove.robot import DEFAULT_PARAMS, MorphoGearParams
from morphomove.world.schema import ControllerSpec, PlannerSpec, WorldSpec

EXAMPLE_LIMIT_S = 8
"""Longest run of one example (the paper planner takes well under a second on paper-barrier);
longer is a hang."""

BASE: dict[str, Any] = yaml.safe_load(
    resources.files("morphomove.world.scenarios").joinpath("paper-barrier.yaml").read_text("utf-8")
)


@dataclass(frozen=True)
class Raw:
    """YAML text written as it is (what a Python value cannot express: aliases, explicit
    unhashable keys, escapes)."""

    text: str


def _bomb(tag: str) -> Raw:
    """A flow list of nine nested aliases, 9 ** 9 leaves once expanded."""
    parts = [f"&{tag}0 [1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    parts += [f"&{tag}{i} [{', '.join([f'*{tag}{i - 1}'] * 9)}]" for i in range(1, 9)]
    return Raw("[" + ", ".join(parts) + "]")


HOSTILE_RAW = [
    Raw("{? [a, b] : 1}"),  # an unhashable key
    Raw("{? {a: 1} : 1}"),
    Raw("[" * 65 + "]" * 65),  # deep nesting
    Raw("[" * 300 + "]" * 300),
    Raw("{a: " * 100 + "1" + "}" * 100),
    _bomb("b"),
    Raw("[&r 0.5, *r, *r]"),  # a harmless alias
    Raw('"\\ud800"'),  # a lone surrogate
    Raw('"\\udfffx"'),
    Raw("{<<: {x: 1}, y: 2}"),  # a merge key
    Raw("{<<: [1, 2]}"),
    Raw("!!binary aGVsbG8="),
    Raw("2001-13-45"),  # a date no calendar has
    Raw("!!python/object:os.system ls"),
    Raw("9" * 500),
    Raw("0x1F"),
    Raw("~"),
]

NUMBERS = [
    1e308, -1e308, 1.7976931348623157e308, 5e-324, -5e-324, 1e-300, 1e-6, 1e6, 1e300, 0.0,
    -0.0, -1.0, 1.0, 2.0, math.nan, math.inf, -math.inf, 10**400, -(10**400), 2**63, 20000,
    0, 1, 3, -1, 1000000,
]  # fmt: skip

WRONG_TYPES: list[Any] = ["x", "", "0.1", True, False, None, [], {}, [1, 2, 3], {"a": 1}]


@dataclass(frozen=True)
class Scale:
    """Multiply the number already there (the robot's default where the key is new) by
    ``factor``: a plausible value that often still plans, or meets a check past the schema."""

    factor: float


_SCALES = st.builds(Scale, st.sampled_from([0.9, 1.1, 0.5, 1.5, 2.0, 0.0, 10.0, -1.0]))
VALUES = st.one_of(
    _SCALES,
    _SCALES,  # twice: half of the mutations stay near the base, so some examples plan
    st.floats(min_value=-1.0, max_value=12.0),
    st.sampled_from(NUMBERS),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(10**30), max_value=10**30),
    st.sampled_from(WRONG_TYPES),
    st.sampled_from(HOSTILE_RAW),
    st.lists(st.sampled_from(NUMBERS), min_size=0, max_size=5),
)


def _paths(data: Any, prefix: tuple[Any, ...] = ()) -> Iterator[tuple[Any, ...]]:
    """Every key and list element under ``data``, containers included."""
    items = data.items() if isinstance(data, dict) else enumerate(data)
    for key, value in items:
        yield (*prefix, key)
        if isinstance(value, dict | list):
            yield from _paths(value, (*prefix, key))


PATHS = sorted(
    {
        *_paths(BASE),
        *(
            (s, k)
            for s, m in (("world", WorldSpec), ("planner", PlannerSpec))
            for k in m.model_fields
        ),
        *(("controller", k) for k in ControllerSpec.model_fields),
        *(("robot", f.name) for f in fields(MorphoGearParams)),
        ("world", "obstacles", 0, "box", "min", 3),
    },
    key=repr,
)
"""Where a mutation may put its value: the base's own keys and list elements, every key the
schema and the robot accept (absent from the base), and one that no schema accepts."""


def _mutated(mutations: list[tuple[tuple[Any, ...], Any]]) -> dict[str, Any]:
    data = json.loads(json.dumps(BASE))  # a deep copy
    for path, value in mutations:
        node = data
        for part in path[:-1]:
            if isinstance(node, dict):
                if not isinstance(node.get(part), dict | list):
                    node[part] = {}
                node = node[part]
            elif isinstance(node, list) and isinstance(part, int) and part < len(node):
                node = node[part]
            else:
                break
        else:
            last = path[-1]
            if isinstance(value, Scale):
                value = _scaled(node, path, value.factor)
            if isinstance(node, dict):
                node[last] = value
            elif isinstance(node, list) and isinstance(last, int):
                if last < len(node):
                    node[last] = value
                else:
                    node.append(value)
    return data


def _scaled(node: Any, path: tuple[Any, ...], factor: float) -> Any:
    """The number at ``path`` in ``node`` (its parent) times ``factor``, an int kept an int."""
    last = path[-1]
    if isinstance(node, dict):
        current = node.get(last)
    else:
        current = node[last] if isinstance(last, int) and last < len(node) else None
    if current is None and path[0] == "robot":
        current = getattr(DEFAULT_PARAMS, str(last), None)
    if isinstance(current, tuple | list):
        return [_scaled_number(v, factor) for v in current]
    return _scaled_number(current, factor)


def _scaled_number(value: Any, factor: float) -> Any:
    if isinstance(value, bool) or not isinstance(value, int | float):
        return factor
    return round(value * factor) if isinstance(value, int) else value * factor


def _yaml(value: Any) -> str:
    """``value`` as flow-style YAML (a float as YAML 1.2 spells it, a string JSON-escaped)."""
    if isinstance(value, Raw):
        return value.text
    if isinstance(value, bool) or value is None:
        return json.dumps(value)
    if isinstance(value, float):
        if math.isnan(value):
            return ".nan"
        if math.isinf(value):
            return ".inf" if value > 0 else "-.inf"
        return repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_yaml(v) for v in value) + "]"
    return "{" + ", ".join(f"{_yaml(k)}: {_yaml(v)}" for k, v in value.items()) + "}"


class _Timeout(BaseException):
    """Raised by the alarm; a BaseException, so the CLI's ``except Exception`` cannot hide it."""


def _on_alarm(signum: int, frame: Any) -> None:
    raise _Timeout


def _plan(path: str, limit_s: int = EXAMPLE_LIMIT_S) -> tuple[int, str]:
    """``morphomove plan PATH`` in-process: its exit code and stderr (0 s: no time limit)."""
    out, err = io.StringIO(), io.StringIO()
    previous = signal.signal(signal.SIGALRM, _on_alarm)
    signal.alarm(limit_s)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(["plan", path])
    except _Timeout:
        pytest.fail(f"morphomove plan took over {EXAMPLE_LIMIT_S} s on {path}")
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    return code, err.getvalue()


@pytest.fixture(scope="module")
def scenario_path(tmp_path_factory: pytest.TempPathFactory) -> Any:
    path = tmp_path_factory.mktemp("fuzz") / "mutated.yaml"
    path.write_text(_yaml(BASE), encoding="utf-8")
    assert _plan(str(path), limit_s=0)[0] == 0  # the base plans; the planner compiles here
    return path


@settings(
    max_examples=100,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(st.lists(st.tuples(st.sampled_from(PATHS), VALUES), min_size=1, max_size=2))
def test_no_scenario_makes_plan_crash_or_hang(scenario_path, mutations):
    text = _yaml(_mutated(mutations))
    scenario_path.write_text(text, encoding="utf-8")
    code, stderr = _plan(str(scenario_path))
    event(f"exit {code}")
    assert code in (0, 2, 3), stderr
    assert "internal error" not in stderr and "Traceback" not in stderr, stderr
    assert len(stderr.encode("utf-8")) < 1024, stderr[:300]
