"""How steady this host's speed is: the same single-thread full-screen render, timed frame after
frame in one process, on each core in turn (pinned where the OS allows it).

The MPI validation can check a prediction only to within the host's own spread on identical work.
This probe measures that spread without MPI, the frame, the decomposition or the model: one scene,
one call, the same pixels every time. Process CPU seconds are reported beside the wall seconds, so
waiting for a core (another job) is told apart from the core running the same instructions slower.

    .venv/bin/python benchmarks/validation/host_speed.py [--dataset bluntfin] [--view 0] [--frames 30]

writes benchmarks/results/host_speed.json (then `benchmarks/generators/report.py --stamp host_speed`).
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks" / "generators"))
from report import write_result  # noqa: E402  (the result file's format, one definition)


def _args(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--dataset", default="bluntfin")
    p.add_argument("--view", default="0")
    p.add_argument("--size", type=int, default=512, help="screen width and height in pixels")
    p.add_argument("--frames", type=int, default=30, help="timed frames per core, after one warm-up frame")
    p.add_argument("--json-out", default=str(ROOT / "benchmarks" / "results" / "host_speed.json"))
    p.add_argument("--smoke", action="store_true", help="a tiny synthetic scene, 3 frames, output to a temporary file")
    a = p.parse_args(argv)
    if a.smoke:
        import tempfile
        a.dataset, a.size, a.frames = "synthetic:dims=8x8x8,seed=0", 32, 3
        a.json_out = str(Path(tempfile.mkdtemp(prefix="host-speed-")) / "host_speed.json")
    return a


def cores() -> list[int | None]:
    """The cores to pin to in turn ([None]: this OS cannot pin, one unpinned run)."""
    if not hasattr(os, "sched_getaffinity"):
        return [None]
    return sorted(os.sched_getaffinity(0))


def time_frames(draw, frames: int) -> list[tuple[float, float, float, float, int]]:
    """(wall, CPU, user, system seconds, page faults) of `draw()` per frame, after one untimed
    warm-up call. User beside system time and the faults tell a slower core from the kernel's work
    (allocation, page faults) that the same call may cost at one time and not another."""
    import resource
    draw()
    out = []
    for _ in range(frames):
        w, c, t, r = time.perf_counter(), time.process_time(), os.times(), resource.getrusage(resource.RUSAGE_SELF)
        draw()
        t1, r1 = os.times(), resource.getrusage(resource.RUSAGE_SELF)
        out.append((time.perf_counter() - w, time.process_time() - c, t1.user - t.user, t1.system - t.system,
                    (r1.ru_minflt + r1.ru_majflt) - (r.ru_minflt + r.ru_majflt)))
    return out


def summary(cpu: list[float]) -> dict:
    """min, median, max, max / min and the share of frames over 1.1 x the fastest."""
    t = np.array(cpu)
    return {"min": float(t.min()), "median": float(np.median(t)), "max": float(t.max()),
            "max_over_min": float(t.max() / t.min()), "share_over_1.1_min": float(np.mean(t > 1.1 * t.min()))}


def main(argv=None) -> int:
    from sortfirst.algorithms.render.renderer import render
    from sortfirst.algorithms.render.transfer_function import default_path, load
    from sortfirst.algorithms.scene.build import build_scene
    a = _args(argv)
    scene = build_scene(a.dataset, a.view, a.size, a.size, None)
    tf = load(default_path(a.dataset))
    load_start = os.getloadavg()
    home = os.sched_getaffinity(0) if hasattr(os, "sched_getaffinity") else None
    rows, per_core = [], {}
    try:
        for core in cores():
            if core is not None:
                os.sched_setaffinity(0, {core})
            got = time_frames(lambda: render(scene, tf, threads=1, checked=True), a.frames)
            rows += [[core, i, *g] for i, g in enumerate(got)]
            per_core[core] = summary([g[1] for g in got])
    finally:
        if home is not None:
            os.sched_setaffinity(0, home)
    every = summary([r[3] for r in rows])  # the CPU column
    notes = [f"{a.dataset} view {a.view} at {a.size} x {a.size}, the renderer on one thread, {a.frames} timed "
             "frames per core after one warm-up frame, pinned to each core in turn",
             "process CPU seconds per frame, all cores: min {min:.3f}, median {median:.3f}, max {max:.3f} s; "
             "max / min {max_over_min:.2f}; {share:.0%} of frames over 1.1 x the fastest".format(
                 share=every["share_over_1.1_min"], **every),
             f"system seconds in all {sum(r[5] for r in rows):.2f} of {sum(r[3] for r in rows):.2f} CPU seconds; "
             f"page faults in all {sum(r[6] for r in rows)}"]
    notes += [f"core {k}: min {s['min']:.3f}, median {s['median']:.3f}, max {s['max']:.3f} s (max / min "
              f"{s['max_over_min']:.2f})" for k, s in per_core.items()]
    write_result(a.json_out, "benchmarks/validation/host_speed.py", argv or sys.argv[1:],
                 "The host's speed on identical work (one render, frame after frame)",
                 ["core", "frame", "wall_s", "cpu_s", "user_s", "system_s", "page_faults"], rows, notes, load_start)
    print("\n".join(notes))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
