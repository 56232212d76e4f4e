"""Fuzzing the command line: no scenario file and no option value makes it crash or hang.

Hypothesis properties, each derandomised (CI runs the same examples every time) and bounded:

* ``plan`` over mutated scenarios: the built-in ``paper-barrier`` with a few fields (or
  sections, or new keys) replaced by hostile values (huge and tiny floats, NaN and infinities,
  integers of hundreds of digits, negative numbers, wrong types, unhashable keys, deep nesting,
  aliases and alias bombs, merge keys, lone surrogates), written as a YAML file;
* ``mission --sim kinematic`` over the same mutations of a small world (:data:`SMALL`: a walk,
  a flight over a low wall and a walk, half a second);
* ``plan``, ``mission`` and ``experiment`` with fuzzed option values (:data:`OPTION_VALUES`:
  huge, tiny, NaN, infinite, negative, long, unicode, surrogate and empty texts beside valid
  ones) and output paths.

The batch commands' part (sweep files and counts) is in tests/test_fuzz_batch.py.
All run in-process. Every example must end, within :data:`EXAMPLE_LIMIT_S`, with exit code 0,
2 (bad input), 3 (no path) or 4 (mission failed), a message under 1 KB and no "internal error"
(a traceback).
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
"""Longest run of one example (the paper planner takes well under a second on paper-barrier,
a mission on :data:`SMALL` half a second, an experiment on the kinematic plant two); longer is a
hang."""

BASE: dict[str, Any] = yaml.safe_load(
    resources.files("morphomove.world.scenarios").joinpath("paper-barrier.yaml").read_text("utf-8")
)

SMALL: dict[str, Any] = {
    "name": "fuzz-small",
    "world": {
        "size_m": [2.4, 1.2, 1.5],
        "resolution_m": 0.1,
        "obstacles": [{"box": {"min": [1.1, 0.0, 0.0], "max": [1.3, 1.2, 0.4]}}],
    },
    "start": [0.4, 0.6, 0.0],
    "goal": [2.0, 0.6, 0.0],
}
"""The mission fuzzer's world: 2.4 x 1.2 m with a 40 cm wall across it (walk, fly, walk)."""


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


