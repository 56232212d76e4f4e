"""validate_plan: each rule rejects the plan that breaks it, and accepts good plans."""

from __future__ import annotations

import numpy as np
import pytest

from morphomove.errors import InvalidPlanError
from morphomove.planning.plan import Mode, Plan, Segment
from morphomove.planning.validate import PlanReport, expected_point, validate_plan
from morphomove.world.grid import build_grid

# 1 m cells: a 6 x 3 x 3 world with a wall at x = 2 (cells i = 2), 1 cell high
GRID = build_grid((6.0, 3.0, 3.0), 1.0, [((2.0, 0.0, 0.0), (2.9, 3.0, 0.9))])
START, GOAL = (0.5, 1.5, 0.0), (5.5, 1.5, 0.0)


def _seg(mode: str, pts) -> Segment:
    return Segment(Mode(mode), np.asarray(pts, dtype=float))


def _plan(*segs: Segment) -> Plan:
    return Plan(segments=segs, expanded_nodes=1, planning_time_s=0.0)


def _good() -> Plan:
    return _plan(
        _seg("walk", [[0.5, 1.5, 0], [1.5, 1.5, 0]]),
        _seg(
            "fly", [[1.5, 1.5, 0], [1.5, 1.5, 1.5], [2.5, 1.5, 1.5], [3.5, 1.5, 1.5], [3.5, 1.5, 0]]
        ),
        _seg("walk", [[3.5, 1.5, 0], [4.5, 1.5, 0], [5.5, 1.5, 0]]),
    )


def test_good_plan_passes_with_a_report():
    rep = validate_plan(_good(), GRID, START, GOAL)
    assert isinstance(rep, PlanReport)
    assert rep.modes == ("walk", "fly", "walk") and rep.n_segments == 3 and rep.n_points == 8
    assert rep.length_m == pytest.approx(1 + 1.5 + 2 + 1.5 + 2)
    assert rep.n_samples > rep.n_points  # the lines were sampled


def test_expected_point_projects_ground_cells():
    np.testing.assert_allclose(expected_point(GRID, (0.2, 1.9, 0.0)), [0.5, 1.5, 0.0])
    np.testing.assert_allclose(expected_point(GRID, (0.2, 1.9, 1.2)), [0.5, 1.5, 1.5])


