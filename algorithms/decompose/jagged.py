"""Jagged decompositions (Section 6.2.2): HJD (1D arrays, recursive bisection), OJD-I and OJD-E
(2D arrays, probe-based optimal jagged partition on the IAH SAT / the exact model).

P = p x q (`stripes.grid_shape`): p horizontal stripes, each cut independently into q vertical
stripes; regions k = q r + c, classified with IMY and IMX^r (Section 7.3). ``transposed=True``
cuts the other way: p vertical stripes first, each cut into q horizontal pieces (region
k = q c + r, c the vertical stripe). More processors than lines: trailing stripes are empty (load 0).
"""
from __future__ import annotations

import time

import numpy as np

from sortfirst.algorithms.partition import ccp
from sortfirst.algorithms.workload import empty_lines
from sortfirst.algorithms.partition import jagged as jk
from sortfirst.algorithms.classify.inverse import PRIMITIVE_BYTES, classify_jagged, inverse_map, loads_of, redistribution_steps
from sortfirst.algorithms.workload.context import WorkloadContext
from sortfirst.algorithms.decompose.result import Decomposition
from sortfirst.algorithms.decompose.stripes import array_steps, check_grid, jagged_owner, jagged_rects, subdivision_counts, transpose_rects, mesh_grid_setup
from sortfirst.core.workcounts import WorkLog
from sortfirst.algorithms.workload.arrays_2d import IAH_SCALE, Exact2D, IAH2D


def finish_jagged(ctx: WorkloadContext, P: int, name: str, n: int | None, outer_px: np.ndarray,
                  inner_px: np.ndarray, transposed: bool, work: WorkLog, home: np.ndarray,
                  item_bytes: int, extra: dict) -> Decomposition:
    """Classification, owner map, rectangles and loads of a jagged layout given in pixel cuts:
    outer (p+1,) along y (x if transposed), inner (p, q+1) along the other dimension."""
    p, q = inner_px.shape[0], inner_px.shape[1] - 1
    W, H = ctx.width, ctx.height
    im_outer = inverse_map(outer_px)
    im_inner = np.stack([inverse_map(inner_px[r]) for r in range(p)])  # p small arrays
    indptr, indices, lookups = classify_jagged(ctx.boxes, im_outer, im_inner, q, transposed)
    redistribution_steps(work, home, indptr, indices, lookups, item_bytes, "classify:jagged")
    owner = jagged_owner(im_outer, im_inner, q)
    rects = jagged_rects(outer_px, inner_px)
    if transposed:
        owner, rects = np.ascontiguousarray(owner.T), transpose_rects(rects)
    extra = dict(extra, outer_cuts=outer_px.tolist(), inner_cuts=inner_px.tolist(),
                 orientation="transposed" if transposed else "horizontal")
    return Decomposition(name, P, n, owner, loads_of(indices, P), indptr, indices, work, rects=rects,
                         grid=(p, q), extra=extra)


