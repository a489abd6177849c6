"""Host prices per kernel: every kernel a phase of the MPI frame runs, timed the way the frame runs it.

For each algorithm (ORB-1D excepted: its frame is the distributed form of orb1d.py), P and workload
model on the calibration scenes, this process does what one rank of the MPI frame does between its
barriers, on one thread (frame.py's own functions): T_WL the fill of the rank's own boxes
(`frame.local_fill`), T_S the replicated decomposition on the warm context minus its classification
(spy.py, as the frame subtracts it), T_R the classification of the rank's own boxes and the packing
of its records (`frame.local_migration`, the communication excluded: it is priced from the measured
Alltoallv curve). Each timing is the fastest of `repeat` in process CPU seconds on one thread
(calibration.cpu_clock, the clock of the micro-benchmarks whose prices the fit scales): what
MPI.Wtime measures on a rank that has a core to itself, and on a shared host not inflated by the
time the process waits for one (a wall-clock timing of tens of milliseconds is preempted on a
loaded host even at its fastest of a few).

Beside every timing stand the work log's counts of that rank in that phase as the kernels did them
(`Compute.kernel_counts`). Per kernel k, t = call_k + s_k sum_op c_op count_op is fitted by exact
non-negative least squares on relative residuals over its samples, c_op being the op's one
micro-benchmarked price (host_operation_costs): call_k is the kernel's fixed cost per call and s_k
how much faster or slower than the micro-benchmark this kernel does its ops, so its price of op is
s_k c_op. Two numbers per kernel, not one per (kernel, op): the samples (two views, two models,
P = 2 and 4) vary the counts too little to separate ops within a kernel, and a free per-op fit
extrapolates badly to other scenes. A phase whose steps name more than one kernel is fitted once
the other kernels are known (steps naming none are priced at the op's one price and subtracted).
"""
from __future__ import annotations


import numpy as np

from sortfirst.core.workcounts import KERNEL_CALL, Compute

PHASES = ("T_WL", "T_S", "T_R")
# the calibration scenes: views of the host dataset that the validation (views 0 and 3) does not use
CALIBRATION_VIEWS = ("1", "2")
SKIP = ("ORB-1D",)  # its frame runs the distributed levels (orb1d.py), not one kernel per phase


def _best(fn, repeat: int) -> float:
    from sortfirst.experiments.calibration import cpu_clock
    fn()  # compiled kernels and caches warm, as in the frame's timed repeats
    best = np.inf
    for _ in range(repeat):
        t0 = cpu_clock()
        fn()
        best = min(best, cpu_clock() - t0)
    return float(best)


def phase_samples(scene, algorithm: str, P: int, workload: str, weights, mesh: int | None, repeat: int,
                  spy, fills: dict | None = None) -> list[tuple[str, float, list[tuple[str, dict]]]]:
    """[(phase, seconds, [(kernel, {op: count}) per Compute step])] for every rank of one frame.
    `fills`: T_WL timings already taken, by (scene, model, arrays, mesh, P, rank): a rank's fill
    is the same work for every algorithm that fills the same arrays (frame.array_family), so it
    is timed once and its timing stands beside each such algorithm's counts."""
    from sortfirst.algorithms.decompose.registry import decompose, default_mesh, get
    from sortfirst.algorithms.workload.context import WorkloadContext
    from sortfirst.algorithms.workload.model import WorkloadModel
    from . import frame
    model = WorkloadModel("weighted", 1.0, weights["alpha_S"], weights["alpha_P"]) if weights else WorkloadModel()
    W, H = scene.width, scene.height
    ctx = WorkloadContext.from_scene(scene, model)
    n = (default_mesh(W, H) if mesh is None else mesh) if get(algorithm).uses_mesh else None
    family = frame.array_family(algorithm)
    fills = {} if fills is None else fills
    d = decompose(algorithm, ctx, P, n)  # also the warm-up of the timed subdivisions below
    out = []

    def steps(phase: str, r: int) -> list:
        return [(s.kernel, {op: float(v[r]) for op, v in s.kernel_counts().items()})
                for s in d.work.steps if isinstance(s, Compute) and s.phase == phase]

    def subdivide():  # CPU seconds minus the classification's (the frame's measured_cpu of T_S)
        from sortfirst.experiments.calibration import cpu_clock
        spy.reset()
        t0 = cpu_clock()
        decompose(algorithm, ctx, P, n)
        return cpu_clock() - t0 - spy.cpu_seconds
    t_s = min(subdivide() for _ in range(repeat))
    last = spy.last
    home = ctx.home_for(P, "block", 0)
    for r in range(P):
        rows = np.flatnonzero(home == r)
        boxes = np.ascontiguousarray(scene.bboxes[rows])
        key = (id(scene), model, family, n, P, r)
        if key not in fills:
            fills[key] = _best(lambda: frame.local_fill(boxes, W, H, model, family, n), repeat)
        out.append(("T_WL", fills[key], steps("T_WL", r)))
        out.append(("T_S", t_s, steps("T_S", r)))
        spy.last = last

        def classify():
            if last is not None:
                indptr, dest = spy.replay(rows)
            else:
                from sortfirst.algorithms.classify.rectangle import classify_rect_flat
                indptr, dest, _ = classify_rect_flat(boxes, d.rects)
            return frame.local_migration(scene, rows, indptr, dest, P)
        out.append(("T_R", _best(classify, repeat), steps("T_R", r)))
    return out


