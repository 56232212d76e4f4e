"""The box index: exact point and segment queries against brute force and the voxel grid."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from morphomove.world.boxes import points_in_boxes, segment_boxes_entry
from morphomove.world.grid import build_grid
from morphomove.world.sites import random_site
from morphomove.world.spatial import BoxIndex, ground_layer

_c = st.floats(0.0, 10.0, allow_nan=False)
_size = st.floats(0.05, 4.0, allow_nan=False)


@st.composite
def _boxes(draw: st.DrawFn) -> list:
    n = draw(st.integers(0, 12))
    out = []
    for _ in range(n):
        lo = (draw(_c), draw(_c), draw(st.floats(0.0, 3.0)))
        d = (draw(_size), draw(_size), draw(_size))
        out.append((lo, tuple(a + b for a, b in zip(lo, d, strict=True))))
    return out


_point = st.tuples(_c, _c, st.floats(0.0, 5.0))


@settings(max_examples=150, deadline=None)
@given(
    _boxes(),
    st.floats(0.0, 0.5),
    st.floats(0.3, 5.0),
    st.lists(_point, max_size=20),
)
def test_points_blocked_is_brute_force(boxes, inflation, bucket, points) -> None:
    index = BoxIndex.build(boxes, inflation, bucket)
    pts = np.array(points, dtype=float).reshape(-1, 3)
    want = points_in_boxes(pts, boxes, inflation).any(axis=1) if boxes else np.zeros(len(pts))
    assert np.array_equal(index.points_blocked(pts), want.astype(bool))


@settings(max_examples=150, deadline=None)
@given(_boxes(), st.floats(0.0, 0.5), st.floats(0.3, 5.0), _point, _point)
def test_segment_entry_is_brute_force(boxes, inflation, bucket, p, q) -> None:
    index = BoxIndex.build(boxes, inflation, bucket)
    p, q = np.array(p, dtype=float), np.array(q, dtype=float)
    if boxes:
        lo = np.array([b[0] for b in boxes], dtype=float) - inflation
        hi = np.array([b[1] for b in boxes], dtype=float) + inflation
        want = float(segment_boxes_entry(p, q, lo, hi).min())
    else:
        want = float("inf")
    assert index.segment_entry(p, q) == want
    assert index.segment_free(p, q) == (want == float("inf"))


@settings(max_examples=30, deadline=None)
@given(_boxes(), st.sampled_from([0.1, 0.25, 0.5]), st.floats(0.0, 0.3))
def test_cell_centres_agree_with_the_voxel_grid(boxes, res, inflation) -> None:
    """Occupied cells are those whose centre lies in a grown box: the index says the same.

    A centre within 1e-9 m of a grown box's face is left out of the comparison: the grid's
    cell-range arithmetic and the index's comparison may round a centre lying exactly on a face
    (e.g. a face at z = 1.05 at 0.1 m cells) to opposite sides, and both are right there."""
    size = (12.0, 12.0, 6.0)
    grid = build_grid(size, res, boxes, inflation)
    index = BoxIndex.build(boxes, inflation)
    ii, jj, kk = np.meshgrid(*(np.arange(n) for n in grid.shape), indexing="ij")
    cells = np.stack([ii.ravel(), jj.ravel(), kk.ravel()], axis=1)
    centres = grid.cell_to_world(cells)
    on_face = np.zeros(len(centres), dtype=bool)
    for lo, hi in boxes:
        for face in (
            np.asarray(lo, dtype=float) - inflation,
            np.asarray(hi, dtype=float) + inflation,
        ):
            on_face |= (np.abs(centres - face) < 1e-9).any(axis=1)
    got, want = index.points_blocked(centres), grid.occupied.ravel()
    assert np.array_equal(got[~on_face], want[~on_face])
    ground = ground_layer(size, res, index)
    assert ground.shape == (*grid.shape[:2], 1)
    assert np.array_equal(ground.ground_free, grid.ground_free)


def test_a_segment_grazing_a_face_is_free_and_one_through_a_box_is_not() -> None:
    index = BoxIndex.build([((1.0, 1.0, 0.0), (2.0, 2.0, 1.0))])
    assert index.segment_free((0.0, 1.0, 0.5), (3.0, 1.0, 0.5))  # along the face y = 1
    assert not index.segment_free((0.0, 1.5, 0.5), (3.0, 1.5, 0.5))
    assert index.segment_entry((0.0, 1.5, 0.5), (3.0, 1.5, 0.5)) == 1.0 / 3.0 + 1e-6 / 3.0
    assert not index.point_free((1.0, 1.5, 0.5))  # the face counts as inside
    assert index.point_free((0.99, 1.5, 0.5))
    assert index.polyline_free([(0.0, 0.0, 0.5), (0.5, 0.5, 0.5), (0.5, 3.0, 0.5)])
    assert not index.polyline_free([(0.0, 0.0, 0.5), (3.0, 3.0, 0.5)])


def test_an_empty_index_blocks_nothing() -> None:
    index = BoxIndex.build([])
    assert index.n_boxes == 0
    assert index.point_free((1.0, 2.0, 3.0))
    assert index.segment_free((0.0, 0.0, 0.0), (5.0, 5.0, 5.0))


def test_random_site_is_seeded_and_keeps_start_and_goal_clear() -> None:
    a = random_site(np.random.default_rng(4))
    b = random_site(np.random.default_rng(4))
    assert a == b
    assert a != random_site(np.random.default_rng(5))
    assert len(a.boxes) == 240
    index = BoxIndex.build(a.boxes)
    assert index.point_free(a.start_m) and index.point_free(a.goal_m)
    # the barrier wall spans the whole site, so walking alone cannot reach the goal
    lo, hi = a.boxes[0]
    assert lo[1] == 0.0 and hi[1] == a.size_m[1] and lo[0] > a.start_m[0]
    scenario = a.to_scenario(0.5)
    assert scenario["world"]["max_cells"] == 200 * 200 * 40
    assert len(scenario["world"]["obstacles"]) == 240
