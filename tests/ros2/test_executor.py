"""The gait executor's state machine (pure): timing of samples, publishes and the request,
clamps, the yaw reset, unasked and overlapping cycles, ``initial``."""

from __future__ import annotations

import numpy as np
import pytest

from morphomove.ros2.executor import INITIAL_ORDER, ExecutorConfig, GaitExecutor
from morphomove.ros2.joints import angles12_from_limbs, limbs_from_angles12, pack_theta

DT = 0.01
STAND = (0, -25, -65)


def cycle(n: int, femur: int = -30, tibia: int = -60) -> np.ndarray:
    """(8 n,) one cycle: femur ramps from ``femur`` by one degree a sample."""
    s = np.zeros((n, 4, 3), dtype=np.int64)
    s[:, :, 1] = femur + np.arange(n)[:, None]
    s[:, :, 2] = tibia
    return pack_theta(s)


def run(
    ex: GaitExecutor, t0: float, t1: float
) -> tuple[list[float], list[tuple[float, np.ndarray]]]:
    """Step ``ex`` every 10 ms from ``t0`` to ``t1``: request times and published arrays."""
    requests, published = [], []
    for k in range(round((t1 - t0) / DT) + 1):
        t = t0 + k * DT
        requests += [t] * ex.step(t)
        arr = ex.publish_due(t)
        if arr is not None:
            published.append((t, arr.copy()))
    return requests, published


def test_twelve_order_round_trips_in_the_executors_leg_order() -> None:
    q = np.arange(12).reshape(4, 3)  # package order FL, RL, RR, FR
    a = angles12_from_limbs(q)
    # index 0 is the front-right hip yaw (package limb 3), 4 its femur, 11 the front-left tibia
    assert a[0] == q[3, 0] and a[4] == q[3, 1] and a[11] == q[0, 2]
    assert np.array_equal(limbs_from_angles12(a), q)
    with pytest.raises(ValueError, match="12 values"):
        limbs_from_angles12([1, 2, 3])


def test_samples_every_10_ms_after_100_ms_and_request_10_ms_after_the_last() -> None:
    ex = GaitExecutor(ExecutorConfig(stand_deg=STAND))
    ex.receive_cycle(cycle(20), 1.0)
    assert ex.busy
    seen: list[tuple[float, int]] = []
    requests: list[float] = []
    for k in range(60):
        t = 1.0 + k * DT
        requests += [t] * ex.step(t)
        seen.append((t, int(ex.command_deg[4])))
    first = next(t for t, v in seen if v == -30)
    assert first == pytest.approx(1.1)
    last = next(t for t, v in seen if v == -30 + 19)
    assert last == pytest.approx(1.1 + 19 * DT)
    assert requests == [pytest.approx(last + 0.01)]
    assert not ex.busy and ex.idle
    assert ex.last_request_s == pytest.approx(last + 0.01)


def test_the_20_hz_publisher_sends_every_fifth_sample_in_step_with_the_cycle() -> None:
    ex = GaitExecutor(ExecutorConfig(stand_deg=STAND))
    ex.step(0.0)
    ex.publish_due(0.0)
    ex.receive_cycle(cycle(21), 0.03)  # first sample at 0.13, off the free-running grid
    _, published = run(ex, 0.04, 0.5)
    times = np.array([t for t, _ in published])
    assert np.allclose(times[:2], [0.05, 0.1])  # before the cycle: free-running
    during = [(t, a) for t, a in published if t >= 0.13 - 1e-9]
    assert during[0][0] == pytest.approx(0.13)  # restarted at the first sample
    assert np.allclose(np.diff([t for t, _ in during]), 0.05)
    femurs = [int(a[4]) for _, a in during[:5]]
    assert femurs == [-30, -25, -20, -15, -10]  # samples 0, 5, 10, 15, 20


def test_every_joint_is_clamped_and_the_hip_yaw_held_at_zero() -> None:
    ex = GaitExecutor(ExecutorConfig(stand_deg=STAND))
    s = np.zeros((3, 4, 3), dtype=np.int64)
    s[:, :, 1] = 60  # femur limit 30
    s[:, :, 2] = -120  # tibia limit -90
    ex.receive_cycle(pack_theta(s.clip(-128, 127)), 0.0)
    run(ex, 0.0, 0.12)
    cmd = ex.command_deg
    assert np.all(cmd[0:4] == 0)
    assert np.all(cmd[4:8] == 30) and np.all(cmd[8:12] == -90)


