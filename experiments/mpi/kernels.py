"""Host prices per kernel and of the render, measured inside the MPI frame itself.

`calibrate --host` runs the real MPI frame (frame.py, the program `sortfirst measure` runs) on the
calibration scenes: the host dataset's views 1, 2, 4 and 5 (the validation uses views 0 and 3), both
workload models, every Table 1 algorithm, on as many ranks as the host has cores (P = 2 here, and
4 where there are 4 cores or more). So every kernel is timed exactly the way the frame runs it: after
the barrier of its phase, after the other phases of the frame have run (the render in particular,
which leaves the caches to its own data), while the other ranks compute at the same time, with the
frame's transfer function and region masks. Each rank records its process CPU seconds per phase
(the median over the timed frames); on an idle host that is its wall time, on a loaded one it
leaves out the time the rank waited for a core.

Per rank and phase the samples are (seconds, the work log's counts of that rank in that phase as the
kernels did them, `Compute.kernel_counts`). T_R's communication (the frame's Alltoall and Alltoallv)
is taken off its time at the measured curve the model prices it with, so T_R's samples are its
classification and packing. Per kernel k, t = call_k + box_k B + s_k sum_op c_op count_op is
fitted by exact non-negative least squares on relative residuals, c_op being the op's
micro-benchmarked price (host_operation_costs): call_k is the kernel's fixed cost per call (Python
and NumPy set-up, building the owner map, the arrays a subdivision builds), box_k its cost per
bounding box it reads (B, `Compute.boxes`: reading the box and setting up its loop, e.g. the cell
range and area of an IAH box, work the paper counts no operation for) and s_k how much faster or
slower than the micro-benchmark the kernel does its ops in the frame, so its price of op is s_k c_op.
Three numbers per kernel: the samples vary the counts too little to separate ops within a kernel,
and a free per-op fit extrapolates badly to other scenes. A phase whose steps name more than one kernel is
fitted once the other kernels are known (steps naming none are priced at the op's one price and
subtracted).

The render: t = c0 + a_T N_T + a_S N_S + a_P N_P over every rank's region of those frames (NNLS on
relative residuals, a_T kept in the fit), the region's true counts beside its CPU seconds. c0 (the
per-call set-up, under a millisecond) is reported, not priced: the model's render has no call cost.
T_BB likewise, as the kernel "bbox": t = call + a N + b K over every rank's T_BB (the boxes, the
culling and the scene's rows of its share of the triangle list, as the frame does them), N the
triangles of the rank's share and K the boxes it keeps after culling: a kept box costs several
times a culled triangle, and the view decides how many are kept (the paper's T_BB, what the CC is
priced on, is per triangle of the share).

ORB-1D's frame runs the distributed levels (orb1d.py), not one kernel per phase: its decomposition
phases are priced per op; its renders are samples of the render fit like every other.
"""
from __future__ import annotations

import numpy as np

from sortfirst.core.workcounts import KERNEL_BOX, KERNEL_CALL, Compute, Exchange

PHASES = ("T_WL", "T_S", "T_R")
# the calibration scenes: the documented views of the host dataset that the validation (views 0 and
# 3) does not use: along x, from above, and two obliques (the validation's view 3 is an oblique too)
CALIBRATION_VIEWS = ("1", "2", "4", "5")
SKIP = ("ORB-1D",)  # its frame runs the distributed levels (orb1d.py), not one kernel per phase


def calibration_ranks(cores: int) -> tuple[int, ...]:
    """The rank counts the calibration frames run at: 2, and 4 when the host has 4 cores or more
    (never more ranks than cores: an oversubscribed rank's time is the other ranks' too)."""
    return (2, 4) if cores >= 4 else (2,)


def _median_cpu(rank: dict, phase: str) -> float:
    return float(np.median([t.get("cpu", {}).get(phase, 0.0) for t in rank["times"]]))


