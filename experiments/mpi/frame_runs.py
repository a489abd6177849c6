"""Running the MPI frame (frame.py) of several algorithms on P ranks: what `sortfirst measure`
measures and what `sortfirst calibrate --host` prices the host's kernels from."""
from __future__ import annotations

import json
import tempfile
from dataclasses import dataclass
from pathlib import Path

HOST_NAME = "host"


@dataclass
class Request:
    dataset: str
    view: str = "0"
    algorithm: str = "HHD"
    P: int = 2
    mesh: int | None = None
    workload: str = "count"
    repeat: int = 3
    width: int = 512
    height: int = 512
    data_dir: str | None = None
    seed: int = 0
    distribution: str = "block"
    machine: str = HOST_NAME
    mpiexec: str | None = None
    timeout: float = 600.0
    oversubscribe: bool = False  # up to launch.MAX_OVERSUBSCRIBE ranks per core of this host


def run_frames(scene, req: Request, algorithms: list[str], weights: dict | None, env: dict | None = None,
               image_out: str | None = None) -> tuple[dict, float]:
    """Run the MPI frame of every algorithm on req.P ranks (one start-up, the scene loaded once):
    (frame.py's output: per algorithm each rank's phase times and CPU seconds per repeat and its
    counts, wall seconds of the run). `weights`: the weighted model's relative alphas (None: count)."""
    from . import launch
    from sortfirst.core import limits
    launch.check_ranks(req.P, req.oversubscribe, req.mpiexec)  # cores and MAX_P, before any work
    launch.launcher(req.P, req.mpiexec)  # no MPI -> exit 2 before any work
    if not req.mpiexec:  # every rank of this host builds the same scene again
        per_rank = (launch.RANK_BYTES + scene.triangles_total * limits.BYTES_PER_TRIANGLE
                    + len(scene.vertices) * limits.BYTES_PER_POINT + limits.screen_bytes(req.width, req.height))
        limits.require(f"-P {req.P}: {req.P} MPI ranks, each with the scene", req.P * per_rank)
    with tempfile.TemporaryDirectory(prefix="sortfirst-measure-") as tmp:
        spec = {"dataset": req.dataset, "view": req.view, "width": req.width, "height": req.height,
                "data_dir": req.data_dir, "algorithm": list(algorithms), "mesh": req.mesh,
                "repeat": req.repeat, "seed": req.seed, "distribution": req.distribution,
                "weights": weights, "status_dir": tmp, "image_out": image_out}
        spec_path, out_path = Path(tmp) / "spec.json", Path(tmp) / "out.json"
        spec_path.write_text(json.dumps(spec))
        wall = launch.run("sortfirst.experiments.mpi.frame", [str(spec_path), str(out_path)], req.P,
                          mpiexec=req.mpiexec, timeout=req.timeout, env=env, status_dir=tmp, cleanup=(tmp,))
        return json.loads(out_path.read_text()), wall
