"""One measurement: the frame run for real on P MPI ranks beside the simulator's prediction."""
from __future__ import annotations

import numpy as np

from sortfirst.core.errors import InputError

from .frame_runs import HOST_NAME, Request, run_frames
from .host import check_host_file, host_machine_path  # noqa: F401 (host_machine_path: re-exported)


def load_host(ref: str = HOST_NAME, P: int = 1):
    """The machine to predict with: `host` = the calibrated file in the cache (or a machine named
    host); with more ranks than its nodes (oversubscribed) its node count is raised to P."""
    from sortfirst.machine_models.spec import known_machines, load_machine
    if ref == HOST_NAME and HOST_NAME not in known_machines():
        path = host_machine_path()
        if not path.is_file():
            raise InputError(f"no host machine model at {str(path)!r}: run `sortfirst calibrate --host` first")
        ref = str(path)
    m = load_machine(ref)
    check_host_file(m)
    return (load_machine(ref, {"nodes": P}) if P > m.nodes else m), P > m.nodes


def measure(req: Request, env: dict | None = None) -> dict:
    """Run the MPI frame and predict it; the result of `sortfirst measure --json`."""
    return measure_all(req, [req.algorithm], env)[0]


def measure_all(req: Request, algorithms: list[str], env: dict | None = None,
                image_out: str | None = None) -> list[dict]:
    """`measure` for several algorithms in one MPI run (one start-up, the scene loaded once)."""
    import os

    from sortfirst.algorithms.scene.build import build_scene
    from . import launch, predict
    from .frame import owner_digest
    launch.check_ranks(req.P, req.oversubscribe, req.mpiexec)  # cores and MAX_P, before any work
    launch.launcher(req.P, req.mpiexec)  # no MPI -> exit 2 before any work
    machine, over = load_host(req.machine, req.P)
    load_start = list(os.getloadavg())
    scene = build_scene(req.dataset, req.view, req.width, req.height, req.data_dir)
    out, wall = run_frames(scene, req, algorithms, predict.weights_for(req.workload, machine), env, image_out)
    load = {"start": load_start, "end": list(os.getloadavg())}  # 1, 5, 15 min: a shared host shows here
    rows = []
    for alg, got in zip(algorithms, out["results"]):
        d, counts, fp = predict.prepare(scene, alg, req.P, req.mesh, req.workload, machine, req.seed,
                                        req.distribution)
        predicted = predict.predicted_phases(fp, machine)
        frames, frames_cpu = predict.frame_phases(got["ranks"]), predict.frame_phases(got["ranks"], cpu=True)
        measured, measured_cpu = predict.measured_phases(frames), predict.measured_phases(frames_cpu)
        rank_counts = [r["counts"] for r in got["ranks"]]
        ntsp = np.array([[c["N_T"], c["N_S"], c["N_P"]] for c in rank_counts], dtype=np.int64)
        rows.append({"P": req.P, "algorithm": alg, "dataset": req.dataset, "view": str(req.view),
                     "workload": req.workload, "machine": machine.name, "oversubscribed": over,
                     "repeat": req.repeat, "measured": measured, "predicted": predicted,
                     "error": predict.relative_errors(measured, predicted),
                     "measured_cpu": measured_cpu, "error_cpu": predict.relative_errors(measured_cpu, predicted),
                     "frames": frames, "frames_cpu": frames_cpu,
                     "image_equal": bool(got["image_equal"]),
                     "decomposition_equal": got["owner_sha256"] == owner_digest(d.owner),
                     "counts_equal": bool(np.array_equal(ntsp, counts)),
                     "ranks": rank_counts, "mpi_library": out["mpi_library"], "load_average": load,
                     "wall_seconds": wall / len(algorithms)})
    return rows
