"""Sort-first invariant and counts: region renders from classified triangles stitch to the frame;
per-region N_T, N_S, N_P of the renderer equal the counts-only pass; bounding-box estimates equal
a brute-force tally over the boxes."""
from __future__ import annotations


import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from helpers.meshes import block_scene

from sortfirst.algorithms.render import regions as rr
from sortfirst.algorithms.render import transfer_function as tfm
from sortfirst.algorithms.render.renderer import region_triangles, render, render_decomposition
from sortfirst.algorithms.render.counts import frame_counts, region_counts, region_work, span_table

TF = tfm.from_dict({"color": [[0, 0.1, 0.2, 0.9], [0.5, 0.1, 0.9, 0.3], [1, 1, 0.3, 0.1]],
                    "opacity": [[0, 0.3], [0.5, 2.0], [1, 6.0]], "length_unit": "extent"})


def classify(bboxes, owner, P):
    """Exact box classification by brute force: every region a box's pixels touch."""
    ind, ptr = [], [0]
    for x0, y0, x1, y1 in bboxes:
        ind += np.unique(owner[y0:y1 + 1, x0:x1 + 1]).tolist()
        ptr.append(len(ind))
    return np.array(ptr, np.int64), np.array(ind, np.int64)


def bbox_counts_brute(bboxes, owner, P):
    out = np.zeros((P, 3), np.int64)
    for x0, y0, x1, y1 in bboxes:
        sub = owner[y0:y1 + 1, x0:x1 + 1]
        for k in np.unique(sub):
            m = sub == k
            out[k] += (1, m.any(axis=1).sum(), m.sum())
    return out