def frame_samples(scene, results: list[dict], P: int, workload: str, machine, mesh: int | None = None,
                  seed: int = 0, distribution: str = "block") -> tuple[list, list, list]:
    """From one MPI run (frame.py's results, one per algorithm): (kernel samples
    [(phase, seconds, [(kernel, {op: count}, boxes) per Compute step])] per rank and phase, render
    samples [(seconds, (N_T, N_S, N_P))] per rank, T_BB samples [(seconds, triangles of the share,
    boxes kept after culling)] per rank)."""
    from sortfirst.simulator.pricing import exchange_bytes, measured_exchange
    from . import predict
    from .frame import owner_digest
    samples, renders, bbs = [], [], []
    for got in results:
        alg = got["algorithm"]
        d, counts, _ = predict.prepare(scene, alg, P, mesh, workload, machine, seed, distribution)
        if "owner_sha256" in got and got["owner_sha256"] != owner_digest(d.owner):
            # the ranks' counts would be paired with another decomposition's work log
            raise RuntimeError(f"calibrate --host: {alg}'s MPI frame decomposed differently from this process")
        ranks = got["ranks"]
        for r, rank in enumerate(ranks):
            if rank.get("counts", {}).get("bbox_created", 0) > 0:
                bbs.append((_median_cpu(rank, "T_BB"), float(rank["counts"]["bbox_created"]),
                            float(rank["counts"]["boxes"])))
            if int(counts[r][0]) > 0:
                renders.append((_median_cpu(rank, "T_render"), tuple(float(c) for c in counts[r])))
        if alg in SKIP:
            continue
        comm = sum(measured_exchange(exchange_bytes(s, i, P), machine) or 0.0
                   for i, s in enumerate(d.work.steps) if isinstance(s, Exchange) and s.phase == "T_R")
        for r, rank in enumerate(ranks):
            for ph in PHASES:
                steps = [(s.kernel, {op: float(v[r]) for op, v in s.kernel_counts().items()},
                          0.0 if s.boxes is None else float(s.boxes[r]))
                         for s in d.work.steps if isinstance(s, Compute) and s.phase == ph]
                t = _median_cpu(rank, ph) - (comm if ph == "T_R" else 0.0)
                samples.append((ph, max(t, 0.0), steps))
    return samples, renders, bbs


def fit_kernels(samples, machine) -> tuple[dict, dict]:
    """({kernel: {"call" | "box" | op: seconds}}, {kernel: fit summary}) from phase samples;
    `machine` prices the steps that name no kernel."""
    from sortfirst.experiments.calibration.nnls import nnls
    cols_of = (KERNEL_CALL, KERNEL_BOX, "work")
    rows = []  # (t, t_all, {kernel: {"call": calls, "box": boxes, "work": seconds at the ops' one price}})
    ops_of: dict[str, set] = {}
    for phase, t, steps in samples:
        known, per = 0.0, {}
        for kernel, counts, boxes in steps:
            work = sum(c * machine.cost(op) for op, c in counts.items())
            if not kernel:
                known += work
                continue
            cols = per.setdefault(kernel, dict.fromkeys(cols_of, 0.0))
            cols[KERNEL_CALL] += 1.0
            cols[KERNEL_BOX] += boxes
            cols["work"] += work
            ops_of.setdefault(kernel, set()).update(counts)
        if per:
            rows.append((max(t - known, 0.0), t, per))
    prices: dict[str, dict] = {}
    summary: dict[str, dict] = {}
    fitted: dict[str, np.ndarray] = {}  # kernel -> (call, box, scale)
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
                t_k = t - sum(float(np.array([per[j][c] for c in cols_of]) @ fitted[j]) for j in per if j != k)
                solo.setdefault(k, []).append((max(t_k, 0.0), t_all, per[k]))
            else:
                rest.append((t, t_all, per))
        if not solo and not rest:  # every kernel of the remaining phases is priced
            break
        if not solo:  # kernels that only ever run together: the first of them takes the time
            t, t_all, per = rest[0]
            k = sorted(k for k in per if k not in prices)[0]
            solo[k] = [(t, t_all, per[k])]
        for k, obs in solo.items():
            A = np.array([[cc[c] for c in cols_of] for _, _, cc in obs])
            t = np.array([o[0] for o in obs])
            w = 1.0 / np.maximum(np.array([o[1] for o in obs]), 1e-6)  # relative to the phase's time
            x = nnls(A * w[:, None], t * w)
            fitted[k] = np.asarray(x, dtype=np.float64)
            call, box, scale = (float(v) for v in x)
            prices[k] = {KERNEL_CALL: call, **({KERNEL_BOX: box} if box > 0 else {}),
                         **{op: float(scale * machine.cost(op)) for op in sorted(ops_of[k])}}
            rel = np.abs(A @ x - t) / np.maximum(t, 1e-9)
            summary[k] = {"samples": len(t), "call_s": call, "box_s": box, "op_scale": scale,
                          "median_rel_residual": float(np.median(rel)), "max_rel_residual": float(rel.max())}
        pending = rest
    return prices, summary


