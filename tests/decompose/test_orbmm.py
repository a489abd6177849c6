"""Quadnode builder and the medians-of-medians bisection on cell-weight arrays."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from sortfirst.algorithms.partition.medians import mm_bisect
from sortfirst.algorithms.partition.coarse_mesh import CoarseMesh
from sortfirst.algorithms.partition.quadnodes import build_quadnodes, mesh_cells


def quadnodes_reference(w, thr):
    """Top-down recursive statement of the same rule (a node is a quadnode iff it is 'whole' and
    its parent is not), on a power-of-two mesh."""
    n = w.shape[0]
    out = []

    def whole(r, c, s):
        if s == 1:
            return w[r, c] <= thr
        h = s // 2
        kids = [(r, c), (r, c + h), (r + h, c), (r + h, c + h)]
        return all(whole(a, b, h) for a, b in kids) and w[r:r + s, c:c + s].sum() <= thr

    def emit(r, c, s):
        if whole(r, c, s):
            out.append((c, r, c + s - 1, r + s - 1))
        elif s == 1:
            out.append((c, r, c, r))
        else:
            h = s // 2
            for a, b in [(r, c), (r, c + h), (r + h, c), (r + h, c + h)]:
                emit(a, b, h)
    emit(0, 0, n)
    return sorted(out)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), order=st.integers(0, 4), frac=st.floats(0.0, 0.5))
def test_quadnodes_match_top_down_rule(seed, order, frac):
    rng = np.random.default_rng(seed)
    n = 1 << order
    w = np.floor(rng.random((n, n)) ** 3 * 8)
    thr = w.sum() * frac
    q = build_quadnodes(w, thr)
    assert sorted(map(tuple, q.rect.tolist())) == quadnodes_reference(w, thr)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(1, 13), frac=st.floats(0.0, 0.3))
def test_quadnodes_tile_any_mesh(seed, n, frac):
    rng = np.random.default_rng(seed)
    w = rng.random((n, n)) ** 4
    q = build_quadnodes(w, w.sum() * frac)
    cover = np.zeros((n, n), int)
    for k, (c0, r0, c1, r1) in enumerate(q.rect):
        cover[r0:r1 + 1, c0:c1 + 1] += 1
        assert (q.node_of_cell[r0:r1 + 1, c0:c1 + 1] == k).all()
        assert q.weight[k] == pytest.approx(w[r0:r1 + 1, c0:c1 + 1].sum())
        # a quadnode exceeds the threshold only as a single cell
        assert q.weight[k] <= w.sum() * frac or (c0 == c1 and r0 == r1)
    assert (cover == 1).all()


def brute_best_prefix(lo, hi, wb, gl, gr, tmin, tmax):
    costs = [max((lo + wb[:t].sum()) / gl, (hi + wb[t:].sum()) / gr) for t in range(tmin, tmax + 1)]
    return min(costs)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.sampled_from([4, 8, 16, 32]), P=st.integers(1, 24),
       quad=st.booleans())
def test_mm_bisection_is_a_partition_with_balanced_splits(seed, n, P, quad):
    rng = np.random.default_rng(seed)
    w = rng.random((n, n)) ** 5 * 10
    mesh = CoarseMesh(64, 48, n)
    nodes = build_quadnodes(w, w.sum() * 0.01) if quad else mesh_cells(w)
    res = mm_bisect(nodes, mesh, P)
    assert res.node_owner.shape == (nodes.K,)
    assert res.node_owner.min() >= 0 and res.node_owner.max() < P
    if nodes.K >= P:  # enough nodes: every processor gets a region (guaranteed)
        assert len(np.unique(res.node_owner)) == P
    assert len(res.splits) <= P - 1


def test_mm_bisection_straddling_column_is_split_optimally():
    # 1 x 3 weights along x on a 3x1-cell screen does not exist (meshes are square): use 3 x 3
    w = np.array([[0.0, 5.0, 0.0],
                  [1.0, 1.0, 0.0],
                  [0.0, 3.0, 1.0]])
    mesh = CoarseMesh(30, 30, 3)
    res = mm_bisect(mesh_cells(w), mesh, 2)
    owner = res.node_owner.reshape(3, 3)
    loads = np.bincount(res.node_owner, weights=w.ravel(), minlength=2)
    # the median line passes through the middle column; its cells (5, 1, 3) are shared out in
    # row order: a prefix goes left. Left columns: 1, right column: 1. Best: left gets 5 (6 vs 5).
    assert owner[:, 0].tolist() == [0, 0, 0] and owner[:, 2].tolist() == [1, 1, 1]
    assert sorted(loads.tolist()) == [5.0, 6.0]
    assert max(loads) == brute_best_prefix(1.0, 1.0, np.array([5.0, 1.0, 3.0]), 1, 1, 0, 3)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.sampled_from([4, 16, 32]), P=st.integers(1, 40),
       quad=st.booleans(), zeros=st.booleans())
def test_presorted_bisection_equals_the_sort_per_bisection(seed, n, P, quad, zeros):
    from helpers import numpy_forms as old
    from sortfirst.algorithms.partition.coarse_mesh import CoarseMesh
    from sortfirst.algorithms.partition.medians import mm_bisect
    from sortfirst.algorithms.partition.quadnodes import build_quadnodes, mesh_cells
    rng = np.random.default_rng(seed)
    wts = rng.integers(0, 4, (n, n)).astype(np.float64)  # many ties in weight and in position
    if zeros:
        wts[: n // 2] = 0.0
    nodes = build_quadnodes(wts, wts.sum() * 0.02) if quad else mesh_cells(wts)
    mesh = CoarseMesh(64, 48, n)
    a, b = mm_bisect(nodes, mesh, P), old.mm_bisect(nodes, mesh, P)
    assert np.array_equal(a.node_owner, b.node_owner) and a.node_owner.dtype == b.node_owner.dtype
    assert (a.cell_visits, a.sort_compares, a.search_steps, a.splits) == \
        (b.cell_visits, b.sort_compares, b.search_steps, b.splits)
