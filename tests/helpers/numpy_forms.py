"""The earlier pure-numpy forms of kernels that now run in numba, kept as test oracles: the
kernels must give the same arrays (values and dtypes) as these on every input."""
from __future__ import annotations

import numpy as np


def expand(start, count):
    """Flatten ranges [start_b, start_b + count_b): (owner row b per item, value, indptr)."""
    count = np.asarray(count, dtype=np.int64)
    indptr = np.zeros(len(count) + 1, dtype=np.int64)
    np.cumsum(count, out=indptr[1:])
    row = np.repeat(np.arange(len(count), dtype=np.int64), count)
    offset = np.arange(indptr[-1], dtype=np.int64) - indptr[:-1][row]
    return row, np.asarray(start, dtype=np.int64)[row] + offset, indptr


def classify_1d(boxes, imy):
    b = np.asarray(boxes, dtype=np.int64)
    r0, r1 = imy[b[:, 1]], imy[b[:, 3]]
    _, k, indptr = expand(r0, r1 - r0 + 1)
    return indptr, k.astype(np.int32), np.full(len(b), 2, np.int64)


def classify_rectilinear(boxes, imy, imx, q):
    b = np.asarray(boxes, dtype=np.int64)
    r0, r1 = imy[b[:, 1]].astype(np.int64), imy[b[:, 3]].astype(np.int64)
    c0, c1 = imx[b[:, 0]].astype(np.int64), imx[b[:, 2]].astype(np.int64)
    wc = c1 - c0 + 1
    row, t, indptr = expand(np.zeros(len(b), np.int64), (r1 - r0 + 1) * wc)
    k = q * (r0[row] + t // wc[row]) + c0[row] + t % wc[row]
    return indptr, k.astype(np.int32), np.full(len(b), 4, np.int64)


def classify_jagged(boxes, imy, imx_r, q):
    b = np.asarray(boxes, dtype=np.int64)
    r0, r1 = imy[b[:, 1]].astype(np.int64), imy[b[:, 3]].astype(np.int64)
    h = r1 - r0 + 1
    box_of, r, _ = expand(r0, h)
    c0 = imx_r[r, b[box_of, 0]].astype(np.int64)
    c1 = imx_r[r, b[box_of, 2]].astype(np.int64)
    pair_of, c, pair_ptr = expand(c0, c1 - c0 + 1)
    k = q * r[pair_of] + c
    per_box = np.bincount(box_of, weights=np.diff(pair_ptr), minlength=len(b)).astype(np.int64)
    indptr = np.zeros(len(b) + 1, dtype=np.int64)
    np.cumsum(per_box, out=indptr[1:])
    return indptr, k.astype(np.int32), 2 * h + 2


def migration(home, indptr, indices, P):
    src = np.repeat(np.asarray(home, dtype=np.int64), np.diff(indptr))
    return np.bincount(src * P + indices, minlength=P * P).reshape(P, P).astype(np.int64)


def per_processor(per_box, home, P):
    return np.bincount(np.asarray(home, dtype=np.int64), weights=per_box, minlength=P).astype(np.int64)


def loads(indices, P):
    return np.bincount(np.asarray(indices, dtype=np.int64), minlength=P).astype(np.int64)


def csr_from_pairs(box, proc, B):
    order = np.lexsort((proc, box))
    indptr = np.zeros(B + 1, dtype=np.int64)
    np.cumsum(np.bincount(box, minlength=B), out=indptr[1:])
    return indptr, np.asarray(proc)[order].astype(np.int32)


def classify_cells(cell_boxes, cell_owner, P):
    """Mesh classification cell by cell: the distinct owners of each box's cells, ascending."""
    cb = np.asarray(cell_boxes, dtype=np.int64).reshape(-1, 4)
    owner = np.asarray(cell_owner)
    rows = [np.unique(owner[r0:r1 + 1, c0:c1 + 1]) for c0, r0, c1, r1 in cb]
    indptr = np.zeros(len(cb) + 1, dtype=np.int64)
    np.cumsum([len(r) for r in rows], out=indptr[1:])
    indices = np.concatenate(rows).astype(np.int32) if rows else np.zeros(0, np.int32)
    cells = (cb[:, 2] - cb[:, 0] + 1) * (cb[:, 3] - cb[:, 1] + 1)
    return indptr, indices, cells


def orb_level(bx, hold_b, hold_p, axis_p, cut_p, is_low, partner, P):
    """One ORB-1D level exchange as numpy passes: (exchanged, dropped, received, held, keep, send)."""
    ax = axis_p[hold_p]
    active = ax >= 0
    cb = bx[hold_b]
    lo_end = np.where(ax == 0, cb[:, 0], cb[:, 1])
    hi_end = np.where(ax == 0, cb[:, 2], cb[:, 3])
    c = cut_p[hold_p]
    meets_low = lo_end <= c
    meets_high = hi_end > c
    low_side = is_low[hold_p]
    send = active & np.where(low_side, meets_high, meets_low)
    keep = ~active | np.where(low_side, meets_low, meets_high)
    dst = partner[hold_p[send]]
    exchanged = np.bincount(hold_p[send] * P + dst, minlength=P * P).reshape(P, P)
    dropped = np.bincount(hold_p[~keep], minlength=P)
    received = np.bincount(dst, minlength=P)
    held = np.bincount(hold_p[active], minlength=P)
    return exchanged, dropped, received, held, keep, send


def range_add(shape, r0, r1, c0, c1, v):
    """Sum over boxes of v on the inclusive cell rectangles [r0..r1] x [c0..c1] of an array."""
    R, C = shape
    if R <= 0 or C <= 0 or len(r0) == 0:
        return np.zeros((max(R, 0), max(C, 0)))
    flat = np.concatenate([r0 * (C + 1) + c0, r0 * (C + 1) + c1 + 1,
                           (r1 + 1) * (C + 1) + c0, (r1 + 1) * (C + 1) + c1 + 1])
    vals = np.concatenate([v, -v, -v, v])
    d = np.bincount(flat, weights=vals, minlength=(R + 1) * (C + 1)).reshape(R + 1, C + 1)
    return np.cumsum(np.cumsum(d, axis=0), axis=1)[:R, :C]


def edge_weights(cell_boxes, n):
    """(horizontal, vertical, tallies) of GPD's edge weights by masked range-adds."""
    cb = np.asarray(cell_boxes, dtype=np.int64)
    c0, r0, c1, r1 = cb[:, 0], cb[:, 1], cb[:, 2], cb[:, 3]
    w = c1 - c0 + 1
    h = r1 - r0 + 1
    hor = (h == 1) & (w > 1)
    ver = (w == 1) & (h > 1)
    gen = (w > 1) & (h > 1)
    inv = np.where(gen, 1.0 / (w * h), 0.0)
    eh = range_add((n, n - 1), r0[hor], r1[hor], c0[hor], c1[hor] - 1, np.ones(int(hor.sum())))
    eh += range_add((n, n - 1), r0[gen], r1[gen], c0[gen], c1[gen] - 1, inv[gen])
    ev = range_add((n - 1, n), r0[ver], r1[ver] - 1, c0[ver], c1[ver], np.ones(int(ver.sum())))
    ev += range_add((n - 1, n), r0[gen], r1[gen] - 1, c0[gen], c1[gen], inv[gen])
    tallies = np.where(hor, w - 1, 0) + np.where(ver, h - 1, 0) + np.where(gen, h * (w - 1) + (h - 1) * w, 0)
    return eh, ev, tallies.astype(np.int64)


def mm_bisect(nodes, mesh, P):
    """medians.mm_bisect with one lexsort per bisection (the earlier form)."""
    from sortfirst.algorithms.partition.medians import MMResult, _best_prefix, _log2c
    cs, rs = mesh.col_start(), mesh.row_start()
    x0 = cs[nodes.rect[:, 0]]
    x1 = cs[nodes.rect[:, 2] + 1]
    y0 = rs[nodes.rect[:, 1]]
    y1 = rs[nodes.rect[:, 3] + 1]
    lo2 = np.stack([2 * x0, 2 * y0])   # doubled pixel coordinates, per axis
    hi2 = np.stack([2 * x1, 2 * y1])
    mid = np.stack([x0 + x1, y0 + y1])
    w = nodes.weight
    res = MMResult(np.zeros(nodes.K, dtype=np.int64))
    stack = [(np.arange(nodes.K, dtype=np.int64), 0, P)]
    while stack:
        idx, p0, g = stack.pop()
        if g == 1 or idx.size <= 1:
            res.node_owner[idx] = p0
            continue
        gL, gR = (g + 1) // 2, g // 2
        width = x1[idx].max() - x0[idx].min()
        height = y1[idx].max() - y0[idx].min()
        axis = 0 if width >= height else 1
        other = 1 - axis
        wi = w[idx]
        if wi.sum() <= 0:
            wi = np.ones(idx.size)
        order = np.lexsort((mid[other][idx], mid[axis][idx]))
        cum = np.cumsum(wi[order])
        # each side keeps at least as many nodes as it has processors when the region can afford
        # it (else at least one): clamping the median's rank makes that always feasible below
        need_lo = min(gL, max(1, idx.size - gR))
        need_hi = min(gR, max(1, idx.size - gL))
        k = int(np.searchsorted(cum, cum[-1] * gL / g, side="left"))
        k = min(max(k, need_lo - 1), idx.size - need_hi)
        m = mid[axis][idx[order[k]]]
        border = (lo2[axis][idx] < m) & (m < hi2[axis][idx])
        low = ~border & (mid[axis][idx] < m)
        high = ~border & ~low
        b_idx = np.nonzero(border)[0]
        b_idx = b_idx[np.lexsort((mid[axis][idx[b_idx]], mid[other][idx[b_idx]]))]
        s = b_idx.size
        n_lo, n_hi = int(low.sum()), int(high.sum())
        t_min = min(max(0, need_lo - n_lo), s)
        t_max = max(min(s, s + n_hi - need_hi), t_min)
        t = _best_prefix(float(wi[low].sum()), float(wi[high].sum()), wi[b_idx], gL, gR, t_min, t_max)
        low[b_idx[:t]] = True
        high = ~low
        res.cell_visits += idx.size
        res.sort_compares += idx.size * _log2c(idx.size) + s * _log2c(s)
        res.search_steps += t_max - t_min + 1
        res.splits.append((p0, g, axis, int(m), s))
        stack.append((idx[high], p0 + gL, gR))
        stack.append((idx[low], p0, gL))
    return res
