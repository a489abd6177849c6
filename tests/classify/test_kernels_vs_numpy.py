"""Inverse-mapping and mesh classification kernels give the arrays of the earlier numpy forms."""
import numpy as np
from hypothesis import given, settings, strategies as st

from sortfirst.algorithms.classify.inverse import classify_1d, classify_jagged, classify_rectilinear, inverse_map
from sortfirst.algorithms.classify.mesh import classify_cells
from helpers import numpy_forms as old
from helpers.boxes import random_boxes


def same(a, b):
    return a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a, b)


def cuts(rng, M, k):
    """CCP-style cuts of M lines into k stripes (empty stripes only at the end)."""
    inner = np.sort(rng.choice(np.arange(1, M), size=min(k - 1, M - 1), replace=False))
    c = np.concatenate([[0], inner, np.full(k + 1 - 1 - len(inner), M)])
    return c.astype(np.int64)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000), p=st.integers(1, 6), q=st.integers(1, 6), B=st.integers(0, 200))
def test_stripe_classifications_equal_numpy(seed, p, q, B):
    rng = np.random.default_rng(seed)
    W, H = 37, 29
    boxes = random_boxes(rng, B, W, H, size=15, clustered=bool(seed % 2))
    imy = inverse_map(cuts(rng, H, p))
    imx_r = np.stack([inverse_map(cuts(rng, W, q)) for _ in range(p)])
    for new, ref in ((classify_jagged(boxes, imy, imx_r, q), old.classify_jagged(boxes, imy, imx_r, q)),
                     (classify_rectilinear(boxes, imy, imx_r[0], q),
                      old.classify_rectilinear(boxes, imy, imx_r[0], q)),
                     (classify_1d(boxes, imy), old.classify_1d(boxes, imy))):
        assert all(same(a, b) for a, b in zip(new, ref))
    # transposed: the boxes' x and y swapped, read in place
    imx_t = inverse_map(cuts(rng, W, p))
    imy_t = np.stack([inverse_map(cuts(rng, H, q)) for _ in range(p)])
    new = classify_jagged(boxes, imx_t, imy_t, q, transposed=True)
    ref = old.classify_jagged(boxes[:, [1, 0, 3, 2]], imx_t, imy_t, q)
    assert all(same(a, b) for a, b in zip(new, ref))


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.sampled_from([1, 4, 9, 16]), P=st.integers(1, 64),
       B=st.integers(0, 120), mode=st.sampled_from(["random", "checker", "rows"]))
def test_mesh_classification_equals_cell_by_cell_scan(seed, n, P, B, mode):
    rng = np.random.default_rng(seed)
    if mode == "checker":  # every cell its own owner run: big boxes meet many owners, the buffer must grow
        owner = (np.add.outer(np.arange(n), 3 * np.arange(n)) % P).astype(np.int32)
    elif mode == "rows":  # rows repeating the row above (skipped), changing in a few rows or columns
        owner = np.repeat(rng.integers(0, P, (1, n)), n, axis=0).astype(np.int32)
        for r in rng.integers(0, n, 3):
            owner[r:, rng.integers(0, n):] = rng.integers(0, P)
    else:
        owner = rng.integers(0, P, (n, n)).astype(np.int32)
    c0, r0 = rng.integers(0, n, B), rng.integers(0, n, B)
    cb = np.stack([c0, r0, rng.integers(c0, n), rng.integers(r0, n)], axis=1).astype(np.int32)
    new = classify_cells(cb, owner, P)
    ref = old.classify_cells(cb, owner, P)
    assert all(same(a, b) for a, b in zip(new, ref))


def test_mesh_classification_grows_its_buffer():
    # 10 boxes over the whole mesh, 64 owners each: 640 entries, past the first 2 B + P = 84
    owner = np.arange(64, dtype=np.int32).reshape(8, 8)
    cb = np.tile(np.array([[0, 0, 7, 7]], np.int32), (10, 1))
    ip, ix, cells = classify_cells(cb, owner, 64)
    ref = old.classify_cells(cb, owner, 64)
    assert all(same(a, b) for a, b in zip((ip, ix, cells), ref)) and len(ix) == 640


def test_boxes_outside_the_inverse_maps_are_rejected():
    import pytest
    imy = inverse_map(np.array([0, 5, 10]))
    imx = np.stack([inverse_map(np.array([0, 4, 8]))] * 2)
    for bad in ([0, 0, 3, 10], [0, -1, 3, 4], [0, 6, 3, 4], [0, 0, 8, 4]):
        boxes = np.array([[0, 0, 1, 1], bad], np.int32)
        with pytest.raises(ValueError, match="box 1"):
            classify_jagged(boxes, imy, imx, 2)
        if bad[1] < 0 or bad[3] >= 10 or bad[1] > bad[3]:
            with pytest.raises(ValueError, match="box 1"):
                classify_1d(boxes, imy)
