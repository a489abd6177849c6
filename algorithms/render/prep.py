"""Per-triangle set-up of the scanline renderer: vertex order, scanline range, depth and scalar planes.

Depth z and scalar s are linear on a triangle. They are evaluated at a pixel center directly from
the triangle's plane, z = z0 + dz/dx (xc - x0) + dz/dy (yc - y0) about its first vertex, rather than
by adding dz/dx pixel after pixel: the value is then a function of (triangle, pixel) alone, so a
span clipped to a region yields bit-identical samples to the unclipped one (the sort-first
invariant), and rounding does not accumulate along long spans. Values are clamped to the triangle's
own range, which keeps nearly edge-on triangles (tiny projected area, huge gradients) sane.
"""
from __future__ import annotations

from sortfirst.algorithms import jit_cache  # noqa: F401 (numba's cache folder, set before any kernel)
import numba as nb
import numpy as np

from sortfirst.algorithms.scene.raster import first_row, last_row, sort3_by_y

# Columns of the per-triangle plane table `geo`.
X0, Y0, Z0, ZX, ZY, S0, SX, SY, ZLO, ZHI, SLO, SHI = range(12)
NGEO = 12


@nb.njit(cache=True)
def prepare(vx, vy, vz, vs, tris, bboxes, sub, row_lo, row_hi):
    """For the triangles `sub` (indices into tris): sorted vertex ids (n, 3), first and last
    scanline (clipped to the box and to rows row_lo..row_hi; r1 < r0 when none), and `geo`."""
    n = sub.shape[0]
    ord3 = np.empty((n, 3), dtype=np.int64)
    r0 = np.empty(n, dtype=np.int64)
    r1 = np.empty(n, dtype=np.int64)
    geo = np.empty((n, NGEO), dtype=np.float64)
    x = np.empty(3)
    y = np.empty(3)
    for q in range(n):
        t = sub[q]
        v = tris[t]
        for k in range(3):
            x[k] = vx[v[k]]
            y[k] = vy[v[k]]
        i0, i1, i2 = sort3_by_y(x, y)
        a, b, c = v[i0], v[i1], v[i2]
        ord3[q, 0] = a
        ord3[q, 1] = b
        ord3[q, 2] = c
        r0[q] = max(max(first_row(vy[a]), bboxes[t, 1]), row_lo)
        r1[q] = min(min(last_row(vy[c]), bboxes[t, 3]), row_hi)
        ex1, ey1 = vx[b] - vx[a], vy[b] - vy[a]
        ex2, ey2 = vx[c] - vx[a], vy[c] - vy[a]
        det = ex1 * ey2 - ey1 * ex2
        dz1, dz2 = vz[b] - vz[a], vz[c] - vz[a]
        ds1, ds2 = vs[b] - vs[a], vs[c] - vs[a]
        g = geo[q]
        g[X0], g[Y0], g[Z0], g[S0] = vx[a], vy[a], vz[a], vs[a]
        if det != 0.0 and np.isfinite(det):
            inv = 1.0 / det
            g[ZX] = (dz1 * ey2 - dz2 * ey1) * inv
            g[ZY] = (dz2 * ex1 - dz1 * ex2) * inv
            g[SX] = (ds1 * ey2 - ds2 * ey1) * inv
            g[SY] = (ds2 * ex1 - ds1 * ex2) * inv
        else:  # no area: covers no pixel center in exact arithmetic; clamps bound any stray sample
            g[ZX] = g[ZY] = g[SX] = g[SY] = 0.0
        g[ZLO] = min(vz[a], min(vz[b], vz[c]))
        g[ZHI] = max(vz[a], max(vz[b], vz[c]))
        g[SLO] = min(vs[a], min(vs[b], vs[c]))
        g[SHI] = max(vs[a], max(vs[b], vs[c]))
    return ord3, r0, r1, geo


@nb.njit(cache=True)
def y_buckets(r0, r1, row_lo, row_hi):
    """Counting sort of the triangles by first scanline (the y-bucket): (order, bucket_ptr) with
    the triangles starting on row j at order[bucket_ptr[j-row_lo]:bucket_ptr[j-row_lo+1]].
    Triangles crossing no row of the range are left out."""
    nrows = row_hi - row_lo + 1
    cnt = np.zeros(nrows + 1, dtype=np.int64)
    for q in range(r0.shape[0]):
        if r1[q] >= r0[q]:
            cnt[r0[q] - row_lo + 1] += 1
    for j in range(nrows):
        cnt[j + 1] += cnt[j]
    ptr = cnt.copy()
    fill = cnt[:-1].copy()
    order = np.empty(cnt[nrows], dtype=np.int64)
    for q in range(r0.shape[0]):
        if r1[q] >= r0[q]:
            k = r0[q] - row_lo
            order[fill[k]] = q
            fill[k] += 1
    return order, ptr
