"""Inverse-mapping primitive classification (Section 7.3) and the redistribution steps (T_R).

IMY[y] = horizontal stripe of screen row y; IMX[x] = vertical stripe of column x (rectilinear);
IMX^r[x] = vertical stripe of column x inside horizontal stripe r (jagged). Regions are numbered
row-major, k = q r + c (0-based). A box [x0, y0, x1, y1] goes to

- 1D:          k in IMY[y0] .. IMY[y1]                                   (2 lookups)
- rectilinear: r in IMY[y0] .. IMY[y1], c in IMX[x0] .. IMX[x1]           (4 lookups)
- jagged:      r in IMY[y0] .. IMY[y1], c in IMX^r[x0] .. IMX^r[x1]       (2h + 2 lookups, h stripes)

Stripes come from CCP cuts, whose empty parts are always the trailing ones, so an index range
IMX[x0]..IMX[x1] never passes over an empty region. Results are CSR (indptr, indices): the
processors of box b are indices[indptr[b]:indptr[b+1]] in ascending order.
"""
from __future__ import annotations

from sortfirst.core import jit_cache  # noqa: F401 (numba's cache folder, set before any kernel)
import numba as nb
import numpy as np

from sortfirst.algorithms.partition.tally import count_of, migration_matrix, sum_by
from sortfirst.algorithms.partition.coarse_mesh import integer_boxes
from sortfirst.core.workcounts import PRIMITIVE_BYTES, WorkLog  # the default record: the decompositions import it here


def inverse_map(cuts: np.ndarray) -> np.ndarray:
    """Cuts (S+1,) of lines 0..M-1 into S stripes -> (M,) int32 stripe of every line."""
    cuts = np.asarray(cuts, dtype=np.int64)
    return np.repeat(np.arange(len(cuts) - 1, dtype=np.int32), np.diff(cuts))


@nb.njit(cache=True)
def _stripes_csr(boxes, imy, imx_r, q, lo_x, lo_y, hi_x, hi_y, indptr, indices, stripes, fill):
    """One pass of the two-pass CSR build (count with fill=False, then write) of a jagged layout:
    box b goes to k = q r + c for r in IMY[y0] .. IMY[y1], c in IMX^r[x0] .. IMX^r[x1], ascending.
    A single row of imx_r serves every stripe (rectilinear). The box's x0, y0, x1, y1 are its
    columns lo_x, lo_y, hi_x, hi_y. The counting pass also writes the stripes each box meets."""
    one = imx_r.shape[0] == 1
    M, N = imy.shape[0], imx_r.shape[1]
    for b in range(boxes.shape[0]):
        if not fill and not (0 <= boxes[b, lo_y] <= boxes[b, hi_y] < M and 0 <= boxes[b, lo_x] <= boxes[b, hi_x] < N):
            return b  # a box outside the inverse maps (or inverted)
        r0 = imy[boxes[b, lo_y]]
        r1 = imy[boxes[b, hi_y]]
        x0 = boxes[b, lo_x]
        x1 = boxes[b, hi_x]
        j = indptr[b]
        for r in range(r0, r1 + 1):
            t = 0 if one else r
            c0 = imx_r[t, x0]
            c1 = imx_r[t, x1]
            if fill:
                for c in range(c0, c1 + 1):
                    indices[j] = q * r + c
                    j += 1
            else:
                j += c1 - c0 + 1
        if not fill:
            indptr[b + 1] = j
            stripes[b] = r1 - r0 + 1
    return -1


