"""The pose watchdog's staleness logic: fresh, hold after 0.5 s, lost after the grace time."""

from __future__ import annotations

import pytest

from morphomove.ros2.watchdog import (
    DEFAULT_WATCHDOG,
    PoseWatchdog,
    Staleness,
    WatchdogParams,
)

TOPIC = "/vicon/morphogear"


def test_a_pose_within_half_a_second_is_fresh() -> None:
    dog = PoseWatchdog(TOPIC, 0.0)
    dog.feed(10.0)
    report = dog.check(10.4)
    assert report.state is Staleness.FRESH
    assert not report.changed and report.line == ""


def test_no_pose_for_more_than_the_stale_bound_holds_and_says_so_once() -> None:
    dog = PoseWatchdog(TOPIC, 0.0)
    dog.feed(1.0)
    first = dog.check(1.0 + DEFAULT_WATCHDOG.stale_s + 0.01, "walking")
    assert first.state is Staleness.HOLD and first.changed
    assert TOPIC in first.line and "no new gait cycle" in first.line
    again = dog.check(1.8, "walking")
    assert again.state is Staleness.HOLD and not again.changed and again.line == ""


def test_flying_holds_position() -> None:
    dog = PoseWatchdog(TOPIC, 0.0)
    report = dog.check(0.7, "flying")
    assert report.state is Staleness.HOLD
    assert "position hold" in report.line


def test_a_pose_back_resumes_with_a_line() -> None:
    dog = PoseWatchdog(TOPIC, 0.0)
    dog.check(1.0)
    dog.feed(1.5)
    report = dog.check(1.6)
    assert report.state is Staleness.FRESH and report.changed
    assert "back" in report.line


def test_still_absent_after_the_grace_time_is_lost_and_named() -> None:
    dog = PoseWatchdog(TOPIC, 0.0)
    dog.feed(2.0)
    assert dog.classify(2.0 + DEFAULT_WATCHDOG.grace_s - 0.01) is Staleness.HOLD
    report = dog.check(2.0 + DEFAULT_WATCHDOG.grace_s + 0.01)
    assert report.state is Staleness.LOST
    message = dog.lost_message(2.0 + DEFAULT_WATCHDOG.grace_s + 0.01)
    assert TOPIC in message and "did not answer" in message


def test_age_counts_from_the_start_before_any_pose_and_restart_resets_it() -> None:
    dog = PoseWatchdog(TOPIC, 5.0)
    assert dog.age_s(4.0) == 0.0
    assert dog.classify(5.0 + DEFAULT_WATCHDOG.grace_s + 0.1) is Staleness.LOST
    dog.restart(20.0)
    assert dog.state is Staleness.FRESH and dog.classify(20.3) is Staleness.FRESH


def test_an_older_pose_does_not_rejuvenate() -> None:
    dog = PoseWatchdog(TOPIC, 0.0)
    dog.feed(3.0)
    dog.feed(1.0)
    assert dog.age_s(3.2) == pytest.approx(0.2)


@pytest.mark.parametrize(("stale", "grace"), [(0.0, 1.0), (1.0, 1.0), (2.0, 1.0)])
def test_bounds_must_be_ordered(stale: float, grace: float) -> None:
    with pytest.raises(ValueError, match="stale_s"):
        WatchdogParams(stale_s=stale, grace_s=grace)
