"""Screen space: bounding boxes are conservative, culling is counted, scenes are deterministic."""
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import assume, given, settings, strategies as st

from sortfirst.algorithms.scene import datasets
from sortfirst.algorithms.scene import raster
from sortfirst.core.errors import InputError
from sortfirst.algorithms.scene.build import build_scene, scene_from_arrays
from helpers.data import requires_bluntfin


def covered_exact(tri, W, H):
    """Pixel centers covered under the top-left rule, by exact rational arithmetic (independent of
    the float raster code): a center c is covered iff c + (e, e^2) is strictly inside for tiny e > 0.
    e = 1e-60 is below every feature of float inputs (float64 resolves ~1e-16 near these values)."""
    e = Fraction(1, 10**60)
    P = [(Fraction(x), Fraction(y)) for x, y in tri]
    area = (P[1][0] - P[0][0]) * (P[2][1] - P[0][1]) - (P[1][1] - P[0][1]) * (P[2][0] - P[0][0])
    if area == 0:
        return set()
    out = set()
    xs = [p[0] for p in P]
    ys = [p[1] for p in P]
    for j in range(max(0, int(min(ys)) - 1), min(H, int(max(ys)) + 2)):
        for i in range(max(0, int(min(xs)) - 1), min(W, int(max(xs)) + 2)):
            cx, cy = Fraction(2 * i + 1, 2) + e, Fraction(2 * j + 1, 2) + e * e
            s = []
            for a in range(3):
                (ax, ay), (bx, by) = P[a], P[(a + 1) % 3]
                s.append((bx - ax) * (cy - ay) - (by - ay) * (cx - ax))
            if all(v > 0 for v in s) or all(v < 0 for v in s):
                out.add((i, j))
    return out


eighths = st.integers(-16, 8 * 14).map(lambda v: v / 8)  # includes centers (k + 0.5) and edges (k)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(eighths, eighths), min_size=3, max_size=3))
def test_boxes_are_conservative(tri):
    W = H = 12
    v = np.array([[x, y, 0.0] for x, y in tri])
    scene = scene_from_arrays("t", "0", v, np.zeros(3), np.array([[0, 1, 2]]), np.array([True]), W, H)
    cover = covered_exact(tri, W, H)
    if scene.B == 0:
        assert not cover  # culled only if it covers no pixel center
        return
    x0, y0, x1, y1 = scene.bboxes[0]
    assert all(x0 <= i <= x1 and y0 <= j <= y1 for i, j in cover)
    assert 0 <= x0 <= x1 < W and 0 <= y0 <= y1 < H


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.floats(-3, 15), st.floats(-3, 15)), min_size=3, max_size=3))
def test_raster_count_matches_exact_in_general_position(tri):
    """Away from exact ties (random floats), the float raster counts equal the exact predicate."""
    W = H = 12
    tri = [(Fraction(x), Fraction(y)) for x, y in tri]
    # general position: no pixel center within 1e-9 px of an edge line (floats round near ties)
    xs, ys = [p[0] for p in tri], [p[1] for p in tri]
    for j in range(max(-1, int(min(ys)) - 1), min(13, int(max(ys)) + 2)):
        for i in range(max(-1, int(min(xs)) - 1), min(13, int(max(xs)) + 2)):
            c = (Fraction(2 * i + 1, 2), Fraction(2 * j + 1, 2))
            for a in range(3):
                (ax, ay), (bx, by) = tri[a], tri[(a + 1) % 3]
                cr = (bx - ax) * (c[1] - ay) - (by - ay) * (c[0] - ax)
                L2 = (bx - ax) ** 2 + (by - ay) ** 2
                assume(L2 == 0 or cr * cr > Fraction(1, 10**18) * L2)
    v = np.array([[float(x), float(y), 0.0] for x, y in tri])
    scene = scene_from_arrays("t", "0", v, np.zeros(3), np.array([[0, 1, 2]]), np.array([True]), W, H)
    exact = covered_exact(tri, W, H)
    got = raster.covered_pixel_counts(v, scene.triangles, scene.bboxes).sum() if scene.B else 0
    assert got == len(exact)


def test_culling_counts_offscreen_and_nopixel():
    v = np.array([[-10, -10, 0], [-5, -10, 0], [-5, -5, 0],        # wholly off screen
                  [2.1, 2.1, 0], [2.4, 2.1, 0], [2.1, 2.4, 0],     # tiny: covers no center
                  [0, 0, 0], [8, 0, 0], [0, 8, 0]], dtype=float)   # covers centers
    tris = np.arange(9).reshape(3, 3)
    s = scene_from_arrays("t", "0", v, np.zeros(9), tris, np.ones(3, bool), 8, 8)
    assert (s.culled_offscreen, s.culled_nopixel, s.B) == (1, 1, 1)
    assert s.source.tolist() == [2]
    np.testing.assert_array_equal(s.bboxes[0], [0, 0, 7, 7])


