"""The renderer's prepared triangle tables against the shared coverage rule: the kernel's spans
from prepared edges (slopes divided out once) equal raster.span_at bit for bit, the vertex order
equals raster.sort3_by_y, and the scanline range equals the one computed from the sorted
vertices. Coordinates on a coarse lattice make ties (equal y, equal x, repeated vertices) common."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings, strategies as st

from sortfirst.algorithms.render.kernel import _span
from sortfirst.algorithms.render.prep import prepare, scan_ranges, y_buckets
from sortfirst.algorithms.scene.raster import first_row, last_row, sort3_by_y, span_at

coord = st.one_of(st.integers(0, 6).map(lambda k: k * 0.5),
                  st.floats(0.0, 3.0, allow_nan=False, allow_infinity=False))


def _same(a: float, b: float) -> bool:
    return (a == b and np.signbit(a) == np.signbit(b)) or (a != a and b != b)


@settings(max_examples=300, deadline=None)
@given(st.lists(coord, min_size=6, max_size=6), st.lists(st.floats(-2, 2), min_size=6, max_size=6))
def test_prepared_spans_equal_raster_span_at(xy, zs):
    x = np.array(xy[0::2])
    y = np.array(xy[1::2])
    vz, vs = np.array(zs[:3]), np.array(zs[3:])
    tris = np.array([[0, 1, 2]], dtype=np.int64)
    bboxes = np.array([[0, 0, 7, 7]], dtype=np.int32)
    sub = np.zeros(1, np.int64)
    r0, r1 = scan_ranges(y, tris, bboxes, sub, 0, 7)
    i0, i1, i2 = sort3_by_y(x, y)
    assert r0[0] == max(first_row(y[i0]), 0) and r1[0] == min(last_row(y[i2]), 7)
    order, _, pos = y_buckets(r0, r1, 0, 7)
    ord3, r1p, geo, edges, bx0, bx1, gid, inter = prepare(
        x, y, vz, vs, tris, bboxes, np.ones(1, bool), sub, np.zeros(1, np.int64), np.zeros(1, np.int64), r1)
    assert list(ord3[0]) == [i0, i1, i2]
    for j in range(int(r0[0]), int(r1[0]) + 1):
        yc = j + 0.5
        got = _span(edges, 0, yc)
        want = span_at(x, y, i0, i1, i2, yc)
        assert _same(got[0], want[0]) and _same(got[1], want[1]), (j, got, want)
    assert order.size == (1 if r1[0] >= r0[0] else 0)