def test_a_yawed_command_is_reset_leg_by_leg_before_the_cycle() -> None:
    ex = GaitExecutor(ExecutorConfig(stand_deg=STAND))
    ex._cmd[0:4] = 20  # the hips yawed (as a turn through /angles_control would leave them)
    ex.receive_cycle(cycle(5), 0.0)
    order: list[int] = []
    t = 0.0
    while ex.command_deg[4] != -30 and t < 10:
        ex.step(t)
        for leg in range(4):
            if ex.command_deg[leg] == 0 and leg not in order:
                order.append(leg)
        t += DT
    assert tuple(order) == INITIAL_ORDER
    # each leg: lift (20 deg of yaw at 1.5 deg a tick is 14 ticks), turn, set down, in turn
    assert t > 0.1 + 4 * 3 * 0.2


def test_a_cycle_without_a_request_plays_too() -> None:
    ex = GaitExecutor(ExecutorConfig(stand_deg=STAND))
    assert ex.last_request_s is None
    ex.receive_cycle(cycle(10), 5.0)
    requests, _ = run(ex, 5.0, 5.5)
    assert len(requests) == 1 and ex.cycles_received == 1


def test_a_cycle_while_one_plays_overlaps_as_the_current_source_does() -> None:
    ex = GaitExecutor(ExecutorConfig(stand_deg=STAND))
    ex.receive_cycle(cycle(30, femur=-40), 0.0)
    ex.receive_cycle(cycle(30, femur=-80), 0.05)
    requests, _ = run(ex, 0.0, 1.0)
    assert len(requests) == 2  # each playback asks for its own next cycle
    assert requests[1] - requests[0] == pytest.approx(0.05)


def test_the_earlier_executor_waits_for_the_rights_first() -> None:
    ex = GaitExecutor(ExecutorConfig(stand_deg=STAND, rights_wait_s=1.0))
    ex.receive_cycle(cycle(30), 0.0)
    ex.receive_cycle(cycle(30), 0.05)
    requests, _ = run(ex, 0.0, 2.0)
    assert len(requests) == 2
    # the second starts once the first ended (its poll), then waits 100 ms and plays 30
    assert requests[1] - requests[0] >= 0.1 + 29 * DT + 0.01 - 1e-9


def test_initial_returns_to_standing_and_is_dropped_while_busy() -> None:
    lines: list[str] = []
    ex = GaitExecutor(ExecutorConfig(stand_deg=STAND), log=lines.append)
    ex.receive_cycle(cycle(10, femur=-60, tibia=-30), 0.0)
    run(ex, 0.0, 0.3)
    assert ex.command_deg[4] == -51
    assert ex.receive_command("initial", 0.31)
    assert not ex.receive_command("initial", 0.32)
    assert "dropped" in lines[-1]
    assert not ex.receive_command("forwardKMPC_30", 0.33)
    run(ex, 0.31, 5.0)
    assert np.array_equal(ex.command_deg, np.repeat(STAND, 4))
    assert not ex.busy


def test_initial_moves_at_75_deg_per_second() -> None:
    ex = GaitExecutor(ExecutorConfig(stand_deg=STAND))
    ex._cmd[4:8] = -25 + 30  # femurs 30 deg off: each leg lifts (femur 0) then sets down
    ex._cmd[8:12] = -65
    ex.receive_command("initial", 0.0)
    t, done = 0.0, None
    while t < 10:
        ex.step(t)
        if not ex.busy:
            done = t
            break
        t += DT
    assert done is not None
    # per leg: tibia -65 -> -90 with femur 5 -> 0 (25 deg at 1.5 deg a 20 ms tick: 16 ticks,
    # the last step written without a wait), then back: 4 legs x 2 moves x 16 ticks
    assert done == pytest.approx(4 * 2 * 16 * 0.02, abs=0.011)


def test_a_malformed_cycle_is_refused_and_nothing_plays() -> None:
    ex = GaitExecutor(ExecutorConfig(stand_deg=STAND))
    with pytest.raises(ValueError, match="8 x N"):
        ex.receive_cycle(list(range(7)), 0.0)
    assert ex.idle and not ex.busy and ex.cycles_received == 0


def test_the_config_refuses_a_bad_wait() -> None:
    with pytest.raises(ValueError, match="rights_wait_s"):
        ExecutorConfig(rights_wait_s=-1.0)