# ---- HJD --------------------------------------------------------------------------------------
def hjd(ctx: WorkloadContext, P: int, mesh: int | None = None, seed: int = 0, grid=None,
        transposed: bool = False, distribution: str = "block", item_bytes: int = PRIMITIVE_BYTES,
        **options) -> Decomposition:
    """Heuristic Jagged Decomposition: recursive bisection of the scanlines into p stripes (YS/YE),
    then of each stripe's columns into q (its own XS/XE arrays), at pixel resolution."""
    t0 = time.perf_counter()
    p, q = check_grid(P, grid)
    home = ctx.home_for(P, distribution, seed)
    work = WorkLog(P)
    t_ctx = ctx if not transposed else _transposed_context(ctx)
    M, N = t_ctx.height, t_ctx.width
    array_steps(work, t_ctx.fill_work("rows", P, home), "YS/YE", "fill:rows")
    ts = time.perf_counter()
    F, G = t_ctx.row_chain()
    rows = ccp.rb_heuristic(F, G, p)
    t_sub = time.perf_counter() - ts
    work.compute("T_S", "rb CCP on scanlines (replicated)", kernel="subdivide:HJD", **subdivision_counts(rows))
    arrays, inc = t_ctx.stripe_cols(rows.cuts)
    n_arr = 5 if ctx.model.weighted else 2  # XS, XE (+ span starts/ends, pixel density)
    work.compute("T_WL", "XS^r/XE^r of every stripe", kernel="fill:stripe_cols", array_inc=t_ctx.per_processor(inc, home, P),
                 psum_add=n_arr * p * N, boxes=np.bincount(home, minlength=P)[:P])
    work.global_sum("T_GS", n_arr * p * N, label="XS^r/XE^r")
    ts = time.perf_counter()
    inner = np.empty((p, q + 1), np.int64)
    per_stripe = []
    for r in range(p):  # p stripes, each one CCP call
        Fr, Gr = arrays[r].chain(ctx.model)
        res = ccp.rb_heuristic(Fr, Gr, q)
        inner[r] = res.cuts
        per_stripe.append(subdivision_counts(res))
    t_sub += time.perf_counter() - ts
    # the stripes are cut in parallel: processor k works on stripe k // q, then all gather the cuts
    stripe_of = np.arange(P) // q
    work.compute("T_S", "rb CCP of each stripe's columns (one stripe per processor group)", kernel="subdivide:HJD",
                 **{op: np.array([per_stripe[r][op] for r in stripe_of], np.int64) for op in per_stripe[0]})
    work.all_gather("T_S", np.where(np.arange(P) % q == 0, q - 1, 0), label="stripe cuts")
    d = finish_jagged(ctx, P, "HJD", None, rows.cuts, inner, transposed, work, home, item_bytes,
                      {"subdivision_seconds": t_sub})
    d.seconds = time.perf_counter() - t0
    return d


def _transposed_context(ctx: WorkloadContext) -> WorkloadContext:
    """The same boxes with x and y swapped (for the transposed jagged orientation of HJD).

    Note: under the weighted model the transposed arrays treat columns as the span direction; this
    orientation is an option beyond the paper (which only cuts horizontal stripes first)."""
    return ctx.cached("jagged.transposed", lambda: WorkloadContext(
        ctx.boxes[:, [1, 0, 3, 2]], ctx.height, ctx.width, ctx.model, home=ctx.home, source=ctx.source, total=ctx.total))


# ---- OJD --------------------------------------------------------------------------------------
def exact_oracle(ex: Exact2D, model) -> tuple[np.ndarray, np.ndarray, bool]:
    """(A, c, integral) of the exact model under the workload model."""
    aT, aS, aP = model.coeffs()
    z = np.zeros_like(ex.SXY)
    A = np.stack([ex.SXY, ex.EXY, ex.EX, ex.EY,
                  ex.SS if ex.SS is not None else z, ex.SE if ex.SE is not None else z,
                  ex.PIX if ex.PIX is not None else z]).astype(np.float64)
    c = np.array([aT, aS if ex.SS is not None else 0.0, aP if ex.PIX is not None else 0.0])
    return A, c, not model.weighted


def iah_oracle(iah: IAH2D, model) -> tuple[np.ndarray, np.ndarray, bool]:
    """(A, c, integral): the IAH SAT in A[6]. The count model keeps the exact fixed-point SAT
    (integers in units of 2**-32, exact in float64 below 2**53); the weighted one the combined SAT."""
    n1 = iah.T_sat.shape[0]
    A = np.zeros((7, n1, n1))
    if model.weighted:
        A[6] = iah.sat
        return A, np.array([0.0, 0.0, 1.0]), False
    A[6] = iah.T_sat
    integral = bool(iah.T_sat[-1, -1] < 2 ** 53)
    return A, np.array([0.0, 0.0, 1.0]), integral


