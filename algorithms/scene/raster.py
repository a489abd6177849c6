"""The pixel-coverage rule shared by culling, counting and rendering.

Pixel (i, j) has its center at (i + 0.5, j + 0.5). A triangle covers the pixel iff the center lies
in the half-open region the triangle spans: scanline j is crossed iff ymin <= j + 0.5 < ymax, and on
that scanline the span is the half-open interval [x_left, x_right). Half-open intervals are the
top-left fill rule: a center on an edge shared by two triangles is counted by exactly one of them.

Edge intersections are computed from the edge's endpoints taken in a canonical order (lower y
first, ties by x), so that two triangles sharing an edge compute bit-identical crossings: no cracks
and no double counting between neighbours.
"""
from __future__ import annotations

import math

from sortfirst.core import jit_cache  # noqa: F401 (numba's cache folder, set before any kernel)
import numba as nb
import numpy as np


@nb.njit(cache=True, inline="always")
def edge_x_at(xa: float, ya: float, xb: float, yb: float, y: float) -> float:
    """x of the edge (a, b) at height y, from canonically ordered endpoints."""
    if ya > yb or (ya == yb and xa > xb):
        xa, ya, xb, yb = xb, yb, xa, ya
    if yb == ya:
        return xa
    return xa + (y - ya) * ((xb - xa) / (yb - ya))


@nb.njit(cache=True, inline="always")
def first_row(ymin: float) -> int:
    """Smallest j with ymin <= j + 0.5."""
    return int(math.ceil(ymin - 0.5))


@nb.njit(cache=True, inline="always")
def last_row(ymax: float) -> int:
    """Largest j with j + 0.5 < ymax."""
    return int(math.ceil(ymax - 0.5)) - 1


@nb.njit(cache=True, inline="always")
def sort3(xa, ya, xb, yb, xc, yc):
    """Vertex order (top, middle, bottom) of a triangle's vertices a, b, c by y, ties by x: a
    deterministic orientation (the one ordering of the scene, the counts and the renderer)."""
    i0, i1, i2 = 0, 1, 2
    x = (xa, xb, xc)
    y = (ya, yb, yc)
    if y[i1] < y[i0] or (y[i1] == y[i0] and x[i1] < x[i0]):
        i0, i1 = i1, i0
    if y[i2] < y[i1] or (y[i2] == y[i1] and x[i2] < x[i1]):
        i1, i2 = i2, i1
        if y[i1] < y[i0] or (y[i1] == y[i0] and x[i1] < x[i0]):
            i0, i1 = i1, i0
    return i0, i1, i2


@nb.njit(cache=True)
def sort3_by_y(x: np.ndarray, y: np.ndarray):
    """`sort3` of the vertices x[0..2], y[0..2]."""
    return sort3(x[0], y[0], x[1], y[1], x[2], y[2])


@nb.njit(cache=True)
def span_at(x: np.ndarray, y: np.ndarray, i0: int, i1: int, i2: int, yc: float):
    """The span [xl, xr) of the triangle (vertices sorted by y: i0, i1, i2) at scanline center yc.

    The long edge (i0, i2) is on one side; the short edge (i0, i1) or (i1, i2) on the other.
    """
    xlong = edge_x_at(x[i0], y[i0], x[i2], y[i2], yc)
    if yc < y[i1]:
        xshort = edge_x_at(x[i0], y[i0], x[i1], y[i1], yc)
    else:
        xshort = edge_x_at(x[i1], y[i1], x[i2], y[i2], yc)
    if xlong <= xshort:
        return xlong, xshort
    return xshort, xlong


@nb.njit(cache=True)
def _nan_min3(a, b, c):
    """min(a, b, c) as numpy's min reduction gives it: NaN if any is NaN."""
    if a != a or b != b or c != c:
        return np.nan
    m = a
    if b < m:
        m = b
    if c < m:
        m = c
    return m


@nb.njit(cache=True)
def _nan_max3(a, b, c):
    if a != a or b != b or c != c:
        return np.nan
    m = a
    if b > m:
        m = b
    if c > m:
        m = c
    return m


@nb.njit(cache=True)
def box_corners(vx, vy, tris, width, height, boxes, on_screen):
    """scene.build.bounding_boxes of float64 vertices in one pass, each value as its numpy form
    computes it: per triangle the min / max of its vertices' x and y, ceil(v - 0.5) (and - 1 for
    the high corners) as int64, and whether the unclipped box overlaps the screen."""
    for t in range(tris.shape[0]):
        a, b, c = tris[t, 0], tris[t, 1], tris[t, 2]
        xlo = _nan_min3(vx[a], vx[b], vx[c])
        xhi = _nan_max3(vx[a], vx[b], vx[c])
        ylo = _nan_min3(vy[a], vy[b], vy[c])
        yhi = _nan_max3(vy[a], vy[b], vy[c])
        boxes[t, 0] = np.int64(np.ceil(xlo - 0.5))
        boxes[t, 1] = np.int64(np.ceil(ylo - 0.5))
        boxes[t, 2] = np.int64(np.ceil(xhi - 0.5) - 1)
        boxes[t, 3] = np.int64(np.ceil(yhi - 0.5) - 1)
        on_screen[t] = (xhi > 0) & (xlo < width) & (yhi > 0) & (ylo < height)


@nb.njit(cache=True)
def _covered_counts(vx, vy, tris, bboxes, stop_at_first):
    n = tris.shape[0]
    out = np.zeros(n, dtype=np.int64)
    x = np.empty(3)
    y = np.empty(3)
    for t in range(n):
        for k in range(3):
            x[k] = vx[tris[t, k]]
            y[k] = vy[tris[t, k]]
        i0, i1, i2 = sort3_by_y(x, y)
        j0 = max(first_row(y[i0]), bboxes[t, 1])
        j1 = min(last_row(y[i2]), bboxes[t, 3])
        c = 0
        for j in range(j0, j1 + 1):
            xl, xr = span_at(x, y, i0, i1, i2, j + 0.5)
            a = max(first_row(xl), bboxes[t, 0])
            b = min(last_row(xr), bboxes[t, 2])
            if b >= a:
                c += b - a + 1
                if stop_at_first:
                    break
        out[t] = c
    return out


def covered_pixel_counts(vertices: np.ndarray, triangles: np.ndarray, bboxes: np.ndarray,
                         any_only: bool = False) -> np.ndarray:
    """Number of pixel centers each triangle covers, clipped to its (screen-clipped) box.

    With ``any_only`` the count stops at the first covered scanline (a cheap non-empty test).
    """
    v = np.ascontiguousarray(vertices, dtype=np.float64)
    return _covered_counts(np.ascontiguousarray(v[:, 0]), np.ascontiguousarray(v[:, 1]),
                           np.ascontiguousarray(triangles, dtype=np.int64),
                           np.ascontiguousarray(bboxes, dtype=np.int32), any_only)