def test_synthetic_is_deterministic():
    a = build_scene("synthetic:dims=8x7x6,seed=3", "3", 64, 48)
    b = build_scene("synthetic:dims=8x7x6,seed=3", "3", 64, 48)
    c = build_scene("synthetic:dims=8x7x6,seed=4", "3", 64, 48)
    np.testing.assert_array_equal(a.vertices, b.vertices)
    np.testing.assert_array_equal(a.bboxes, b.bboxes)
    assert not np.array_equal(a.vertices, c.vertices)


def test_every_view_shows_the_whole_volume():
    for v in range(6):
        s = build_scene("synthetic:dims=6x6x6,seed=1", v, 100, 80)
        assert s.culled_offscreen == 0
        assert (s.vertices[:, 0] > 0).all() and (s.vertices[:, 0] < 100).all()
        assert (s.vertices[:, 1] > 0).all() and (s.vertices[:, 1] < 80).all()


def test_triangle_cache_is_reused(monkeypatch):
    from sortfirst.algorithms.scene import tetrahedra
    build_scene("synthetic:dims=5x5x5,seed=9", "0", 32, 32)

    def boom(dims):
        raise AssertionError("triangles recomputed despite the cache")
    monkeypatch.setattr(tetrahedra, "triangles", boom)
    s = build_scene("synthetic:dims=5x5x5,seed=9", "1", 32, 32)
    assert s.triangles_total == tetrahedra.counts((5, 5, 5))["triangles"]


@pytest.mark.parametrize("spec", ["synthetic:dims=0x3x3", "synthetic:dims=-2x3x3", "synthetic:dims=3x3",
                                  "synthetic:dims=3000x3000x3000", "synthetic:dims=3x3x3,seed=1.5",
                                  "synthetic:dims=3x3x3,seed=x", "synthetic:dims=3x3x3,color=red", "nope"])
def test_bad_dataset_specs(spec):
    with pytest.raises(InputError):
        datasets.load(spec)


@requires_bluntfin
def test_real_bluntfin_scene():
    s = build_scene("bluntfin", "0")
    assert s.triangles_total == 381_548
    assert s.B + s.culled_offscreen + s.culled_nopixel == s.triangles_total
    assert s.bboxes.dtype == np.int32 and s.bboxes.shape == (s.B, 4)


def test_bounding_boxes_kernel_equals_the_numpy_gather():
    """scene.build.bounding_boxes (one kernel pass, raster.box_corners) gives exactly the boxes and
    on-screen mask of the numpy form (gather the 3 vertices, min / max, ceil(v - 0.5)), also for
    half-pixel coordinates, NaN and infinite vertices and negative (wrapped) indices."""
    from sortfirst.algorithms.scene.build import bounding_boxes
    rng = np.random.default_rng(7)
    s = rng.normal(100, 300, (2000, 3))
    s[rng.integers(0, 2000, 100), 0] = rng.integers(-5, 400, 100) + 0.5
    s[rng.integers(0, 2000, 100), 1] = rng.integers(-5, 300, 100) + 0.5
    s[rng.integers(0, 2000, 20), 0] = np.nan
    s[rng.integers(0, 2000, 20), 1] = np.inf
    s[rng.integers(0, 2000, 20), 1] = -np.inf
    tris = rng.integers(-2000, 2000, (20000, 3))
    boxes, on = bounding_boxes(s, tris, 300, 200)
    x, y = s[:, 0][tris], s[:, 1][tris]
    xlo, xhi, ylo, yhi = x.min(1), x.max(1), y.min(1), y.max(1)
    assert np.array_equal(on, (xhi > 0) & (xlo < 300) & (yhi > 0) & (ylo < 200)) and 0 < on.sum() < len(on)
    fin = np.isfinite(np.stack([xlo, xhi, ylo, yhi], 1)).all(1)  # numpy's cast of NaN / inf is undefined
    want = np.stack([np.ceil(xlo - 0.5), np.ceil(ylo - 0.5), np.ceil(xhi - 0.5) - 1, np.ceil(yhi - 0.5) - 1], 1)
    assert boxes.dtype == np.int64 and np.array_equal(boxes[fin], want[fin].astype(np.int64))
    with pytest.raises(IndexError):
        bounding_boxes(s, np.array([[0, 1, 2000]]), 300, 200)
