"""GPD (Section 6.2.5): the mesh-cell graph partitioned by METIS (pymetis).

Vertices: the n x n cells with IAH weights; edges: 4-neighbours weighted by the paper's vertical /
horizontal / general box rule (gpd_graph.py), both scaled to integers by one common factor.
METIS method: multilevel recursive bisection (METIS_PartGraphRecursive, pMeTiS), the method the
paper used ("recursive-bisection based pMeTiS", O(e log P)); it also balances better than k-way at
METIS's default tolerances for the small P here. Determinism: METIS is deterministic for a fixed
seed, so the seed (default 0, `seed` argument) is always set explicitly.
Regions may be non-contiguous, as in the paper; classification is mesh-based (7.1).
"""
from __future__ import annotations

import contextlib
import ctypes
import os
import sys
import time
from dataclasses import dataclass

import numpy as np

from sortfirst.algorithms.catalog import default_mesh
from sortfirst.algorithms.classify.mesh import classify_cells_counted
from sortfirst.algorithms.partition.tally import sum_by
from sortfirst.algorithms.decompose.common_2d import PRIMITIVE_BYTES, loads_from_csr, redistribution_steps
from sortfirst.algorithms.decompose.result import Decomposition
from sortfirst.algorithms.partition.cell_graph import edge_values, edge_weights, grid_adjacency, integer_weights
from sortfirst.core.workcounts import WorkLog


@dataclass(frozen=True)
class MeshGraph:
    """The METIS input of one mesh (the same for every P): CSR adjacency and integer weights."""
    xadj: np.ndarray
    adjncy: np.ndarray
    vweights: np.ndarray
    eweights: np.ndarray


def mesh_graph(vertex: np.ndarray, edges: np.ndarray, n: int) -> MeshGraph:
    """The graph metis_partition hands to METIS; edges are the weights of grid_adjacency(n)'s entries."""
    xadj, adjncy, _ = grid_adjacency(n)
    vw, ew, _ = integer_weights(vertex, edges)
    return MeshGraph(xadj, adjncy, vw, ew)


def metis_partition(vertex: np.ndarray, edges: np.ndarray, n: int, P: int, seed: int = 0,
                    graph: MeshGraph | None = None) -> np.ndarray:
    """(n, n) int32 part of each cell; edges are the weights of grid_adjacency(n)'s entries
    (`graph`: mesh_graph(vertex, edges, n) if the caller holds it already)."""
    import pymetis
    if P == 1:
        return np.zeros((n, n), dtype=np.int32)
    g = mesh_graph(vertex, edges, n) if graph is None else graph
    xadj, adjncy, vw, ew = g.xadj, g.adjncy, g.vweights, g.eweights
    opts = pymetis.Options(seed=int(seed))
    with _c_stdout_to_stderr():
        _, parts = pymetis.part_graph(P, adjacency=pymetis.CSRAdjacency(xadj, adjncy), vweights=vw,
                                      eweights=ew, recursive=True, options=opts)
    return np.asarray(parts, dtype=np.int32).reshape(n, n)


@contextlib.contextmanager
def _c_stdout_to_stderr():
    """METIS reports problems (e.g. more parts than weighted vertices) with printf on the C stdout,
    which would corrupt `--json` output: point file descriptor 1 at stderr for the call."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        os.dup2(2, 1)
        yield
    finally:
        ctypes.CDLL(None).fflush(None)  # C stdio buffers are flushed while fd 1 is still stderr
        os.dup2(saved, 1)
        os.close(saved)


def _graph(ctx, n: int):
    """Edge weights, their adjncy-ordered values and the METIS graph of mesh n (P-independent)."""
    ew = edge_weights(ctx.cell_boxes(n), n)
    edges = edge_values(ew, n)
    return ew, edges, mesh_graph(ctx.iah(n).weights, edges, n)


def gpd(ctx, P: int, mesh: int | None = None, seed: int = 0, **options) -> Decomposition:
    n = int(mesh) if mesh is not None else default_mesh(ctx.width, ctx.height)
    t0 = time.perf_counter()
    home = ctx.home_for(P, options.get("distribution", "block"), seed)
    m = ctx.mesh(n)
    iah = ctx.iah(n)
    ew, edges, graph = ctx.cached(("gpd.graph", n), lambda: _graph(ctx, n))
    cell_owner = metis_partition(iah.weights, edges, n, P, seed, graph)
    seconds = time.perf_counter() - t0
    indptr, indices, cells, visits = classify_cells_counted(ctx.cell_boxes(n), cell_owner, P)
    work = WorkLog(P)
    fw = ctx.fill_work("iah", P, home, n)
    n_edges = 2 * n * (n - 1)
    work.compute("T_WL", "IAH tally + edge-weight tally + SAT", kernel="fill:gpd", boxes=fw["boxes"],
                 array_inc=fw["array_inc"] + sum_by(home, ew.tallies, P),
                 psum_add=fw["psum_add"] + 2 * n_edges)
    work.global_sum("T_GS", fw["words"] + n_edges, label="IAH mesh + edge weights")
    logP = int(np.ceil(np.log2(P))) if P > 1 else 0
    work.compute("T_S", "GPD pMeTiS on the mesh graph (replicated)", kernel="subdivide:GPD",
                 metis_edge=len(edges) * logP)
    redistribution_steps(work, home, indptr, indices, "table_lookup", cells,
                         "mesh-based classification (tally onto owner-marked cells)",
                         options.get("item_bytes", PRIMITIVE_BYTES), "classify:mesh", visits)
    return Decomposition("GPD", P, n, m.expand_cells(cell_owner), loads_from_csr(indices, P),
                         indptr, indices, work, seconds=seconds,
                         extra={"cell_owner": cell_owner, "metis": "recursive", "seed": int(seed)})
