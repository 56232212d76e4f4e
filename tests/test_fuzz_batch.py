"""Fuzzing the batch commands (the part of the fuzzer in tests/test_fuzz.py for sweeps): no sweep
file and no count makes ``sweep``, ``compare`` or ``experiment`` crash, hang or allocate
without bound.

Hypothesis properties, derandomised and bounded as in tests/test_fuzz.py:

* ``sweep`` over generated sweep files: every field (kind, seeds, seed, controllers, fixed,
  grid, random and its distributions) drawn from valid values, counts far over their bounds,
  wrong types and hostile YAML (aliases and alias bombs, deep nesting, repeated keys);
* ``sweep``, ``compare`` and ``experiment`` with fuzzed counts (``--jobs``, ``--random``,
  ``--seeds``, ``--seed``) and ``--out`` folders.

The trials themselves do not run: the property is about what is accepted and refused before
the first one, so the batch runner is replaced by one that stops the command at that point
(:class:`_Accepted`, counted as exit 0). Every example must end within :data:`LIMIT_S` with
exit 0 or 2, no traceback and an error message under 2 KB.
"""

from __future__ import annotations

import contextlib
import io
import signal
from typing import Any

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from morphomove.cli import main

LIMIT_S = 15
"""Longest run of one example: validating a few hundred cells; more is a hang."""


class _Accepted(BaseException):
    """Raised where the first trial would run: the input was accepted."""


class _Timeout(BaseException):
    """Raised by the alarm."""


def _accept(*args: Any, **kwargs: Any) -> Any:
    raise _Accepted


def _on_alarm(signum: int, frame: Any) -> None:
    raise _Timeout


def _run(argv: list[str]) -> tuple[int, str]:
    """``morphomove ARGV`` in-process, stopped where the trials would start: code, stderr."""
    err = io.StringIO()
    previous = signal.signal(signal.SIGALRM, _on_alarm)
    signal.alarm(LIMIT_S)
    try:
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
            try:
                code = main(argv)
            except SystemExit as exc:
                code = exc.code if isinstance(exc.code, int) else 1
            except _Accepted:
                code = 0
    except _Timeout:
        pytest.fail(f"morphomove {' '.join(a[:40] for a in argv)} took over {LIMIT_S} s")
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    return code, err.getvalue()


def _check(code: int, stderr: str) -> None:
    assert code in (0, 2), stderr[:500]
    assert "Traceback" not in stderr and "internal error" not in stderr, stderr[:500]
    assert len(stderr.encode("utf-8", "backslashreplace")) < 2048, stderr[:300]


@pytest.fixture
def stopped(monkeypatch: pytest.MonkeyPatch) -> None:
    """The batch runners stop the command before the first trial."""
    monkeypatch.setattr("morphomove.batch.sweep.run_sweep", _accept)
    monkeypatch.setattr("morphomove.cli.compare.run_batch", _accept)
    monkeypatch.setattr("morphomove.cli.experiment.run_batch", _accept)


COUNTS = [1, 2, 0, -1, 1_000_001, 10**9, 2**63, 10**400, 1.5, 1e23, "3", None, True, [], {}]
"""Counts: small valid ones, then over their bounds, then of the wrong type."""

KEYS = [
    "controller.r", "controller.horizon", "controller.q_diag", "controller.q_diag.0",
    "simulator.disturbance", "simulator.sensor", "robot.mass_kg", "world.size_m", "start",
    "", "controller", "controller.horizn", "nope.x", "controller.r.x", "\ud800",
]  # fmt: skip
VALUES: list[Any] = [
    0.2, 2.0, 3, 5, -1, 0, 1e308, float("nan"), float("inf"), 10**400, "none", "rough",
    "ideal", "x", "", None, True, [], [1, 2], {"a": 1},
]  # fmt: skip
RAW = [
    "&a [1, 1, 1]",
    "[" * 70 + "]" * 70,
    "{a: 1, a: 2}",
    "[&b0 [1,1,1,1,1,1,1,1,1], &b1 [*b0,*b0,*b0,*b0,*b0,*b0,*b0,*b0,*b0], "
    "&b2 [*b1,*b1,*b1,*b1,*b1,*b1,*b1,*b1,*b1], &b3 [*b2,*b2,*b2,*b2,*b2,*b2,*b2,*b2,*b2]]",
    "!!python/object:os.system ls",
    '"\\ud800"',
]


class Raw(str):
    """YAML text written as it is."""


def _yaml(value: Any) -> str:
    if isinstance(value, Raw):
        return str(value)
    if isinstance(value, bool) or value is None:
        return {True: "true", False: "false", None: "null"}[value]
    if isinstance(value, float):
        return ".nan" if value != value else ".inf" if value == float("inf") else repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return '"' + value.encode("unicode_escape").decode("ascii").replace('"', '\\"') + '"'
    if isinstance(value, list):
        return "[" + ", ".join(_yaml(v) for v in value) + "]"
    return "{" + ", ".join(f"{_yaml(k)}: {_yaml(v)}" for k, v in value.items()) + "}"


