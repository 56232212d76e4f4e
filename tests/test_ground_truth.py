"""No ground truth in any decision: during a full mission on the twin (the default mission:
walk, fly, land, walk; with motion capture and with onboard sensing) the simulator's true state
is read only by the simulator itself, the recorders and the metrics.

The twin's truth is reachable through its accessors (:meth:`TwinPlant.truth`, ``data``,
``history``, ``feet_in_contact``, ``tilt_rad``); each is wrapped to note the module of every
caller. Mission code reaches the truth only through
:func:`morphomove.sim.truth.recorded_pose`, for its records; its callers are checked against
the record sites by name, so a new read of the truth in mission code (a decision) fails.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator
from typing import Any

import pytest

from morphomove.mission.options import MissionOptions
from morphomove.mission.runner import run_mission
from morphomove.status import ExitStatus
from morphomove.world.scenario import load_scenario

ALLOWED_PREFIXES = ("morphomove.sim.", "morphomove.record.")
"""Modules that may read the simulator's truth: the simulator (the sensors read it there) and
the recorders."""

METRICS_MODULES = frozenset(
    {
        "morphomove.mission.metrics",
        "morphomove.mission.experiments",
        "morphomove.mission.ablation",
        "morphomove.mission.flight_experiments",
        "morphomove.mission.flight_results",
    }
)
"""The metrics modules: they score the truth."""

RECORD_SITES = frozenset(
    {
        "MissionLoop.event",  # an event's true position in the mission log
        "MissionLoop.stand_at_start",  # the pose where a failed reset left the robot
        "follow_path",  # a walk log's first pose
        "_cycles",  # where a failed walk left the robot, the log's last pose
        "_stand_and_judge",  # the true distance to the path's end, a metric of the log
    }
)
"""The functions of the mission layer that record the truth through ``recorded_pose``."""

ACCESSORS = ("truth", "feet_in_contact", "tilt_rad")
PROPERTIES = ("data", "history")


def allowed(module: str) -> bool:
    """Whether ``module`` may read the truth."""
    return module.startswith(ALLOWED_PREFIXES) or module in METRICS_MODULES


def _caller(depth: int = 2) -> tuple[str, str]:
    frame = sys._getframe(depth)
    return str(frame.f_globals.get("__name__", "?")), frame.f_code.co_qualname


def _noting(fn: Callable[..., Any], name: str, log: list[tuple[str, str, str]]) -> Any:
    def wrapped(*args: Any, **kwargs: Any) -> Any:
        log.append((name, *_caller()))
        return fn(*args, **kwargs)

    return wrapped


@pytest.fixture
def reads(monkeypatch: pytest.MonkeyPatch) -> Iterator[list[tuple[str, str, str]]]:
    """Every read of the twin's truth during the test: (accessor, caller module, function)."""
    import morphomove.mission.follower as follower
    import morphomove.mission.loop as loop
    import morphomove.sim.truth as truth
    from morphomove.sim.twin.plant import TwinPlant

    log: list[tuple[str, str, str]] = []
    for name in ACCESSORS:
        monkeypatch.setattr(TwinPlant, name, _noting(getattr(TwinPlant, name), name, log))
    for name in PROPERTIES:
        getter = getattr(TwinPlant, name).fget
        monkeypatch.setattr(TwinPlant, name, property(_noting(getter, name, log)))
    recorded = _noting(truth.recorded_pose, "recorded_pose", log)
    for module in (truth, loop, follower):
        monkeypatch.setattr(module, "recorded_pose", recorded)
    yield log


def leaks(log: list[tuple[str, str, str]]) -> list[tuple[str, str, str]]:
    """The reads of the truth no decision-free caller made."""
    out = []
    for accessor, module, function in log:
        if module.startswith("tests.") or module.startswith("test_"):
            continue  # this test's own look at the result
        if accessor == "recorded_pose":
            if module.startswith("morphomove.mission.") and function not in RECORD_SITES:
                out.append((accessor, module, function))
        elif not allowed(module):
            out.append((accessor, module, function))
    return out


@pytest.mark.slow
@pytest.mark.parametrize("sensor", ["mocap", "onboard"])
def test_a_full_mission_decides_without_the_truth(reads, sensor):
    sc = load_scenario("paper-barrier")
    result = run_mission(sc, MissionOptions(plant="twin", seed=0, sensor=sensor))
    assert result.modes_executed == ["walk", "fly", "walk"], result.message
    assert result.status is ExitStatus.REACHED, result.message
    assert reads, "the instrumentation saw no read of the truth at all"
    assert any(a == "recorded_pose" for a, _, _ in reads)  # the records were kept
    assert leaks(reads) == []


def test_the_check_sees_a_leak():
    """A read from a decision module is a leak; the simulator's own reads and the record sites
    are not."""
    log = [
        ("truth", "morphomove.sim.twin.sensing", "TwinSensing.true_state"),
        ("recorded_pose", "morphomove.mission.loop", "MissionLoop.event"),
        ("data", "morphomove.record.sampler", "JointSampler.sample"),
        ("truth", "morphomove.mission.flight", "touchdown"),
        ("recorded_pose", "morphomove.mission.loop", "MissionLoop.finish"),
    ]
    assert leaks(log) == [log[3], log[4]]
