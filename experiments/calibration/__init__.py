"""Micro-benchmarks of this project's own kernels: seconds per counted operation on this host.

Every priced operation of the work-count vocabulary (sortfirst.core.workcounts.VOCABULARY)
except the three rendering terms (fitted by `sortfirst calibrate` from whole-region renders) has a
kernel here that does exactly that work with the code the algorithms run: the bounding-box
projection of scene.build, ORB-1D's tally, the padded prefix sums of workload.model, the CCP
kernels (region query, greedy search, probe) of partition.ccp, inverse-mapping and rectangle-tree
classification, the Hilbert order of HCD, METIS through gpd.metis_partition. Each kernel is timed
`repeats` times (process CPU time, not wall time) on inputs large enough that one timing lasts
milliseconds. The price is the fastest
timing per unit (the same estimator as the render calibration's best-of-repeats, so that the one
CPU-speed factor relates like with like; on a shared host the fastest run is the least disturbed),
reported with the median, the quartiles and the slowest, so that a noisy host shows as a wide spread.

`host_unit_costs()` returns unscaled host seconds; `sortfirst calibrate` scales them by the render
calibration's CPU-speed factor and reports them beside the CC's derived prices
(machine_models/derivations/cc_costs.yaml), as a diagnostic of this code, never as a CC price.
"""
from __future__ import annotations

import contextlib
import time
from dataclasses import asdict, dataclass
from typing import Callable

from sortfirst.core import jit_cache  # noqa: F401 (numba's cache folder, set before any kernel)
import numba as nb
import numpy as np

from sortfirst.algorithms.partition import ccp
from sortfirst.core.errors import InputError
from sortfirst.core.workcounts import PRIMITIVE_BYTES, RENDER_OPS, VOCABULARY

from .nnls import nnls

MEASURED_OPS = tuple(op for op in VOCABULARY if op not in RENDER_OPS)


@dataclass(frozen=True)
class UnitCost:
    """Seconds per unit of one operation: the median over repeats and its spread."""
    op: str
    seconds: float       # the price: fastest timing per unit (the estimator of the render fit)
    median: float
    q1: float
    q3: float
    max: float
    repeats: int
    units: int           # units per timing
    kernel: str          # what was timed

    @property
    def iqr_rel(self) -> float:
        """Interquartile range relative to the median."""
        return (self.q3 - self.q1) / self.median if self.median > 0 else 0.0

    def scaled(self, factor: float) -> "UnitCost":
        return UnitCost(self.op, self.seconds * factor, self.median * factor, self.q1 * factor,
                        self.q3 * factor, self.max * factor, self.repeats, self.units, self.kernel)

    def to_dict(self) -> dict:
        return asdict(self)


def cpu_clock() -> float:
    """CPU seconds of this process: on a shared host, time spent preempted is not counted (wall
    time would be inflated by the other jobs' load, and by more the longer a timing lasts)."""
    return time.process_time()


@contextlib.contextmanager
def one_thread():
    """Run the timed kernels on one thread: numba's pool and the BLAS pool (numpy's matmul in the
    projection) each limited to 1. A timing is process CPU time, which counts every thread of a
    pool, so a multi-threaded kernel would be priced at the sum over its threads (2x for the
    projection's matmul on 2 cores), and the model prices work per processor, on one core."""
    import numba
    from threadpoolctl import threadpool_limits
    before = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        with threadpool_limits(limits=1):
            yield
    finally:
        numba.set_num_threads(before)


def _time(fn: Callable[[], object], repeats: int) -> np.ndarray:
    fn()  # compile / warm caches
    out = np.empty(repeats)
    for i in range(repeats):
        t0 = cpu_clock()
        fn()
        out[i] = cpu_clock() - t0
    return out


def _summary(op: str, seconds: np.ndarray, units: float, kernel: str) -> UnitCost:
    per = seconds / units
    q1, med, q3 = np.percentile(per, [25, 50, 75])
    return UnitCost(op, float(per.min()), float(med), float(q1), float(q3), float(per.max()),
                    int(len(per)), int(units), kernel)


# --- numba drivers: loop inside compiled code so that no Python call overhead is timed -----------
@nb.njit(cache=True)
def _greedy_loop(F, G, starts, L, st):
    s = 0
    for t in range(starts.shape[0]):
        s += ccp._greedy_end(F, G, starts[t], L, st)
    return s


@nb.njit(cache=True)
def _probe_loop(F, G, s, P, Ls, st):
    k = 0
    for t in range(Ls.shape[0]):
        k += ccp._probe(F, G, s, P, Ls[t], st)
    return k