BAD = {
    "no-segments": (_plan(), "no segments"),
    "walk-through-wall": (
        _plan(_seg("walk", [[0.5, 1.5, 0], [1.5, 1.5, 0], [3.5, 1.5, 0], [5.5, 1.5, 0]])),
        "crosses or touches occupied cell (2, 1, 0)",
    ),
    "walk-point-in-wall": (
        _plan(_seg("walk", [[0.5, 1.5, 0], [1.5, 1.5, 0], [2.5, 1.5, 0], [5.5, 1.5, 0]])),
        "point 2 [2.5, 1.5, 0.0] is in occupied cell",
    ),
    "fly-through-wall": (
        _plan(
            _seg("walk", [[0.5, 1.5, 0], [1.5, 1.5, 0]]),
            _seg("fly", [[1.5, 1.5, 0], [1.5, 1.5, 1.5], [3.5, 1.5, 0]]),
            _seg("walk", [[3.5, 1.5, 0], [5.5, 1.5, 0]]),
        ),
        "fly segment 1 crosses or touches occupied cell (2, 1, 0)",
    ),
    "wrong-start": (
        _plan(_seg("walk", [[0.5, 0.5, 0], [1.5, 1.5, 0]]), *_good().segments[1:]),
        "not at the start cell centre",
    ),
    "wrong-goal": (
        _plan(*_good().segments[:2], _seg("walk", [[3.5, 1.5, 0], [4.5, 1.5, 0]])),
        "not at the goal cell centre",
    ),
    "start-not-projected": (
        _plan(_seg("walk", [[0.5, 1.5, 0.5], [1.5, 1.5, 0]]), *_good().segments[1:]),
        "starts at [0.5, 1.5, 0.5], not at the start cell centre [0.5, 1.5, 0.0]",
    ),
    "broken-junction": (
        _plan(
            _seg("walk", [[0.5, 1.5, 0], [1.5, 1.5, 0]]),
            _seg("fly", [[1.5, 0.5, 0], [1.5, 1.5, 1.5], [3.5, 1.5, 1.5], [3.5, 1.5, 0]]),
            _seg("walk", [[3.5, 1.5, 0], [5.5, 1.5, 0]]),
        ),
        "do not share their junction",
    ),
    "not-merged": (
        _plan(
            _seg("walk", [[0.5, 1.5, 0], [0.5, 2.5, 0]]),
            _seg("walk", [[0.5, 2.5, 0], [1.5, 1.5, 0]]),
            *_good().segments[1:],
        ),
        "both walk; merge them",
    ),
    "walk-in-the-air": (
        _plan(
            _seg("walk", [[0.5, 1.5, 0], [1.5, 1.5, 1.5]]),
            _seg("fly", [[1.5, 1.5, 1.5], [3.5, 1.5, 1.5], [3.5, 1.5, 0]]),
            _seg("walk", [[3.5, 1.5, 0], [5.5, 1.5, 0]]),
        ),
        "walk segment 0 point 1 is at z = 1.5",
    ),
    "fly-on-the-ground": (
        _plan(
            _seg("walk", [[0.5, 1.5, 0], [0.5, 0.5, 0]]),
            _seg(
                "fly",
                [[0.5, 0.5, 0], [1.5, 1.5, 0], [1.5, 1.5, 1.5], [3.5, 1.5, 1.5], [3.5, 1.5, 0]],
            ),
            _seg("walk", [[3.5, 1.5, 0], [5.5, 1.5, 0]]),
        ),
        "fly segment 1 point 1 [1.5, 1.5, 0.0] is in the ground layer",
    ),
    "fly-end-hovering-low": (
        _plan(
            _seg("walk", [[0.5, 1.5, 0], [1.5, 1.5, 0]]),
            _seg("fly", [[1.5, 1.5, 0], [1.5, 1.5, 1.5], [3.5, 1.5, 1.5], [3.5, 1.5, 0.4]]),
            _seg("walk", [[3.5, 1.5, 0.4], [5.5, 1.5, 0]]),
        ),
        "neither on the ground (z = 0) nor in a flight cell",
    ),
    "outside-the-world": (
        _plan(
            _seg("walk", [[0.5, 1.5, 0], [1.5, 1.5, 0]]),
            _seg("fly", [[1.5, 1.5, 0], [1.5, 1.5, 3.5], [3.5, 1.5, 3.5], [3.5, 1.5, 0]]),
            _seg("walk", [[3.5, 1.5, 0], [5.5, 1.5, 0]]),
        ),
        "outside the world",
    ),
    "one-point-segment": (
        _plan(_seg("walk", [[0.5, 1.5, 0]]), *_good().segments[1:]),
        "needs at least 2",
    ),
    "nan-point": (
        _plan(_seg("walk", [[0.5, 1.5, 0], [np.nan, 1.5, 0]]), *_good().segments[1:]),
        "non-finite",
    ),
    "wrong-shape": (
        _plan(Segment(Mode.WALK, np.zeros((2, 2)))),
        "shape (2, 2)",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_each_rule_rejects_its_violation(case):
    plan, words = BAD[case]
    with pytest.raises(InvalidPlanError) as info:
        validate_plan(plan, GRID, START, GOAL)
    assert words in str(info.value)


def test_sub_cell_sampling_catches_a_thin_corner():
    # diagonal walk between two free cells past an occupied corner cell: only the samples see it
    grid = build_grid((3.0, 3.0, 2.0), 1.0, [((1.0, 0.0, 0.0), (1.9, 0.9, 0.9))])
    plan = _plan(_seg("walk", [[0.5, 0.5, 0], [1.5, 1.5, 0]]))
    with pytest.raises(InvalidPlanError, match="crosses or touches occupied cell"):
        validate_plan(plan, grid, (0.5, 0.5, 0), (1.5, 1.5, 0))
    # the same move with the corner free passes
    free = build_grid((3.0, 3.0, 2.0), 1.0, [])
    validate_plan(plan, free, (0.5, 0.5, 0), (1.5, 1.5, 0))


def test_merge_rule_can_be_relaxed_and_one_point_plans_pass():
    two_walks = _plan(
        _seg("walk", [[0.5, 1.5, 0], [0.5, 2.5, 0]]), _seg("walk", [[0.5, 2.5, 0], [1.5, 1.5, 0]])
    )
    validate_plan(two_walks, GRID, START, (1.5, 1.5, 0), require_merged=False)
    one = _plan(_seg("walk", [[0.5, 1.5, 0]]))
    assert validate_plan(one, GRID, START, START).length_m == 0.0


def test_touch_and_go_zero_length_walk_is_valid():
    plan = _plan(
        _seg("walk", [[0.5, 1.5, 0], [1.5, 1.5, 0]]),
        _seg("fly", [[1.5, 1.5, 0], [1.5, 1.5, 1.5], [3.5, 1.5, 1.5], [3.5, 1.5, 0]]),
        _seg("walk", [[3.5, 1.5, 0], [3.5, 1.5, 0]]),
        _seg("fly", [[3.5, 1.5, 0], [4.5, 1.5, 1.5], [5.5, 1.5, 0]]),
    )
    rep = validate_plan(plan, GRID, START, GOAL)  # raises InvalidPlanError if rejected
    assert rep.modes == ("walk", "fly", "walk", "fly") and rep.n_segments == 4
    assert rep.length_m == pytest.approx(1.0 + 5.0 + 0.0 + 2 * np.hypot(1.0, 1.5))
