"""The scanline kernel of Challinger's DVR algorithm (Section 2), in numba.

Per scanline j (center yc = j + 0.5) of a block of rows:
  1. the active-primitive list is updated incrementally: triangles whose last scanline has passed
     are dropped, the y-bucket of row j is appended;
  2. each active triangle yields one span [xl, xr) from its two active edges (raster.span_at: the
     shared coverage rule), clipped to its box and cut by the region's runs into pieces, each
     pushed into the x-bucket of its first pixel (a linked list per column);
  3. along the scanline the active span list is kept in depth order: spans of the pixel's x-bucket
     are inserted, spans that ended are deleted, the z-intersections are re-evaluated and an
     insertion sort (near-linear: depth order changes little from pixel to pixel) restores the
     order by (z, triangle id). The id tie-break makes the order a total one, so the same set of
     spans gives the same order whatever subset of triangles a region holds;
  4. every consecutive pair of the list of which at least one face is interior bounds a cell (the
     paper's rule); so does a pair of two exterior faces when an odd number of exterior faces lie
     at or before the first (a tetrahedron entered and left through two boundary faces, at the
     mesh's edges and corners, which the paper's rule misses); otherwise the pair is a gap outside
     the mesh (non-convex grids, or coincident boundary faces inside the volume). A cell is
     sampled at the mid-point (scalar = mean of the two face-interpolated values, exact for linear
     tetrahedra, or 3D inverse-distance over the faces' corners), alpha = 1 - exp(-tau(s) dz), and
     composited front to back in premultiplied RGBA.
     The parity is exact in floating point: with canonical edge crossings and half-open spans every
     pixel center is covered by an even number of faces of any closed surface (the boundary).
Counts: spans after clipping (pieces) and pixels rasterized (span-pixel fragments) per block.
"""
from __future__ import annotations

import math

from sortfirst.algorithms import jit_cache  # noqa: F401 (numba's cache folder, set before any kernel)
import numba as nb
import numpy as np

from sortfirst.algorithms.scene.raster import first_row, last_row, span_at
from sortfirst.algorithms.render.prep import SHI, SLO, SX, SY, S0, X0, Y0, ZHI, ZLO, ZX, ZY, Z0


@nb.njit(cache=True, inline="always")
def _bracket(knots, s):
    """(lo, hi, w): s lies between knots[lo] and knots[hi] at fraction w; ends clamp."""
    n = knots.shape[0]
    if n == 1 or s <= knots[0]:
        return 0, 0, 0.0
    if s >= knots[n - 1]:
        return n - 1, n - 1, 0.0
    lo, hi = 0, n - 1
    while hi - lo > 1:  # invariant: knots[lo] <= s < knots[hi]
        mid = (lo + hi) >> 1
        if knots[mid] <= s:
            lo = mid
        else:
            hi = mid
    return lo, hi, (s - knots[lo]) / (knots[hi] - knots[lo])


@nb.njit(cache=True, inline="always")
def _bracket_grid(knots, kgrid, g0, ginv, s):
    """_bracket's result, found from a uniform grid over the knots (kgrid[c]: the interval at the
    left edge of cell c) and a short scan: O(1), no unpredictable branches of a binary search."""
    n = knots.shape[0]
    if n == 1 or s <= knots[0]:
        return 0, 0, 0.0
    if s >= knots[n - 1]:
        return n - 1, n - 1, 0.0
    c = int((s - g0) * ginv)
    c = min(max(c, 0), kgrid.shape[0] - 1)
    lo = kgrid[c]
    while lo > 0 and knots[lo] > s:
        lo -= 1
    while knots[lo + 1] <= s:
        lo += 1
    return lo, lo + 1, (s - knots[lo]) / (knots[lo + 1] - knots[lo])


