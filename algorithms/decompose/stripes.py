"""Shared pieces of the stripe-based decompositions (HHD, OHD, HJD, OJD-I, OJD-E, RD): processor
grids, stripe cuts -> rectangles and owner maps, and the work-log steps of the array phases.

A jagged layout is p horizontal stripes (row cuts, (p+1,) pixel rows) each split into q vertical
stripes (column cuts, (p, q+1) pixel columns); rectilinear = jagged with equal column cuts in every
stripe; 1D = jagged with q = 1. Region k = q r + c.
"""
from __future__ import annotations

import math

import numpy as np

from sortfirst.algorithms.catalog import default_mesh
from sortfirst.algorithms.partition.ccp import CCPResult
from sortfirst.core.workcounts import WorkLog


def grid_shape(P: int) -> tuple[int, int]:
    """P = p x q with p <= q as close as possible: p = the largest divisor of P <= sqrt(P).

    A prime P gives 1 x P (one horizontal stripe of P vertical stripes: the 2D schemes degenerate
    to a vertical 1D decomposition). Pass ``grid=(p, q)`` to an algorithm to override.
    """
    p = max(d for d in range(1, math.isqrt(P) + 1) if P % d == 0)
    return p, P // p


def check_grid(P: int, grid) -> tuple[int, int]:
    from sortfirst.core.errors import InputError
    if grid is None:
        return grid_shape(P)
    p, q = (int(g) for g in grid)
    if p < 1 or q < 1 or p * q != P:
        raise InputError(f"grid={grid!r}: p x q must equal P={P} with p, q >= 1")
    return p, q


def mesh_grid_setup(ctx, P: int, mesh, grid, distribution: str, seed: int):
    """What every p x q mesh decomposition starts from: (n, p, q, home, work log, coarse mesh)."""
    from sortfirst.core.workcounts import WorkLog
    n = int(mesh) if mesh is not None else default_mesh(ctx.width, ctx.height)
    p, q = check_grid(P, grid)
    return n, p, q, ctx.home_for(P, distribution, seed), WorkLog(P), ctx.mesh(n)


def jagged_rects(row_cuts: np.ndarray, col_cuts: np.ndarray) -> np.ndarray:
    """(p q, 4) inclusive pixel rectangles [x0, y0, x1, y1] (empty stripes give x1 < x0 or y1 < y0)."""
    row_cuts = np.asarray(row_cuts, dtype=np.int64)
    col_cuts = np.atleast_2d(np.asarray(col_cuts, dtype=np.int64))
    p, q = col_cuts.shape[0], col_cuts.shape[1] - 1
    r = np.repeat(np.arange(p), q)
    c = np.tile(np.arange(q), p)
    return np.stack([col_cuts[r, c], row_cuts[r], col_cuts[r, c + 1] - 1, row_cuts[r + 1] - 1], axis=1)


def jagged_owner(imy: np.ndarray, imx_r: np.ndarray, q: int) -> np.ndarray:
    """(H, W) int32 owner map: owner[y, x] = q IMY[y] + IMX^{IMY[y]}[x]."""
    imx_r = np.atleast_2d(imx_r)
    return (q * imy[:, None].astype(np.int32) + imx_r[imy]).astype(np.int32)


def transpose_rects(rects: np.ndarray) -> np.ndarray:
    return np.asarray(rects)[:, [1, 0, 3, 2]]


def array_steps(work: WorkLog, fill: dict, label: str, kernel: str = "") -> None:
    """T_WL (local fill + prefix sums, by `kernel`) and T_GS (global sum of the arrays' words)."""
    work.compute("T_WL", label, kernel=kernel, boxes=fill.get("boxes"), array_inc=fill["array_inc"],
                 psum_add=fill["psum_add"])
    work.global_sum("T_GS", fill["words"], label=label)


def subdivision_counts(*results: CCPResult) -> dict[str, int]:
    """Replicated subdivision work of one or more CCP runs, in vocabulary names."""
    return {"wl_query": sum(r.evals for r in results), "search_step": sum(r.steps for r in results),
            "probe": sum(r.probes for r in results)}