def fit_kernels(samples, machine) -> tuple[dict, dict]:
    """({kernel: {"call" | op: seconds}}, {kernel: fit summary}) from phase samples; `machine`
    prices the steps that name no kernel."""
    from sortfirst.experiments.calibration.nnls import nnls
    rows = []  # (t, {kernel: {"call": calls, "work": seconds at the ops' one price}})
    ops_of: dict[str, set] = {}
    for phase, t, steps in samples:
        known, per = 0.0, {}
        for kernel, counts in steps:
            work = sum(c * machine.cost(op) for op, c in counts.items())
            if not kernel:
                known += work
                continue
            cols = per.setdefault(kernel, {KERNEL_CALL: 0.0, "work": 0.0})
            cols[KERNEL_CALL] += 1.0
            cols["work"] += work
            ops_of.setdefault(kernel, set()).update(counts)
        if per:
            rows.append((max(t - known, 0.0), t, per))
    prices: dict[str, dict] = {}
    summary: dict[str, dict] = {}
    fitted: dict[str, tuple[float, float]] = {}  # kernel -> (call, scale)
    pending = rows
    while pending:
        solo: dict[str, list] = {}
        rest = []
        for t, t_all, per in pending:
            unknown = [k for k in per if k not in prices]
            if not unknown:
                continue
            if len(unknown) == 1:
                k = unknown[0]
                t_k = t - sum(fitted[j][0] * per[j][KERNEL_CALL] + fitted[j][1] * per[j]["work"]
                              for j in per if j != k)
                solo.setdefault(k, []).append((max(t_k, 0.0), t_all, per[k]))
            else:
                rest.append((t, t_all, per))
        if not solo:  # kernels that only ever run together: the first of them takes the time
            t, t_all, per = rest[0]
            k = sorted(k for k in per if k not in prices)[0]
            solo[k] = [(t, t_all, per[k])]
        for k, obs in solo.items():
            A = np.array([[cc[KERNEL_CALL], cc["work"]] for _, _, cc in obs])
            t = np.array([o[0] for o in obs])
            w = 1.0 / np.maximum(np.array([o[1] for o in obs]), 1e-6)  # relative to the phase's time
            call, scale = nnls(A * w[:, None], t * w)
            fitted[k] = (float(call), float(scale))
            prices[k] = {KERNEL_CALL: float(call), **{op: float(scale * machine.cost(op)) for op in sorted(ops_of[k])}}
            rel = np.abs(A @ np.array([call, scale]) - t) / np.maximum(t, 1e-9)
            summary[k] = {"samples": len(t), "call_s": float(call), "op_scale": float(scale),
                          "median_rel_residual": float(np.median(rel)), "max_rel_residual": float(rel.max())}
        pending = rest
    return prices, summary



def host_kernel_prices(scenes, algorithms, Ps=(2, 4), repeat: int = 3, machine=None,
                       weights=None, progress=None) -> tuple[dict, dict]:
    """Time every kernel on the calibration scenes (one thread) and fit its prices:
    ({kernel: {price: seconds}}, {kernel: fit summary})."""
    from sortfirst.experiments.calibration import one_thread
    from .spy import ClassifierSpy
    spy = ClassifierSpy()
    samples = []
    fills: dict = {}  # one timing per distinct T_WL fill (phase_samples)
    with one_thread():
        for sc in scenes:
            for workload in ("count", "weighted"):
                for alg in algorithms:
                    if alg in SKIP:
                        continue
                    for P in Ps:
                        if progress:
                            progress(f"{sc.dataset} view {sc.view} {workload} {alg} P={P}")
                        samples += phase_samples(sc, alg, P, workload, weights if workload == "weighted" else None,
                                                 None, repeat, spy, fills)
    return fit_kernels(samples, machine)