def _chain(M: int, rng) -> tuple[np.ndarray, np.ndarray]:
    """A 1D stripe chain in difference form (F[j] = YS prefix, G[i] = YE prefix before i)."""
    c = np.cumsum(rng.integers(0, 200, M)).astype(np.float64)
    return c[None, :], np.concatenate([[0.0], c[:-1]])[None, :]


def _boxes(B: int, W: int, H: int, rng, side: int = 12) -> np.ndarray:
    x0, y0 = rng.integers(0, W, B), rng.integers(0, H, B)
    return np.stack([x0, y0, np.minimum(W - 1, x0 + rng.integers(0, side, B)),
                     np.minimum(H - 1, y0 + rng.integers(0, side, B))], 1).astype(np.int64)


def _balanced_tree(W: int, H: int, P: int):
    """A bisection tree of P leaves cutting each region at its middle along its longer side."""
    from sortfirst.algorithms.classify.rectangle import OrbTreeBuilder
    tb = OrbTreeBuilder()
    stack = [(tb.new_node(), (0, 0, W - 1, H - 1), 0, P)]
    while stack:
        v, (x0, y0, x1, y1), p0, g = stack.pop()
        if g == 1:
            tb.set_leaf(v, p0)
            continue
        axis = 0 if x1 - x0 >= y1 - y0 else 1
        lo, hi = (x0, x1) if axis == 0 else (y0, y1)
        cut = (lo + hi) // 2
        a, b = tb.new_node(), tb.new_node()
        tb.set_split(v, axis, cut, a, b)
        gL = (g + 1) // 2
        ra = (x0, y0, cut, y1) if axis == 0 else (x0, y0, x1, cut)
        rb = (cut + 1, y0, x1, y1) if axis == 0 else (x0, cut + 1, x1, y1)
        stack += [(a, ra, p0, gL), (b, rb, p0 + gL, g - gL)]
    return tb.finish()