def random_owner(rng, W, H, P, cell):
    o = rng.integers(0, P, (H // cell + 1, W // cell + 1))
    return np.kron(o, np.ones((cell, cell), int))[:H, :W].astype(np.int32)


def check_stitch(sc, owner, P, tf=TF):
    seq = render(sc, tf)
    indptr, indices = classify(sc.bboxes, owner, P)
    d = render_decomposition(sc, tf, owner, indptr, indices, P)
    assert np.abs(d.image - seq.image).max() <= 1e-12
    assert np.array_equal(d.image, seq.image)  # in fact bit-identical
    w = region_work(sc, owner, indptr, indices, P)
    assert np.array_equal(d.counts, w.true)
    assert np.array_equal(span_table(sc).region_counts(owner, indices, P), d.counts)
    assert np.array_equal(w.bbox, bbox_counts_brute(sc.bboxes, owner, P))
    assert np.array_equal(w.true[:, 0], w.bbox[:, 0])  # exact classification sends the bb-count
    assert w.true[:, 2].sum() == seq.N_P  # pixels are never replicated, spans are
    assert w.true[:, 1].sum() >= seq.N_S
    assert np.all(w.true[:, 1:] <= w.bbox[:, 1:])
    return d, w


def test_rectangle_and_mask_regions():
    sc, *_ = block_scene(np.ones((4, 3, 3), bool), W=48, H=40, az=27, el=33)
    seq = render(sc, TF)
    # quadrants as rectangles
    img = np.zeros_like(seq.image)
    for rect in ((0, 0, 20, 17), (21, 0, 47, 17), (0, 18, 20, 39), (21, 18, 47, 39)):
        x0, y0, x1, y1 = rect
        b = sc.bboxes
        sub = np.nonzero((b[:, 0] <= x1) & (b[:, 2] >= x0) & (b[:, 1] <= y1) & (b[:, 3] >= y0))[0]
        r = render(sc, TF, region=rect, triangles=sub)
        img[y0:y1 + 1, x0:x1 + 1] = r.image[y0:y1 + 1, x0:x1 + 1]
        outside = np.ones((40, 48), bool)
        outside[y0:y1 + 1, x0:x1 + 1] = False
        assert np.all(r.image[outside] == 0)  # nothing drawn outside the region
    assert np.array_equal(img, seq.image)
    # a checkerboard owner map (non-rectangular regions, many runs per row)
    yy, xx = np.mgrid[0:40, 0:48]
    owner = (((xx // 5) + (yy // 3)) % 3).astype(np.int32)
    check_stitch(sc, owner, 3)


@settings(max_examples=10, deadline=None)
@given(st.integers(0, 10_000), st.integers(1, 7), st.integers(1, 9), st.floats(0, 360), st.floats(-70, 70))
def test_random_owner_maps_stitch_exactly(seed, P, cell, az, el):
    rng = np.random.default_rng(seed)
    occ = rng.random((3, 3, 2)) < 0.7
    occ[0, 0, 0] = True
    sc, *_ = block_scene(occ, W=32, H=30, az=az, el=el, seed=seed)
    check_stitch(sc, random_owner(rng, 32, 30, P, cell), P)


def test_span_table_counts_every_owner_map_of_a_scene():
    """One table, many owner maps (as a sweep uses it): each equals the renderer's own counts."""
    sc, *_ = block_scene(np.ones((3, 4, 3), bool), W=45, H=38, az=61, el=-24)
    st = span_table(sc)
    rng = np.random.default_rng(3)
    for P, cell in ((1, 1), (2, 45), (5, 1), (7, 4), (16, 2)):
        owner = random_owner(rng, 45, 38, P, cell)
        indptr, indices = classify(sc.bboxes, owner, P)
        d = render_decomposition(sc, TF, owner, indptr, indices, P)
        assert np.array_equal(st.region_counts(owner, indices, P), d.counts)
    with pytest.raises(ValueError, match="does not match"):
        st.region_counts(np.zeros((38, 44), np.int32), indices, P)


def test_frame_counts_match_render():
    sc, *_ = block_scene(np.ones((3, 3, 3), bool), W=40, H=40)
    r = render(sc, TF)
    fc = frame_counts(sc)
    assert tuple(fc.true[0]) == (r.N_T, r.N_S, r.N_P)
    b = sc.bboxes.astype(np.int64)
    h, w = b[:, 3] - b[:, 1] + 1, b[:, 2] - b[:, 0] + 1
    assert tuple(fc.bbox[0]) == (sc.B, h.sum(), (h * w).sum())  # Section 2.1 on the full screen


def test_region_runs():
    m = np.zeros((5, 7), bool)
    m[1, 2:5] = True
    m[1, 6] = True
    m[3, 0] = True
    runs = rr.mask(m)
    assert (runs.y0, runs.y1) == (1, 3)
    assert runs.row_ptr.tolist() == [0, 2, 2, 3]
    assert runs.run_a.tolist() == [2, 6, 0] and runs.run_b.tolist() == [4, 6, 0]
    assert runs.pixels == m.sum()
    assert rr.mask(np.zeros((3, 3), bool)).y1 < 0
    r = rr.rectangle(-3, 2, 100, 2, 7, 5)
    assert (r.y0, r.y1, r.run_a.tolist(), r.run_b.tolist()) == (2, 2, [0], [6])
    o = np.array([[0, 0, 1, 1, 0], [2, 2, 2, 2, 2]])
    orr = rr.owner_runs(o)
    assert orr.row_ptr.tolist() == [0, 3, 4]
    assert orr.run_a.tolist() == [0, 2, 4, 0] and orr.run_b.tolist() == [1, 3, 4, 4]
    assert orr.run_owner.tolist() == [0, 1, 0, 2]


def test_region_triangles_transpose():
    indptr = np.array([0, 2, 3, 3, 5])
    indices = np.array([0, 2, 1, 2, 0])
    lists = region_triangles(indptr, indices, 3)
    assert [x.tolist() for x in lists] == [[0, 3], [1], [0, 3]]


def test_empty_region_and_no_triangles():
    sc, *_ = block_scene(np.ones((2, 2, 2), bool), W=20, H=20)
    r = render(sc, TF, region=np.zeros((20, 20), bool))
    assert (r.N_S, r.N_P) == (0, 0) and not r.image.any()
    r = render(sc, TF, triangles=np.zeros(0, np.int64))
    assert (r.N_T, r.N_S, r.N_P) == (0, 0, 0)


# ---- the twelve algorithms of Table 1 on a synthetic scene ----

ALGS = ("HHD", "OHD", "HJD", "ORB-1D", "OJD-I", "ORB-I", "ORBMM-Q", "ORBMM-M", "HCD", "GPD",
        "OJD-E", "RD")


@pytest.fixture(scope="module")
def synthetic_scene():
    from sortfirst.algorithms.scene.build import build_scene
    return build_scene("synthetic:dims=12x10x9,seed=5", "3", 64, 56)


@pytest.mark.parametrize("name", ALGS)
def test_sort_first_invariant_all_algorithms(name, synthetic_scene):
    from sortfirst.algorithms.decompose import registry
    from sortfirst.algorithms.workload.context import WorkloadContext
    assert name in registry.ALGORITHMS
    sc = synthetic_scene
    ctx = WorkloadContext(sc.bboxes, sc.width, sc.height, source=sc.source, total=sc.triangles_total)
    P = 6
    d = registry.decompose(name, ctx, P, 16)
    seq = render(sc, TF)
    rd = render_decomposition(sc, TF, d.owner, d.indptr, d.indices, P)
    assert np.abs(rd.image - seq.image).max() <= 1e-12
    counts = region_counts(sc, d.owner, d.indptr, d.indices, P)
    assert np.array_equal(rd.counts, counts)
    assert np.array_equal(counts[:, 0], d.loads)
    assert counts[:, 2].sum() == seq.N_P
    # the classification sends every triangle to every region whose pixels it covers
    w = region_work(sc, d.owner, P=P)
    assert np.all(w.true[:, 0] <= counts[:, 0])