@nb.njit(cache=True, inline="always")
def _idw_scalar(ord3, t1, t2, vx, vy, vz, vs, xc, yc, zm, zscale):
    """3D inverse-distance interpolation of the scalar at (xc, yc, zm) over the corners of the
    entry and exit faces (each distinct vertex once); depth scaled to pixels by zscale."""
    num = 0.0
    den = 0.0
    for k in range(6):
        v = ord3[t1, k] if k < 3 else ord3[t2, k - 3]
        if k >= 3 and (v == ord3[t1, 0] or v == ord3[t1, 1] or v == ord3[t1, 2]):
            continue
        dx, dy, dz = vx[v] - xc, vy[v] - yc, (vz[v] - zm) * zscale
        d = math.sqrt(dx * dx + dy * dy + dz * dz)
        if d == 0.0:
            return vs[v]
        num += vs[v] / d
        den += 1.0 / d
    return num / den


# Columns of a span record (one row of 16 float64: ids and flags are exact in float64).
RZ, RS, ZROW, ZXC, SROW, SXC, RX0, RZLO, RZHI, RSLO, RSHI, RG, RINT, REND, RQ = range(15)
NREC = 16


@nb.njit(cache=True, inline="always")
def _eval(rec, k, xc):
    """z-intersection and face scalar of span record k at pixel center xc, clamped to its triangle.
    Evaluated from the span's row constants, never incrementally: a function of (triangle, pixel)."""
    dx = xc - rec[k, RX0]
    z = rec[k, ZROW] + rec[k, ZXC] * dx
    s = rec[k, SROW] + rec[k, SXC] * dx
    rec[k, RZ] = min(max(z, rec[k, RZLO]), rec[k, RZHI])
    rec[k, RS] = min(max(s, rec[k, RSLO]), rec[k, RSHI])


@nb.njit(cache=True, inline="always")
def _before(a, i, b, k):
    """Total depth order of record a[i] against b[k]: by z, ties by triangle id."""
    return a[i, RZ] < b[k, RZ] or (a[i, RZ] == b[k, RZ] and a[i, RG] < b[k, RG])


@nb.njit(cache=True, inline="always")
def _copy(dst, k, src, i):
    for c in range(NREC):
        dst[k, c] = src[i, c]


@nb.njit(cache=True, inline="always")
def _perm_before(nw, p, q):
    return nw[p, RZ] < nw[q, RZ] or (nw[p, RZ] == nw[q, RZ] and nw[p, RG] < nw[q, RG])


@nb.njit(cache=True)
def _sort_perm(nw, m, perm, tmp):
    """perm[0:m] = order of the records nw[0:m] by depth: insertion sort on runs of 16, then
    bottom-up merges (the spans entering at one pixel can be many, in no particular order)."""
    for k in range(m):
        perm[k] = k
    for lo in range(0, m, 16):
        hi = min(lo + 16, m)
        for k in range(lo + 1, hi):
            e = perm[k]
            j = k - 1
            while j >= lo and _perm_before(nw, e, perm[j]):
                perm[j + 1] = perm[j]
                j -= 1
            perm[j + 1] = e
    width = 16
    src, dst = perm, tmp
    swapped = False
    while width < m:
        for lo in range(0, m, 2 * width):
            mid = min(lo + width, m)
            hi = min(lo + 2 * width, m)
            a, b = lo, mid
            for k in range(lo, hi):
                if b >= hi or (a < mid and not _perm_before(nw, src[b], src[a])):
                    dst[k] = src[a]
                    a += 1
                else:
                    dst[k] = src[b]
                    b += 1
        src, dst = dst, src
        swapped = not swapped
        width *= 2
    if swapped:
        for k in range(m):
            perm[k] = tmp[k]


