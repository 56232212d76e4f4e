"""Exact box geometry: containment, distance, segment entry."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from morphomove.world.boxes import (
    box_distance_m,
    point_in_box,
    points_in_boxes,
    segment_box_entry,
)

BOX = ((-0.5, -0.3, -0.2), (0.4, 0.6, 0.5))
_coord = st.floats(-2.0, 2.0, allow_nan=False)


def test_point_in_box_includes_the_boundary_and_the_margin() -> None:
    assert point_in_box((0.4, 0.6, 0.5), BOX)
    assert not point_in_box((0.41, 0.0, 0.0), BOX)
    assert point_in_box((0.41, 0.0, 0.0), BOX, margin_m=0.02)


@settings(max_examples=100, deadline=None)
@given(
    st.lists(st.tuples(_coord, _coord, _coord), min_size=0, max_size=8),
    st.floats(0.0, 0.3, allow_nan=False),
)
def test_points_in_boxes_agrees_with_point_in_box(points, margin) -> None:
    boxes = [BOX, ((0.0, 0.0, 0.0), (1.0, 1.0, 1.0))]
    out = points_in_boxes(np.array(points, dtype=float).reshape(-1, 3), boxes, margin)
    assert out.shape == (len(points), 2)
    for n, p in enumerate(points):
        for b, box in enumerate(boxes):
            assert out[n, b] == point_in_box(p, box, margin)
    assert points_in_boxes([(0.0, 0.0, 0.0)], []).shape == (1, 0)


def test_box_distance() -> None:
    assert box_distance_m((0.0, 0.0, 0.0), ((1.0, 0.0, 0.0), (2.0, 1.0, 1.0))) == 1.0
    assert box_distance_m((0.0, 0.0, 0.0), BOX) == 0.0
    assert box_distance_m((3.0, 4.0, 0.0), ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))) == 5.0


@settings(max_examples=150, deadline=None)
@given(st.tuples(_coord, _coord, _coord), st.tuples(_coord, _coord, _coord))
def test_segment_box_entry_agrees_with_dense_sampling(a, b):
    box = BOX
    p, q = np.array(a), np.array(b)
    f = segment_box_entry(p, q, box, tol_m=0.0)
    ts = np.linspace(0.0, 1.0, 4001)
    pts = p + ts[:, None] * (q - p)
    inside = np.all((pts > np.array(box[0]) + 1e-3) & (pts < np.array(box[1]) - 1e-3), axis=1)
    if inside.any():
        assert f is not None and f <= ts[np.argmax(inside)] + 1e-12
    if f is not None:
        e = p + f * (q - p)
        assert np.all(e >= np.array(box[0]) - 1e-9) and np.all(e <= np.array(box[1]) + 1e-9)


@settings(max_examples=300, deadline=None)
@given(
    st.lists(st.tuples(*[st.floats(-2, 2, allow_nan=False)] * 6), min_size=1, max_size=6),
    st.tuples(*[st.floats(-3, 3, allow_nan=False)] * 3),
    st.tuples(*[st.floats(-3, 3, allow_nan=False)] * 3),
    st.booleans(),
)
def test_many_boxes_entry_equals_one_box_at_a_time(raw, p, q, axis_parallel) -> None:
    """The vectorised slab test gives exactly the one-box fractions (inf for no entry)."""
    from morphomove.world.boxes import segment_box_entry, segment_boxes_entry

    boxes = [
        ((min(a, d), min(b, e), min(c, f)), (max(a, d), max(b, e), max(c, f)))
        for a, b, c, d, e, f in raw
    ]
    p_a, q_a = np.array(p), np.array(q)
    if axis_parallel:
        q_a[1:] = p_a[1:]  # a move along x only: the parallel-axis branch
    lo = np.array([b[0] for b in boxes])
    hi = np.array([b[1] for b in boxes])
    many = segment_boxes_entry(p_a, q_a, lo, hi)
    for k, box in enumerate(boxes):
        one = segment_box_entry(p_a, q_a, box)
        assert (one is None and many[k] == np.inf) or one == many[k]
