"""The vocabulary of counted work, and the program of steps an algorithm hands to the simulator.

Every algorithm returns, beside its result, what it did, as counts of named operations. The
machine model prices every name (an unpriced name is an error there, never a zero); the simulator
turns counts into time. Keeping the names in one table here is what lets the two sides agree.

A decomposition's parallel run is a list of *steps* in program order, each tagged with the phase
of Section 3 it belongs to (T_BB, T_WL, T_GS, T_S, T_R):

- ``Compute``: each processor performs ``counts[op][k]`` operations ``op`` (per-processor arrays),
  e.g. filling local arrays from local boxes, or a replicated subdivision (same count everywhere).
- ``GlobalSum``: element-wise sum of a ``words``-word array over a processor group (recursive
  doubling); every processor of the group ends with the sum.
- ``Exchange``: personalized messages, ``items[src, dst]`` records of ``item_bytes`` each
  (the all-to-all migration of primitives, or ORB-1D's pairwise box exchange at one level).
- ``AllGather``: every processor contributes ``words[k]`` words and all receive everything
  (the final broadcast of region assignments after a parallel subdivision).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

# name -> (meaning, the paper's symbol where it has one)
VOCABULARY: dict[str, tuple[str, str]] = {
    "bbox_create": ("project one triangle's 3 vertices and take min/max: one bounding box", "T_BB"),
    "array_inc": ("increment one workload-array entry (exact or IAH tally, or ORB-1D update)", "t_inc"),
    "psum_add": ("one addition of a prefix sum or summed-area table", "t_psum"),
    "sum_add": ("one addition when combining received words in a global sum", "t_psum"),
    "wl_query": ("one O(1) region-workload query (Eq. 2, 3 or 4)", "-"),
    "search_step": ("one step of a binary search / greedy scan (compare + index update)", "-"),
    "probe": ("one probe call of a probe-based CCP (set-up, excluding its search steps)", "-"),
    "table_lookup": ("one table lookup (inverse mapping, or an owner-marked mesh cell)", "t_lup"),
    "rect_test": ("one rectangle-intersection test of a box and a region", "t_comp"),
    "buffer_copy": ("copy one primitive record into one send buffer", "-"),
    "cell_visit": ("visit one coarse-mesh cell in a traversal (Hilbert, quadtree, medians)", "-"),
    "sort_compare": ("one comparison while sorting", "-"),
    "metis_edge": ("METIS work per graph edge and bisection level (e log P)", "-"),
    "render_triangle": ("renderer work per triangle of a region (transform, y-bucket, active list)", "alpha_T"),
    "render_span": ("renderer work per span (edge rasterization, clipping, x-bucket)", "alpha_S"),
    "render_pixel": ("renderer work per rasterized pixel (sort, insert/delete, sample, composite)", "alpha_P"),
}

# Two counts where the kernel and the paper differ. A Compute step names the kernel that does its
# work (`kernel`, one of KERNELS) and keeps the paper's operation counts (`counts`: what the
# Parsytec CC model prices, Table 3 and Section 7); where this project's kernel does a different
# amount of the same operation it also records what it actually did (`actual`: op -> per-processor
# counts, the same vocabulary). A machine that prices kernels (the `host` model: `kernels:` in its
# file) prices the actual counts at the kernel's own price of each op plus the kernel's fixed
# per-call cost; every other machine prices the paper's counts at one price per op.
# op -> {kernel: what the actual count is}: the ops whose actual count differs from the paper's.
ACTUAL_COUNTS: dict[str, dict[str, str]] = {
    "table_lookup": {
        "classify:mesh": "owner-map cells read by classify.mesh._distinct_owners: one per run of equal "
                         "owners along each box row, rows that repeat the row above skipped (the paper "
                         "counts every covered cell, a_b)",
    },
}

# kernel -> what it is (the code a phase runs). Every op's price may depend on the kernel on a
# machine that prices kernels; ops a kernel's prices do not list fall back to the op's one price.
KERNELS: dict[str, str] = {
    "bbox": "the bounding boxes of a node's share of the full triangle list, culled as the scene is "
            "(scene.build.scene_from_arrays): bbox_create per triangle of the share, the per-box price "
            "per box kept after culling",
    "fill:rows": "YS/YE (weighted: + the span and pixel terms) of the local boxes + prefix sums (stripes)",
    "fill:cols": "XS/XE of the local boxes + prefix sums",
    "fill:orb1d": "ORB-1D's local XS/XE/YS/YE tally + prefix sums",
    "fill:stripe_cols": "XS^r/XE^r of every horizontal stripe (HJD)",
    "fill:iah": "IAH cell tally + summed-area table",
    "fill:exact": "exact 2D arrays SXY/EXY/EX/EY + their prefix sums",
    "fill:gpd": "IAH tally + edge-weight tally + SAT (GPD)",
    "classify:1d": "inverse mapping of horizontal stripes (classify.inverse.classify_1d)",
    "classify:jagged": "inverse mapping of a jagged partition (classify.inverse.classify_jagged)",
    "classify:rectilinear": "inverse mapping of a rectilinear partition (classify.inverse.classify_rectilinear)",
    "classify:rect": "rectangle intersection on the bisection tree (classify.rectangle)",
    "classify:mesh": "owner-marked mesh cells (classify.mesh.classify_cells)",
    **{f"subdivide:{a}": f"{a}'s subdivision of the summed arrays" for a in
       ("HHD", "OHD", "HJD", "ORB-1D", "OJD-I", "ORB-I", "ORBMM-Q", "ORBMM-M", "HCD", "GPD", "OJD-E", "RD")},
}
KERNEL_CALL = "call"  # a kernel's fixed cost per call, the name of that price in a machine's `kernels:`
# a kernel's cost per bounding box it reads (reading the box, its loop set-up: the cell range and
# area of an IAH box, a classification's bounds), the name of that price in a machine's `kernels:`;
# the paper counts no such work, so only a machine that prices kernels charges it
KERNEL_BOX = "box"


# The phases of one frame, in order (Section 9.3): bounding boxes, workload arrays, global sum,
# subdivision, redistribution, then rendering. The decomposition is every phase before T_render.
PHASES = ("T_BB", "T_WL", "T_GS", "T_S", "T_R", "T_render")
DECOMPOSITION_PHASES = PHASES[:-1]
RENDER_OPS = ("render_triangle", "render_span", "render_pixel")  # Eq. 1's terms, in T_render
WORD_BYTES = 4  # one word of the workload arrays, the global sum and the gathered loads (int32 / float32)
# The full triangle record the MPI frame migrates: 3 vertices x (x, y, z, scalar) + the triangle id,
# float32 words (52 bytes); the CC's model migrates a 16-byte indexed record (parsytec-cc.yaml).
RECORD_WORDS = 13
# The default record of one migrating primitive (an indexed triangle): 3 int32 vertex indices into
# the vertex array every node holds (coordinates + scalar, replicated), plus one 4-byte word for the
# interior/exterior flag the renderer's span list needs (Sec. 3) = 16 bytes. Machines set it as
# `program: {primitive_bytes: N}`; derivation in docs/calibration.md.
PRIMITIVE_BYTES = 4 * WORD_BYTES


def check_ops(names) -> None:
    """Raise ValueError on an operation name that is not in the vocabulary."""
    unknown = sorted(set(names) - set(VOCABULARY))
    if unknown:
        raise ValueError(f"unknown work-count operation(s): {', '.join(unknown)}")


@dataclass
class Compute:
    phase: str
    counts: dict[str, np.ndarray]  # op -> (P,) int64 or float64 operation counts per processor
    label: str = ""
    kernel: str = ""               # the kernel doing the work (KERNELS); "" = none named
    actual: dict[str, np.ndarray] = field(default_factory=dict)  # what the kernel did where it differs
    boxes: np.ndarray | None = None  # (P,) bounding boxes the kernel reads per processor (KERNEL_BOX)

    def __post_init__(self) -> None:
        check_ops(self.counts)
        check_ops(self.actual)
        if self.kernel and self.kernel not in KERNELS:
            raise ValueError(f"unknown kernel {self.kernel!r}")

    def kernel_counts(self) -> dict[str, np.ndarray]:
        """The counts of what the kernel did: the paper's, replaced by `actual` where it differs."""
        return {**self.counts, **self.actual} if self.actual else self.counts