@nb.njit(cache=True)
def render_block(ja, jb, ybo, ybp, row_lo, r1, ord3, geo, gid, inter, bx0, bx1,
                 vx, vy, vz, vs, rptr, run_a, run_b, ry0,
                 knots, table, kgrid, g0, ginv, ert, idw, zscale, image, cnt):
    """Render rows ja..jb of a region. cnt[0] += spans (pieces), cnt[1] += pixels rasterized."""
    n = r1.shape[0]
    width = image.shape[1]
    act_tri = np.empty(max(n, 1), dtype=np.int64)
    nact = 0
    # active list at the block's first row: triangles started earlier and still running
    for p in range(ybp[ja - row_lo]):
        q = ybo[p]
        if r1[q] >= ja:
            act_tri[nact] = q
            nact += 1
    cap = 64
    pc = np.empty((cap, NREC))      # the row's span pieces (x-bucket entries)
    nxt = np.empty(cap, np.int64)   # x-bucket linked lists
    act = np.empty((cap, NREC))     # active span list, in depth order
    nw = np.empty((cap, NREC))      # spans entering at the current pixel
    perm = np.empty(cap, np.int64)
    perm2 = np.empty(cap, np.int64)
    tmp = np.empty((1, NREC))
    head = np.full(width, -1, dtype=np.int64)
    xs = np.empty(3)
    ys = np.empty(3)
    n_spans = 0
    n_pix = 0
    for j in range(ja, jb + 1):
        # 1. active primitive list: drop finished triangles, append the y-bucket of row j
        w = 0
        for k in range(nact):
            q = act_tri[k]
            if r1[q] >= j:
                act_tri[w] = q
                w += 1
        nact = w
        for p in range(ybp[j - row_lo], ybp[j - row_lo + 1]):
            act_tri[nact] = ybo[p]
            nact += 1
        r_lo, r_hi = rptr[j - ry0], rptr[j - ry0 + 1]
        if r_hi == r_lo or nact == 0:
            continue
        need = nact * (r_hi - r_lo)
        if need > cap:  # scratch holds one row only: reallocate, nothing to copy
            cap = max(need, 2 * cap)
            pc = np.empty((cap, NREC))
            nxt = np.empty(cap, np.int64)
            act = np.empty((cap, NREC))
            nw = np.empty((cap, NREC))
            perm = np.empty(cap, np.int64)
            perm2 = np.empty(cap, np.int64)
        # 2. one span per active triangle, clipped to the region's runs, into the x-bucket
        yc = j + 0.5
        npc = 0
        xmin_row = width
        xmax_row = -1
        for k in range(nact):
            q = act_tri[k]
            for m in range(3):
                xs[m] = vx[ord3[q, m]]
                ys[m] = vy[ord3[q, m]]
            xl, xr = span_at(xs, ys, 0, 1, 2, yc)
            if not (xl == xl and xr == xr):
                continue
            # clamp before rounding: huge coordinates must not overflow the integer conversion
            a = max(first_row(max(xl, bx0[q] - 1.0)), bx0[q])
            b = min(last_row(min(xr, bx1[q] + 2.0)), bx1[q])
            if b < a:
                continue
            g = geo[q]
            zrow = g[Z0] + g[ZY] * (yc - g[Y0])
            srow = g[S0] + g[SY] * (yc - g[Y0])
            for r in range(r_lo, r_hi):
                if run_b[r] < a:
                    continue
                if run_a[r] > b:
                    break
                pa = max(a, run_a[r])
                pb = min(b, run_b[r])
                f = pc[npc]
                f[ZROW] = zrow
                f[ZXC] = g[ZX]
                f[SROW] = srow
                f[SXC] = g[SX]
                f[RX0] = g[X0]
                f[RZLO] = g[ZLO]
                f[RZHI] = g[ZHI]
                f[RSLO] = g[SLO]
                f[RSHI] = g[SHI]
                f[RG] = gid[q]
                f[RINT] = 1.0 if inter[q] else 0.0
                f[REND] = pb
                f[RQ] = q
                nxt[npc] = head[pa]
                head[pa] = npc
                npc += 1
                n_pix += pb - pa + 1
                xmin_row = min(xmin_row, pa)
                xmax_row = max(xmax_row, pb)
        n_spans += npc
        # 3. march along the scanline with the depth-sorted active span list
        nspan = 0
        for i in range(xmin_row, xmax_row + 1):
            if nspan == 0 and head[i] == -1:
                continue
            xc = i + 0.5
            w = 0
            zprev = -np.inf
            gprev = -1.0
            for k in range(nspan):  # delete ended spans, re-evaluate the others, keep the order
                if act[k, REND] < i:
                    continue
                if w != k:
                    _copy(act, w, act, k)
                _eval(act, w, xc)
                z = act[w, RZ]
                g = act[w, RG]
                if z < zprev or (z == zprev and g < gprev):
                    # two faces crossed in depth since the last pixel (rare): move it back;
                    # the list's maximum, zprev, is unchanged
                    _copy(tmp, 0, act, w)
                    m = w - 1
                    while m >= 0 and _before(tmp, 0, act, m):
                        _copy(act, m + 1, act, m)
                        m -= 1
                    _copy(act, m + 1, tmp, 0)
                else:
                    zprev = z
                    gprev = g
                w += 1
            nspan = w
            # spans of this pixel's x-bucket: evaluated, sorted, merged in from the back
            m = 0
            e = head[i]
            head[i] = -1
            while e != -1:
                _copy(nw, m, pc, e)
                _eval(nw, m, xc)
                m += 1
                e = nxt[e]
            if m > 0:
                _sort_perm(nw, m, perm, perm2)
                a_ = nspan - 1
                b_ = m - 1
                for k in range(nspan + m - 1, -1, -1):
                    if a_ >= 0 and _before(nw, perm[b_], act, a_):
                        _copy(act, k, act, a_)
                        a_ -= 1
                    else:
                        _copy(act, k, nw, perm[b_])
                        b_ -= 1
                        if b_ < 0:
                            break
                nspan += m
            # 4. mid-point sample of every cell between consecutive faces, front to back
            A = 0.0
            R = 0.0
            G = 0.0
            Bc = 0.0
            ext_odd = False
            for k in range(nspan - 1):
                in1 = act[k, RINT] != 0.0
                in2 = act[k + 1, RINT] != 0.0
                if not in1:
                    ext_odd = not ext_odd
                if not (in1 or in2 or ext_odd):
                    continue
                dz = act[k + 1, RZ] - act[k, RZ]
                if dz <= 0.0:
                    continue
                if idw:
                    s = _idw_scalar(ord3, int(act[k, RQ]), int(act[k + 1, RQ]), vx, vy, vz, vs,
                                    xc, yc, 0.5 * (act[k, RZ] + act[k + 1, RZ]), zscale)
                else:
                    s = 0.5 * (act[k, RS] + act[k + 1, RS])
                lo, hi, f = _bracket_grid(knots, kgrid, g0, ginv, s)
                tv = table[lo, 3] + f * (table[hi, 3] - table[lo, 3])
                if tv <= 0.0:
                    continue
                al = -math.expm1(-tv * dz)
                wgt = (1.0 - A) * al
                R += wgt * (table[lo, 0] + f * (table[hi, 0] - table[lo, 0]))
                G += wgt * (table[lo, 1] + f * (table[hi, 1] - table[lo, 1]))
                Bc += wgt * (table[lo, 2] + f * (table[hi, 2] - table[lo, 2]))
                A += wgt
                if A >= ert:
                    break
            image[j, i, 0] = R
            image[j, i, 1] = G
            image[j, i, 2] = Bc
            image[j, i, 3] = A
    cnt[0] += n_spans
    cnt[1] += n_pix


@nb.njit(cache=True, parallel=True)
def render_blocks_parallel(blocks, ybo, ybp, row_lo, r1, ord3, geo, gid, inter, bx0, bx1,
                           vx, vy, vz, vs, rptr, run_a, run_b, ry0,
                           knots, table, kgrid, g0, ginv, ert, idw, zscale, image):
    """Blocks of rows [blocks[b], blocks[b+1]) rendered by parallel threads (disjoint rows)."""
    nb_ = blocks.shape[0] - 1
    cnt = np.zeros((nb_, 2), dtype=np.int64)
    for b in nb.prange(nb_):
        render_block(blocks[b], blocks[b + 1] - 1, ybo, ybp, row_lo, r1, ord3, geo, gid, inter,
                     bx0, bx1, vx, vy, vz, vs, rptr, run_a, run_b, ry0,
                     knots, table, kgrid, g0, ginv, ert, idw, zscale, image, cnt[b])
    return cnt
