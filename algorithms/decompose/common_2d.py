"""Shared ends of the six Decomposition-II algorithms: owner maps, loads, and the redistribution
steps (T_R) counted from a classification CSR and the initial distribution of the boxes.

Redistribution (Section 7): each processor classifies its home boxes (the scheme's test or lookup
work per box), copies each primitive into the send buffer of every processor it goes to
(one buffer_copy per destination, the local one included), then the (P, P) migration matrix
items[home[b], dest] is exchanged (diagonal = primitives that stay).
"""
from __future__ import annotations

import numpy as np

from sortfirst.algorithms.classify.inverse import PRIMITIVE_BYTES, classify_and_migrate  # the record size all twelve share
from sortfirst.algorithms.partition.tally import count_of, sort_pairs
from sortfirst.core.workcounts import WorkLog


def paint_rects(rects: np.ndarray, width: int, height: int) -> np.ndarray:
    """(H, W) int32 owner map of P disjoint inclusive rectangles covering the screen."""
    owner = np.full((height, width), -1, dtype=np.int32)
    for p, (x0, y0, x1, y1) in enumerate(np.asarray(rects)):  # P rectangles, one slice each
        if x1 >= x0 and y1 >= y0:
            owner[y0:y1 + 1, x0:x1 + 1] = p
    if (owner < 0).any():
        raise AssertionError("rectangles do not cover the screen")
    return owner


def loads_from_csr(indices: np.ndarray, P: int) -> np.ndarray:
    return count_of(indices, P)


def csr_from_pairs(box: np.ndarray, proc: np.ndarray, B: int) -> tuple[np.ndarray, np.ndarray]:
    """CSR (indptr, indices ascending per box) from (box, processor) pairs without duplicates."""
    order = sort_pairs(box, proc)
    indptr = np.zeros(B + 1, dtype=np.int64)
    np.cumsum(count_of(box, B), out=indptr[1:])
    return indptr, np.asarray(proc)[order].astype(np.int32)


def redistribution_steps(work: WorkLog, home: np.ndarray, indptr: np.ndarray, indices: np.ndarray,
                         op: str, per_box_ops: np.ndarray, label: str,
                         item_bytes: int = PRIMITIVE_BYTES, kernel: str = "",
                         actual_per_box: np.ndarray | None = None) -> None:
    """T_R: the classification compute (op per box, at the box's home) and the migration.
    actual_per_box: the op's count per box as `kernel` performs it, where it differs."""
    classify_and_migrate(work, home, indptr, indices, op, per_box_ops, label, item_bytes, kernel, actual_per_box)
