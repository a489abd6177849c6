"""The one path from a decomposition to a frame program: the decomposition's work log, each
node's initial share of the triangles (T_BB), its rendering counts, the sequential counts and
the optional final gather. The API, the pipeline (`sortfirst run` and `simulate`) and the MPI
prediction all build their frames here, so a frame is the same frame wherever it is simulated.
"""
from __future__ import annotations

import numpy as np


def block_counts(total: int, P: int) -> np.ndarray:
    """Triangles of the full list each processor holds initially (equal contiguous blocks): T_BB work."""
    starts = -(-np.arange(P + 1, dtype=np.int64) * total // P)
    return np.diff(starts)


def kept_counts(scene, P: int) -> np.ndarray:
    """Boxes each processor keeps after culling its block of the full triangle list: T_BB's kept
    boxes of a decomposition that does not say which share it started from (`held`)."""
    from sortfirst.algorithms.workload.context import initial_home
    return np.bincount(initial_home(scene.source, scene.triangles_total, P), minlength=P)[:P]


def frame_program(scene, decomposition, counts: np.ndarray, sequential: np.ndarray,
                  gather_bytes_per_pixel: int | None = None):
    """The FrameProgram (simulator/pricing.py) of `decomposition` of `scene`: `counts` (P, 3)
    N_T, N_S, N_P per region, `sequential` (3,) the whole scene's; a final gather of every
    region's pixels to node 0 at `gather_bytes_per_pixel` (None: no gather, as in the paper). T_BB's
    kept boxes are the decomposition's initial share (`held`, block or random as it was run)."""
    from sortfirst.simulator.pricing import FrameProgram
    d = decomposition
    gather = None
    if gather_bytes_per_pixel is not None and d.P > 1:
        gather = np.bincount(d.owner.ravel(), minlength=d.P)[: d.P] * gather_bytes_per_pixel
    return FrameProgram(d.work, block_counts(scene.triangles_total, d.P), np.asarray(counts), sequential, gather,
                        bbox_kept=d.held if d.held is not None else kept_counts(scene, d.P))