def _mutation_paths(base: dict[str, Any]) -> list[tuple[Any, ...]]:
    """Where a mutation may put its value: the base's own keys and list elements, every key the
    schema and the robot accept (absent from the base), and one that no schema accepts."""
    return sorted(
        {
            *_paths(base),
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


PATHS = _mutation_paths(BASE)
SMALL_PATHS = _mutation_paths(SMALL)


def _mutated(
    mutations: list[tuple[tuple[Any, ...], Any]], base: dict[str, Any] = BASE
) -> dict[str, Any]:
    data = json.loads(json.dumps(base))  # a deep copy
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
    if isinstance(value, int):
        try:
            return round(value * factor)
        except OverflowError:  # an integer of hundreds of digits (a previous mutation's)
            return value
    return value * factor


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


def _run(argv: list[str], limit_s: int = EXAMPLE_LIMIT_S) -> tuple[int, str, str]:
    """``morphomove ARGV`` in-process: its exit code (argparse's too), stdout and stderr (0 s:
    no time limit)."""
    out, err = io.StringIO(), io.StringIO()
    previous = signal.signal(signal.SIGALRM, _on_alarm)
    signal.alarm(limit_s)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(argv)
            except SystemExit as exc:  # argparse: a usage error (2) or --help (0)
                code = exc.code if isinstance(exc.code, int) else 1
    except _Timeout:
        pytest.fail(f"morphomove {shown(argv)} took over {limit_s} s")
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    return code, out.getvalue(), err.getvalue()


def _plan(path: str, limit_s: int = EXAMPLE_LIMIT_S) -> tuple[int, str]:
    """``morphomove plan PATH`` in-process: its exit code and stderr."""
    code, _, stderr = _run(["plan", path], limit_s)
    return code, stderr


def _check_outcome(code: int, stdout: str, stderr: str, codes: tuple[int, ...]) -> None:
    """The contract of every fuzzed run: a documented exit code, no traceback, no raw Python
    warning, an error message under 1 KB (progress lines before it, one per segment or seed,
    are not counted). (Printing a file name that is not UTF-8 is tested in a real process,
    tests/cli/test_edge.py: here stdout is a StringIO.)"""
    assert code in codes, stderr
    assert "internal error" not in stderr and "Traceback" not in stderr, stderr
    assert "Warning" not in stderr, stderr  # numpy's or a dependency's, raw
    lines = stderr.splitlines(keepends=True)
    first = next((n for n, t in enumerate(lines) if t.startswith(("usage:", "morphomove "))), None)
    message = "".join(lines[first:]) if first is not None else ""
    assert len(message.encode("utf-8", "backslashreplace")) < 1024, message[:300]


@pytest.fixture(scope="module")
def scenario_path(tmp_path_factory: pytest.TempPathFactory) -> Any:
    path = tmp_path_factory.mktemp("fuzz") / "mutated.yaml"
    path.write_text(_yaml(BASE), encoding="utf-8")
    assert _plan(str(path), limit_s=0)[0] == 0  # the base plans; the planner compiles here
    return path


@pytest.fixture(scope="module")
def small_path(tmp_path_factory: pytest.TempPathFactory) -> Any:
    path = tmp_path_factory.mktemp("fuzz") / "small.yaml"
    path.write_text(_yaml(SMALL), encoding="utf-8")
    code, _, stderr = _run(["mission", str(path), "--sim", "kinematic"], limit_s=0)
    assert code == 0, stderr  # the base reaches its goal; CasADi and the kernels load here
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
    code, stdout, stderr = _run(["plan", str(scenario_path)])
    event(f"exit {code}")
    _check_outcome(code, stdout, stderr, (0, 2, 3))


@settings(
    max_examples=200,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(st.lists(st.tuples(st.sampled_from(SMALL_PATHS), VALUES), min_size=1, max_size=2))
def test_no_scenario_makes_mission_crash_or_hang(small_path, mutations):
    small_path.write_text(_yaml(_mutated(mutations, SMALL)), encoding="utf-8")
    code, stdout, stderr = _run(["mission", str(small_path), "--sim", "kinematic"])
    event(f"exit {code}")
    _check_outcome(code, stdout, stderr, (0, 2, 3, 4))


HOSTILE_TEXT = [
    "", " ", "-1", "0", "-0", "nan", "NaN", "inf", "-inf", "1e308", "1e309", "-1e308",
    "5e-324", "1e-320", "9" * 400, "-" + "9" * 30, "2147483648", "1_000", "0x10", "1.5",
    "\u0661", "\u00b2", "\u00e9t\u00e9", "\ud800", "\udcff", "x" * 2000, "--", "=",
]  # fmt: skip
"""Texts no option takes as they are (or takes with a meaning of its own): each option's
fuzzed values are these and a few valid ones (:data:`OPTION_VALUES`)."""

OPTION_VALUES: dict[str, list[str]] = {
    "--seed": ["0", "1", "7", "4294967295"],
    "--horizon": ["2", "3", "5", "50", "500"],
    "--disturbance": ["default", "none"],
    "--controller": ["mpc", "open-loop"],
    "--objective": ["paper", "energy", "time", "distance"],
    "--sim": ["kinematic"],  # the twin would take a minute per example
    "--clearance-m": ["0", "0.1", "0.5", "1e308"],
    "--seeds": ["1"],  # more seeds: a longer run, not a failure
    "--json": ["{tmp}/out.json", "/dev/null", "{tmp}", "{tmp}/missing/out.json", "/"],
    "--plot": ["{tmp}/fig.png", "{tmp}/fig.txt", "{tmp}/fig", "{tmp}/\udcff.png"],
    "--video": ["{tmp}/v.mp4", "{tmp}/v.avi"],
}
"""Valid (or near-valid) values of each option; every option also gets :data:`HOSTILE_TEXT`."""

COMMAND_OPTIONS: dict[str, list[str]] = {
    "plan": ["--objective", "--sim", "--clearance-m", "--json", "--plot", "--no-shortcut"],
    "mission": [
        "--seed", "--horizon", "--disturbance", "--controller", "--objective", "--json",
        "--plot", "--video", "--no-replan",
    ],
    "experiment": [
        "--seed", "--horizon", "--disturbance", "--controller", "--seeds", "--json", "--plot",
    ],
}  # fmt: skip
"""The options fuzzed per command (``mission`` and ``experiment`` always get ``--sim
kinematic`` first; a fuzzed ``--sim`` after it wins, as on a real command line)."""

POSITIONALS: dict[str, list[str]] = {
    "plan": ["{small}", "paper-barrier", "paper-corridor", "{tmp}", "missing.yaml"],
    "mission": ["{small}", "{small}", "paper-barrier", "missing.yaml"],
    "experiment": ["straight-line", "complex-xy", "paper-table", "straight"],
}
"""The SCENARIO (``plan``, ``mission``) or NAME (``experiment``) argument's values."""

_FLAGS = {"--no-shortcut", "--no-replan"}


@st.composite
def command_lines(draw: st.DrawFn) -> list[str]:
    """A command, its positional argument and up to three fuzzed options."""
    command = draw(st.sampled_from(sorted(COMMAND_OPTIONS)))
    positional = draw(st.sampled_from(POSITIONALS[command] + HOSTILE_TEXT[:4]))
    argv = [command, positional]
    if command != "plan":
        argv += ["--sim", "kinematic"]
    options = draw(
        st.lists(st.sampled_from(COMMAND_OPTIONS[command] + ["--sim"]), max_size=3, unique=True)
    )
    for option in options:
        argv.append(option)
        if option not in _FLAGS:  # half valid, half hostile
            valid = st.sampled_from(OPTION_VALUES[option])
            argv.append(draw(st.one_of(valid, st.sampled_from(HOSTILE_TEXT))))
    return argv


@settings(
    max_examples=400,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(command_lines())
def test_no_option_value_makes_a_command_crash_or_hang(
    small_path, tmp_path_factory, monkeypatch, argv
):
    tmp = tmp_path_factory.getbasetemp() / "fuzz-options"
    tmp.mkdir(exist_ok=True)
    monkeypatch.chdir(tmp)  # an output named by a fuzzed value ("--json 0") lands here
    argv = [a.replace("{tmp}", str(tmp)).replace("{small}", str(small_path)) for a in argv]
    code, stdout, stderr = _run(argv)
    event(f"{argv[0]} exit {code}")
    _check_outcome(code, stdout, stderr, (0, 2, 3, 4))


def shown(argv: list[str]) -> str:
    """A command line for a message, each argument cut to 40 characters."""
    return " ".join(a if len(a) <= 40 else a[:37] + "..." for a in argv)