def optimal_jagged(A: np.ndarray, c: np.ndarray, n: int, p: int, q: int, transposed: bool,
                   integral: bool) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    """(bottleneck, outer cuts (p+1,), inner cuts (p, q+1), stats) in mesh cells."""
    st = np.zeros(4, np.int64)
    o = 1 if transposed else 0
    L = jk.ojd_kernel(A, c, o, n, n, p, q, integral, st)
    oc, ic, ok = jk.jagged_cuts(A, c, o, n, n, p, q, L, st)
    if not ok:
        raise AssertionError(f"OJD: bottleneck {L} not feasible")
    oc = ccp._spread(oc, n)
    for r in range(p):
        if oc[r + 1] > oc[r]:
            ic[r] = ccp._spread(ic[r], n)
    return L, oc, ic, st


def _ojd(ctx: WorkloadContext, P: int, mesh: int | None, name: str, exact: bool, seed: int, grid,
         transposed: bool, distribution: str, item_bytes: int) -> Decomposition:
    t0 = time.perf_counter()
    n, p, q, home, work, m = mesh_grid_setup(ctx, P, mesh, grid, distribution, seed)
    if exact:
        array_steps(work, ctx.fill_work("exact", P, home, n), "SXY/EXY/EX/EY", "fill:exact")
    else:
        array_steps(work, ctx.fill_work("iah", P, home, n), "IAH SAT", "fill:iah")
    build = exact_oracle if exact else iah_oracle
    on = empty_lines.enabled()  # mesh rows/columns no box touches dropped: the same cuts (empty_lines.py)
    if on:
        A, c, integral, lines = empty_lines.oracle(ctx, n, exact, build)
    else:
        A, c, integral = build(ctx.exact_2d(n) if exact else ctx.iah(n), ctx.model)
    ts = time.perf_counter()
    if on:
        L, oc, ic, st = empty_lines.optimal_jagged(A, c, n, p, q, transposed, integral, lines)
    else:
        L, oc, ic, st = optimal_jagged(A, c, n, p, q, transposed, integral)
    t_sub = time.perf_counter() - ts
    work.compute("T_S", "probe-based optimal jagged partition (replicated)", kernel=f"subdivide:{name}",
                 wl_query=int(st[jk.EVALS]), search_step=int(st[jk.STEPS]), probe=int(st[jk.PROBES]))
    outer_starts = m.col_start() if transposed else m.row_start()
    inner_starts = m.row_start() if transposed else m.col_start()
    bottleneck = L / IAH_SCALE if (not exact and not ctx.model.weighted) else L
    d = finish_jagged(ctx, P, name, n, outer_starts[oc], inner_starts[ic], transposed, work, home,
                      item_bytes, {"subdivision_seconds": t_sub, "bottleneck_model": float(bottleneck),
                                   "bisection_iterations": int(st[jk.ITERS])})
    d.seconds = time.perf_counter() - t0
    return d


def ojd_e(ctx: WorkloadContext, P: int, mesh: int | None = None, seed: int = 0, grid=None,
          transposed: bool = False, distribution: str = "block", item_bytes: int = PRIMITIVE_BYTES,
          **options) -> Decomposition:
    """Optimal Jagged Decomposition on the exact model (O(1) Eq. 4 rectangle counts)."""
    return _ojd(ctx, P, mesh, "OJD-E", True, seed, grid, transposed, distribution, item_bytes)


def ojd_i(ctx: WorkloadContext, P: int, mesh: int | None = None, seed: int = 0, grid=None,
          transposed: bool = False, distribution: str = "block", item_bytes: int = PRIMITIVE_BYTES,
          **options) -> Decomposition:
    """Optimal Jagged Decomposition on the IAH summed-area table (Eq. 3)."""
    return _ojd(ctx, P, mesh, "OJD-I", False, seed, grid, transposed, distribution, item_bytes)