def _kernels(rng, record_bytes: int) -> dict[str, Callable[[int], UnitCost]]:
    """op -> function(repeats) -> UnitCost. Sizes give ~1-20 ms per timing on a 2020s core."""
    W = H = 512
    k: dict[str, Callable[[int], UnitCost]] = {}

    def bbox_create(rep):
        from sortfirst.algorithms.scene.build import bounding_boxes
        from sortfirst.algorithms.scene.views import camera
        T = 200_000
        rel = rng.random((3 * T, 3)) - 0.5  # 3 unshared vertices per triangle, already centred
        tris = np.arange(3 * T, dtype=np.int64).reshape(T, 3)
        R, scale = camera(30.0, 20.0), 0.45 * W

        def kernel():
            # the per-vertex transform of scene.views.project (its per-scene centring and radius
            # are done once per view, not per triangle), then scene.build.bounding_boxes
            cam = rel @ R.T
            scr = np.empty_like(cam)
            scr[:, 0] = 0.5 * W + scale * cam[:, 0]
            scr[:, 1] = 0.5 * H + scale * cam[:, 1]
            scr[:, 2] = cam[:, 2]
            return bounding_boxes(scr, tris, W, H)
        t = _time(kernel, rep)
        return _summary("bbox_create", t, T, "transform of 3 vertices as scene.views.project + scene.build.bounding_boxes")
    k["bbox_create"] = bbox_create

    def array_inc(rep):
        from sortfirst.algorithms.decompose.orb1d_parallel import _tally
        B = 500_000
        bx = _boxes(B, W, H, rng)
        procs = np.zeros(B, np.int64)
        t = _time(lambda: _tally(1, W, H, procs, bx, +1), rep)
        return _summary("array_inc", t, 4 * B, "orb1d_parallel._tally (XS/XE/YS/YE increments)")
    k["array_inc"] = array_inc

    def psum_add(rep):
        from sortfirst.algorithms.workload.model import _prefix_pad
        a = rng.integers(0, 100, 2_000_000).astype(np.int64)
        t = _time(lambda: _prefix_pad(a), rep)
        return _summary("psum_add", t, len(a), "workload.model._prefix_pad (padded prefix sum)")
    k["psum_add"] = psum_add

    def sum_add(rep):
        acc = rng.integers(0, 100, 2_000_000).astype(np.int32)
        recv = rng.integers(0, 100, 2_000_000).astype(np.int32)
        t = _time(lambda: np.add(acc, recv, out=acc), rep)
        return _summary("sum_add", t, len(acc), "element-wise add of a received 4-byte-word array into the local one")
    k["sum_add"] = sum_add

    F, G = _chain(4096, rng)
    M = F.shape[1]

    def wl_query(rep):
        # Eq. 4 on the exact 2D arrays, vectorized as the algorithms query them (6 table reads)
        from sortfirst.algorithms.workload.context import WorkloadContext
        n = 1_000_000
        ex = WorkloadContext(_boxes(200_000, W, H, rng).astype(np.int32), W, H).exact_2d(256)
        a = rng.integers(0, 256, (n, 2))
        r = np.column_stack([a.min(1), rng.integers(0, 256, n), a.max(1), rng.integers(0, 256, n)])
        r[:, [1, 3]] = np.sort(r[:, [1, 3]], axis=1)
        t = _time(lambda: ex.count_many(r), rep)
        return _summary("wl_query", t, n, "workload.arrays_2d.Exact2D.count_many (Eq. 4 region queries)")
    k["wl_query"] = wl_query

    def search_step(rep):
        # the CCP's greedy binary search (compiled, its region query inlined): time per step. The
        # query inside each step is part of this price, so it is an upper bound of the step alone
        n = 100_000
        starts = rng.integers(1, M // 2, n).astype(np.int64)
        L = float(F[0, -1]) / 8
        st = np.zeros(4, np.int64)
        _greedy_loop(F, G, starts, L, st)
        steps = int(st[ccp.STEPS])
        t = _time(lambda: _greedy_loop(F, G, starts, L, st), rep)
        return _summary("search_step", t, steps, "partition.ccp._greedy_end binary search, per step (query inlined)")
    k["search_step"] = search_step

    def probe(rep):
        # a probe call that starts past the chain's end does its set-up (counter, bounds, loop
        # entry) and returns before any search step: exactly the cost a probe adds to its steps
        n = 2_000_000
        Ls = np.full(n, float(F[0, -1]))
        st = np.zeros(4, np.int64)
        t = _time(lambda: _probe_loop(F, G, M, 16, Ls, st), rep)
        return _summary("probe", t, n, "partition.ccp._probe set-up (called at the chain's end: no search steps)")
    k["probe"] = probe

    def table_lookup(rep):
        from sortfirst.algorithms.classify.inverse import classify_1d, inverse_map
        B = 400_000
        bx = _boxes(B, W, H, rng)
        imy = inverse_map(np.linspace(0, H, 17).astype(np.int64))
        t = _time(lambda: classify_1d(bx, imy), rep)
        return _summary("table_lookup", t, 2 * B, "classify.inverse.classify_1d (2 inverse-map lookups per box, CSR out)")
    k["table_lookup"] = table_lookup

    def rect_test(rep):
        from sortfirst.algorithms.classify.rectangle import classify_rect_tree
        B = 300_000
        bx = _boxes(B, W, H, rng)
        tree = _balanced_tree(W, H, 16)
        tests = int(classify_rect_tree(bx, tree)[2].sum())
        t = _time(lambda: classify_rect_tree(bx, tree), rep)
        return _summary("rect_test", t, tests, "classify.rectangle.classify_rect_tree (16-leaf tree)")
    k["rect_test"] = rect_test

    def buffer_copy(rep):
        B = 500_000
        records = rng.integers(0, 255, (B, record_bytes), dtype=np.uint8)
        order = rng.permutation(B)
        buf = np.empty_like(records)
        t = _time(lambda: np.take(records, order, axis=0, out=buf), rep)
        return _summary("buffer_copy", t, B, f"gather {record_bytes}-byte primitive records into a send buffer")
    k["buffer_copy"] = buffer_copy

    def cell_visit(rep):
        from sortfirst.algorithms.partition.hilbert import hilbert_chain
        n = 512
        t = _time(lambda: hilbert_chain(n), rep)
        return _summary("cell_visit", t, n * n, "partition.hilbert.hilbert_chain (HCD's traversal of a 512^2 mesh)")
    k["cell_visit"] = cell_visit

    def sort_compare(rep):
        N = 500_000
        a = rng.random(N)
        t = _time(lambda: np.sort(a, kind="stable"), rep)
        return _summary("sort_compare", t, N * np.log2(N), "stable sort of N keys, per N log2 N comparisons")
    k["sort_compare"] = sort_compare

    def metis_edge(rep):
        # GPD's own input: IAH cell weights and the symmetric edge weights of random boxes
        from sortfirst.algorithms.decompose.gpd import metis_partition
        from sortfirst.algorithms.partition.cell_graph import edge_values, edge_weights
        from sortfirst.algorithms.workload.context import WorkloadContext
        n, P = 128, 16
        ctx = WorkloadContext(_boxes(100_000, W, H, rng).astype(np.int32), W, H)
        vertex = ctx.iah(n).weights
        edges = edge_values(edge_weights(ctx.cell_boxes(n), n), n)
        t = _time(lambda: metis_partition(vertex, edges, n, P), rep)
        return _summary("metis_edge", t, len(edges) * int(np.log2(P)),
                        "decompose.gpd.metis_partition (pymetis) on GPD's 128^2 cell graph of random boxes, "
                        "P = 16, per edge x log2 P")
    k["metis_edge"] = metis_edge
    return k


def host_unit_costs(repeats: int = 9, ops=None, seed: int = 0, record_bytes: int = PRIMITIVE_BYTES,
                    progress: Callable[[str], None] | None = None) -> dict[str, UnitCost]:
    """{operation: UnitCost} in seconds per unit on this host, unscaled (median over `repeats`).

    `ops` restricts the set (default: every non-rendering operation of the vocabulary);
    `record_bytes` is the migrating-primitive record the buffer copy moves.
    """
    if repeats < 3:
        raise ValueError("repeats must be >= 3 (a median and quartiles need them)")
    ops = MEASURED_OPS if ops is None else tuple(ops)
    unknown = sorted(set(ops) - set(MEASURED_OPS))
    if unknown:
        raise ValueError(f"no micro-benchmark for: {', '.join(unknown)}")
    kernels = _kernels(np.random.default_rng(seed), int(record_bytes))
    out = {}
    with one_thread():
        for op in ops:
            if progress:
                progress(op)
            out[op] = kernels[op](repeats)
    return out


def host_cpu() -> str:
    """CPU model name from /proc/cpuinfo (or the platform's processor string)."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    import platform
    return platform.processor() or "unknown"


# ---- the render fit (shared by `sortfirst calibrate` and `calibrate --host`) ---------------------
def regression_samples(scene, n: int, repeat: int, seed: int, on_region=None, transfer=None):
    """(n, 3) true counts and (n,) best single-thread render seconds of random rectangles, rendered
    with `transfer` (default: a constant opacity; the MPI frame's calibration passes the dataset's own)."""
    import numpy as np

    from sortfirst.algorithms.render.renderer import render
    from sortfirst.algorithms.render.transfer_function import constant
    W, H = scene.width, scene.height
    tf = constant(1.0) if transfer is None else transfer
    bb = scene.bboxes
    render(scene, tf, region=(0, 0, 7, 7), triangles=np.arange(min(scene.B, 10)), threads=1)  # compile
    rng = np.random.default_rng(seed)
    X, t = [], []
    for i in range(n):
        if i == 0:
            x0, y0, x1, y1 = 0, 0, W - 1, H - 1
        else:  # log-uniform sides so that wide, tall, small and large regions all occur
            w = int(np.exp(rng.uniform(np.log(4), np.log(W))))
            h = int(np.exp(rng.uniform(np.log(4), np.log(H))))
            x0, y0 = int(rng.integers(0, W - w + 1)), int(rng.integers(0, H - h + 1))
            x1, y1 = x0 + w - 1, y0 + h - 1
        idx = np.flatnonzero((bb[:, 0] <= x1) & (bb[:, 2] >= x0) & (bb[:, 1] <= y1) & (bb[:, 3] >= y0))
        best = np.inf
        for _ in range(repeat):  # process CPU time (one thread renders): preemption not counted
            c0 = cpu_clock()
            r = render(scene, tf, region=(x0, y0, x1, y1), triangles=idx, threads=1)
            best = min(best, cpu_clock() - c0)
        X.append((r.N_T, r.N_S, r.N_P))
        t.append(best)
        if on_region is not None:
            on_region(1, f"region {x1 - x0 + 1}x{y1 - y0 + 1}")
    return np.array(X, dtype=np.float64), np.array(t)


def estimate_alphas(X, t) -> dict[str, float]:
    """Eq. 1's alphas relative to alpha_T, estimated as the paper estimated its own: a least-squares
    fit of measured region times t = c0 + a_T N_T + a_S N_S + a_P N_P (non-negative, on relative
    residuals as `sortfirst calibrate` fits them; an unweighted fit lets the full-screen regions
    decide and can give a negative alpha). What the weighted partitioner is given; the simulator
    charges the cost table's frozen split instead."""
    import numpy as np
    t = np.asarray(t, dtype=np.float64)
    A = np.column_stack([np.ones(len(t)), np.asarray(X, dtype=np.float64)])
    w = 1.0 / np.maximum(t, 1e-9)
    a = nnls(A * w[:, None], t * w, keep=1)[1:]
    if a[0] <= 0:
        raise InputError("calibration: no fit of the region times with alpha_T > 0; time more regions")
    return {"alpha_T": 1.0, "alpha_S": float(a[1] / a[0]), "alpha_P": float(a[2] / a[0])}