def _classify_stripes(boxes: np.ndarray, imy: np.ndarray, imx_r: np.ndarray, q: int,
                      transposed: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(indptr (B+1,) int64, indices int32, stripes met per box (B,) int64) of boxes (B,4)
    [x0, y0, x1, y1] ([y0, x0, y1, x1] if transposed) over the inverse maps imy (M,) and
    imx_r (rows, N)."""
    b = integer_boxes(boxes)
    imy = np.ascontiguousarray(imy, dtype=np.int64)
    imx_r = np.ascontiguousarray(np.atleast_2d(imx_r), dtype=np.int64)
    cols = (1, 0, 3, 2) if transposed else (0, 1, 2, 3)
    B = b.shape[0]
    indptr = np.zeros(B + 1, dtype=np.int64)
    stripes = np.empty(B, dtype=np.int64)
    _check_boxes(_stripes_csr(b, imy, imx_r, q, *cols, indptr, np.empty(0, np.int32), stripes, False))
    indices = np.empty(int(indptr[-1]), dtype=np.int32)
    _stripes_csr(b, imy, imx_r, q, *cols, indptr, indices, stripes, True)
    return indptr, indices, stripes


@nb.njit(cache=True)
def _rows_csr(boxes, imy, indptr, indices, fill):
    """The 1D form of _stripes_csr: box b goes to k in IMY[y0] .. IMY[y1]."""
    M = imy.shape[0]
    for b in range(boxes.shape[0]):
        if not fill and not 0 <= boxes[b, 1] <= boxes[b, 3] < M:
            return b
        r0 = imy[boxes[b, 1]]
        r1 = imy[boxes[b, 3]]
        if fill:
            j = indptr[b]
            for r in range(r0, r1 + 1):
                indices[j] = r
                j += 1
        else:
            indptr[b + 1] = indptr[b] + r1 - r0 + 1
    return -1


def _check_boxes(bad: int) -> None:
    if bad >= 0:
        raise ValueError(f"box {bad} lies outside the inverse maps (or has x1 < x0 or y1 < y0)")


def classify_1d(boxes: np.ndarray, imy: np.ndarray):
    """(indptr, indices, lookups per box) of a horizontal 1D decomposition."""
    b = integer_boxes(boxes)
    imy = np.ascontiguousarray(imy, dtype=np.int64)
    indptr = np.zeros(b.shape[0] + 1, dtype=np.int64)
    _check_boxes(_rows_csr(b, imy, indptr, np.empty(0, np.int32), False))
    indices = np.empty(int(indptr[-1]), dtype=np.int32)
    _rows_csr(b, imy, indptr, indices, True)
    return indptr, indices, np.full(b.shape[0], 2, np.int64)


def classify_rectilinear(boxes: np.ndarray, imy: np.ndarray, imx: np.ndarray, q: int):
    """(indptr, indices, lookups per box) of a p x q rectilinear decomposition."""
    indptr, indices, _ = _classify_stripes(boxes, imy, np.asarray(imx)[None, :], q)
    return indptr, indices, np.full(len(indptr) - 1, 4, np.int64)


def classify_jagged(boxes: np.ndarray, imy: np.ndarray, imx_r: np.ndarray, q: int,
                    transposed: bool = False):
    """(indptr, indices, lookups per box) of a jagged decomposition; imx_r (p, W) holds IMX^r.
    `transposed`: boxes are given as [y0, x0, y1, x1] (the layout cuts x first)."""
    indptr, indices, h = _classify_stripes(boxes, imy, imx_r, q, transposed)
    return indptr, indices, 2 * h + 2  # IMY at both ends, IMX^r at both ends of each stripe met


def loads_of(indices: np.ndarray, P: int) -> np.ndarray:
    """(P,) int64 boxes sent to each processor."""
    return count_of(indices, P)


def migration(home: np.ndarray, indptr: np.ndarray, indices: np.ndarray, P: int) -> np.ndarray:
    """(P, P) primitives from each box's home (row) to each destination (column)."""
    return migration_matrix(home, indptr, indices, P)


def redistribution_steps(work: WorkLog, home: np.ndarray, indptr: np.ndarray, indices: np.ndarray,
                         lookups: np.ndarray, item_bytes: int = PRIMITIVE_BYTES, kernel: str = "") -> None:
    """T_R: each processor classifies its home boxes (table lookups) and copies each primitive into
    the send buffer of every destination (local one included); then the all-to-all migration."""
    classify_and_migrate(work, home, indptr, indices, "table_lookup", lookups,
                         "inverse-mapping classification", item_bytes, kernel)


def classify_and_migrate(work: WorkLog, home: np.ndarray, indptr: np.ndarray, indices: np.ndarray,
                         op: str, per_box_ops: np.ndarray, label: str, item_bytes: int = PRIMITIVE_BYTES,
                         kernel: str = "", actual_per_box: np.ndarray | None = None) -> None:
    """T_R: the classification compute (`op` per box, at the box's home, by `kernel`, which reads
    each of its home boxes) and the all-to-all migration. actual_per_box: the op's count per box as
    `kernel` performs it, where it differs."""
    P = work.P
    items = migration(home, indptr, indices, P)
    actual = None if actual_per_box is None else {op: sum_by(home, actual_per_box, P)}
    # a box's copies all leave from its home: the row sums are the buffer copies per processor
    work.compute("T_R", label, kernel=kernel, actual=actual, boxes=np.bincount(home, minlength=P)[:P],
                 **{op: sum_by(home, per_box_ops, P), "buffer_copy": items.sum(axis=1)})
    work.exchange("T_R", items, item_bytes, label="primitive migration")