@dataclass
class GlobalSum:
    phase: str
    words: int  # 4-byte words in the summed array
    group: np.ndarray | None = None  # processor ids (a power-of-two-labelled group); None = all
    label: str = ""
    actual_bytes: int | None = None  # what a real program sends where it differs (the MPI frame's float64)


@dataclass
class Exchange:
    phase: str
    items: np.ndarray  # (P, P) int64: records sent from src (row) to dst (column); diagonal = local
    item_bytes: int
    label: str = ""


@dataclass
class AllGather:
    phase: str
    words: np.ndarray  # (P,) 4-byte words contributed by each processor
    label: str = ""


Step = Compute | GlobalSum | Exchange | AllGather


@dataclass
class WorkLog:
    """Accumulates the steps of one parallel run for P processors."""
    P: int
    steps: list = field(default_factory=list)

    def _per_processor(self, ops: dict) -> dict:
        counts = {}
        for op, v in ops.items():
            a = np.asarray(v)
            counts[op] = np.full(self.P, a, dtype=a.dtype if a.dtype.kind == "f" else np.int64) \
                if a.ndim == 0 else a.astype(np.float64 if a.dtype.kind == "f" else np.int64)
        return counts

    def compute(self, phase: str, label: str = "", *, kernel: str = "", actual: dict | None = None,
                boxes=None, **ops) -> None:
        """Per-processor counts: each value a scalar (same on all P) or a length-P array.
        kernel: the kernel doing it; actual: op -> what that kernel did where it differs;
        boxes: the bounding boxes that kernel reads on each processor."""
        self.steps.append(Compute(phase, self._per_processor(ops), label, kernel,
                                  self._per_processor(actual or {}),
                                  None if boxes is None else self._per_processor({"b": boxes})["b"]))

    def global_sum(self, phase: str, words: int, group=None, label: str = "") -> None:
        self.steps.append(GlobalSum(phase, int(words), None if group is None else np.asarray(group), label))

    def exchange(self, phase: str, items: np.ndarray, item_bytes: int, label: str = "") -> None:
        self.steps.append(Exchange(phase, np.asarray(items, dtype=np.int64), int(item_bytes), label))

    def all_gather(self, phase: str, words, label: str = "") -> None:
        self.steps.append(AllGather(phase, np.broadcast_to(np.asarray(words, dtype=np.int64), (self.P,)).copy(), label))

    def totals(self) -> dict[str, float]:
        """Sum of every operation over all processors and compute steps (for tests and reports)."""
        out: dict[str, float] = {}
        for s in self.steps:
            if isinstance(s, Compute):
                for op, v in s.counts.items():
                    out[op] = out.get(op, 0) + v.sum()
        return out
