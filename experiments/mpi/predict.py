"""The simulator's prediction of an MPI frame, and the measured phases beside it.

Same chain as `sortfirst simulate` (experiments/runs/pipeline.py): the same scene, decomposition and
workload model, the true region counts, priced on the `host` machine. The final gather is priced
with the bytes the MPI program sends (float64 RGBA: 32 bytes per pixel).
"""
from __future__ import annotations

import numpy as np

from sortfirst.core.workcounts import PHASES as MODEL_PHASES

PHASES = MODEL_PHASES + ("T_gather",)
GATHER_BYTES_PER_PIXEL = 32


def weights_for(workload: str, machine) -> dict | None:
    """Relative Eq. 1 weights (alpha_T = 1) the ranks use: the machine's partitioner estimate, else its
    render costs (pipeline.workload_model)."""
    if workload != "weighted":
        return None
    from sortfirst.experiments.runs.pipeline import workload_model
    m = workload_model("weighted", machine)
    return {"alpha_S": m.alpha_S, "alpha_P": m.alpha_P}


def prepare(scene, algorithm: str, P: int, mesh: int | None, workload: str, machine, seed: int = 0,
            distribution: str = "block"):
    """(decomposition, (P, 3) true counts, frame program) of the frame on `machine`."""
    from sortfirst.algorithms.decompose.registry import decompose, default_mesh, get
    from sortfirst.algorithms.render.counts import frame_counts, region_work
    from sortfirst.algorithms.workload.context import WorkloadContext
    from sortfirst.algorithms.workload.model import WorkloadModel
    from sortfirst.experiments.runs.frames import frame_program
    ctx = WorkloadContext.from_scene(scene, WorkloadModel.from_machine(workload, machine))
    n = (default_mesh(scene.width, scene.height) if mesh is None else mesh) if get(algorithm).uses_mesh else None
    # the records the frame migrates (program.primitive_bytes: 52 B on the host model)
    d = decompose(algorithm, ctx, P, n, seed=seed, distribution=distribution, item_bytes=machine.primitive_bytes)
    if machine.curves and algorithm != "ORB-1D" and P > 1:
        _frame_sum_bytes(d.work, ctx, algorithm, n)
    counts = region_work(scene, d.owner, d.indptr, d.indices, P).true
    return d, counts, frame_program(scene, d, counts, frame_counts(scene).true[0], GATHER_BYTES_PER_PIXEL)


def _frame_sum_bytes(work, ctx, algorithm: str, n) -> None:
    """The bytes the frame's T_GS Allreduce sends (float64 arrays) on the first global sum of T_GS
    (the others, e.g. HJD's stripe arrays, the frame sums inside its replicated T_S)."""
    from sortfirst.core.workcounts import GlobalSum
    from .frame import allreduce_bytes
    for s in work.steps:
        if isinstance(s, GlobalSum) and s.phase == "T_GS":
            s.actual_bytes = allreduce_bytes(ctx, algorithm, n)
            return


def predicted_phases(fp, machine) -> dict:
    """The frame's consecutive phases (simulator/pricing.py: from the last node finishing what
    came before to the last node finishing the phase, what barriers between phases measure) and
    the total they add up to."""
    from sortfirst.simulator.frame import simulate_frame
    r = simulate_frame(fp, machine)
    return {**{ph: float(r.phases.get(ph, 0.0)) for ph in PHASES}, "total": r.total}


def frame_phases(ranks: list[dict], cpu: bool = False) -> dict:
    """Per phase and for the total, the slowest rank's time in each timed frame, in frame order
    (phases start after a barrier); cpu: in the ranks' CPU seconds instead of wall seconds."""
    K = len(ranks[0]["times"])
    pick = (lambda r, i: r["times"][i].get("cpu", {})) if cpu else (lambda r, i: r["times"][i])
    out = {ph: [float(max(pick(r, i).get(ph, 0.0) for r in ranks)) for i in range(K)] for ph in PHASES}
    out["total"] = [float(sum(out[ph][i] for ph in PHASES)) for i in range(K)]
    return out


def measured_phases(frames: dict) -> dict:
    """What a measurement reports: the median over the timed frames (frame_phases) of each phase's
    slowest rank, and of the frames' totals."""
    return {ph: float(np.median(ts)) for ph, ts in frames.items()}


def relative_errors(measured: dict, predicted: dict) -> dict:
    """(predicted - measured) / measured per phase; None where nothing was measured."""
    return {ph: ((predicted[ph] - measured[ph]) / measured[ph] if measured[ph] > 0 else None)
            for ph in measured}