def fit_render(renders) -> dict:
    """t = c0 + a_T N_T + a_S N_S + a_P N_P by NNLS on relative residuals (a_T kept in the fit):
    {"c0", "render_triangle", "render_span", "render_pixel", "samples", "median_rel_residual",
    "max_rel_residual"}; None coefficients where the samples cannot give a_T > 0."""
    from sortfirst.experiments.calibration.nnls import nnls
    t = np.array([s for s, _ in renders], dtype=np.float64)
    X = np.array([c for _, c in renders], dtype=np.float64).reshape(-1, 3)
    A = np.column_stack([np.ones(len(t)), X])
    w = 1.0 / np.maximum(t, 1e-9)
    coef = nnls(A * w[:, None], t * w)
    if coef[1] <= 0:  # N_T collinear with N_S: the best fit with alpha_T kept in it
        coef = nnls(A * w[:, None], t * w, keep=1)
    rel = np.abs(A @ coef - t) / np.maximum(t, 1e-9)
    return {"c0": float(coef[0]), "render_triangle": float(coef[1]), "render_span": float(coef[2]),
            "render_pixel": float(coef[3]), "samples": int(len(t)),
            "median_rel_residual": float(np.median(rel)) if len(t) else float("nan"),
            "max_rel_residual": float(rel.max()) if len(t) else float("nan")}


def fit_bbox(bbs) -> dict:
    """The "bbox" kernel's prices, t = call + a N + b K (N triangles of the share, K boxes kept after
    culling), by NNLS on relative residuals: {"call", "bbox_create": a, "box": b, "samples",
    "median_rel_residual"} (None prices: no sample). Culling a triangle and keeping its box (its
    scene row, data and box) cost differently, and a view decides how many are kept."""
    from sortfirst.experiments.calibration.nnls import nnls
    t = np.array([s[0] for s in bbs], dtype=np.float64)
    X = np.array([s[1:] for s in bbs], dtype=np.float64).reshape(-1, 2)
    none = {"call": None, "bbox_create": None, "box": None, "samples": int(len(t)), "median_rel_residual": float("nan")}
    if not len(t) or not (X[:, 0] > 0).all():
        return none
    A = np.column_stack([np.ones(len(t)), X])
    w = 1.0 / np.maximum(t, 1e-9)  # minimise sum ((predicted - t) / t)^2
    coef = nnls(A * w[:, None], t * w)
    if coef[1] <= 0:  # no price per triangle of the share (samples too alike): the micro-benchmark's stays
        return none
    rel = np.abs(A @ coef - t) / np.maximum(t, 1e-9)
    return {"call": float(coef[0]), "bbox_create": float(coef[1]), "box": float(coef[2]), "samples": int(len(t)),
            "median_rel_residual": float(np.median(rel))}


def host_kernel_prices(dataset: str, views, algorithms, machine, ranks=(2,), repeat: int = 3,
                       data_dir: str | None = None, mpiexec: str | None = None, timeout: float = 600,
                       progress=None, size: tuple[int, int] = (512, 512)) -> tuple[dict, dict, dict, dict]:
    """Run the MPI frame on the calibration scenes and fit every kernel's prices and the render's:
    ({kernel: {price: seconds}}, {kernel: fit summary}, the render fit (fit_render), T_BB's (fit_bbox)).
    `machine`: the host model so far (micro-benchmarked op prices, measured collective curves, the
    weighted model's alphas); `size`: the frames' screen (W, H)."""
    from sortfirst.algorithms.scene.build import build_scene
    from . import predict
    from .frame_runs import Request, run_frames
    samples, renders, bbs = [], [], []
    for view in views:
        scene = build_scene(dataset, view, size[0], size[1], data_dir)
        for workload in ("count", "weighted"):
            for P in ranks:
                if progress:
                    progress(f"{dataset} view {view} {workload} P={P}: MPI frames of {len(algorithms)} algorithms")
                req = Request(dataset, view, P=P, workload=workload, repeat=repeat, width=size[0], height=size[1],
                              data_dir=data_dir,
                              mpiexec=mpiexec, timeout=timeout, oversubscribe=True)
                out, _ = run_frames(scene, req, list(algorithms), predict.weights_for(workload, machine))
                s, r, b = frame_samples(scene, out["results"], P, workload, machine)
                samples += s
                renders += r
                bbs += b
    prices, summary = fit_kernels(samples, machine)
    return prices, summary, fit_render(renders), fit_bbox(bbs)