_value = st.one_of(st.sampled_from(VALUES), st.sampled_from(RAW).map(Raw))
_count = st.sampled_from(COUNTS)
_distribution = st.one_of(
    st.builds(lambda a, b: {"uniform": [a, b]}, st.sampled_from(VALUES), st.sampled_from(VALUES)),
    st.builds(lambda a, b: {"loguniform": [a, b]}, _count, _count),
    st.builds(lambda a, b: {"integers": [a, b]}, _count, _count),
    st.builds(lambda vs: {"choice": vs}, st.lists(_value, max_size=3)),
    _value,
)
_small = st.sampled_from([1, 2, 3])
_random = st.builds(
    lambda n, params: {"samples": n, "params": params},
    st.one_of(_small, _count),
    st.dictionaries(st.sampled_from(KEYS), _distribution, max_size=2),
)
_grid = st.dictionaries(st.sampled_from(KEYS), st.one_of(st.lists(_value, max_size=4), _value))
FIELDS: dict[str, Any] = {
    "kind": st.sampled_from(["walk", "plan", "flight", "nope", "", 3]),
    "controllers": st.sampled_from([["open-loop"], ["mpc", "open-loop"], [], ["nope"], "mpc"]),
    "seeds": st.one_of(_small, _count),
    "seed": st.sampled_from([0, 7, -1, 2**64, 10**400, "x"]),
    "fixed": st.dictionaries(st.sampled_from(KEYS), _value, max_size=2),
    "grid": _grid,
    "random": _random,
    "extra": _value,
}


@st.composite
def sweep_files(draw: st.DrawFn) -> str:
    """A sweep file's text: a few fields drawn from :data:`FIELDS`, sometimes one twice."""
    names = draw(st.lists(st.sampled_from(sorted(FIELDS)), min_size=1, max_size=4, unique=True))
    lines = [f"{name}: {_yaml(draw(FIELDS[name]))}" for name in names]
    if draw(st.booleans()) and len(lines) > 1:
        lines.append(lines[0])  # a repeated key
    return "\n".join(lines) + "\n"


SETTINGS = settings(
    max_examples=150,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)


@SETTINGS
@given(sweep_files())
def test_no_sweep_file_makes_sweep_crash_or_hang(stopped, tmp_path_factory, text):
    folder = tmp_path_factory.getbasetemp() / "fuzz-sweep"
    folder.mkdir(exist_ok=True)
    spec = folder / "spec.yaml"
    spec.write_text(text, encoding="utf-8", errors="surrogatepass")
    code, stderr = _run(["sweep", str(spec), "--out", str(folder / "out"), "--jobs", "1"])
    event(f"exit {code}")
    _check(code, stderr)


COUNT_TEXT = [
    "1", "2", "0", "-1", "1024", "1025", "10000", "10001", "1000000000", "9" * 30, "9" * 5000,
    "1e3", "1.5", "nan", "", " ", "0x10", "\u0661", "\ud800",
]  # fmt: skip
OUT_TEXT = ["{tmp}/out", "", "{tmp}/missing/out", "{tmp}/spec.yaml", "/dev/null", "\ud800"]


@st.composite
def count_lines(draw: st.DrawFn) -> list[str]:
    """A batch command with fuzzed counts (and, for ``sweep``, a fuzzed ``--out``)."""
    command = draw(st.sampled_from(["sweep", "compare", "paper-table"]))
    options = {"sweep": ["--jobs", "--seed"], "compare": ["--jobs", "--random", "--seed"]}
    argv = (
        ["sweep", "{tmp}/spec.yaml", "--out", draw(st.sampled_from(OUT_TEXT))]
        if command == "sweep"
        else ["experiment", "paper-table", "--sim", "kinematic"]
        if command == "paper-table"
        else ["compare"]
    )
    names = options.get(command, ["--jobs", "--seeds", "--seed"])
    for name in draw(st.lists(st.sampled_from(names), min_size=1, max_size=3, unique=True)):
        argv += [name, draw(st.sampled_from(COUNT_TEXT))]
    return argv


@SETTINGS
@given(count_lines())
def test_no_count_makes_a_batch_command_crash_hang_or_allocate(stopped, tmp_path_factory, argv):
    tmp = tmp_path_factory.getbasetemp() / "fuzz-counts"
    tmp.mkdir(exist_ok=True)
    (tmp / "spec.yaml").write_text("controllers: [open-loop]\nseeds: 2\n")
    code, stderr = _run([a.replace("{tmp}", str(tmp)) for a in argv])
    event(f"{argv[0]} exit {code}")
    _check(code, stderr)
