"""WorkloadContext: the bounding boxes of one scene on one screen under one workload model, with
every workload array built lazily once and shared by all algorithms and all P.

Also the initial distribution of primitives over processors (``home``), from which the
per-processor work of the local phases (array fill, classification) is counted.
"""
from __future__ import annotations

import numpy as np

from sortfirst.algorithms.partition.tally import sum_by
from sortfirst.algorithms.partition.coarse_mesh import CoarseMesh
from sortfirst.algorithms.workload.model import Arrays1D, WorkloadModel, rows_arrays, rows_fill_increments, stripe_cols_arrays
from sortfirst.algorithms.workload.model import cols_arrays
from sortfirst.algorithms.workload.arrays_2d import Exact2D, IAH2D, build_exact_2d, build_iah


def initial_home(source: np.ndarray, total: int, P: int, distribution: str = "block", seed: int = 0) -> np.ndarray:
    """(len(source),) int32 initial processor of the triangles `source` (their indices in the full
    list of `total` triangles) for P processors. block: processor k holds triangles
    [k T/P, (k+1) T/P) of the full list; random: the same equal blocks of a seeded random
    permutation of it."""
    T = max(int(total), 1)
    if distribution == "block":
        pos = np.asarray(source, dtype=np.int64)
    elif distribution == "random":
        pos = np.random.default_rng(seed).permutation(T)[source]
    else:
        raise ValueError(f"distribution must be block or random, not {distribution!r}")
    return ((pos * P) // T).astype(np.int32)


class WorkloadContext:
    """Boxes (B, 4) int32 inclusive [x0, y0, x1, y1] on a W x H screen, and their workload arrays.

    ``home`` (B,) int32: the initial processor of each box, if fixed by the caller; otherwise
    `home_for` derives it from ``source`` (index of each box's triangle in the full triangle list of
    ``total`` triangles): contiguous blocks of the full list by default.
    """

    def __init__(self, boxes: np.ndarray, width: int, height: int,
                 model: WorkloadModel = WorkloadModel(), home: np.ndarray | None = None,
                 source: np.ndarray | None = None, total: int | None = None):
        b = np.ascontiguousarray(boxes, dtype=np.int32).reshape(-1, 4)
        if len(b) and (b[:, 0].min() < 0 or b[:, 1].min() < 0 or b[:, 2].max() >= width
                       or b[:, 3].max() >= height or (b[:, 2] < b[:, 0]).any() or (b[:, 3] < b[:, 1]).any()):
            raise ValueError("boxes must be non-empty inclusive rectangles inside the screen")
        self.boxes = b
        self.width = int(width)
        self.height = int(height)
        self.model = model
        self.home = None if home is None else np.asarray(home, dtype=np.int32)
        self.source = np.arange(len(b), dtype=np.int64) if source is None else np.asarray(source, np.int64)
        self.total = int(total) if total is not None else (int(self.source.max()) + 1 if len(b) else 0)
        self._cache: dict = {}

    @classmethod
    def from_scene(cls, scene, model: WorkloadModel = WorkloadModel()) -> "WorkloadContext":
        """The context of a scene's boxes (algorithms/scene/types.py), each box's home following
        its triangle's place in the full triangle list."""
        return cls(scene.bboxes, scene.width, scene.height, model, source=scene.source, total=scene.triangles_total)

    @property
    def B(self) -> int:
        return int(self.boxes.shape[0])

    def _cached(self, key, make):
        if key not in self._cache:
            self._cache[key] = make()
        return self._cache[key]

    def cached(self, key, make):
        """make() once per key for this context: what every algorithm and P of the workload would
        otherwise recompute (a caller's key names its module, e.g. ("gpd.graph", n))."""
        return self._cached(key, make)

    # ---- initial distribution -------------------------------------------------------------
    def home_for(self, P: int, distribution: str = "block", seed: int = 0) -> np.ndarray:
        """(B,) int32 initial processor of each box for P processors.

        block: processor k holds triangles [k T/P, (k+1) T/P) of the full list of T triangles;
        random: the same equal blocks of a seeded random permutation of the full list.
        Computed once per (P, distribution, seed) and shared, so the array is read-only.
        """
        if self.home is not None:
            if self.B and int(self.home.max()) >= P:
                raise ValueError(f"the given home assignment uses processors >= P={P}")
            return self.home
        if distribution not in ("block", "random"):
            raise ValueError(f"distribution must be block or random, not {distribution!r}")
        return self._cached(("home", int(P), distribution, seed if distribution == "random" else None),
                            lambda: self._home(P, distribution, seed))

    def _home(self, P: int, distribution: str, seed: int) -> np.ndarray:
        home = initial_home(self.source, self.total, P, distribution, seed)
        home.setflags(write=False)
        return home

    # ---- arrays ------------------------------------------------------------------------------
    def mesh(self, n: int) -> CoarseMesh:
        return self._cached(("mesh", n), lambda: CoarseMesh(self.width, self.height, int(n)))

    def cell_boxes(self, n: int) -> np.ndarray:
        """(B, 4) int32 boxes in mesh-cell coordinates."""
        return self._cached(("cells", n), lambda: self.mesh(n).cell_boxes(self.boxes))

    def rows_1d(self) -> Arrays1D:
        """YS/YE over the H scanlines at pixel resolution (Eq. 2) (+ span/pixel arrays if weighted)."""
        return self._cached("rows", lambda: rows_arrays(self.boxes, self.height, self.model.weighted))

    def cols_1d(self, y0: int = 0, y1: int | None = None) -> Arrays1D:
        """XS/XE over the W columns for the boxes touching rows y0..y1 (default: the full screen)."""
        y1 = self.height - 1 if y1 is None else y1
        return self._cached(("cols", y0, y1),
                            lambda: cols_arrays(self.boxes, self.width, y0, y1, self.model.weighted))

    def stripe_cols(self, row_cut: np.ndarray) -> tuple[list[Arrays1D], np.ndarray]:
        """XS^r/XE^r of every horizontal stripe r = rows row_cut[r]..row_cut[r+1]-1 (HJD), built in
        one pass over the boxes, and the array increments each box made (2 H_b, Table 3)."""
        return stripe_cols_arrays(self.boxes, np.asarray(row_cut), self.width, self.model.weighted)

    def exact_2d(self, n: int) -> Exact2D:
        """SXY, EXY, EX, EY on the n x n mesh: O(1) exact rectangle counts (Eq. 4)."""
        return self._cached(("exact", n), lambda: build_exact_2d(self.boxes, self.mesh(n), self.model.weighted,
                                                                   self.cell_boxes(n)))

    def iah(self, n: int) -> IAH2D:
        """IAH cell weights (n, n) [row, col] and their summed-area table (Eq. 3)."""
        return self._cached(("iah", n), lambda: build_iah(self.boxes, self.mesh(n), self.model, self.cell_boxes(n)))

    def row_chain(self) -> tuple[np.ndarray, np.ndarray]:
        """Difference form (F, G) of horizontal-stripe costs under the model (HHD, OHD)."""
        return self._cached("row_chain", lambda: self.rows_1d().chain(self.model))

    # ---- per-processor work of the local fill ------------------------------------------------
    def per_processor(self, per_box: np.ndarray, home: np.ndarray, P: int) -> np.ndarray:
        """(P,) int64 sums of a per-box count over each processor's home boxes."""
        return sum_by(home, per_box, P) if self.B else np.zeros(P, np.int64)

    def fill_work(self, arrays: str, P: int, home: np.ndarray, n: int | None = None) -> dict:
        """Local fill work of one array family: {array_inc: (P,), psum_add: int, words: int,
        boxes: (P,) the boxes each processor fills from}.

        arrays: "rows" (YS/YE), "cols" (XS/XE over the full screen), "exact" / "iah" (mesh n).
        Prefix sums are counted one addition per entry per pass (a 2D prefix = 2 passes).
        The same for every algorithm filling the same family at the same P from the same home
        map, so it is computed once per (family, P, n) for a read-only home map (home_for's;
        array_inc then read-only too).
        """
        if np.asarray(home).flags.writeable:  # a caller's array may change between calls
            return self._fill_work(arrays, P, home, n)
        key = ("fill", arrays, int(P), n)
        hit = self._cache.get(key)
        if hit is None or hit[0] is not home:
            hit = (home, self._fill_work(arrays, P, home, n))
            hit[1]["array_inc"].setflags(write=False)
            hit[1]["boxes"].setflags(write=False)
            self._cache[key] = hit
        return dict(hit[1])

    def _fill_work(self, arrays: str, P: int, home: np.ndarray, n: int | None) -> dict:
        w = self.model.weighted
        boxes = np.bincount(np.asarray(home, dtype=np.int64), minlength=P)[:P] if self.B else np.zeros(P, np.int64)
        if arrays in ("rows", "cols"):
            M = self.height if arrays == "rows" else self.width
            inc = rows_fill_increments(self.B, w)
            psum = (2 + 4) * M if w else 2 * M
            return {"array_inc": self.per_processor(inc, home, P), "psum_add": psum,
                    "words": (4 if w else 2) * M, "boxes": boxes}
        if arrays in ("exact", "iah"):
            a = self.exact_2d(n) if arrays == "exact" else self.iah(n)
            return {"array_inc": self.per_processor(a.fill_inc, home, P), "psum_add": a.psum_adds,
                    "words": a.words, "boxes": boxes}
        raise ValueError(f"unknown array family {arrays!r}")
