import numpy as np
from hypothesis import given, settings, strategies as st

from sortfirst.algorithms.partition.cell_graph import edge_values, edge_weights, grid_adjacency, integer_weights


def brute_edges(cb, n):
    eh = np.zeros((n, n - 1))
    ev = np.zeros((n - 1, n))
    for c0, r0, c1, r1 in cb:
        w, h = c1 - c0 + 1, r1 - r0 + 1
        if w == 1 and h == 1:
            continue
        inc = 1.0 if (w == 1 or h == 1) else 1.0 / (w * h)
        for r in range(r0, r1 + 1):
            for c in range(c0, c1 + 1):
                if c < c1:
                    eh[r, c] += inc
                if r < r1:
                    ev[r, c] += inc
    return eh, ev


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(2, 9))
def test_edge_weights_follow_the_three_box_kinds(seed, n):
    rng = np.random.default_rng(seed)
    a = rng.integers(0, n, size=(30, 2))
    b = np.minimum(a + rng.geometric(0.5, size=(30, 2)) - 1, n - 1)
    cb = np.concatenate([a, b], axis=1)[:, [0, 1, 2, 3]]
    ew = edge_weights(cb, n)
    eh, ev = brute_edges(cb, n)
    assert np.allclose(ew.horizontal, eh) and np.allclose(ew.vertical, ev)
    w = cb[:, 2] - cb[:, 0] + 1
    h = cb[:, 3] - cb[:, 1] + 1
    assert ew.tallies.sum() == sum((h_ * (w_ - 1) + (h_ - 1) * w_) if (w_ > 1 or h_ > 1) else 0
                                   for w_, h_ in zip(w, h))


@settings(max_examples=20, deadline=None)
@given(n=st.integers(1, 12))
def test_grid_adjacency_is_the_symmetric_four_neighbour_graph(n):
    xadj, adj, kind = grid_adjacency(n)
    assert len(adj) == 4 * n * n - 4 * n  # 4mn - 2(m + n) with m = n (Section 6.2.5)
    pairs = set()
    for v in range(n * n):
        nb = adj[xadj[v]:xadj[v + 1]]
        assert list(nb) == sorted(nb)
        for u, k in zip(nb, kind[xadj[v]:xadj[v + 1]]):
            r, c, r2, c2 = v // n, v % n, u // n, u % n
            assert abs(r - r2) + abs(c - c2) == 1 and k == (1 if c == c2 else 0)
            pairs.add((v, u))
    assert all((u, v) in pairs for v, u in pairs)


def test_edge_values_line_up_with_adjacency():
    n = 5
    rng = np.random.default_rng(3)
    a = rng.integers(0, n, size=(50, 2))
    b = np.minimum(a + rng.integers(0, 3, size=(50, 2)), n - 1)
    cb = np.concatenate([a, b], axis=1)
    ew = edge_weights(cb, n)
    xadj, adj, _ = grid_adjacency(n)
    vals = edge_values(ew, n)
    for v in range(n * n):
        for j in range(xadj[v], xadj[v + 1]):
            u = adj[j]
            lo, hi = min(u, v), max(u, v)
            want = ew.horizontal[lo // n, lo % n] if hi - lo == 1 else ew.vertical[lo // n, lo % n]
            assert vals[j] == want
    vw, ewi, scale = integer_weights(np.ones((n, n)), vals)
    assert (ewi >= 1).all() and vw.sum() == round(n * n * scale)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.sampled_from([1, 2, 5, 16, 33]), B=st.integers(0, 300))
def test_edge_weights_kernel_equals_the_masked_range_adds_bit_for_bit(seed, n, B):
    from helpers import numpy_forms as old
    rng = np.random.default_rng(seed)
    c0, r0 = rng.integers(0, n, B), rng.integers(0, n, B)
    span = max(1, n // 3)
    cb = np.stack([c0, r0, np.minimum(n - 1, c0 + rng.integers(0, span, B)),
                   np.minimum(n - 1, r0 + rng.integers(0, span, B))], axis=1).astype(np.int32)
    ew = edge_weights(cb, n)
    for a, b in zip((ew.horizontal, ew.vertical, ew.tallies), old.edge_weights(cb, n)):
        assert a.dtype == b.dtype and a.shape == b.shape
        assert np.ascontiguousarray(a).tobytes() == np.ascontiguousarray(b).tobytes()  # same floats, bit for bit
