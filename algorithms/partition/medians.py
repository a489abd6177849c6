"""Orthogonal recursive bisection with medians of medians (ORBMM, Section 6.2.3).

One bisection of a region (a set of nodes) for a group of g processors, split into
gL = ceil(g/2) and gR = floor(g/2) with load targets in proportion:
1. the longer dimension of the region's pixel bounding box is cut (ties: x);
2. the median line m is the node mid-point (along that axis) at which the weight of the nodes
   sorted by mid-point first reaches total * gL / g;
3. nodes entirely on one side of m go to that side; the border nodes that straddle m are sorted
   along the line (by their mid-point in the other coordinate) and a prefix of them goes to the
   low side, the rest to the high side, the prefix chosen to minimize max(WL / gL, WR / gR)
   (ties: the prefix nearest the proportional count, then the shorter), while keeping on each side
   at least as many nodes as it has processors (the median's rank is clamped so that this is
   always feasible): with K >= P nodes every processor gets a non-empty region.
Coordinates are doubled pixel coordinates so mid-points are integers: a node spanning pixel
columns [x0, x1) has mid-point x0 + x1 and straddles m iff 2 x0 < m < 2 x1.
A region with zero weight is split by node count instead (any split is balanced; this keeps it
geometric). A single node that cannot be split leaves the rest of its group with empty regions.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sortfirst.algorithms.partition.coarse_mesh import CoarseMesh
from sortfirst.algorithms.partition.quadnodes import Nodes


@dataclass
class MMResult:
    node_owner: np.ndarray             # (K,) int64 processor of each node
    cell_visits: int = 0               # nodes scanned over all bisections
    sort_compares: int = 0             # k log2 k per sort
    search_steps: int = 0              # candidate prefixes evaluated for border nodes
    splits: list = field(default_factory=list)  # (p0, g, axis, m, n_border) per bisection


def _log2c(k: int) -> int:
    return int(np.ceil(np.log2(k))) if k > 1 else 0


def _best_prefix(base_lo: float, base_hi: float, wb: np.ndarray, gL: int, gR: int,
                 t_min: int, t_max: int) -> int:
    pre = np.concatenate([[0.0], np.cumsum(wb)])
    t = np.arange(t_min, t_max + 1)
    lo = base_lo + pre[t]
    hi = base_hi + (pre[-1] - pre[t])
    cost = np.maximum(lo / gL, hi / gR)
    best = cost.min()
    cand = t[cost <= best * (1 + 1e-12) + 1e-300]
    target = len(wb) * gL / (gL + gR)
    return int(cand[np.argmin(np.abs(cand - target))])


def mm_bisect(nodes: Nodes, mesh: CoarseMesh, P: int) -> MMResult:
    """Assign the nodes to P processors by recursive medians-of-medians bisection."""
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
    # Every region's nodes sorted along each axis (mid-point, then the other mid-point, then node id:
    # the stable lexsort of the region's ascending node ids) come from one global sort per axis,
    # filtered down the recursion, instead of a sort per bisection.
    by_axis = (np.lexsort((mid[1], mid[0])), np.lexsort((mid[0], mid[1])))
    local = np.empty(nodes.K, dtype=np.int64)  # node id -> position in the current region's idx
    on_low = np.zeros(nodes.K, dtype=bool)
    stack = [(np.arange(nodes.K, dtype=np.int64), by_axis, 0, P)]
    while stack:
        idx, sorted_ids, p0, g = stack.pop()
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
        local[idx] = np.arange(idx.size)
        order = local[sorted_ids[axis]]  # = np.lexsort((mid[other][idx], mid[axis][idx])), idx ascending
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
        on_low[idx] = low
        lo_sorted = tuple(ids[on_low[ids]] for ids in sorted_ids)
        hi_sorted = tuple(ids[~on_low[ids]] for ids in sorted_ids)
        stack.append((idx[high], hi_sorted, p0 + gL, gR))
        stack.append((idx[low], lo_sorted, p0, gL))
    return res
