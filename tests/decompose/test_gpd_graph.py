"""GPD builds its METIS graph once per mesh and context: the cached graph is the graph METIS got
before (same arrays), so every P partitions the same way as with a fresh context."""
import numpy as np

from sortfirst.algorithms.decompose.gpd import gpd, mesh_graph, metis_partition
from sortfirst.algorithms.partition.cell_graph import edge_values, edge_weights, grid_adjacency, integer_weights
from sortfirst.algorithms.workload.context import WorkloadContext
from helpers.boxes import random_boxes


def test_cached_graph_gives_the_fresh_partition():
    rng = np.random.default_rng(3)
    W = H = 64
    bx = random_boxes(rng, 3000, W, H, size=12, clustered=True)
    n = 16
    shared = WorkloadContext(bx, W, H)
    for P in (2, 3, 8, 5):
        fresh = gpd(WorkloadContext(bx, W, H), P, n)
        again = gpd(shared, P, n)
        assert np.array_equal(fresh.owner, again.owner)
        assert np.array_equal(fresh.indptr, again.indptr) and np.array_equal(fresh.indices, again.indices)
        assert np.array_equal(fresh.extra["cell_owner"], again.extra["cell_owner"])
    ctx = WorkloadContext(bx, W, H)
    edges = edge_values(edge_weights(ctx.cell_boxes(n), n), n)
    g = mesh_graph(ctx.iah(n).weights, edges, n)
    xadj, adjncy, _ = grid_adjacency(n)
    vw, ew, _ = integer_weights(ctx.iah(n).weights, edges)
    for a, b in ((g.xadj, xadj), (g.adjncy, adjncy), (g.vweights, vw), (g.eweights, ew)):
        assert a.dtype == b.dtype and np.array_equal(a, b)
    assert np.array_equal(metis_partition(ctx.iah(n).weights, edges, n, 6, 0, g),
                          metis_partition(ctx.iah(n).weights, edges, n, 6, 0))


def test_home_for_is_cached_and_read_only():
    rng = np.random.default_rng(1)
    ctx = WorkloadContext(random_boxes(rng, 50, 20, 20), 20, 20)
    h = ctx.home_for(4)
    assert h is ctx.home_for(4) and not h.flags.writeable
    assert np.array_equal(h, (np.arange(50) * 4) // 50)
    r = ctx.home_for(4, "random", seed=2)
    assert r is ctx.home_for(4, "random", seed=2) and r is not ctx.home_for(4, "random", seed=3)
