"""One result type for all twelve decompositions, and the quality measures of Section 8.

Metrics (Eqs. 5-7): B boxes on screen, B' = sum of loads (boxes counted once per region they touch),
B'max the bottleneck load, B_avg = B / P, r = (B' - B) / B, eps = (B'max - B'avg) / B'avg with
B'avg = B' / P, and LI = (B'max - B_avg) / B_avg, which equals r + eps + r * eps.

Topological measures (Table 2) are measured on the owner map: the total perimeter is the number of
unit pixel edges between pixels of different owners; a junction is a pixel corner around which the
four pixels have d >= 3 distinct owners, weighted d - 1.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sortfirst.core.workcounts import WorkLog


@dataclass
class Metrics:
    B: int
    B_prime: int
    B_max: int
    B_avg: float
    r: float
    epsilon: float
    LI: float


def load_metrics(loads: np.ndarray, B: int) -> Metrics:
    loads = np.asarray(loads, dtype=np.int64)
    P = len(loads)
    Bp = int(loads.sum())
    Bmax = int(loads.max()) if P else 0
    if B == 0 or Bp == 0:
        return Metrics(B, Bp, Bmax, B / P if P else 0.0, 0.0, 0.0, 0.0)
    Bavg = B / P
    r = (Bp - B) / B
    eps = (Bmax - Bp / P) / (Bp / P)
    LI = (Bmax - Bavg) / Bavg
    return Metrics(B, Bp, Bmax, Bavg, r, eps, LI)


def total_perimeter(owner: np.ndarray) -> int:
    return int((owner[:, 1:] != owner[:, :-1]).sum() + (owner[1:, :] != owner[:-1, :]).sum())


def junction_weight(owner: np.ndarray) -> int:
    """Sum over interior pixel corners of (d - 1) for d >= 3 distinct owners among the 4 pixels."""
    a, b = owner[:-1, :-1], owner[:-1, 1:]
    c, d = owner[1:, :-1], owner[1:, 1:]
    distinct = (1 + (b != a) + ((c != a) & (c != b)) + ((d != a) & (d != b) & (d != c)))
    return int(np.where(distinct >= 3, distinct - 1, 0).sum())


@dataclass
class Decomposition:
    """A P-way decomposition of a W x H screen and everything measured on it."""
    algorithm: str
    P: int
    mesh: int | None                 # coarse-mesh n for the 2D-array algorithms, None for 1D arrays
    owner: np.ndarray                # (H, W) int32 processor per pixel (row index = y)
    loads: np.ndarray                # (P,) int64 boxes intersecting each region
    indptr: np.ndarray               # CSR of the classification: boxes -> processors
    indices: np.ndarray
    work: WorkLog                    # the counted steps of the parallel run
    rects: np.ndarray | None = None  # (P, 4) inclusive pixel rectangles [x0,y0,x1,y1]; empty: x1<x0
    grid: tuple[int, int] | None = None  # (p, q) for HJD, OJD-I, OJD-E, RD
    seconds: float = 0.0             # wall time of the subdivision run in this process
    extra: dict = field(default_factory=dict)
    held: np.ndarray | None = None   # (P,) boxes each processor holds initially (its share after culling)

    @property
    def B(self) -> int:
        return int(len(self.indptr) - 1)

    def metrics(self) -> Metrics:
        """Metrics over the boxes on screen (every box of the scene is on screen after culling)."""
        return load_metrics(self.loads, self.B)

    def summary(self) -> dict:
        m = self.metrics()
        return {
            "algorithm": self.algorithm, "P": self.P, "mesh": self.mesh,
            "B": m.B, "B_prime": m.B_prime, "B_max": m.B_max, "B_avg": m.B_avg,
            "r": m.r, "epsilon": m.epsilon, "LI": m.LI,
            "loads": [int(x) for x in self.loads],
            "total_perimeter": total_perimeter(self.owner),
            "junction_weight": junction_weight(self.owner),
            "grid": list(self.grid) if self.grid is not None else None,
            "seconds": self.seconds,
        }
